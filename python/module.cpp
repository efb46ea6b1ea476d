// The Python module's native part, `jamrheo._jamrheo`: the runner layer (runner/runs.hpp,
// oscillate.hpp, ensemble.hpp, the study's analysis) bound for Python, with packings and results as
// objects holding numpy copies of their data. Keys are those of the protocol key tables
// (protocol/keys.hpp): a keyword argument is set on the table exactly as a --flag is, so names,
// defaults, ranges and messages are the command line's. The datasets of a result are those of its
// file (io::sample_columns, io::event_columns, io::step_columns). The pure-Python package
// (python/jamrheo/__init__.py) documents the functions and turns the tables into numpy arrays.
//
// The GIL is released while C++ runs; callbacks (progress, the signal check) take it back. A
// SIGINT while a run goes on stops it as it stops the command line: the run ends with status
// interrupted, its output (if one was given) holds everything so far and resumes, and the
// KeyboardInterrupt is raised with the result attached as its `result`.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/core/version.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/quasistatic_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/physics/packing.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/oscillation.hpp"
#include "jamrheo/runner/ensemble.hpp"
#include "jamrheo/runner/oscillate.hpp"
#include "jamrheo/runner/reports.hpp"
#include "jamrheo/runner/runs.hpp"

namespace py = pybind11;
using namespace jamrheo;

