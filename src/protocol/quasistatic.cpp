#include "jamrheo/protocol/quasistatic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/names.hpp"
#include "jamrheo/minimize/strain_step.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/physics/modes.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::protocol {
namespace {

using PairList = std::vector<std::pair<std::int32_t, std::int32_t>>;

PairList contacts_of(const State& s, const neighbor::NeighborList& nl) {
  PairList out;
  for (const auto& p : physics::contact_pairs(s, nl)) out.emplace_back(p.i, p.j);
  return out;
}

}  // namespace

ContactDiff diff_contacts(const PairList& before, const PairList& after) {
  ContactDiff d;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(d.made));
  std::set_difference(before.begin(), before.end(), after.begin(), after.end(), std::back_inserter(d.broken));
  return d;
}

namespace {
constexpr NameTable<StrainSchedule, 2> kScheduleNames{{{
    {StrainSchedule::kFixed, "fixed"},
    {StrainSchedule::kLog, "log"},
}}};
}  // namespace

std::string_view name(StrainSchedule s) { return kScheduleNames.name(s); }
std::optional<StrainSchedule> parse_strain_schedule(std::string_view s) { return kScheduleNames.parse(s); }
std::string strain_schedule_names() { return kScheduleNames.list(); }

std::vector<double> quasistatic_strains(const QuasistaticOptions& opt) {
  std::vector<double> g{0.0};
  if (opt.schedule == StrainSchedule::kFixed) {
    const auto n = static_cast<long>(std::floor(opt.gamma_max / opt.gamma_step + 1e-9));
    for (long k = 1; k <= n; ++k) g.push_back(static_cast<double>(k) * opt.gamma_step);
    if (g.back() < opt.gamma_max * (1 - 1e-12)) g.push_back(opt.gamma_max);
  } else {
    const double r = std::log(opt.gamma_max / opt.gamma_min);
    for (std::int64_t k = 0; k < opt.steps; ++k)
      g.push_back(opt.gamma_min *
                  std::exp(r * static_cast<double>(k) / static_cast<double>(std::max<std::int64_t>(opt.steps - 1, 1))));
  }
  return g;
}

