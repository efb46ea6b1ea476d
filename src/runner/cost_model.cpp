#include "jamrheo/runner/cost_model.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <system_error>
#include <utility>

#include "jamrheo/core/error.hpp"

namespace fs = std::filesystem;

namespace jamrheo::runner {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string stem(const std::string& file) { return fs::path(file).stem().string(); }

bool outside(double x, double lo, double hi) { return x < lo * (1.0 - 1e-9) || x > hi * (1.0 + 1e-9); }

std::string hours(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const double h = seconds / 3600.0;
  return h >= 10.0 ? fmt::format("{:.0f}", h) : fmt::format("{:.2g}", h);
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  if (seconds < 120.0) return fmt::format("{:.0f} s", seconds);
  if (seconds < 7200.0) return fmt::format("{:.0f} min", seconds / 60.0);
  if (seconds < 3.0 * 86400.0) return fmt::format("{:.1f} h", seconds / 3600.0);
  return fmt::format("{:.1f} days", seconds / 86400.0);
}

}  // namespace

std::vector<CostRun> planned_runs(const protocol::Study& st, const protocol::Sample& smp,
                                  const protocol::SampleOptions& o) {
  const auto& c = st.conditions.at(smp.condition);
  std::vector<CostRun> out;
  auto add = [&](std::string key, std::string task, double rate, double work) {
    CostRun r;
    r.key = std::move(key);
    r.task = std::move(task);
    r.condition = c.name();
    r.N = static_cast<double>(c.N);
    r.pressure = c.pressure;
    r.alpha = c.alpha;
    r.rate = rate;
    r.work = work;
    out.push_back(std::move(r));
  };
  add("prepare", "prepare", 0.0, 1.0);
  for (const auto& p : protocol::sample_protocols(st, smp)) {
    if (p == "startup") {
      for (std::size_t k = 0; k < st.gamma_dots.size() && k < o.startup.size(); ++k)
        add(stem(protocol::startup_file_name(st.gamma_dots[k])), "startup", st.gamma_dots[k],
            o.startup[k].get_real("gamma_max"));
    } else if (p == "quasistatic") {
      const auto& q = o.quasistatic;
      const double strains = q.get_string("schedule") == "log"
                                 ? static_cast<double>(q.get_int("steps"))
                                 : std::ceil(q.get_real("gamma_max") / q.get_real("gamma_step"));
      add(p, p, 0.0, strains);
    } else {
      add(p, p, 0.0, 1.0);
    }
    // Further relaxation amplitudes cost what a relaxation does (the model has no amplitude).
    if (p == "relax")
      for (std::size_t k = 1; k < st.gamma0s.size(); ++k)
        add(stem(protocol::relax_amplitude_file_name(st.gamma0s[k])), "relax", 0.0, 1.0);
  }
  return out;
}

std::vector<CostRun> measured_runs(const std::string& folder) {
  const io::StudyFolder f(folder);
  if (!fs::exists(f.study_file()))
    throw FileError(fmt::format("{}: not a study folder (no study.toml) to calibrate the cost model on", folder));
  const auto st = protocol::load_study(f.study_file());
  const auto o = protocol::sample_options(st, nullptr);
  std::vector<CostRun> out;
  for (const auto& smp : protocol::study_samples(st)) {
    const std::string dir = f.sample_dir(st, smp);
    if (io::StudyFolder::status(dir) != "done") continue;
    const auto m = io::StudyFolder::read_marker(dir);
    for (auto run : planned_runs(st, smp, o))
      for (const auto& [key, seconds] : m.protocol_seconds)
        if (key == run.key && seconds > 0.0) {
          run.seconds = seconds;
          out.push_back(run);
        }
  }
  return out;
}