namespace {

// ---------------------------------------------------------------- keys

/// A keyword argument's value as the text a --flag would carry.
std::string key_text(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();  // the shortest exact text
  // numpy scalars and other numbers
  if (py::hasattr(v, "__index__")) return py::str(py::int_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
  if (py::hasattr(v, "__float__"))
    return py::repr(py::float_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
  throw InputError(fmt::format("keyword {}: a {} is not a value of a key (give a number, a bool or a string)", key,
                               py::str(py::type::of(v).attr("__name__")).cast<std::string>()));
}

/// The table with the protocol file (if any) and the keyword arguments set on it; the
/// assignments given, as key=value (a resume's overrides).
std::vector<std::string> set_keys(protocol::Options& table, const std::string& file, const py::dict& keys,
                                  bool read_file = true) {
  if (!file.empty() && read_file) table.load_file(file);
  std::vector<std::string> given;
  for (const auto& [k, v] : keys) {
    const std::string key = py::str(k).cast<std::string>();
    const std::string text = key_text(key, v);
    table.set(key, text, "keyword " + key);
    given.push_back(key);
    given.back() += "=";
    given.back() += text;
  }
  return given;
}

protocol::Options table_of(const std::string& protocol) {
  if (protocol == "prepare") return protocol::prepare_keys();
  if (protocol == "relax") return protocol::relax_keys();
  if (protocol == "startup") return protocol::startup_keys();
  if (protocol == "reverse") return protocol::reverse_keys();
  if (protocol == "oscillate") return protocol::oscillate_keys();
  if (protocol == "creep") return protocol::creep_keys();
  if (protocol == "quasistatic") return protocol::quasistatic_keys();
  if (protocol == "analyze") return runner::analysis_keys();
  throw InputError(fmt::format("no protocol '{}' (prepare, relax, startup, reverse, oscillate, creep, quasistatic, "
                               "analyze)",
                               protocol));
}

py::list key_table(const std::string& protocol) {
  py::list out;
  const auto table = table_of(protocol);
  for (const auto& s : table.specs()) {
    py::dict d;
    d["key"] = s.key;
    d["flag"] = protocol::flag_name(s.key);
    d["type"] = protocol::type_label(s.type);
    d["default"] = s.default_value;
    d["range"] = protocol::interval_text(s);
    d["units"] = s.units;
    d["help"] = s.help;
    d["fixed_on_resume"] = s.fixed_on_resume;
    out.append(d);
  }
  return out;
}

/// What the file's /meta/argv says of a call from Python.
std::string call_text(const std::string& fn, const std::string& packing, const std::vector<std::string>& given) {
  std::string t = "python: jamrheo." + fn + "(";
  if (!packing.empty()) t += packing;
  for (const auto& g : given) t += (t.back() == '(' ? "" : ", ") + g;
  return t + ")";
}

/// A path argument: str or os.PathLike.
std::string fspath(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

// ---------------------------------------------------------------- numpy

template <typename T>
py::array_t<T> vec(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> xy(const Vec2Array& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{2}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    m(static_cast<py::ssize_t>(i), 0) = v[i].x();
    m(static_cast<py::ssize_t>(i), 1) = v[i].y();
  }
  return a;
}

// ---------------------------------------------------------------- stopping and progress

/// should_stop and progress for a run with the GIL released: every 50 ms the signal handlers run
/// (PyErr_CheckSignals, which takes the GIL); a Python error there, or in the progress callback,
/// stops the run and is raised once it has returned.
class PythonStop {
 public:
  explicit PythonStop(py::object progress) : progress_(std::move(progress)) {}
  bool should_stop() {
    if (stop_) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(50)) return false;
    last_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) capture();
    return stop_;
  }
  /// Call the progress callback (if any) with `info`, built under the GIL.
  template <typename Info>
  void progress(Info&& info) {
    if (!progress_ || progress_.is_none() || stop_) return;
    py::gil_scoped_acquire gil;
    try {
      progress_(info());
    } catch (py::error_already_set& e) {
      e.restore();
      capture();
    }
  }
  /// With the GIL: raise the error that stopped the run, with `result` attached.
  void raise_if_stopped(const py::object& result) {
    if (!error_) return;
    py::object value = error_->value();
    if (value && !value.is_none() && !result.is_none()) {
      try {
        py::setattr(value, "result", result);
      } catch (py::error_already_set&) {
        PyErr_Clear();
      }
    }
    throw *error_;
  }
  bool stopped() const { return stop_; }

 private:
  void capture() {
    error_.emplace();  // fetches the Python error set now
    stop_ = true;
  }
  py::object progress_;
  std::atomic<bool> stop_{false};
  std::optional<py::error_already_set> error_;
  std::chrono::steady_clock::time_point last_{};
};

// ---------------------------------------------------------------- packings

struct Packing {
  io::PackingData data;
  std::string source;                      ///< the file it was read from, or how it was made
  std::optional<runner::Prepared> prepared;  ///< made by prepare(): the preparation's summary
  std::optional<physics::PackingObservables> obs_;
  std::optional<physics::HessianModulus> hessian_;

  const physics::PackingObservables& obs() {
    if (!obs_) obs_ = physics::observe_packing(data.state, data.alpha);
    return *obs_;
  }
  const physics::HessianModulus& hessian() {
    if (!hessian_) {
      physics::require_jammed(data.state, source, "G0");
      hessian_ = physics::shear_modulus_hessian(data.state, physics::PowerLawContact{data.alpha, 1.0});
    }
    return *hessian_;
  }
  py::array_t<std::int32_t> contacts() const {
    neighbor::VerletCache nl;
    nl.update(data.state);
    const auto pairs = physics::contact_pairs(data.state, nl.list());
    py::array_t<std::int32_t> a({static_cast<py::ssize_t>(pairs.size()), py::ssize_t{2}});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      m(static_cast<py::ssize_t>(k), 0) = pairs[k].i;
      m(static_cast<py::ssize_t>(k), 1) = pairs[k].j;
    }
    return a;
  }
  void save(const std::string& path, bool overwrite) const {
    runner::claim_outputs({path}, {source}, overwrite ? runner::ExistingOutput::kOverwrite : runner::ExistingOutput::kKeep);
    io::Meta meta = data.meta;
    if (meta.created.empty()) meta.created = io::utc_now();
    if (prepared)
      runner::write_prepared(path, *prepared, meta);
    else
      io::write_packing(path, data.state, data.alpha, nullptr, meta);
  }
};

Packing prepare(const std::string& file, const py::dict& keys) {
  auto table = protocol::prepare_keys();
  const auto given = set_keys(table, file, keys);
  Packing p;
  {
    py::gil_scoped_release release;
    p.prepared = runner::prepare_packing(table);
  }
  p.data.state = p.prepared->result.state;
  p.data.alpha = p.prepared->options.alpha;
  p.data.meta = runner::new_meta(table, call_text("prepare", "", given), table.get_int("seed"));
  p.source = "prepare()";
  p.obs_ = p.prepared->observables;
  return p;
}

/// A packing made elsewhere: the checks of an imported text packing (io::read_text_packing and
/// io::finish_import), with the rows of the arrays named in the messages.
Packing from_arrays(const py::array_t<double, py::array::c_style | py::array::forcecast>& positions,
                    const py::array_t<double, py::array::c_style | py::array::forcecast>& radii, double Lx, double Ly,
                    double gamma, double alpha) {
  if (positions.ndim() != 2 || positions.shape(1) != 2)
    throw InputError(fmt::format("from_arrays: positions must be an N x 2 array (it is {}-dimensional{})",
                                 positions.ndim(),
                                 positions.ndim() == 2 ? fmt::format(", N x {}", positions.shape(1)) : ""));
  if (radii.ndim() != 1 || radii.shape(0) != positions.shape(0))
    throw InputError(fmt::format("from_arrays: radii must be an array of N = {} values", positions.shape(0)));
  if (!(Lx > 0) || !(Ly > 0) || !std::isfinite(Lx) || !std::isfinite(Ly) || !std::isfinite(gamma))
    throw InputError(fmt::format("from_arrays: the box needs Lx > 0, Ly > 0 and a finite gamma (Lx = {}, Ly = {}, "
                                 "gamma = {})",
                                 Lx, Ly, gamma));
  if (!(alpha >= 2.0)) throw InputError(fmt::format("from_arrays: alpha = {} needs alpha >= 2", alpha));
  const auto n = static_cast<std::size_t>(positions.shape(0));
  if (n < 2) throw InputError(fmt::format("from_arrays: {} disks (need at least 2)", n));
  Packing p;
  p.source = "from_arrays()";
  auto& s = p.data.state;
  s.box = geometry::LeesEdwardsBox(Lx, Ly, gamma);
  p.data.alpha = alpha;
  const auto P = positions.unchecked<2>();
  const auto R = radii.unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) {
    const double x = P(static_cast<py::ssize_t>(i), 0), y = P(static_cast<py::ssize_t>(i), 1),
                 r = R(static_cast<py::ssize_t>(i));
    if (!std::isfinite(x) || !std::isfinite(y) || !(r > 0) || !std::isfinite(r))
      throw InputError(fmt::format("from_arrays: disk {} at ({}, {}) with radius {}: need finite x, y and radius > 0",
                                   i, x, y, r));
    const Vec2 xi(x, y);
    if (!physics::near_box(s.box, xi))
      throw InputError(fmt::format("from_arrays: disk {} at ({}, {}) is more than {:g} box sizes away from the {} x "
                                   "{} box",
                                   i, x, y, physics::kMaxBoxesAway, Lx, Ly));
    s.pos.push_back(xi);
    s.radius.push_back(r);
  }
  for (auto& x : s.pos) s.box.wrap(x);
  s.set_at_rest();
  if (const auto c = physics::find_coincident_pair(s))
    throw InputError(fmt::format("from_arrays: disks {} and {} are {:.3g} apart, closer than {} of their radius sum "
                                 "(coincident disks have no contact direction)",
                                 c->i, c->j, c->r, physics::kMinCentreSeparation));
  p.data.meta.argv = "python: jamrheo.Packing.from_arrays";
  return p;
}

