#pragma once
// The key table of every protocol: each key of its protocol file (and --flag of the command line)
// with its type, default, allowed range, units and help text, and the typed run options it
// resolves to. The defaults are those of the library's option structs (PrepareOptions,
// RelaxOptions and its loadings, QuasistaticOptions), read from them: one owner for each default
// and range, used by the command line, the study parser and the tests alike.
#include <cstdint>
#include <string>
#include <vector>

#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/options.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

Options prepare_keys();
/// The key tables of the loadings' protocols (each loading's keys(), src/protocol/loadings/): its
/// own keys, then those of the integrator and the scene (run_keys).
Options relax_keys();
Options startup_keys();
Options reverse_keys();
/// With the sweep keys (oscillation_sweep_from).
Options oscillate_keys();
Options creep_keys();
Options quasistatic_keys();

/// The points of a frequency and amplitude sweep (the grid of both; a single point when neither
/// sweeps), frequencies running fastest.
struct OscillationPoint {
  double omega = 0.0, gamma0 = 0.0;
};
struct OscillationSweep {
  double omega_max = 0.0;  ///< 0: no frequency sweep
  std::int64_t omegas_per_decade = 2;
  double gamma0_max = 0.0;  ///< 0: no amplitude sweep
  std::int64_t gamma0s_per_decade = 2;
  std::vector<OscillationPoint> points;
  bool sweeps() const { return points.size() > 1 || omega_max != 0.0 || gamma0_max != 0.0; }
};
OscillationSweep oscillation_sweep_from(const Options& o, const std::string& origin);
/// The sweep's keys (omega_max, omegas_per_decade, gamma0_max, gamma0s_per_decade).
std::vector<OptionSpec> oscillation_sweep_keys();

/// The typed options of resolved keys, with the checks across keys; `origin` names where the
/// values came from (a file, "relax options") in the messages of InputError.
minimize::PrepareOptions prepare_from(const Options& o);
/// The run options of a loading's key table: the loading chosen by the table's name
/// (Loading::from_keys; an oscillation of the keys gamma0 and omega, the sweep's points are
/// oscillation_sweep_from), the integrator and the scene.
RelaxOptions relax_from(const Options& o, const std::string& origin);
QuasistaticOptions quasistatic_from(const Options& o, const std::string& origin);

/// A resumed relaxation or start-up continues the stored run: the keys that define it (marked
/// OptionSpec::fixed_on_resume in the tables: the strain, the output grid, the scene, the
/// integrator and the grazing rule) keep their stored values. `resumed` is `stored` with the
/// overrides of the resuming command applied; InputError naming the first key they change. The
/// others (t_end or gamma_max, tolerances, budgets, checkpoints, stop_when_relaxed) may change.
void check_resume(const Options& stored, const Options& resumed, const std::string& origin);

/// Each table's keys bound to the members of its struct (binder.hpp): the one declaration of
/// each option, from which the tables, their resolvers and the defaults tests come. The run keys
/// are all of them; run_keys takes those a loading chooses.
const Binder<RelaxOptions>& run_key_binder();
const Binder<OscillationSweep>& sweep_key_binder();
const Binder<minimize::PrepareOptions>& prepare_key_binder();
const Binder<QuasistaticOptions>& quasistatic_key_binder();

}  // namespace jamrheo::protocol
