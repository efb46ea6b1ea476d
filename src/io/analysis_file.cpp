#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/study_files.hpp"

namespace jamrheo::io {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void write_analysis(const std::string& path, const StudyData& data, const analysis::StudyAnalysis& a,
                    const analysis::AnalysisOptions& opt) {
  write_atomically(path, [&](Hdf5File& f) {
    f.set_attr("/", "schema", "jamrheo/analysis");
    f.set_attr("/", "schema_version", kAnalysisSchemaVersion);
    f.set_attr("/", "study", data.study.name);
    f.set_attr("/", "study_text", data.study.text);
    f.set_attr("/", "options",
               fmt::format("bins_per_decade = {}\ndelta_tau = {}\ndelta_star = {}\nbootstrap = {}\nseed = {}\n"
                           "theta_t_min = {}\ntheta_R_min = {}\ntheta_s_max = {}\nnu_drop_min = {}\nnu_drop_max = {}\n"
                           "ncc_min_changes = {}\n",
                           opt.bins_per_decade, opt.delta_tau, opt.delta_star, opt.bootstrap, opt.seed, opt.theta_t_min,
                           opt.theta_R_min, opt.theta_s_max, opt.nu_drop_min, opt.nu_drop_max, opt.ncc_min_changes));
    const auto nc = static_cast<std::uint64_t>(data.conditions.size());
    f.create_group("/conditions");
    auto col = [&](const std::string& name, auto get, const char* units, const char* what) {
      std::vector<double> v, e;
      for (std::size_t k = 0; k < nc; ++k) {
        v.push_back(get(a.conditions[k]));
        e.push_back(get(a.se[k]));
      }
      f.write("/conditions/" + name, v, {nc}, units, what);
      f.write("/conditions/" + name + "_se", e, {nc}, units, "bootstrap standard error");
    };
    std::vector<double> N, p, al;
    std::vector<std::int64_t> ns, nf;
    for (std::size_t k = 0; k < nc; ++k) {
      N.push_back(static_cast<double>(data.conditions[k].N));
      p.push_back(data.conditions[k].pressure);
      al.push_back(data.conditions[k].alpha);
      ns.push_back(static_cast<std::int64_t>(data.conditions[k].samples.size()));
      nf.push_back(static_cast<std::int64_t>(data.failed[k]));
    }
    f.write("/conditions/N", N, {nc}, "", "number of disks");
    f.write("/conditions/pressure", p, {nc}, "k0", "target pressure");
    f.write("/conditions/alpha", al, {nc}, "", "contact-law exponent");
    f.write("/conditions/samples", ns, {nc}, "", "finished packings");
    f.write("/conditions/failed", nf, {nc}, "", "failed packings (left out)");
    col(
        "G0", [](const auto& r) { return r.G0; }, "k0", "mean linear modulus (Hessian)");
    col(
        "z", [](const auto& r) { return r.z; }, "", "mean contact number without rattlers");
    col(
        "delta_z", [](const auto& r) { return r.delta_z; }, "", "mean z - 4");
    col(
        "tau_star", [](const auto& r) { return r.tau_star; }, "tau0",
        "the paper's: <G_r>(tau*) = (1 + delta_tau) <G_r(end)>, over the same relaxed packings");
    col(
        "tau_star_G0", [](const auto& r) { return r.tau_star_G0; }, "tau0",
        "<G_r>(tau*) = (1 + delta_tau) <G0> of the relaxed packings (secondary)");
    col(
        "tau_star_all", [](const auto& r) { return r.tau_star_all; }, "tau0",
        "the paper's tau* with the packings that rearranged kept in (secondary)");
    col(
        "tau_star_small", [](const auto& r) { return r.tau_star_small; }, "tau0",
        "the paper's tau* at the smallest further strain amplitude, over every packing relaxed at it (secondary)");
    col(
        "tau_star_small_intact", [](const auto& r) { return r.tau_star_small_intact; }, "tau0",
        "the same over the packings that did not rearrange at that amplitude (secondary)");
    col(
        "G0_relaxed", [](const auto& r) { return r.G0_relaxed; }, "k0", "mean G0 of the relaxed packings");
    col(
        "G_r_final", [](const auto& r) { return r.G_r_final; }, "k0",
        "mean over the relaxed packings of G_r at the end of each run");
    col(
        "relaxed", [](const auto& r) { return static_cast<double>(r.relaxed); }, "", "packings relaxed");
    col(
        "unsettled", [](const auto& r) { return static_cast<double>(r.unsettled); }, "",
        "relaxed packings whose run ended before G_r settled");
    col(
        "rearranged", [](const auto& r) { return static_cast<double>(r.rearranged); }, "",
        "relaxed packings whose final G_r differs from their G0 by more than rearranged_tol (left out of G_r, tau*)");
    col(
        "gamma_cc", [](const auto& r) { return r.gamma_cc; }, "", "mean strain of the first contact change");
    col(
        "gamma_dot_dagger", [](const auto& r) { return r.gamma_dot_dagger; }, "1/tau0",
        "rate where gamma* = gamma-dagger");
    col(
        "gamma_dot_dagger_median", [](const auto& r) { return r.gamma_dot_dagger_median; }, "1/tau0",
        "rate where gamma* = the packings' median gamma-dagger");
    col(
        "gamma_dot_dagger_est", [](const auto& r) { return r.gamma_dot_dagger_est; }, "1/tau0", "gamma-dagger / tau*");
    const auto nd = static_cast<std::uint64_t>(opt.deltas.size());
    std::vector<double> gd, gde;
    for (std::size_t k = 0; k < nc; ++k)
      for (std::size_t d = 0; d < nd; ++d) {
        gd.push_back(a.conditions[k].gamma_dagger[d]);
        gde.push_back(a.se[k].gamma_dagger[d]);
      }
    f.write("/conditions/deltas", opt.deltas, {nd}, "", "Delta of gamma-dagger(Delta)");
    f.write("/conditions/gamma_dagger", gd, {nc, nd}, "", "strain where sigma/(G0 gamma) fell by Delta");
    f.write("/conditions/gamma_dagger_se", gde, {nc, nd}, "", "bootstrap standard error");
    std::vector<double> gm, gme;
    for (std::size_t k = 0; k < nc; ++k)
      for (std::size_t d = 0; d < nd; ++d) {
        gm.push_back(a.conditions[k].gamma_dagger_median[d]);
        gme.push_back(a.se[k].gamma_dagger_median[d]);
      }
    f.write("/conditions/gamma_dagger_median", gm, {nc, nd}, "", "median of the packings' own gamma-dagger(Delta)");
    f.write("/conditions/gamma_dagger_median_se", gme, {nc, nd}, "", "bootstrap standard error");

    f.create_group("/condition");
    auto averaged = [&](const std::string& g, const analysis::Averaged& av, const char* xname, const char* yname,
                        const char* xunits, const char* yunits) {
      const auto n = static_cast<std::uint64_t>(av.x.size());
      f.write(g + "/" + xname, av.x, {n}, xunits, "bin centre (geometric mean)");
      f.write(g + "/" + yname, av.mean, {n}, yunits, "mean over packings");
      f.write(g + "/" + yname + "_se", av.se, {n}, yunits, "standard error of the mean");
      f.write(g + "/n", av.n, {n}, "", "packings in the bin");
      if (av.median.size() == av.x.size()) f.write(g + "/" + yname + "_median", av.median, {n}, yunits, "median over packings");
      if (av.dominance.size() == av.x.size())
        f.write(g + "/" + yname + "_dominance", av.dominance, {n}, "",
                "max over packings of |mean - mean without it| / (se of the mean without it); above 1: one "
                "packing's");
      if (av.band_lo.size() == av.x.size()) {
        f.write(g + "/" + yname + "_band_lo", av.band_lo, {n}, yunits, "2.5 % quantile of the bootstrap means");
        f.write(g + "/" + yname + "_band_hi", av.band_hi, {n}, yunits, "97.5 % quantile of the bootstrap means");
      }
    };
    for (std::size_t k = 0; k < nc; ++k) {
      const auto& r = a.conditions[k];
      const std::string g = "/condition/" + data.conditions[k].name;
      f.create_group(g);
      if (!r.relax.x.empty()) {
        f.create_group(g + "/relax");
        averaged(g + "/relax", r.relax, "t", "G_r", "tau0", "k0");
      }
      if (!r.relax_amplitudes.empty()) {
        f.create_group(g + "/relax_amplitudes");
        for (const auto& [g0, av] : r.relax_amplitudes) {
          const std::string s = fmt::format("{}/relax_amplitudes/g0_{:.3g}", g, g0);
          f.create_group(s);
          averaged(s, av, "t", "G_r", "tau0", "k0");
          f.set_attr(s, "gamma0", g0);
        }
      }
      if (k < data.fields.size() && data.fields[k]) {
        const auto& fl = *data.fields[k];
        const std::string s = g + "/relax_fields";
        f.create_group(s);
        const auto n = static_cast<std::uint64_t>(fl.x.size()), nt = static_cast<std::uint64_t>(fl.t.size());
        f.write(s + "/t", fl.t, {nt}, "tau0", "times of the frames");
        f.write(s + "/x", fl.x, {n}, "mean diameter", "position before the step");
        f.write(s + "/y", fl.y, {n}, "mean diameter", "position before the step");
        f.write(s + "/radius", fl.r, {n}, "mean diameter", "disk radius");
        f.write(s + "/ux", fl.ux, {nt, n}, "mean diameter", "displacement since before the step (minimum image)");
        f.write(s + "/uy", fl.uy, {nt, n}, "mean diameter", "displacement since before the step (minimum image)");
        f.write(s + "/nonaffine_ux", fl.nonaffine_ux, {nt, n}, "mean diameter", "u - gamma0 y e_x");
        f.write(s + "/nonaffine_uy", fl.nonaffine_uy, {nt, n}, "mean diameter", "u - gamma0 y e_x");
        f.set_attr(s, "Lx", fl.Lx);
        f.set_attr(s, "Ly", fl.Ly);
        f.set_attr(s, "gamma", fl.gamma);
        f.set_attr(s, "gamma0", fl.gamma0);
        f.set_attr(s, "sample", fl.sample);
      }
      if (!r.qs.x.empty()) {
        f.create_group(g + "/quasistatic");
        averaged(g + "/quasistatic", r.qs, "gamma", "sigma_over_gamma", "", "k0");
        const auto n = static_cast<std::uint64_t>(r.qs_ncc.x.size());
        f.write(g + "/quasistatic/n_cc_gamma", r.qs_ncc.x, {n}, "", "strain of the n_cc bins");
        f.write(g + "/quasistatic/n_cc", r.qs_ncc.mean, {n}, "", "mean contact-change density");
        f.write(g + "/quasistatic/n_cc_se", r.qs_ncc.se, {n}, "", "standard error");
        f.write(g + "/quasistatic/n_make", r.qs_make.mean, {n}, "", "mean N_make / N");
        f.write(g + "/quasistatic/n_break", r.qs_break.mean, {n}, "", "mean N_break / N");
      }
      if (!r.osc.omega.empty()) {
        const auto& o = r.osc;
        const auto& e = a.se[k].osc;
        const auto no = static_cast<std::uint64_t>(o.omega.size());
        const std::string G = g + "/oscillate";
        f.create_group(G);
        f.write(G + "/omega", o.omega, {no}, "1 / tau0", "angular frequency");
        f.write(G + "/gamma0", o.gamma0, {no}, "", "strain amplitude");
        f.write(G + "/G_storage", o.G_storage, {no}, "k0", "mean G' over packings (last cycle)");
        f.write(G + "/G_storage_se", e.G_storage, {no}, "k0", "bootstrap standard error");
        f.write(G + "/G_loss", o.G_loss, {no}, "k0", "mean G'' over packings (last cycle)");
        f.write(G + "/G_loss_se", e.G_loss, {no}, "k0", "bootstrap standard error");
        std::vector<std::int64_t> n(o.n.begin(), o.n.end());
        f.write(G + "/n", n, {no}, "", "packings behind each mean");
        std::vector<double> g0, wc, wc_se;
        for (const auto& [amp, w] : o.omega_c) {
          g0.push_back(amp);
          wc.push_back(w);
          wc_se.push_back(e.omega_c.count(amp) ? e.omega_c.at(amp) : kNaN);
        }
        const auto ncross = static_cast<std::uint64_t>(g0.size());
        f.write(G + "/crossover_gamma0", g0, {ncross}, "", "strain amplitude of each crossover");
        f.write(G + "/omega_c", wc, {ncross}, "1 / tau0",
                "crossover frequency where <G''> = <G'> (NaN: not bracketed)");
        f.write(G + "/omega_c_se", wc_se, {ncross}, "1 / tau0", "bootstrap standard error");
      }
      if (!r.creep.x.empty()) {
        const std::string G = g + "/creep";
        f.create_group(G);
        averaged(G, r.creep, "t", "J_G0", "tau0", "");
        f.set_attr(G, "arrested_fraction", r.creep_arrested);
        f.set_attr(G, "arrested_fraction_se", a.se[k].creep_arrested);
      }
      if (!r.startup.empty()) {
        f.create_group(g + "/startup");
        f.set_attr(g + "/startup", "eq17_kick", r.eq17_kick);
        for (const auto& [rate, av] : r.startup) {
          const std::string s = fmt::format("{}/startup/g{:.3g}", g, rate);
          f.create_group(s);
          averaged(s, av, "gamma", "sigma_over_gamma", "", "k0");
          const auto& at = r.startup_t.at(rate);
          f.write(s + "/t", at.x, {static_cast<std::uint64_t>(at.x.size())}, "tau0", "bin centre in time");
          if (const auto e = r.startup_eq17.find(rate); e != r.startup_eq17.end()) {
            f.write(s + "/sigma_over_gamma_eq17", e->second, {static_cast<std::uint64_t>(e->second.size())}, "k0",
                    "linear response from <G_r> (Eq. 17) with the kick of the step (attribute eq17_kick of the "
                    "startup group) at the times t");
            f.set_attr(s, "eq17_max_deviation", r.eq17_deviation.at(rate));
          }
          f.set_attr(s, "gamma_dot", rate);
          f.set_attr(s, "gamma_star", r.gamma_star.at(rate));
          const auto it = a.se[k].gamma_star.find(rate);
          f.set_attr(s, "gamma_star_se", it == a.se[k].gamma_star.end() ? kNaN : it->second);
        }
      }
    }
    f.create_group("/exponents");
    const auto ne = static_cast<std::uint64_t>(a.exponents.size());
    std::vector<double> v, e, sys, lo, hi, wv, we;
    std::vector<std::int64_t> reps;
    for (std::size_t k = 0; k < a.exponents.size(); ++k) {
      const auto& x = a.exponents[k];
      v.push_back(x.value);
      e.push_back(x.se);
      sys.push_back(x.systematic);
      lo.push_back(x.ci_low);
      hi.push_back(x.ci_high);
      wv.push_back(x.weighted);
      we.push_back(x.weighted_se);
      if (!x.windows.empty()) f.set_attr("/exponents", fmt::format("e{}_windows", k), x.windows);
      reps.push_back(static_cast<std::int64_t>(x.replicates));
      f.set_attr("/exponents", fmt::format("e{}_id", k), x.id);
      f.set_attr("/exponents", fmt::format("e{}_primary", k), static_cast<std::int64_t>(x.primary ? 1 : 0));
      f.set_attr("/exponents", fmt::format("e{}_name", k), x.name);
      f.set_attr("/exponents", fmt::format("e{}_symbol", k), x.symbol);
      f.set_attr("/exponents", fmt::format("e{}_method", k), x.method);
      f.set_attr("/exponents", fmt::format("e{}_paper", k), x.paper);
    }
    f.write("/exponents/value", v, {ne}, "", "fitted exponent");
    f.write("/exponents/se", e, {ne}, "", "bootstrap standard error over packings");
    f.write("/exponents/replicates", reps, {ne}, "", "finite bootstrap replicates");
    f.write("/exponents/systematic", sys, {ne}, "",
            "half the spread over the fit windows tried (attribute e<k>_windows; NaN: none tried)");
    f.write("/exponents/ci_low", lo, {ne}, "", "2.5 % quantile of the bootstrap replicates");
    f.write("/exponents/ci_high", hi, {ne}, "", "97.5 % quantile of the bootstrap replicates");
    f.write("/exponents/weighted", wv, {ne}, "",
            "the power-law fit weighted by 1 / (se / value)^2 of each condition (NaN: not such a fit)");
    f.write("/exponents/weighted_se", we, {ne}, "", "bootstrap standard error of the weighted fit");
  });
}

}  // namespace jamrheo::io