CostModel::CostModel(const std::vector<CostRun>& measured) {
  std::map<std::string, std::vector<const CostRun*>> by_task;
  for (const auto& r : measured)
    if (r.seconds > 0.0 && r.work > 0.0 && r.N > 0.0 && r.pressure > 0.0) by_task[r.task].push_back(&r);
  for (const auto& [task, runs] : by_task) {
    const bool rated = task == "startup";
    const auto n = static_cast<Eigen::Index>(runs.size());
    // Unknowns c, a, b, r, e; one row per run, then the four prior rows.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 4, 5);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n + 4);
    Fit f;
    f.runs = runs.size();
    f.N_lo = f.p_lo = f.rate_lo = f.alpha_lo = std::numeric_limits<double>::infinity();
    f.N_hi = f.p_hi = f.rate_hi = f.alpha_hi = -std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& r = *runs[static_cast<std::size_t>(i)];
      A(i, 0) = 1.0;
      A(i, 1) = std::log(r.N);
      A(i, 2) = std::log(r.pressure);
      A(i, 3) = rated && r.rate > 0.0 ? std::log(r.rate) : 0.0;
      A(i, 4) = r.alpha - 2.0;
      y(i) = std::log(r.seconds / r.work);
      f.N_lo = std::min(f.N_lo, r.N);
      f.N_hi = std::max(f.N_hi, r.N);
      f.p_lo = std::min(f.p_lo, r.pressure);
      f.p_hi = std::max(f.p_hi, r.pressure);
      f.alpha_lo = std::min(f.alpha_lo, r.alpha);
      f.alpha_hi = std::max(f.alpha_hi, r.alpha);
      if (rated) {
        f.rate_lo = std::min(f.rate_lo, r.rate);
        f.rate_hi = std::max(f.rate_hi, r.rate);
      }
    }
    const double prior[4] = {1.0, 0.0, 0.0, 0.0};
    for (Eigen::Index j = 0; j < 4; ++j) {
      A(n + j, j + 1) = kPriorWeight;
      y(n + j) = kPriorWeight * prior[j];
    }
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(y);
    f.c = x(0);
    f.a = x(1);
    f.b = x(2);
    f.r = x(3);
    f.e = x(4);
    const Eigen::VectorXd res = (A * x - y).head(n);
    f.scatter = std::sqrt(res.squaredNorm() / static_cast<double>(n));
    fits_[task] = f;
  }
}

double CostModel::predict(const CostRun& run, bool* extrapolated) const {
  const auto it = fits_.find(run.task);
  if (it == fits_.end()) return kNaN;
  const auto& f = it->second;
  const bool rated = run.task == "startup" && run.rate > 0.0;
  if (extrapolated)
    *extrapolated = outside(run.N, f.N_lo, f.N_hi) || outside(run.pressure, f.p_lo, f.p_hi) ||
                    outside(run.alpha, f.alpha_lo, f.alpha_hi) || (rated && outside(run.rate, f.rate_lo, f.rate_hi));
  return run.work * std::exp(f.c + f.a * std::log(run.N) + f.b * std::log(run.pressure) +
                             (rated ? f.r * std::log(run.rate) : 0.0) + f.e * (run.alpha - 2.0));
}

