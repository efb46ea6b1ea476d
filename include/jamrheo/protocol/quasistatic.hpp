#pragma once
// Quasistatic shear (docs/model.md, protocol 5): strain steps, each an affine step x -> x + dgamma y with
// the Lees–Edwards offset shifted by dgamma Ly, followed by re-minimisation of the disks at fixed
// box (FIRE, then Newton on the Hessian). Contact changes (docs/model.md, protocol 6) are counted against
// the network at gamma = 0 and logged step by step.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/protocol/frame.hpp"
#include "jamrheo/protocol/run_status.hpp"

namespace jamrheo::protocol {

enum class StrainSchedule {
  kFixed,  ///< equal steps gamma_step up to gamma_max
  kLog,    ///< `steps` strains log-spaced from gamma_min to gamma_max
};
/// "fixed", "log".
std::string_view name(StrainSchedule s);
std::optional<StrainSchedule> parse_strain_schedule(std::string_view s);
std::string strain_schedule_names();

struct QuasistaticOptions {
  StrainSchedule schedule = StrainSchedule::kLog;
  double gamma_step = 1e-3;  ///< fixed schedule: step size
  double gamma_min = 1e-9;   ///< log schedule: first strain
  double gamma_max = 1e-2;   ///< final strain
  std::int64_t steps = 600;  ///< log schedule: number of strains from gamma_min to gamma_max
  double fire_tol = 1e-8;    ///< FIRE hands over to Newton at max|F| < fire_tol x mean contact force
  std::int64_t max_fire_iterations = 10'000'000;  ///< per step
  double plastic_tol = 1e-12;                     ///< an energy drop larger than plastic_tol x energy counts as plastic
  /// A configuration frame at every frame_every-th strain, counting from gamma = 0, and at the
  /// last (0: none); its H5MD time is the strain.
  std::int64_t frame_every = 0;
  /// At every strain the lowest non-trivial eigenvalue of the backbone Hessian
  /// (physics::soft_modes): it goes to zero as the packing approaches a plastic instability.
  bool soft_modes = true;
};

struct QuasistaticStep {
  double gamma, sigma_xy, dsigma_xy, p, energy, z, max_force;
  double energy_affine;  ///< energy right after the affine step, before re-minimisation
  std::int64_t contacts, n_make, n_break, changed, fire_iterations, newton_iterations, plastic;
  double n_cc;
  double soft_mode;  ///< lowest non-trivial Hessian eigenvalue (NaN: not computed, or unjammed)
};

/// A pair that is in contact at this step and was not at the previous one (kind +1), or the reverse.
struct StepContactChange {
  std::int64_t step;
  double gamma;
  std::int32_t i, j, kind;
};

struct QuasistaticRun {
  QuasistaticOptions options;
  std::vector<QuasistaticStep> steps;  ///< steps[0] is gamma = 0
  std::vector<StepContactChange> changes;
  std::vector<Frame> frames;         ///< with QuasistaticOptions::frame_every; Frame::sample indexes steps
  double G0 = 0.0;                   ///< Hessian, for sigma / (G0 gamma)
  double first_change_gamma = -1.0;  ///< strain of the first contact change (-1: none)
  std::int64_t plastic_events = 0;
  std::int64_t unjammed_steps = 0;     ///< strains at which no contact carried load (packing unjammed)
  double first_unjammed_gamma = -1.0;  ///< the first of them (-1: none)
  double wall = 0.0;
  RunStatus status = RunStatus::kRunning;
  std::string message;
};

/// The strains of the schedule (gamma = 0 first).
std::vector<double> quasistatic_strains(const QuasistaticOptions& opt);

/// Shear `packing` quasistatically. `after_step` is called after every step (for checkpoints);
/// `should_stop` is polled between steps. A minimisation that does not converge sets status
/// kFailed and throws ConvergenceError after calling after_step.
void quasistatic(const State& packing, double alpha, QuasistaticRun& run,
                 const std::function<void(const QuasistaticRun&)>& after_step = {},
                 const std::function<bool()>& should_stop = {});

/// Made and broken pairs between two sorted contact lists.
struct ContactDiff {
  std::vector<std::pair<std::int32_t, std::int32_t>> made, broken;
};
ContactDiff diff_contacts(const std::vector<std::pair<std::int32_t, std::int32_t>>& before,
                          const std::vector<std::pair<std::int32_t, std::int32_t>>& after);

/// The contact-change density (docs/model.md, protocol 6): n_cc = (N_make + N_break) / N, contacts made
/// and broken against the network at zero strain, per disk.
inline double contact_change_density(std::int64_t made, std::int64_t broken, std::size_t n_disks) {
  return static_cast<double>(made + broken) / static_cast<double>(n_disks);
}

}  // namespace jamrheo::protocol