void quasistatic(const State& packing, double alpha, QuasistaticRun& run,
                 const std::function<void(const QuasistaticRun&)>& after_step,
                 const std::function<bool()>& should_stop) {
  const auto wall0 = std::chrono::steady_clock::now();
  const auto& opt = run.options;
  const physics::PowerLawContact law{alpha, 1.0};
  try {
    run.G0 = physics::shear_modulus_hessian(packing, law).G0;
  } catch (const std::exception&) {
    run.G0 = std::nan("");
  }
  const auto strains = quasistatic_strains(opt);
  State s = packing;
  s.set_at_rest();
  neighbor::VerletCache nl;
  nl.update(s);
  const PairList initial = contacts_of(s, nl.list());
  PairList previous = initial;
  double sigma0 = 0.0, e_prev = 0.0;
  for (std::size_t k = 0; k < strains.size(); ++k) {
    QuasistaticStep st{};
    st.gamma = strains[k];
    if (k > 0) {
      // Affine step plus offset shift, with the non-affine displacements the linear response
      // predicts, then re-minimisation at fixed box. The box strain is the accumulated strain
      // itself, not a sum of rounded steps.
      const double dgamma = strains[k] - strains[k - 1];
      {
        State affine = s;
        minimize::affine_shear(affine, dgamma);
        affine.box.set_gamma(packing.box.gamma() + strains[k]);
        nl.update(affine);
        st.energy_affine = physics::elastic_energy(affine, nl.list(), law);
      }
      minimize::linear_response_shear(s, nl, law, dgamma);
      s.box.set_gamma(packing.box.gamma() + strains[k]);
      nl.update(s);
      minimize::ReminimiseOptions ro;
      ro.fire_tol = opt.fire_tol;
      ro.max_fire_iterations = static_cast<std::size_t>(opt.max_fire_iterations);
      const auto rm = minimize::reminimise(s, nl, law, ro);
      st.fire_iterations = rm.fire_iterations;
      st.newton_iterations = rm.newton_iterations;
      const auto& r = rm.newton;
      st.max_force = r.residual.max_force;
      if (!r.converged) {
        run.status = RunStatus::kFailed;
        run.message = fmt::format(
            "the re-minimisation after the strain step to gamma = {:.6e} (step {}) did not converge: max|F| = "
            "{:.3e} after {} FIRE and {} Newton iterations ({}); raise max_fire_iterations or use smaller steps",
            st.gamma, k, r.residual.max_force, st.fire_iterations, st.newton_iterations, r.message);
        run.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        if (after_step) after_step(run);
        throw ConvergenceError(run.message);
      }
    }
    nl.update(s);
    const auto f = physics::compute_forces(s, nl.list(), law);
    const Mat2 sigma = f.stress(s.box.area());
    st.sigma_xy = sigma(0, 1);
    if (k == 0) sigma0 = st.sigma_xy;
    st.dsigma_xy = st.sigma_xy - sigma0;
    st.p = physics::pressure(sigma);
    st.energy = f.energy;
    if (k == 0) {
      st.max_force = f.max_force;
      st.energy_affine = f.energy;
    }
    const PairList now = contacts_of(s, nl.list());
    st.contacts = static_cast<std::int64_t>(now.size());
    std::vector<neighbor::Pair> np;
    for (const auto& [i, j] : now) np.push_back({i, j});
    const auto net = physics::analyze_contacts(s.size(), np);
    st.z = net.z;
    st.soft_mode = std::nan("");
    if (opt.soft_modes && physics::is_jammed(net)) {
      try {
        st.soft_mode = physics::soft_modes(s, law, 1).eigenvalues.at(0);
      } catch (const ConvergenceError&) {
        // a backbone that cannot be factorised: left NaN
      }
    }
    if (!physics::is_jammed(net)) {
      // No contact carries load at this minimum: the strain has unjammed the packing (finite
      // packings at low pressure can; further strain may jam them again). The stress is zero.
      ++run.unjammed_steps;
      if (run.first_unjammed_gamma < 0) run.first_unjammed_gamma = st.gamma;
    }
    const auto d0 = diff_contacts(initial, now);
    st.n_make = static_cast<std::int64_t>(d0.made.size());
    st.n_break = static_cast<std::int64_t>(d0.broken.size());
    st.n_cc = contact_change_density(st.n_make, st.n_break, s.size());
    const auto dp = diff_contacts(previous, now);
    st.changed = static_cast<std::int64_t>(dp.made.size() + dp.broken.size());
    for (const auto& [i, j] : dp.made) run.changes.push_back({static_cast<std::int64_t>(k), st.gamma, i, j, 1});
    for (const auto& [i, j] : dp.broken) run.changes.push_back({static_cast<std::int64_t>(k), st.gamma, i, j, -1});
    if (st.changed > 0 && run.first_change_gamma < 0) run.first_change_gamma = st.gamma;
    // Loading raises the energy; a drop is a plastic rearrangement.
    st.plastic = (k > 0 && st.energy < e_prev - opt.plastic_tol * std::max(e_prev, 1e-300)) ? 1 : 0;
    run.plastic_events += st.plastic;
    e_prev = st.energy;
    previous = now;
    run.steps.push_back(st);
    const auto every = static_cast<std::size_t>(std::max<std::int64_t>(opt.frame_every, 0));
    if (every > 0 && (k % every == 0 || k + 1 == strains.size())) {
      State frame = s;
      frame.time = st.gamma;  // a quasistatic run has no time: its frames are labelled by the strain
      run.frames.push_back({static_cast<std::int64_t>(k), std::move(frame)});
    }
    run.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (after_step) after_step(run);
    if (should_stop && should_stop() && k + 1 < strains.size()) {
      run.status = RunStatus::kInterrupted;
      run.message = fmt::format("stopped by a signal after step {} (gamma = {:.6e})", k, st.gamma);
      return;
    }
  }
  run.status = RunStatus::kFinished;
}

}  // namespace jamrheo::protocol
