// The protocols, read(), and the studies (ensemble, analyze).
#include "binding.hpp"
#include <fstream>

#include "commands.hpp"
#include "jamrheo/io/exchange.hpp"

namespace jamrheo::python {
namespace {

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

/// Whether `path` is an HDF5 file: its signature at 0 or after a user block (512, 1024, 2048, ...
/// bytes; jamrheo's files have one). Else it is read as an exchange format.
bool is_hdf5(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw FileError(fmt::format("{}: cannot open the file", path));
  const std::string signature("\x89HDF\r\n\x1a\n", 8);
  for (std::streamoff at = 0;; at = at == 0 ? 512 : 2 * at) {
    char sig[8] = {};
    f.clear();
    f.seekg(at);
    if (!f.read(sig, sizeof sig)) return false;
    if (std::string(sig, 8) == signature) return true;
  }
}

py::object read_any(const std::string& path) {
  if (!is_hdf5(path)) {  // jamrheo's text, LAMMPS data or extended XYZ, by the file's name
    Packing p;
    p.data = io::import_packing(path, io::exchange_format(path, ""));
    p.source = path;
    return py::cast(std::move(p));
  }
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

void bind_functions(py::module_& m) {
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

}  // namespace jamrheo::python
