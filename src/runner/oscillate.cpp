#include "jamrheo/runner/oscillate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/linear_response.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/sweep_file.hpp"
#include "jamrheo/physics/modulus.hpp"

namespace jamrheo::runner {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// G*(omega) of the linearised dynamics about the packing at each distinct frequency; NaN where
/// the factorisation fails.
std::map<double, std::complex<double>> linear_moduli(const State& packing, double alpha,
                                                     const protocol::RelaxOptions& ro,
                                                     const std::vector<protocol::OscillationPoint>& pts) {
  std::vector<double> omegas;
  omegas.reserve(pts.size());
  for (const auto& p : pts) omegas.push_back(p.omega);
  std::map<double, std::complex<double>> out;
  integrate::SceneOptions scene = ro.scene;
  scene.linearised = true;
  try {
    const integrate::Dynamics dyn(packing, physics::PowerLawContact{alpha, 1.0}, 0.0, scene);
    const auto g = integrate::complex_modulus(dyn, omegas);
    for (std::size_t k = 0; k < omegas.size(); ++k) out[omegas[k]] = g[k];
  } catch (const std::exception&) {
    for (double w : omegas) out[w] = {kNaN, kNaN};
  }
  return out;
}

struct Column {
  const char* name;
  const char* units;
  const char* what;
};
// The sweep table's columns; a point's time-domain values are those of its last cycle.
const std::vector<Column> kColumns{
    {"omega", "1 / tau0", "angular frequency"},
    {"gamma0", "", "strain amplitude"},
    {"G_storage", "k0", "G' of the last cycle (time domain)"},
    {"G_loss", "k0", "G'' of the last cycle (time domain)"},
    {"G_storage_over_G0", "", "G' / G0"},
    {"G_loss_over_G0", "", "G'' / G0"},
    {"I3_over_I1", "", "third harmonic over the first, last cycle"},
    {"I5_over_I1", "", "fifth harmonic over the first, last cycle"},
    {"sigma_mean", "k0", "mean stress change over the last cycle"},
    {"dissipated", "k0", "energy dissipated per unit area in the last cycle"},
    {"n_cc", "", "contact changes per disk at the end against the packing before t = 0"},
    {"makes_last_cycle", "", "contacts made in the last cycle"},
    {"breaks_last_cycle", "", "contacts broken in the last cycle"},
    {"events", "", "contact events of the whole run"},
    {"steps", "", "integrator steps of the whole run"},
    {"wall", "s", "wall time of the whole run"},
    {"G_storage_linear", "k0", "G' of the linearised dynamics (frequency domain, exact)"},
    {"G_loss_linear", "k0", "G'' of the linearised dynamics (frequency domain, exact)"},
};

std::vector<double> row_of(const OscillatePoint& p, double G0) {
  const bool td = !p.cycles.empty();
  const protocol::CycleResult c = td ? p.cycles.back() : protocol::CycleResult{};
  auto v = [td](double x) { return td ? x : kNaN; };
  return {p.point.omega,
          p.point.gamma0,
          v(c.G_storage),
          v(c.G_loss),
          v(c.G_storage / G0),
          v(c.G_loss / G0),
          v(c.I3),
          v(c.I5),
          v(c.sigma_mean),
          v(c.dissipated),
          v(c.n_cc),
          v(static_cast<double>(c.makes)),
          v(static_cast<double>(c.breaks)),
          v(static_cast<double>(p.events)),
          v(static_cast<double>(p.steps)),
          v(p.wall),
          p.linear.real(),
          p.linear.imag()};
}

void write_table(const std::string& path, const State& packing, double alpha, const Oscillated& o, std::size_t n_points,
                 bool time_domain, const io::Meta& meta) {
  io::SweepTable t;
  for (const auto& c : kColumns) {
    t.columns.emplace_back(c.name);
    t.units.emplace_back(c.units);
    t.descriptions.emplace_back(c.what);
  }
  const fs::path dir = fs::path(path).parent_path();
  for (const auto& p : o.points) {
    t.rows.push_back(row_of(p, o.G0));
    t.files.push_back(p.file.empty() ? "" : fs::path(p.file).lexically_relative(dir.empty() ? "." : dir).string());
  }
  t.G0 = o.G0;
  t.points = static_cast<std::int64_t>(n_points);
  t.time_domain = time_domain;
  io::write_sweep(path, packing, alpha, t, meta);
}

OscillatePoint point_of(const protocol::OscillationPoint& at, const protocol::RelaxRun& run, std::size_t n_disks) {
  OscillatePoint p;
  p.point = at;
  p.cycles = protocol::cycle_results(run, n_disks);
  p.status = run.status;
  p.events = static_cast<std::int64_t>(run.events.size());
  p.steps = run.solver.steps + run.verlet_steps;
  p.wall = run.wall;
  return p;
}

}  // namespace