// ---------------------------------------------------------------- results

/// A run of the dynamics (relax, startup, reverse, oscillate, creep) and its file's contents.
struct Run {
  runner::Relaxed r;
  std::string schema() const { return std::string(r.run.options.loading.schema()); }
  py::dict samples() const {
    py::dict d;
    for (const auto& c : io::sample_columns(r.run.options.loading, r.run.G0, r.packing.size())) {
      if (c.real) {
        std::vector<double> v;
        for (const auto& s : r.run.samples) v.push_back(c.real(s));
        d[py::str(c.name)] = vec(v);
      } else {
        std::vector<std::int64_t> v;
        for (const auto& s : r.run.samples) v.push_back(c.count(s));
        d[py::str(c.name)] = vec(v);
      }
    }
    return d;
  }
  py::dict events() const {
    py::dict d;
    for (const auto& c : io::event_columns()) {
      if (c.real) {
        std::vector<double> v;
        for (const auto& e : r.run.events) v.push_back(c.real(e));
        d[py::str(c.name)] = vec(v);
      } else {
        std::vector<std::int64_t> v;
        for (const auto& e : r.run.events) v.push_back(c.count(e));
        d[py::str(c.name)] = vec(v);
      }
    }
    return d;
  }
  py::dict cycles() const {
    py::dict d;
    if (!r.run.options.loading.has_cycles()) return d;
    const auto C = protocol::cycle_results(r.run, r.packing.size());
    auto col = [&](const char* name, auto get) {
      std::vector<double> v;
      v.reserve(C.size());
      for (const auto& c : C) v.push_back(static_cast<double>(get(c)));
      d[name] = vec(v);
    };
    col("cycle", [](const auto& c) { return c.cycle; });
    col("t_start", [](const auto& c) { return c.t_start; });
    col("G_storage", [](const auto& c) { return c.G_storage; });
    col("G_loss", [](const auto& c) { return c.G_loss; });
    col("I3", [](const auto& c) { return c.I3; });
    col("I5", [](const auto& c) { return c.I5; });
    col("sigma_mean", [](const auto& c) { return c.sigma_mean; });
    col("dissipated", [](const auto& c) { return c.dissipated; });
    col("n_cc", [](const auto& c) { return c.n_cc; });
    return d;
  }
  py::dict solver() const {
    const auto& s = r.run.solver;
    py::dict d;
    d["steps"] = s.steps;
    d["rhs_evals"] = s.rhs_evals;
    d["linear_setups"] = s.linear_setups;
    d["factorisations"] = s.factorisations;
    d["analyses"] = s.analyses;
    d["nonlinear_iterations"] = s.nonlinear_iterations;
    d["nonlinear_failures"] = s.nonlinear_failures;
    d["error_test_failures"] = s.error_test_failures;
    d["order_reductions"] = s.order_reductions;
    d["root_evals"] = s.root_evals;
    d["restarts"] = s.restarts;
    d["setup_seconds"] = s.setup_seconds;
    d["solve_seconds"] = s.solve_seconds;
    d["nonzeros"] = s.nonzeros;
    d["verlet_steps"] = r.run.verlet_steps;
    d["verlet_rhs_evals"] = r.run.rhs_evals;
    d["sliding_pairs"] = r.run.sliding_pairs;
    d["reinstated_pairs"] = r.run.reinstated_pairs;
    d["missed_crossings"] = r.run.missed_crossings;
    d["rebuilds"] = r.run.rebuilds;
    d["recoveries"] = r.run.recoveries;
    return d;
  }
  void save(const std::string& path, bool overwrite) const {
    runner::claim_outputs({path}, {}, overwrite ? runner::ExistingOutput::kOverwrite : runner::ExistingOutput::kKeep);
    io::write_relax(path, r.packing, r.alpha, r.run, r.meta);
  }
};

