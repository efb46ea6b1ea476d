// Packings (prepare, from_arrays) and the classes of packings and results.
#include "binding.hpp"

namespace jamrheo::python {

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

void bind_objects(py::module_& m) {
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
}

}  // namespace jamrheo::python