std::string cost_report(const protocol::Study& st, const io::StudyPlan& plan, const std::string& folder,
                        const std::vector<std::string>& calibrate_from, int workers) {
  std::string text;
  auto out = std::back_inserter(text);
  const io::StudyFolder here(folder);
  std::vector<CostRun> measured, own;
  std::vector<std::pair<std::string, std::size_t>> sources;
  if (fs::exists(here.study_file())) {
    own = measured_runs(folder);
    measured = own;
    sources.emplace_back(folder + " (this study)", own.size());
  }
  for (const auto& dir : calibrate_from) {
    std::error_code ec;
    if (!own.empty() && fs::equivalent(dir, folder, ec)) continue;  // counted once, as this study's
    const auto m = measured_runs(dir);
    measured.insert(measured.end(), m.begin(), m.end());
    sources.emplace_back(dir, m.size());
  }
  const CostModel model(measured);

  fmt::format_to(out, "\ncost estimate of study '{}' in {}\n", st.name, folder);
  text += "  calibrated on the protocol runs measured on this machine in:";
  for (const auto& [dir, n] : sources) fmt::format_to(out, " {} ({} runs);", dir, n);
  if (sources.empty()) text += " nothing;";
  text +=
      "\n  model, per protocol: log(seconds / work) = c + a log N + b log p + r log gamma_dot + e (alpha - 2), "
      "least squares with weak priors a = 1, b = r = e = 0;\n  work: the strains of a quasistatic run, the final "
      "strain of a start-up, 1 for the rest\n\n";
  text += "| protocol | runs | a (N) | b (p) | r (rate) | e (alpha) | scatter | N measured | p measured |\n";
  text += "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [task, f] : model.fits())
    fmt::format_to(out, "| {} | {} | {:.2f} | {:.2f} | {} | {:.2f} | x{:.2f} | {:g} ... {:g} | {:.3g} ... {:.3g} |\n",
                   task, f.runs, f.a, f.b, task == "startup" ? fmt::format("{:.2f}", f.r) : "–", f.e,
                   std::exp(f.scatter), f.N_lo, f.N_hi, f.p_lo, f.p_hi);

  // This study's measured means per (condition, run): they stand for the rest of the condition.
  std::map<std::pair<std::string, std::string>, std::pair<double, std::size_t>> own_mean;
  for (const auto& r : own) {
    auto& m = own_mean[{r.condition, r.key}];
    m.first += r.seconds;
    ++m.second;
  }
  const auto o = protocol::sample_options(st, nullptr);
  std::set<std::string> todo_dirs;
  for (const auto& smp : plan.todo) todo_dirs.insert(smp.dir(st));
  struct Row {
    std::size_t samples = 0, done = 0;
    double done_seconds = 0.0, todo_seconds = 0.0;
    bool measured = false, model = false, extrapolated = false, unknown = false;
  };
  std::vector<Row> rows(st.conditions.size());
  std::set<std::string> missing;
  std::map<std::string, double> by_task;
  double longest = 0.0;
  for (const auto& smp : plan.all) {
    auto& row = rows[smp.condition];
    ++row.samples;
    if (!todo_dirs.count(smp.dir(st))) {
      const std::string dir = here.sample_dir(st, smp);
      if (io::StudyFolder::status(dir) == "done") {
        ++row.done;
        row.done_seconds += io::StudyFolder::read_marker(dir).seconds;
      }
      continue;
    }
    double s = 0.0;
    for (const auto& run : planned_runs(st, smp, o)) {
      const auto it = own_mean.find({run.condition, run.key});
      if (it != own_mean.end()) {
        const double m = it->second.first / static_cast<double>(it->second.second);
        s += m;
        by_task[run.task] += m;
        row.measured = true;
        continue;
      }
      bool ex = false;
      const double p = model.predict(run, &ex);
      if (!std::isfinite(p)) {
        row.unknown = true;
        missing.insert(run.task);
        continue;
      }
      s += p;
      by_task[run.task] += p;
      row.model = true;
      row.extrapolated = row.extrapolated || ex;
    }
    row.todo_seconds += s;
    longest = std::max(longest, s);
  }
  text +=
      "\n| condition | samples | done | core-h done | core-h to do | h per sample to do | from |\n| --- | --- | --- | "
      "--- | --- | --- | --- |\n";
  double done_total = 0.0, todo_total = 0.0;
  for (std::size_t c = 0; c < rows.size(); ++c) {
    const auto& r = rows[c];
    const std::size_t left = r.samples - r.done;
    std::string from;
    if (r.measured) from = "measured here";
    if (r.model) from += std::string(from.empty() ? "" : " + ") + (r.extrapolated ? "model, extrapolated" : "model");
    if (r.unknown) from += std::string(from.empty() ? "" : " + ") + "uncalibrated runs left out";
    if (left == 0) from = "finished";
    fmt::format_to(out, "| {} | {} | {} | {} | {} | {} | {} |\n", st.conditions[c].name(), r.samples, r.done,
                   hours(r.done_seconds), hours(r.todo_seconds),
                   left ? fmt::format("{:.3g}", r.todo_seconds / 3600.0 / static_cast<double>(left)) : "–", from);
    done_total += r.done_seconds;
    todo_total += r.todo_seconds;
  }
  const int w = std::max(1, workers);
  fmt::format_to(out,
                 "\ntotal: {}{} core-hours to do ({} done); on {} worker{} about {} of wall time (no less than the "
                 "longest sample to do, {})\n",
                 missing.empty() ? "" : "more than ", hours(todo_total), hours(done_total), w, w == 1 ? "" : "s",
                 duration(std::max(todo_total / w, longest)), duration(longest));
  if (!by_task.empty()) {
    std::string t;
    for (const auto& [task, sec] : by_task)
      t += fmt::format("{}{} {} ({:.0f} %)", t.empty() ? "" : ", ", task, hours(sec), 100.0 * sec / todo_total);
    fmt::format_to(out, "to do by protocol, core-hours: {}\n", t);
  }
  if (!missing.empty()) {
    std::string m;
    for (const auto& t : missing) m += (m.empty() ? "" : ", ") + t;
    fmt::format_to(out,
                   "not counted: {} (no measured run to calibrate on: run some samples, or pass "
                   "--calibrate-from a study folder that ran them)\n",
                   m);
  }
  return text;
}

}  // namespace jamrheo::runner