std::string sweep_point_file(const std::string& sweep_output, std::size_t k, const protocol::OscillationPoint& p) {
  fs::path dir(sweep_output);
  dir.replace_extension();
  return (dir / fmt::format("{:03d}_omega{:.3e}_gamma0{:.3e}.h5", k, p.omega, p.gamma0)).string();
}

namespace {

/// A sweep and the linear response alone write their table, and a sweep its points' files: they
/// need an output; InputError without one.
bool out_required(const OscillateRequest& rq, const protocol::OscillationSweep& sweep) {
  if (rq.output.empty() && (rq.linear || sweep.sweeps()))
    throw InputError("oscillate: a sweep writes a file for each of its points and a table; give it an output");
  return !rq.output.empty();
}

}  // namespace

Oscillated oscillate(const OscillateRequest& rq, const RelaxHooks& hooks,
                     const std::function<void(const OscillatePoint&, double G0)>& on_point) {
  const auto sweep = protocol::oscillation_sweep_from(rq.keys, "oscillate options");
  const auto ro = protocol::relax_from(rq.keys, "oscillate options");
  if (out_required(rq, sweep)) check_writable(rq.output);
  const io::PackingData d = rq.packing_data ? *rq.packing_data : io::read_packing(rq.packing);
  physics::require_jammed(d.state, rq.packing, "oscillate");
  Oscillated out;
  out.sweep = rq.linear || sweep.sweeps();
  const auto lin = linear_moduli(d.state, d.alpha, ro, sweep.points);
  const io::Meta meta = new_meta(rq.keys, rq.argv, d.meta.seed);
  if (rq.linear) {
    out.G0 = physics::shear_modulus_hessian(d.state, physics::PowerLawContact{d.alpha, 1.0}).G0;
    for (const auto& pt : sweep.points) {
      OscillatePoint p;
      p.point = pt;
      p.linear = lin.at(pt.omega);
      out.points.push_back(p);
      if (on_point) on_point(out.points.back(), out.G0);
    }
    write_table(rq.output, d.state, d.alpha, out, sweep.points.size(), false, meta);
    return out;
  }
  if (out.sweep) {
    fs::path dir(rq.output);
    dir.replace_extension();
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
      throw FileError(fmt::format("{}: cannot create the folder of the sweep's runs ({})", dir.string(), ec.message()));
  }
  for (std::size_t k = 0; k < sweep.points.size(); ++k) {
    const auto& pt = sweep.points[k];
    RelaxRequest r{rq.packing, out.sweep ? sweep_point_file(rq.output, k, pt) : rq.output, rq.keys, false, {}, rq.argv,
                   rq.packing_data};
    r.keys.set("omega", fmt::format("{}", pt.omega), "the sweep");
    r.keys.set("gamma0", fmt::format("{}", pt.gamma0), "the sweep");
    r.keys.set("omega_max", "0", "the sweep");
    r.keys.set("gamma0_max", "0", "the sweep");
    r.resume = rq.resume && fs::exists(r.output);
    if (r.resume) r.keys = protocol::oscillate_keys();
    out.last = relax(r, hooks);
    const Relaxed& done = out.last;
    OscillatePoint p = point_of(pt, done.run, d.state.size());
    p.file = r.output;
    p.linear = lin.at(pt.omega);
    p.skipped = done.already_complete;
    if (k == 0) out.G0 = done.run.G0;
    out.points.push_back(p);
    const bool stopped = done.run.status == protocol::RunStatus::kInterrupted;
    if (stopped) out.points.pop_back();
    if (out.sweep && !out.points.empty())
      write_table(rq.output, d.state, d.alpha, out, sweep.points.size(), true, meta);
    if (stopped) {
      out.interrupted = true;
      return out;
    }
    if (on_point) on_point(p, out.G0);
  }
  return out;
}

