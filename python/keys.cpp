// Keyword arguments as the keys of the protocol tables, and the small helpers of the module.
#include "binding.hpp"

namespace jamrheo::python {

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

std::vector<std::string> set_keys(protocol::Options& table, const std::string& file, const py::dict& keys,
                                  bool read_file) {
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

std::string call_text(const std::string& fn, const std::string& packing, const std::vector<std::string>& given) {
  std::string t = "python: jamrheo." + fn + "(";
  if (!packing.empty()) t += packing;
  for (const auto& g : given) t += (t.back() == '(' ? "" : ", ") + g;
  return t + ")";
}

std::string fspath(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

}  // namespace jamrheo::python