struct Quasistatic {
  io::QuasistaticFile q;
  py::dict steps() const {
    py::dict d;
    for (const auto& c : io::step_columns()) {
      if (c.count) {
        std::vector<std::int64_t> v;
        for (const auto& s : q.run.steps) v.push_back(s.*c.count);
        d[py::str(c.name)] = vec(v);
      } else {
        std::vector<double> v;
        for (const auto& s : q.run.steps) v.push_back(c.real ? s.*c.real : c.derived(s, q.run.G0));
        d[py::str(c.name)] = vec(v);
      }
    }
    return d;
  }
  py::dict changes() const {
    std::vector<std::int64_t> step, i, j, kind;
    std::vector<double> gamma;
    for (const auto& e : q.run.changes) {
      step.push_back(e.step);
      gamma.push_back(e.gamma);
      i.push_back(e.i);
      j.push_back(e.j);
      kind.push_back(e.kind);
    }
    py::dict d;
    d["step"] = vec(step);
    d["gamma"] = vec(gamma);
    d["i"] = vec(i);
    d["j"] = vec(j);
    d["kind"] = vec(kind);
    return d;
  }
  void save(const std::string& path, bool overwrite) const {
    runner::claim_outputs({path}, {}, overwrite ? runner::ExistingOutput::kOverwrite : runner::ExistingOutput::kKeep);
    io::write_quasistatic(path, q.packing, q.alpha, q.run, q.meta);
  }
};

// ---------------------------------------------------------------- running

/// A packing argument: a Packing, or the path of a packing file.
struct PackingArg {
  const io::PackingData* data = nullptr;
  std::string name;
  std::optional<io::PackingData> read;
};
PackingArg packing_arg(const py::object& packing) {
  PackingArg a;
  if (packing.is_none()) return a;
  if (py::isinstance<Packing>(packing)) {
    auto& p = packing.cast<Packing&>();
    a.data = &p.data;
    a.name = p.source;
  } else {
    a.name = py::str(packing).cast<std::string>();
    a.read = io::read_packing(a.name);
    a.data = &*a.read;
  }
  return a;
}

runner::ExistingOutput existing(bool resume, bool overwrite) {
  if (resume && overwrite)
    throw InputError("resume=True continues the output and overwrite=True replaces it; give one of them");
  return resume ? runner::ExistingOutput::kResume
         : overwrite ? runner::ExistingOutput::kOverwrite
                     : runner::ExistingOutput::kKeep;
}

