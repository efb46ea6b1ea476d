#pragma once
// The analysis of a study: per condition, ensemble averages and the crossovers G0, tau*,
// gamma-dagger(Delta), gamma*, gamma-dot-dagger and the first contact change; across conditions,
// the paper's scaling collapses and power-law exponents. Error bars come from the bootstrap over
// packings: every replicate resamples the packings of every condition and repeats everything.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "jamrheo/analysis/oscillation.hpp"
#include "jamrheo/analysis/statistics.hpp"

namespace jamrheo::analysis {

/// What one packing contributes (NaN / empty where its protocol was not run).
struct SampleData {
  double G0 = 0.0, p = 0.0, z = 0.0, delta_z = 0.0;
  Curve relax;  ///< G_r(t)
  /// With further amplitudes (protocol::Study::gamma0s): gamma0 -> its relaxation, the sample's
  /// own (`relax`) included; `settled` as relax_settled.
  struct Relaxation {
    Curve G_r;
    bool settled = false;
  };
  std::map<double, Relaxation> relax_amplitudes;
  bool relax_settled = false;       ///< stopped once G_r settled: continued at its last value
  Curve qs;                         ///< (sigma - sigma(0)) / gamma against gamma, quasistatic
  Curve qs_ncc, qs_make, qs_break;  ///< n_cc, N_make / N, N_break / N against gamma, quasistatic
  /// Strain of the first contact change in quasistatic shear (NaN: none, or not run).
  double first_change = std::numeric_limits<double>::quiet_NaN();
  std::map<double, Curve> startup;    ///< rate -> (sigma - sigma(0)) / gamma against gamma
  std::map<double, Curve> startup_t;  ///< rate -> the same against t
  std::vector<OscillationPoint> osc;  ///< oscillation: each sweep point's last cycle
  Curve creep;                        ///< creep: J(t) G0 = gamma G0 / sigma against t (t > 0)
  /// Creep at its last output: time, strain and strain rate, and whether the run completed.
  double creep_t = 0.0, creep_gamma = 0.0, creep_rate = 0.0;
  bool creep_complete = false;
};

/// Eq. 17: sigma / gamma after a start-up, in linear response, from the relaxation modulus,
/// (1 / t) int_0^t G_r(t') dt' at each time t; G_r(tr, Gr) by the trapezoid rule between its
/// points, held at its first value before them and at its last after them (NaN points skipped).
/// A relaxation's G_r is the response to a step imposed from rest; a start-up also feels the
/// kick of the step itself (the dashpots' stress while the strain jumps, and the relaxation of
/// the velocities it gives the disks), which adds a constant to the integral once it has died
/// out: the caller adds that as C / t.
std::vector<double> startup_from_relaxation(const std::vector<double>& tr, const std::vector<double>& Gr,
                                            const std::vector<double>& t);

/// Whether a creep run has arrested: it completed, and at its last output the strain rate
/// would move the strain by less than 1e-3 of itself over as long again, |gamma_dot| t < 1e-3 |gamma|.
bool creep_arrested(const SampleData& s);

struct ConditionData {
  std::int64_t N = 0;
  double pressure = 0.0, alpha = 2.0;
  std::string name;
  std::vector<SampleData> samples;
};

struct AnalysisOptions {
  int bins_per_decade = 20;                    ///< log bins of the averages (the default output grid)
  double delta_tau = 0.36787944117144233;      ///< G_r(tau*) = (1 + delta_tau) G0 (paper: 1/e)
  std::vector<double> deltas{0.05, 0.1, 0.2};  ///< gamma-dagger(Delta): sigma/(G0 gamma) down by Delta
  double delta_star = 0.1;                     ///< gamma*: start-up sigma/(G0 gamma) down to 1 + delta_star
  double theta_t_min = 10.0;  ///< fits of theta: t >= theta_t_min tau0 (paper: the affine regime t < 10 excluded) ...
  /// ... and, for theta as the paper defines it (R = G_r / G0 ~ s^-theta, s = t / tau*), where
  /// the data are in the power law: R >= theta_R_min, the decay at least as large as the plateau.
  double theta_R_min = 2.0;
  double theta_s_max = 0.1;  ///< ... for the other observable, (G_r - G0) / G0: t / tau* <= theta_s_max
  /// Further levels of tau*, G_r = (1 + Delta) G0, whose lambda gives the systematic spread of the
  /// tau* exponents (the paper: the scaling holds for a range of Delta).
  std::vector<double> delta_tau_alternatives{0.2, 0.7};
  /// nu as a collapse exponent: sigma / (G0 gamma) against gamma / p^nu over the onset of
  /// softening, where the quasistatic curve has fallen by between nu_drop_min and nu_drop_max of
  /// its value at the smallest strain.
  double nu_drop_min = 0.02;
  double nu_drop_max = 0.5;
  /// ... counting only exponents at which at least this fraction of the most point-curve pairs
  /// overlap (rescaled abscissae slide the curves apart; see fit_collapse).
  double nu_min_overlap = 0.5;
  /// The n_cc collapse takes a condition's strains only where its mean counts at least this many
  /// contact changes per packing (n_cc N >= ncc_min_changes). Below one, the mean of a finite
  /// ensemble is a few packings' single changes (counting noise, and marginal contacts that
  /// change at any strain), which stand far above the density's scaling in log; fitted, they
  /// pull the exponent towards 0.
  double ncc_min_changes = 1.0;
  /// A relaxed packing whose G_r at the end of its run differs from its own G0 by more than this
  /// fraction has rearranged (contacts changed and it found another minimum): counted, reported,
  /// and left out of the secondary tau* "intact".
  double rearranged_tol = 0.01;
  /// The window of x = p N^2 over which the finite-size collapses (mu, lambda) are fitted.
  double collapse_x_min = 0.0;
  double collapse_x_max = std::numeric_limits<double>::infinity();
  int bootstrap = 200;     ///< bootstrap replicates (0: no error bars)
  /// Only the first max_packings packings of each condition (0: all): how an exponent converges
  /// as the ensemble grows.
  std::int64_t max_packings = 0;
  std::uint64_t seed = 1;  ///< of the bootstrap
};

/// The crossovers and averages of one condition (one set of packings).
struct ConditionResult {
  std::size_t samples = 0;
  double G0 = 0.0, z = 0.0, delta_z = 0.0;
  Averaged relax;                               ///< G_r(t)
  std::map<double, Averaged> relax_amplitudes;  ///< gamma0 -> <G_r(t)>, with further amplitudes
  Averaged qs, qs_ncc, qs_make, qs_break;       ///< <sigma - sigma(0)>/gamma; n_cc; makes; breaks
  std::map<double, Averaged> startup;           ///< rate -> <sigma - sigma(0)>/gamma against gamma
  std::map<double, Averaged> startup_t;         ///< rate -> the same against t
  OscillationAverage osc;                       ///< <G'>, <G''> against (omega, gamma0); omega_c
  Averaged creep;                               ///< <J(t) G0> against t
  double creep_arrested = 0.0;                  ///< fraction of the creep runs that arrested (NaN: none)
  /// The relaxed packings (those with a G_r curve), and how many of them rearranged (their run
  /// settled with a final G_r more than rearranged_tol from their own G0). The others are the
  /// linear-response ensemble that `relax`, G0_relaxed (their mean G0), G_r_final (the mean of
  /// their G_r at the end of each run) and tau* are taken over.
  std::size_t relaxed = 0, rearranged = 0;
  /// Relaxed packings whose run ended (t_end) before G_r settled: their last G_r stands in for the
  /// final value, and they cannot be told to have rearranged.
  std::size_t unsettled = 0;
  double G0_relaxed = 0.0, G_r_final = 0.0;
  /// tau* as the paper defines it: <G_r>(tau*) = (1 + Delta) times its final value, <G_r> and the
  /// final value over the same packings (NaN: not resolved).
  double tau_star = 0.0;
  double tau_star_G0 = 0.0;   ///< the same against the mean G0 of the same packings (secondary)
  double tau_star_all = 0.0;  ///< the paper's with the packings that rearranged kept in (secondary)
  /// The paper's tau* at the smallest further amplitude (relax_amplitudes), over every packing
  /// relaxed at it, against their own final value (secondary; NaN without further amplitudes);
  /// that amplitude, and how many of its packings rearranged (settled more than rearranged_tol
  /// from their own G0).
  double tau_star_small = 0.0, gamma0_small = 0.0;
  /// The same over the packings that did not rearrange at that amplitude (as tau_star).
  double tau_star_small_intact = 0.0;
  std::size_t relaxed_small = 0, rearranged_small = 0;
  std::vector<double> tau_star_alt;             ///< one per AnalysisOptions::delta_tau_alternatives
  std::vector<double> gamma_dagger;             ///< one per AnalysisOptions::deltas
  /// The median over packings of each packing's own gamma-dagger(Delta) (its sigma/(G0 gamma)
  /// against its own G0; a packing that has not softened by its last strain counts with that
  /// strain): robust where one packing's plastic event dominates the ensemble mean.
  std::vector<double> gamma_dagger_median;
  double gamma_cc = 0.0;                ///< mean strain of the first contact change
  std::map<double, double> gamma_star;  ///< rate -> gamma*
  /// rate -> sigma / gamma of linear response (Eq. 17) from <G_r>, at the times of startup_t.
  std::map<double, std::vector<double>> startup_eq17;
  /// rate -> max |<sigma/gamma> / Eq. 17 - 1| over the start-up's outputs in the linear regime,
  /// gamma <= 0.1 gamma-dagger(0.1), once the kick of the step has died out, t >= theta_t_min
  /// (NaN where there are none, or gamma-dagger or G_r is not determined).
  std::map<double, double> eq17_deviation;
  /// The kick of the step, C in sigma / gamma = (int_0^t G_r + C) / t: the median over those
  /// outputs of every rate of t <sigma/gamma> - int_0^t <G_r> (NaN: none).
  double eq17_kick = std::numeric_limits<double>::quiet_NaN();
  double gamma_dot_dagger = 0.0;      ///< rate where gamma* = gamma-dagger (measured; NaN: not bracketed)
  double gamma_dot_dagger_est = 0.0;  ///< gamma-dagger / tau* (Eq. 19 with gamma* = gamma-dot tau*)
  /// The same closing rate with the packings' median gamma-dagger (gamma_dagger_median at the
  /// reference Delta) in place of the mean curve's: not set by one packing's early plastic event.
  double gamma_dot_dagger_median = 0.0;
};

/// The index of the Delta closest to 0.1: the gamma-dagger the closing rate and the median are
/// taken with.
std::size_t reference_delta(const AnalysisOptions& opt);

ConditionResult analyse_condition(const ConditionData& c, const std::vector<std::size_t>& idx,
                                  const AnalysisOptions& opt);

/// An exponent, its bootstrap standard error and percentile interval, the paper's value and how
/// it was obtained.
struct Exponent {
  /// A stable identifier (exponents.json, the README's table, tests): mu, lambda, theta_fit, ...
  std::string id;
  /// The paper's estimator of the paper's exponent; the others are other observables, never
  /// compared with the paper's value as if they were it.
  bool primary = false;
  std::size_t n_packings = 0;  ///< packings behind it
  std::string name, symbol, method, paper;
  double value = 0.0, se = 0.0;
  std::size_t replicates = 0;  ///< finite bootstrap replicates behind se
  /// The 2.5 % and 97.5 % quantiles of the bootstrap replicates (NaN: fewer than two).
  double ci_low = std::numeric_limits<double>::quiet_NaN(), ci_high = std::numeric_limits<double>::quiet_NaN();
  /// A power-law fit across conditions again, each condition weighted by 1 / (se / value)^2 with
  /// its bootstrap se (the same weights in every replicate), and that fit's bootstrap se; NaN where
  /// the exponent is not such a fit, or without a bootstrap.
  double weighted = std::numeric_limits<double>::quiet_NaN(), weighted_se = std::numeric_limits<double>::quiet_NaN();
  /// Half the spread of the value over the fit windows tried (systematic, beside the statistical
  /// se); NaN where no windows were tried.
  double systematic = std::numeric_limits<double>::quiet_NaN();
  std::string windows;  ///< the windows tried, in words
};

/// theta as the paper defines it: the power law R = <G_r> / G0 ~ s^-theta, s = t / tau*, fitted to
/// the master curve of the harmonic conditions with a finite tau*, over each condition's initial
/// decay from t = t_min tau0 until R first falls below R_min; NaN where no condition gives two
/// such points.
double theta_of_master_curve(const std::vector<ConditionData>& conds, const std::vector<ConditionResult>& res,
                             double t_min, double R_min);

/// nu as a collapse exponent: the quasistatic sigma / (G0 gamma), relative to its value at the
/// smallest strain, against gamma / p^nu for the conditions of this alpha at their largest N, over
/// the points where it has fallen by between drop_min and drop_max, over exponents at which at
/// least min_overlap of the most overlapping pairs overlap; NaN where fewer than two curves overlap.
double nu_of_onset_collapse(const std::vector<ConditionData>& conds, const std::vector<ConditionResult>& res,
                            double alpha, double drop_min, double drop_max, double min_overlap);

/// Every exponent the conditions determine (NaN where they do not: too few conditions). With
/// `se` (the conditions' standard errors, as res) the power-law fits are repeated weighted; with
/// `windows` the systematic spreads over fit windows and levels are taken.
std::vector<Exponent> exponents(const std::vector<ConditionData>& conds, const std::vector<ConditionResult>& res,
                                const AnalysisOptions& opt, const std::vector<ConditionResult>* se = nullptr,
                                bool windows = true);

struct StudyAnalysis {
  std::vector<ConditionResult> conditions;  ///< all packings
  std::vector<ConditionResult> se;          ///< bootstrap standard errors of the scalar crossovers
  std::vector<Exponent> exponents;
};

StudyAnalysis analyse_study(const std::vector<ConditionData>& conds, const AnalysisOptions& opt);

}  // namespace jamrheo::analysis