std::string oscillation_header() {
  return fmt::format("# {:>10} {:>10} {:>12} {:>12} {:>12} {:>12} {:>10} {:>8} {:>8} {:>9} {:>8}", "omega", "gamma0",
                     "G'/G0", "G''/G0", "G'/G0 lin", "G''/G0 lin", "I3/I1", "n_cc", "events", "steps", "wall_s");
}

std::string oscillation_line(const OscillatePoint& p, double G0) {
  const bool td = !p.cycles.empty();
  const protocol::CycleResult c = td ? p.cycles.back() : protocol::CycleResult{};
  auto num = [td](double x, const char* f) { return td ? fmt::format(fmt::runtime(f), x) : std::string("-"); };
  return fmt::format("  {:>10.3e} {:>10.3e} {:>12} {:>12} {:>12.6e} {:>12.6e} {:>10} {:>8} {:>8} {:>9} {:>8}{}",
                     p.point.omega, p.point.gamma0, num(c.G_storage / G0, "{:.6e}"), num(c.G_loss / G0, "{:.6e}"),
                     p.linear.real() / G0, p.linear.imag() / G0, num(c.I3, "{:.3e}"), num(c.n_cc, "{:.4f}"),
                     td ? std::to_string(p.events) : "-", td ? std::to_string(p.steps) : "-", num(p.wall, "{:.2f}"),
                     p.skipped ? "  (done earlier)" : "");
}

std::string oscillation_report(const std::string& output, const Oscillated& o) {
  std::string text;
  auto out = std::back_inserter(text);
  fmt::format_to(out, "# G0 (Hessian) {:.10e}; time-domain values are those of the last cycle\n", o.G0);
  if (o.sweep) {
    fmt::format_to(out, "# the sweep's table: {} (/sweep/table)", output);
    if (!o.points.empty() && !o.points.front().file.empty())
      fmt::format_to(out, "; each point's run: {}/", fs::path(o.points.front().file).parent_path().string());
    fmt::format_to(out, "\n");
  } else if (!o.points.empty()) {
    fmt::format_to(out, "# the run: {} (/oscillate, its cycles in /oscillate/cycles)\n", output);
  }
  return text;
}

std::string oscillation_study_section(const io::StudyData& d, const analysis::StudyAnalysis& a) {
  std::string r;
  for (std::size_t k = 0; k < a.conditions.size(); ++k) {
    const auto& o = a.conditions[k].osc;
    const auto& e = a.se[k].osc;
    const double G0 = a.conditions[k].G0;
    for (const auto& [g0, wc] : o.omega_c) {
      std::size_t lo = o.omega.size(), hi = 0;
      for (std::size_t q = 0; q < o.omega.size(); ++q)
        if (o.gamma0[q] == g0) {
          if (lo == o.omega.size()) lo = q;
          hi = q;
        }
      if (lo == o.omega.size()) continue;
      if (r.empty())
        r = "\n### Oscillation: the crossover G'' = G' of the ensemble means\n\n| condition | γ0 | ω_c τ0 | ω_c ± se | "
            "ω range | <G'>/G0, <G''>/G0 at the lowest ω | at the highest ω |\n| --- | --- | --- | --- | --- | --- | "
            "--- |\n";
      const double se = e.omega_c.count(g0) ? e.omega_c.at(g0) : std::nan("");
      r += fmt::format("| {} | {:.3g} | {:.4g} | ± {:.2g} | {:.3g} … {:.3g} | {:.4g}, {:.4g} | {:.4g}, {:.4g} |\n",
                       d.conditions[k].name, g0, wc, se, o.omega[lo], o.omega[hi], o.G_storage[lo] / G0,
                       o.G_loss[lo] / G0, o.G_storage[hi] / G0, o.G_loss[hi] / G0);
    }
  }
  return r;
}

}  // namespace jamrheo::runner