py::object dynamics(const std::string& protocol, const py::object& packing, const std::string& output,
                    const std::string& file, bool resume, bool overwrite, const py::object& progress,
                    const py::dict& keys) {
  if (resume && output.empty()) throw InputError(protocol + ": resume=True needs the output of the earlier run");
  PackingArg pk = packing_arg(packing);
  if (!pk.data && !resume) throw InputError(protocol + ": give the packing (a Packing or a packing file)");
  auto table = table_of(protocol);
  const protocol::Options fresh = table;
  const auto given = set_keys(table, file, keys, !resume);
  if (!output.empty())
    runner::claim_outputs({output}, {pk.read ? pk.name : std::string(), file}, existing(resume, overwrite), true);
  // On resume only a packing file is compared with the run's (a Packing object is not).
  runner::RelaxRequest rq{resume && !pk.read ? std::string() : pk.name, output, resume ? fresh : table, resume, given,
                          call_text(protocol, pk.read ? "'" + pk.name + "'" : "packing", given), pk.data};
  PythonStop stop(progress);
  runner::RelaxHooks hooks;
  hooks.should_stop = [&] { return stop.should_stop(); };
  hooks.progress = [&](const protocol::RelaxRun& r) {
    const double t = r.t, wall = r.wall;
    const auto events = r.events.size();
    const auto steps = r.solver.steps + r.verlet_steps;
    stop.progress([&] {
      py::dict d;
      d["t"] = t;
      d["events"] = events;
      d["steps"] = steps;
      d["wall"] = wall;
      return d;
    });
  };
  std::vector<std::string> warnings;
  hooks.warning = [&](const std::string& w) { warnings.push_back(w); };
  Run result;
  {
    py::gil_scoped_release release;
    result.r = runner::relax(rq, hooks);
  }
  for (const auto& w : warnings) PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1);
  py::object obj = py::cast(std::move(result));
  stop.raise_if_stopped(obj);
  return obj;
}

py::object oscillate(const py::object& packing, const std::string& output, const std::string& file, bool resume,
                     bool overwrite, bool linear, const py::object& progress, const py::dict& keys) {
  PackingArg pk = packing_arg(packing);
  if (!pk.data) throw InputError("oscillate: give the packing (a Packing or a packing file)");
  auto table = protocol::oscillate_keys();
  const auto given = set_keys(table, file, keys);
  if (!output.empty())
    runner::claim_outputs({output}, {pk.read ? pk.name : std::string(), file}, existing(resume, overwrite), true);
  runner::OscillateRequest rq;
  rq.packing = pk.name;
  rq.output = output;
  rq.keys = table;
  rq.resume = resume;
  rq.linear = linear;
  rq.argv = call_text("oscillate", pk.read ? "'" + pk.name + "'" : "packing", given);
  rq.packing_data = pk.data;
  PythonStop stop(progress);
  runner::RelaxHooks hooks;
  hooks.should_stop = [&] { return stop.should_stop(); };
  runner::Oscillated o;
  std::size_t done = 0;
  {
    py::gil_scoped_release release;
    o = runner::oscillate(rq, hooks, [&](const runner::OscillatePoint& p, double) {
      ++done;
      const double omega = p.point.omega, gamma0 = p.point.gamma0;
      stop.progress([&] {
        py::dict d;
        d["point"] = done;
        d["omega"] = omega;
        d["gamma0"] = gamma0;
        return d;
      });
    });
  }
  py::object obj;
  if (!o.sweep) {
    Run r;
    r.r = std::move(o.last);
    obj = py::cast(std::move(r));
  } else {
    py::dict d;
    std::vector<double> omega, gamma0, Gs, Gl, Gs_lin, Gl_lin, I3, n_cc;
    std::vector<std::string> files;
    for (const auto& p : o.points) {
      omega.push_back(p.point.omega);
      gamma0.push_back(p.point.gamma0);
      const bool td = !p.cycles.empty();
      Gs.push_back(td ? p.cycles.back().G_storage : std::nan(""));
      Gl.push_back(td ? p.cycles.back().G_loss : std::nan(""));
      I3.push_back(td ? p.cycles.back().I3 : std::nan(""));
      n_cc.push_back(td ? p.cycles.back().n_cc : std::nan(""));
      Gs_lin.push_back(p.linear.real());
      Gl_lin.push_back(p.linear.imag());
      files.push_back(p.file);
    }
    d["omega"] = vec(omega);
    d["gamma0"] = vec(gamma0);
    d["G_storage"] = vec(Gs);
    d["G_loss"] = vec(Gl);
    d["G_storage_linear"] = vec(Gs_lin);
    d["G_loss_linear"] = vec(Gl_lin);
    d["I3"] = vec(I3);
    d["n_cc"] = vec(n_cc);
    d["G0"] = o.G0;
    d["files"] = files;
    d["output"] = output;
    d["interrupted"] = o.interrupted;
    obj = d;
  }
  stop.raise_if_stopped(obj);
  return obj;
}

