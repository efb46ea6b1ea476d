#include "analyze.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/study_files.hpp"

#ifndef JAMRHEO_PYTHON_DIR
#define JAMRHEO_PYTHON_DIR ""
#endif

namespace fs = std::filesystem;

namespace jamrheo::cli {
namespace {

/// "value ± se" with the standard error to two significant digits and the value to match.
std::string pm(double v, double se) {
  if (!std::isfinite(v)) return "–";
  if (!std::isfinite(se) || se <= 0.0) return fmt::format("{:.4g}", v);
  const int digits = std::max(0, 1 - static_cast<int>(std::floor(std::log10(se))));
  if (std::abs(v) >= 1e-3 && std::abs(v) < 1e5 && digits <= 8)
    return fmt::format("{:.{}f} ± {:.{}f}", v, digits, se, digits);
  return fmt::format("{:.3e} ± {:.1e}", v, se);
}

std::string report(const io::StudyData& d, const analysis::StudyAnalysis& a, const analysis::AnalysisOptions& o) {
  std::string r;
  r += fmt::format("# Analysis of study '{}'\n\n", d.study.name);
  std::size_t total = 0, failed = 0, missing = 0;
  for (std::size_t k = 0; k < d.conditions.size(); ++k) {
    total += d.conditions[k].samples.size();
    failed += d.failed[k];
    missing += d.missing[k];
  }
  r += fmt::format(
      "{} conditions, {} finished packings ({} failed, {} not run). Errors are bootstrap standard errors over "
      "packings ({} replicates). tau*: G_r(tau*) = (1 + {:.4g}) G0 on the ensemble-averaged G_r; "
      "gamma-dagger(Delta): the quasistatic <sigma - sigma(0)>/(<G0> gamma) has fallen by Delta from its value at "
      "the smallest strain; gamma*: the start-up curve has come down to 1 + {:.3g}; gamma-dot-dagger: the rate at "
      "which gamma* reaches gamma-dagger({:.3g}).\n\n",
      d.conditions.size(), total, failed, missing, o.bootstrap, o.delta_tau, o.delta_star,
      o.deltas.empty() ? 0.0 : o.deltas[analysis::reference_delta(o)]);
  r += "## Conditions\n\n| N | p | alpha | packings | G0 | Δz | τ* | ";
  for (double dl : o.deltas) r += fmt::format("γ†({:g}) | ", dl);
  r += "γ† median of packings | γ_cc | γ̇† | γ†/τ* |\n|";
  for (std::size_t k = 0; k < 11 + o.deltas.size(); ++k) r += " --- |";
  r += "\n";
  for (std::size_t k = 0; k < d.conditions.size(); ++k) {
    const auto& c = d.conditions[k];
    const auto& v = a.conditions[k];
    const auto& e = a.se[k];
    r += fmt::format("| {} | {:g} | {:g} | {}{} | {} | {} | {} | ", c.N, c.pressure, c.alpha, c.samples.size(),
                     d.failed[k] ? fmt::format(" ({} failed)", d.failed[k]) : "", pm(v.G0, e.G0),
                     pm(v.delta_z, e.delta_z), pm(v.tau_star, e.tau_star));
    for (std::size_t dl = 0; dl < o.deltas.size(); ++dl) r += pm(v.gamma_dagger[dl], e.gamma_dagger[dl]) + " | ";
    const std::size_t ref = analysis::reference_delta(o);
    r += (o.deltas.empty() ? std::string("–") : pm(v.gamma_dagger_median[ref], e.gamma_dagger_median[ref])) + " | ";
    r += fmt::format("{} | {} | {} |\n", pm(v.gamma_cc, e.gamma_cc), pm(v.gamma_dot_dagger, e.gamma_dot_dagger),
                     pm(v.gamma_dot_dagger_est, e.gamma_dot_dagger_est));
  }
  bool any_startup = false;
  for (const auto& v : a.conditions) any_startup = any_startup || !v.gamma_star.empty();
  if (any_startup) {
    r += "\n### Start-up: γ* per rate\n\n| condition | γ̇ | γ* | γ*/(γ̇ τ*) |\n| --- | --- | --- | --- |\n";
    for (std::size_t k = 0; k < d.conditions.size(); ++k)
      for (const auto& [rate, g] : a.conditions[k].gamma_star) {
        const auto it = a.se[k].gamma_star.find(rate);
        r += fmt::format("| {} | {:g} | {} | {:.3g} |\n", d.conditions[k].name, rate,
                         pm(g, it == a.se[k].gamma_star.end() ? NAN : it->second),
                         g / (rate * a.conditions[k].tau_star));
      }
  }
  r += "\n## Exponents\n\n| quantity | symbol | this study | paper | method |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& x : a.exponents)
    r += fmt::format("| {} | {} | {} | {} | {} |\n", x.name, x.symbol, pm(x.value, x.se), x.paper, x.method);
  r += "\n– : not determined by these conditions (too few, not bracketed, or the protocol was not run).\n";
  return r;
}

}  // namespace

int run_analyze(const AnalyzeOptions& opt) {
  const auto data = io::read_study_data(opt.study_dir);
  std::size_t total = 0;
  for (const auto& c : data.conditions) total += c.samples.size();
  if (total == 0)
    throw FileError(fmt::format("{}: no finished samples to analyse (run `jamrheo ensemble` first)", opt.study_dir));
  const fs::path out = opt.output.empty() ? fs::path(opt.study_dir) / "analysis" : fs::path(opt.output);
  fs::create_directories(out);
  auto a = analysis::analyse_study(data.conditions, opt.analysis);
  const std::string h5 = (out / "analysis.h5").string();
  io::write_analysis(h5, data, a, opt.analysis);
  const std::string md = report(data, a, opt.analysis);
  {
    std::ofstream f(out / "report.md");
    f << md;
    if (!f) throw FileError(fmt::format("{}: cannot write", (out / "report.md").string()));
  }
  fmt::print("{}", md);
  fmt::print("\nwrote {} and {}\n", h5, (out / "report.md").string());
  if (!opt.plots) return kExitOk;
  const fs::path script = fs::path(JAMRHEO_PYTHON_DIR) / "plot_study.py";
  const char* py = "/usr/bin/python3";
  if (!fs::exists(script) || !fs::exists(py)) {
    fmt::print(stderr, "jamrheo: plots skipped ({} or {} not found)\n", script.string(), py);
    return kExitOk;
  }
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string s = script.string(), o = out.string();
    ::execl(py, py, s.c_str(), h5.c_str(), "-o", o.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw FileError(
        fmt::format("{}: the plots failed ({} {} {} -o {})", out.string(), py, script.string(), h5, out.string()));
  return kExitOk;
}

}  // namespace jamrheo::cli
