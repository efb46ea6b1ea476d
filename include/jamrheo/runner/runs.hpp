#pragma once
// A protocol run against its files, the layer the command line and a study's samples call: the
// keys resolved into the protocol's options, the packing read and checked, the output checked
// writable before any work, checkpoints and the final file written, an interrupted run resumed
// from its file. Nothing here prints; reports.hpp turns the results into text.
#include <functional>
#include <string>
#include <vector>

#include "jamrheo/io/exchange.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/minimize/strain_step.hpp"
#include "jamrheo/physics/modes.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/physics/observables.hpp"
#include "jamrheo/protocol/options.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::runner {

/// FileError before any computation if `output` cannot be written.
void check_writable(const std::string& output);

/// What may become of an output file that already exists.
enum class ExistingOutput {
  kKeep,       ///< refuse the run (the default: a result is never replaced without a word)
  kOverwrite,  ///< --overwrite: replace it
  kResume,     ///< --resume: continue the run it holds
};
/// The outputs of one command, checked before any work: InputError if an output is the same file
/// as an input (through symlinks, hard links or relative paths) or as another output;
/// OutputExistsError if an output exists and `existing` is kKeep (`resumable`: the message
/// names --resume too); FileError if one cannot be written. Empty paths are skipped.
void claim_outputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                   ExistingOutput existing, bool resumable = false);

/// The /meta of a new output: the command, the resolved keys (and the protocol file's text), the
/// packing's seed, the time it began.
io::Meta new_meta(const protocol::Options& keys, const std::string& argv, std::int64_t seed);

struct Prepared {
  minimize::PrepareOptions options;
  minimize::PrepareResult result;
  physics::PackingObservables observables;
};
/// Prepare a packing from resolved prepare_keys(), in memory.
Prepared prepare_packing(const protocol::Options& keys);
/// Write a prepared packing, with its summary (/summary), to `output`.
void write_prepared(const std::string& output, const Prepared& p, const io::Meta& meta);
/// Prepare a packing from resolved prepare_keys() and write it, with its summary, to `output`.
Prepared prepare(const protocol::Options& keys, const std::string& output, const std::string& argv);

/// What a relaxation or start-up is asked to do.
struct RelaxRequest {
  std::string packing;  ///< the packing file (unused on resume); with packing_data only its name in messages
  std::string output;   ///< "" : no file, the run is held in memory only (not on resume)
  /// relax_keys() or startup_keys(): resolved for a new run; on resume the table whose stored
  /// values the run continues with (the keys given are ignored; `overrides` apply).
  protocol::Options keys;
  bool resume = false;
  std::vector<std::string> overrides;  ///< key=value of the resuming command (check_resume)
  std::string argv;
  /// The packing itself (one a program holds in memory) instead of reading the file `packing`.
  const io::PackingData* packing_data = nullptr;
};

struct RelaxHooks {
  std::function<bool()> should_stop;                        ///< polled after every step
  std::function<void(const protocol::RelaxRun&)> progress;  ///< about once a second
  std::function<void(const std::string&)> warning;          ///< before the run starts
};

struct Relaxed {
  protocol::RelaxRun run;
  bool already_complete = false;  ///< resume of a finished run: nothing was done
  State packing;                  ///< the packing the run began from
  double alpha = 2.0;
  io::Meta meta;                  ///< as the output has it (io::write_relax of these writes it again)
};

/// Run, or resume, a relaxation or start-up. The output holds everything computed so far
/// whatever happens: checkpoints while it runs; when interrupted (status kInterrupted, returned);
/// on a solver failure (status failed; the ConvergenceError is rethrown).
Relaxed relax(const RelaxRequest& request, const RelaxHooks& hooks = {});

/// Quasistatic shear of the packing in `packing` with resolved quasistatic_keys(), written to
/// `output` after every strain; interrupted runs return with status kInterrupted.
protocol::QuasistaticRun quasistatic(const std::string& packing, const protocol::Options& keys,
                                     const std::string& output, const std::string& argv,
                                     const std::function<bool()>& should_stop = {});
/// The same of a packing in memory (`name` names it in messages); `output` "" : no file.
/// `after_step` (optional) after every strain.
protocol::QuasistaticRun quasistatic(const io::PackingData& packing, const std::string& name,
                                     const protocol::Options& keys, const std::string& output, const io::Meta& meta,
                                     const std::function<bool()>& should_stop = {},
                                     const std::function<void(const protocol::QuasistaticRun&)>& after_step = {});

/// G0 of a packing file both ways: from the Hessian, and by strain steps of +/-dgamma with
/// re-minimisation. `off_minimum` when the packing's residual force exceeds 1e-9 of the mean
/// contact force (G0 assumes a minimum).
struct Moduli {
  physics::HessianModulus hessian;
  minimize::StepModulus step;
  double dgamma = 0.0;
  bool off_minimum = false;
  double max_force = 0.0;
  physics::SoftModes soft_modes;  ///< the lowest non-trivial Hessian eigenvalues
};
/// The strain step of the re-minimisation: its default and allowed range.
inline constexpr double kModulusStrain = 1e-7, kModulusStrainMin = 1e-15, kModulusStrainMax = 1e-2;
/// InputError (naming `what`, the flag or argument) unless dgamma is in the allowed range.
void check_modulus_strain(double dgamma, const std::string& what);
Moduli modulus(const std::string& packing, double dgamma);
/// The same of a packing in memory; `name` names it in messages.
Moduli modulus(const io::PackingData& packing, const std::string& name, double dgamma);

/// `jamrheo export`: a packing file in `format`; or a run's frames (frame_every of a relaxation,
/// start-up or quasistatic run): all of them as extended XYZ, the last in text or LAMMPS data.
/// FileError for a run without frames.
struct Exported {
  std::size_t frames = 0, disks = 0;
};
Exported export_file(const std::string& file, const std::string& output, io::ExchangeFormat format);

/// The exit code a finished run stands for: kExitInterrupted for an interrupted one, else kExitOk.
int exit_code(protocol::RunStatus status);

}  // namespace jamrheo::runner