py::object quasistatic(const py::object& packing, const std::string& output, const std::string& file, bool overwrite,
                       const py::object& progress, const py::dict& keys) {
  PackingArg pk = packing_arg(packing);
  if (!pk.data) throw InputError("quasistatic: give the packing (a Packing or a packing file)");
  auto table = protocol::quasistatic_keys();
  const auto given = set_keys(table, file, keys);
  if (!output.empty())
    runner::claim_outputs({output}, {pk.read ? pk.name : std::string(), file}, existing(false, overwrite));
  Quasistatic result;
  result.q.packing = pk.data->state;
  result.q.alpha = pk.data->alpha;
  result.q.meta = runner::new_meta(table, call_text("quasistatic", pk.read ? "'" + pk.name + "'" : "packing", given),
                                   pk.data->meta.seed);
  PythonStop stop(progress);
  auto last = std::chrono::steady_clock::now();
  {
    py::gil_scoped_release release;
    result.q.run = runner::quasistatic(
        *pk.data, pk.name, table, output, result.q.meta, [&] { return stop.should_stop(); },
        [&](const protocol::QuasistaticRun& r) {
          const auto now = std::chrono::steady_clock::now();
          if (now - last < std::chrono::seconds(1)) return;
          last = now;
          const double gamma = r.steps.empty() ? 0.0 : r.steps.back().gamma;
          const auto n = r.steps.size();
          const double wall = r.wall;
          stop.progress([&] {
            py::dict d;
            d["gamma"] = gamma;
            d["steps"] = n;
            d["wall"] = wall;
            return d;
          });
        });
  }
  py::object obj = py::cast(std::move(result));
  stop.raise_if_stopped(obj);
  return obj;
}

py::object read_any(const std::string& path) {
  const std::string schema = io::schema_of(path);
  if (io::is_relax_schema(schema)) {
    auto d = io::read_relax(path);
    Run r;
    r.r.packing = std::move(d.packing);
    r.r.alpha = d.alpha;
    r.r.run = std::move(d.run);
    r.r.meta = std::move(d.meta);
    return py::cast(std::move(r));
  }
  if (schema == "jamrheo/quasistatic") return py::cast(Quasistatic{io::read_quasistatic(path)});
  if (schema == "jamrheo/packing" || schema.empty()) {
    Packing p;
    p.data = io::read_packing(path);
    p.source = path;
    return py::cast(std::move(p));
  }
  return py::none();  // another kind: the Python package reads it whole
}

int ensemble(const std::string& study, const std::string& output, int workers, bool retry_failed, bool dry_run,
             const py::object& progress) {
  runner::EnsembleOptions o;
  o.study = study;
  o.output = output;
  o.workers = workers;
  o.retry_failed = retry_failed;
  o.dry_run = dry_run;
  PythonStop stop(progress);
  if (!progress.is_none()) o.progress = o.plan = [&](const std::string& text) { stop.progress([&] { return text; }); };
  int rc = 0;
  {
    py::gil_scoped_release release;
    rc = runner::run_ensemble(o);
  }
  stop.raise_if_stopped(py::none());
  if (rc == kExitInterrupted) {
    PyErr_SetString(PyExc_KeyboardInterrupt,
                    fmt::format("the study in {} was interrupted; its finished samples are kept, and ensemble() again "
                                "continues it",
                                output)
                        .c_str());
    throw py::error_already_set();
  }
  return rc;
}

