#pragma once
// Building blocks of the key tables (protocol/keys.hpp, the loadings' own tables): one spec per
// key, and the keys every run of the dynamics shares (the integrator, the scene, the grazing
// rule, frames, checkpoints), with what a loading chooses among them.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "jamrheo/protocol/options.hpp"

namespace jamrheo::protocol {

OptionSpec real_key(const char* key, double def, double lo, double hi, const char* units, std::string help,
                    bool lo_exclusive = false);
OptionSpec int_key(const char* key, std::int64_t def, double lo, double hi, std::string help);
OptionSpec bool_key(const char* key, bool def, std::string help);
OptionSpec text_key(const char* key, std::string_view def, std::string help);
/// A key that defines the run (the strain, the output grid, the scene, the integrator, the
/// grazing rule): --resume keeps its stored value.
OptionSpec fixed(OptionSpec s);

/// What a loading chooses among the shared keys of a run.
struct RunKeyChoices {
  bool samples_per_decade = true;  ///< log-spaced outputs (an oscillation's are per cycle)
  bool dynamics = false;           ///< the `dynamics` key (full or linearised about the strained packing)
  /// The default of subtract_residual_forces, and why where it is on.
  bool subtract_residual_forces = false;
  std::string residual_forces_why;
  std::string atol_help;  ///< the help of atol_scale (empty: in units of the imposed strain)
  /// stop_when_relaxed and relaxed_tol, with these helps (empty: not keys of the loading).
  std::string stop_help, relaxed_help;
};

/// The shared keys of a run, in their one order.
std::vector<OptionSpec> run_keys(const RunKeyChoices& c);

/// A table of the loading's own keys followed by the shared ones.
Options loading_table(std::string_view protocol, std::vector<OptionSpec> own, const RunKeyChoices& c);

}  // namespace jamrheo::protocol
