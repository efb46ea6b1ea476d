#pragma once
// The key table of every protocol: each key of its protocol file (and --flag of the command line)
// with its type, default, allowed range, units and help text, and the typed run options it
// resolves to. The defaults are those of the library's option structs (PrepareOptions,
// RelaxOptions with StepStrain or LinearShear, QuasistaticOptions), read from them: one owner for each default and
// range, used by the command line, the study parser and the tests alike.
#include <cstdint>
#include <string>
#include <vector>

#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/protocol/options.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

Options prepare_keys();
Options relax_keys();
/// The relax keys of the integrator and the scene, with gamma_dot, gamma_min and gamma_max in
/// place of gamma0 and the times (and without the relaxation-only keys).
Options startup_keys();
/// Shear reversal: gamma_dot, gamma_min, gamma_reverse, gamma_end, legs, and the keys of the
/// integrator and the scene.
Options reverse_keys();
/// Oscillation: gamma0, omega, cycles and points_per_cycle, the sweep keys, and the keys of the
/// integrator and the scene (no samples_per_decade: the outputs are points_per_cycle per period).
Options oscillate_keys();
/// Creep: sigma, box_inertia, t_min, t_end, stop_when_relaxed, and the keys of the integrator and
/// the scene (the stiff integrators only; subtract_residual_forces on by default).
Options creep_keys();
Options quasistatic_keys();

/// The key table of a loading's protocol: relax_keys() for a StepStrain, startup_keys(),
/// reverse_keys(), oscillate_keys() or creep_keys() for the others (reading a run file's
/// /meta/protocol).
Options loading_keys(const Loading& l);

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

/// The typed options of resolved keys, with the checks across keys; `origin` names where the
/// values came from (a file, "relax options") in the messages of InputError.
minimize::PrepareOptions prepare_from(const Options& o);
/// For relax_keys() a StepStrain; for startup_keys() a LinearShear; for reverse_keys() a
/// ShearReversal; for creep_keys() a Creep; for oscillate_keys() an
/// Oscillation (of the keys gamma0 and omega; the sweep's points are oscillation_sweep_from).
RelaxOptions relax_from(const Options& o, const std::string& origin);
QuasistaticOptions quasistatic_from(const Options& o, const std::string& origin);

/// A resumed relaxation or start-up continues the stored run: the keys that define it (marked
/// OptionSpec::fixed_on_resume in the tables: the strain, the output grid, the scene, the
/// integrator and the grazing rule) keep their stored values. `resumed` is `stored` with the
/// overrides of the resuming command applied; InputError naming the first key they change. The
/// others (t_end or gamma_max, tolerances, budgets, checkpoints, stop_when_relaxed) may change.
void check_resume(const Options& stored, const Options& resumed, const std::string& origin);

}  // namespace jamrheo::protocol
