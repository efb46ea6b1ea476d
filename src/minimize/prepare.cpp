#include "jamrheo/minimize/prepare.hpp"

#include <fmt/format.h>
#include <chrono>

#include "jamrheo/core/error.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/packing.hpp"

namespace jamrheo::minimize {

PrepareResult prepare_packing(const PrepareOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  PrepareResult out;
  physics::PowerLawContact law{opt.alpha, 1.0};
  out.state = physics::random_bidisperse(opt.N, opt.phi_init, opt.seed);
  neighbor::VerletCache nl(opt.skin);
  const Target target{opt.pressure, true, true};

  // A random state quenched directly to a pressure near zero creeps for millions of FIRE steps
  // under the vanishing driving force P V; stepping the pressure down from a jammed state does not.
  if (opt.anneal_from > 0.0) {
    for (double pk = opt.anneal_from; pk > opt.pressure * 1.5; pk /= 10.0) {
      FireOptions fopt;
      fopt.force_tol = 1e-3 * pk;
      fopt.pressure_tol = 1e-3;
      fopt.shear_tol = 1e-3;
      fopt.max_iterations = opt.max_fire_iterations - out.fire_iterations;
      const auto fr = fire_minimize(out.state, nl, law, Target{pk, true, true}, fopt);
      out.fire_iterations += fr.iterations;
      if (!fr.converged)
        throw ConvergenceError(
            fmt::format("prepare: N = {}, seed = {}: FIRE did not reach the annealing stage at pressure "
                        "{:.3g} within max_fire_iterations = {}; raise max_fire_iterations",
                        opt.N, opt.seed, pk, opt.max_fire_iterations));
    }
  }
  NewtonOptions nopt;
  nopt.pressure_tol = opt.pressure_tol;
  nopt.shear_tol = opt.shear_tol;
  const auto r =
      relax_to_minimum(out.state, nl, law, target, opt.fire_tol, opt.max_fire_iterations - out.fire_iterations, nopt);
  out.fire_iterations += r.fire_iterations;  // annealing stages included
  out.newton_iterations = r.newton_iterations;
  out.attempts = r.rounds;
  out.newton = r.newton;
  if (r.fire_exhausted)
    throw ConvergenceError(fmt::format("prepare: N = {}, pressure = {:.3g}, seed = {}: {}; raise max_fire_iterations",
                                       opt.N, opt.pressure, opt.seed, r.newton.message));
  if (!out.newton.converged)
    throw ConvergenceError(
        fmt::format("prepare: no stable shear-stabilised packing reached for N = {}, pressure = {:.3g}, "
                    "seed = {}: {}; try another seed or a higher pressure",
                    opt.N, opt.pressure, opt.seed, out.newton.message));
  out.modulus = physics::shear_modulus_hessian(out.state, law);
  if (!(out.modulus.G0 > 0.0))
    throw ConvergenceError(fmt::format("prepare: packing is not stable against shear (G0 = {:.3e})", out.modulus.G0));
  nl.update(out.state);
  out.energy = physics::elastic_energy(out.state, nl.list(), law);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace jamrheo::minimize