py::dict analyze(const std::string& study_dir, const std::string& output, bool overwrite, bool plots,
                 const py::dict& keys) {
  auto table = runner::analysis_keys();
  set_keys(table, "", keys);
  const auto opt = runner::analysis_from(table);
  const std::filesystem::path folder =
      output.empty() ? std::filesystem::path(study_dir) / "analysis" : std::filesystem::path(output);
  if (std::filesystem::is_directory(folder))
    runner::claim_outputs({(folder / "analysis.h5").string(), (folder / "report.md").string()}, {},
                          overwrite ? runner::ExistingOutput::kOverwrite : runner::ExistingOutput::kKeep);
  runner::Analysed r;
  {
    py::gil_scoped_release release;
    r = runner::analyze(study_dir, output, opt);
    if (plots) cli::run_plot_script("plot_study.py", r.h5, r.folder);
  }
  py::dict d;
  d["folder"] = r.folder;
  d["h5"] = r.h5;
  d["report_md"] = r.report_md;
  d["exponents_json"] = r.exponents_json;
  d["report"] = r.report;
  return d;
}

}  // namespace

PYBIND11_MODULE(_jamrheo, m) {
  m.doc() = "jamrheo's native part; use the package `jamrheo`";
  m.attr("__version__") = software_version();

  static py::exception<ConvergenceError> convergence(m, "ConvergenceError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param): pybind11's signature
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const OutputExistsError& e) {
      PyErr_SetString(PyExc_FileExistsError, e.what());
    } catch (const FileError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const ConvergenceError& e) {
      PyErr_SetString(convergence.ptr(), e.what());
    }
  });

  py::class_<Packing>(m, "Packing")
      .def_static("from_arrays", &from_arrays, py::arg("positions"), py::arg("radii"), py::arg("Lx"), py::arg("Ly"),
                  py::arg("gamma") = 0.0, py::arg("alpha") = 2.0)
      .def_property_readonly("N", [](const Packing& p) { return p.data.state.size(); })
      .def_property_readonly("positions", [](const Packing& p) { return xy(p.data.state.pos); })
      .def_property_readonly("velocities", [](const Packing& p) { return xy(p.data.state.vel); })
      .def_property_readonly("spins", [](const Packing& p) { return vec(p.data.state.omega); })
      .def_property_readonly("radii", [](const Packing& p) { return vec(p.data.state.radius); })
      .def_property_readonly("box", [](const Packing& p) { return py::make_tuple(p.data.state.box.Lx(), p.data.state.box.Ly()); })
      .def_property_readonly("strain", [](const Packing& p) { return p.data.state.box.gamma(); })
      .def_property_readonly("alpha", [](const Packing& p) { return p.data.alpha; })
      .def_property_readonly("seed", [](const Packing& p) { return p.data.meta.seed; })
      .def_property_readonly("source", [](const Packing& p) { return p.source; })
      .def_property_readonly("contacts", &Packing::contacts)
      .def_property_readonly("rattlers",
                             [](Packing& p) {
                               const auto& r = p.obs().net.rattler;
                               py::array_t<bool> a(static_cast<py::ssize_t>(r.size()));
                               for (std::size_t i = 0; i < r.size(); ++i) a.mutable_data()[i] = r[i];
                               return a;
                             })
      .def_property_readonly("n_rattlers", [](Packing& p) { return p.obs().net.n_rattlers; })
      .def_property_readonly("p", [](Packing& p) { return p.obs().p; })
      .def_property_readonly("phi", [](Packing& p) { return p.obs().phi; })
      .def_property_readonly("z", [](Packing& p) { return p.obs().net.z; })
      .def_property_readonly("delta_z", [](Packing& p) { return p.obs().net.delta_z; })
      .def_property_readonly("energy", [](Packing& p) { return p.obs().energy; })
      .def_property_readonly("sigma_xy", [](Packing& p) { return p.obs().sigma_xy; })
      .def_property_readonly("max_force", [](Packing& p) { return p.obs().max_force; })
      .def_property_readonly("G0", [](Packing& p) { return p.hessian().G0; })
      .def_property_readonly("G_affine", [](Packing& p) { return p.hessian().G_affine; })
      .def("moduli",
           [](Packing& p, double dgamma) {
             runner::Moduli mo;
             {
               py::gil_scoped_release release;
               mo = runner::modulus(p.data, p.source, dgamma);
             }
             py::dict d;
             d["G0_hessian"] = mo.hessian.G0;
             d["G_affine"] = mo.hessian.G_affine;
             d["G0_step"] = mo.step.G0;
             d["dgamma"] = mo.dgamma;
             d["step_converged"] = mo.step.converged;
             d["contacts_changed"] = mo.step.contacts_changed;
             d["off_minimum"] = mo.off_minimum;
             d["max_force"] = mo.max_force;
             return d;
           },
           py::arg("dgamma") = runner::kModulusStrain)
      .def_property_readonly("summary",
                             [](const Packing& p) -> py::object {
                               if (!p.data.summary) return py::none();
                               return py::cast(*p.data.summary);
                             })
      .def(
          "save", [](const Packing& x, const py::object& path, bool overwrite) { x.save(fspath(path), overwrite); },
          py::arg("path"), py::arg("overwrite") = false);

  py::class_<Run>(m, "Run")
      .def_property_readonly("schema", &Run::schema)
      .def_property_readonly("status", [](const Run& r) { return std::string(name(r.r.run.status)); })
      .def_property_readonly("message", [](const Run& r) { return r.r.run.message; })
      .def_property_readonly("G0", [](const Run& r) { return r.r.run.G0; })
      .def_property_readonly("G_affine", [](const Run& r) { return r.r.run.G_affine; })
      .def_property_readonly("sigma_pre", [](const Run& r) { return r.r.run.sigma_pre; })
      .def_property_readonly("p_pre", [](const Run& r) { return r.r.run.p_pre; })
      .def_property_readonly("t_reached", [](const Run& r) { return r.r.run.t; })
      .def_property_readonly("wall_seconds", [](const Run& r) { return r.r.run.wall; })
      .def_property_readonly("N", [](const Run& r) { return r.r.packing.size(); })
      .def_property_readonly("protocol", [](const Run& r) { return r.r.meta.protocol; })
      .def_property_readonly("argv", [](const Run& r) { return r.r.meta.argv; })
      .def_property_readonly("already_complete", [](const Run& r) { return r.r.already_complete; })
      .def("_samples", &Run::samples)
      .def("_events", &Run::events)
      .def("_cycles", &Run::cycles)
      .def_property_readonly("solver", &Run::solver)
      .def(
          "save", [](const Run& x, const py::object& path, bool overwrite) { x.save(fspath(path), overwrite); },
          py::arg("path"), py::arg("overwrite") = false);

  py::class_<Quasistatic>(m, "QuasistaticRun")
      .def_property_readonly("status", [](const Quasistatic& q) { return std::string(name(q.q.run.status)); })
      .def_property_readonly("message", [](const Quasistatic& q) { return q.q.run.message; })
      .def_property_readonly("G0", [](const Quasistatic& q) { return q.q.run.G0; })
      .def_property_readonly("first_change_gamma", [](const Quasistatic& q) { return q.q.run.first_change_gamma; })
      .def_property_readonly("plastic_events", [](const Quasistatic& q) { return q.q.run.plastic_events; })
      .def_property_readonly("wall_seconds", [](const Quasistatic& q) { return q.q.run.wall; })
      .def_property_readonly("N", [](const Quasistatic& q) { return q.q.packing.size(); })
      .def_property_readonly("protocol", [](const Quasistatic& q) { return q.q.meta.protocol; })
      .def("_steps", &Quasistatic::steps)
      .def("_changes", &Quasistatic::changes)
      .def(
          "save", [](const Quasistatic& x, const py::object& path, bool overwrite) { x.save(fspath(path), overwrite); },
          py::arg("path"), py::arg("overwrite") = false);

  m.def("prepare", &prepare, py::arg("file"), py::arg("keys"));
  m.def("dynamics", &dynamics, py::arg("protocol"), py::arg("packing"), py::arg("output"), py::arg("file"),
        py::arg("resume"), py::arg("overwrite"), py::arg("progress"), py::arg("keys"));
  m.def("oscillate", &oscillate, py::arg("packing"), py::arg("output"), py::arg("file"), py::arg("resume"),
        py::arg("overwrite"), py::arg("linear"), py::arg("progress"), py::arg("keys"));
  m.def("quasistatic", &quasistatic, py::arg("packing"), py::arg("output"), py::arg("file"), py::arg("overwrite"),
        py::arg("progress"), py::arg("keys"));
  m.def("read", &read_any, py::arg("path"));
  m.def("schema_of", &io::schema_of, py::arg("path"));
  m.def("ensemble", &ensemble, py::arg("study"), py::arg("output"), py::arg("workers"), py::arg("retry_failed"),
        py::arg("dry_run"), py::arg("progress"));
  m.def("analyze", &analyze, py::arg("study_dir"), py::arg("output"), py::arg("overwrite"), py::arg("plots"),
        py::arg("keys"));
  m.def("keys", &key_table, py::arg("protocol"));
}
