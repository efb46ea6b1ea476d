#pragma once
// The pieces of the Python module's native part shared by its files (python/*.cpp): the keys of
// keyword arguments, numpy copies, the stop and progress of a run with the GIL released, and the
// objects a packing and a result are.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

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

namespace jamrheo::python {

namespace py = pybind11;

/// A keyword argument's value as the text a --flag would carry.
std::string key_text(const std::string& key, const py::handle& v);
/// The table with the protocol file (if any, and `read_file`) and the keyword arguments set on
/// it; the assignments given, as key=value (a resume's overrides).
std::vector<std::string> set_keys(protocol::Options& table, const std::string& file, const py::dict& keys,
                                  bool read_file = true);
/// The key table of a protocol by its subcommand's name; ValueError for another name.
protocol::Options table_of(const std::string& protocol);
/// The keys of a protocol as a list of dicts (key, flag, type, default, range, units, help).
py::list key_table(const std::string& protocol);
/// What the file's /meta/argv says of a call from Python.
std::string call_text(const std::string& fn, const std::string& packing, const std::vector<std::string>& given);
/// A path argument: str or os.PathLike.
std::string fspath(const py::object& path);

// ---------------------------------------------------------------- numpy

template <typename T>
py::array_t<T> vec(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

inline py::array_t<double> xy(const Vec2Array& v) {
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
  std::string source;                        ///< the file it was read from, or how it was made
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
    runner::claim_outputs({path}, {source},
                          overwrite ? runner::ExistingOutput::kOverwrite : runner::ExistingOutput::kKeep);
    io::Meta meta = data.meta;
    if (meta.created.empty()) meta.created = io::utc_now();
    if (prepared)
      runner::write_prepared(path, *prepared, meta);
    else
      io::write_packing(path, data.state, data.alpha, nullptr, meta);
  }
};
// ---------------------------------------------------------------- results

/// The datasets of a column table (io::sample_columns, io::event_columns: each a real or a count
/// of a row) over `rows`, by name.
template <class Columns, class Rows>
py::dict column_dict(const Columns& columns, const Rows& rows) {
  py::dict d;
  for (const auto& c : columns) {
    if (c.real) {
      std::vector<double> v;
      v.reserve(rows.size());
      for (const auto& x : rows) v.push_back(c.real(x));
      d[py::str(c.name)] = vec(v);
    } else {
      std::vector<std::int64_t> v;
      v.reserve(rows.size());
      for (const auto& x : rows) v.push_back(c.count(x));
      d[py::str(c.name)] = vec(v);
    }
  }
  return d;
}

/// A run of the dynamics (relax, startup, reverse, oscillate, creep) and its file's contents.
struct Run {
  runner::Relaxed r;
  std::string schema() const { return std::string(r.run.options.loading.schema()); }
  py::dict samples() const {
    return column_dict(io::sample_columns(r.run.options.loading, r.run.G0, r.packing.size()), r.run.samples);
  }
  py::dict events() const { return column_dict(io::event_columns(), r.run.events); }
  py::dict cycles() const {
    if (!r.run.options.loading.has_cycles()) return py::dict();
    return column_dict(io::cycle_columns(r.run.G0), protocol::cycle_results(r.run, r.packing.size()));
  }
  /// The file's /solver attributes, and the run group's counters of pairs and rebuilds.
  py::dict solver() const {
    py::dict d;
    auto put = [&](const io::GroupAttribute<protocol::RelaxRun>& a) {
      std::visit([&](const auto& v) { d[py::str(a.name)] = v; }, a.get(r.run));
    };
    for (const auto& a : io::solver_attributes()) put(a);
    for (const auto& a : io::run_attributes())
      if (a.name == "sliding_pairs" || a.name == "reinstated_pairs" || a.name == "missed_crossings" ||
          a.name == "rebuilds" || a.name == "recoveries")
        put(a);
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

/// A packing prepared from the keys of prepare (and a protocol file), in memory.
Packing prepare(const std::string& file, const py::dict& keys);
/// The classes Packing, Run and QuasistaticRun (objects.cpp).
void bind_objects(py::module_& m);
/// The protocols and studies (runs.cpp).
void bind_functions(py::module_& m);

}  // namespace jamrheo::python
