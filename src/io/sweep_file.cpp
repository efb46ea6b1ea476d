#include "jamrheo/io/sweep_file.hpp"

#include <fmt/format.h>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/hdf5_file.hpp"

namespace jamrheo::io {

void write_sweep(const std::string& path, const State& packing, double alpha, const SweepTable& t, const Meta& meta) {
  const std::size_t nc = t.columns.size();
  if (t.rows.empty()) throw std::invalid_argument("write_sweep: a sweep table without rows");
  if (t.units.size() != nc || t.descriptions.size() != nc || t.files.size() != t.rows.size())
    throw std::invalid_argument("write_sweep: a sweep table with columns, units and files of different lengths");
  write_atomically(path, [&](Hdf5File& f) {
    f.set_attr("/", "schema", "jamrheo/oscillate-sweep");
    f.set_attr("/", "schema_version", kSweepSchemaVersion);
    write_meta(f, meta);
    write_packing_group(f, "/packing", packing, alpha);
    f.create_group("/sweep");
    f.set_attr("/sweep", "G0", t.G0);
    f.set_attr("/sweep", "points", t.points);
    f.set_attr("/sweep", "complete", static_cast<std::int64_t>(t.rows.size()));
    f.set_attr("/sweep", "time_domain", static_cast<std::int64_t>(t.time_domain ? 1 : 0));
    std::vector<double> flat;
    for (const auto& r : t.rows) {
      if (r.size() != nc) throw std::invalid_argument("write_sweep: a row of the wrong length");
      flat.insert(flat.end(), r.begin(), r.end());
    }
    f.write("/sweep/table", flat, {static_cast<std::uint64_t>(t.rows.size()), static_cast<std::uint64_t>(nc)}, "",
            "one row per point of the sweep, one column per quantity (attrs columns, units, descriptions)");
    f.set_attr("/sweep/table", "columns", t.columns);
    f.set_attr("/sweep/table", "column_units", t.units);
    f.set_attr("/sweep/table", "descriptions", t.descriptions);
    f.set_attr("/sweep", "files", t.files);
  });
}

SweepFile read_sweep(const std::string& path) {
  Hdf5File f(path, Hdf5File::Mode::kRead);
  const std::string schema = f.has_attr("/", "schema") ? f.attr_string("/", "schema") : "";
  if (schema != "jamrheo/oscillate-sweep")
    throw FileError(
        fmt::format("{}: not a jamrheo sweep file (attribute /schema is not 'jamrheo/oscillate-sweep')", path));
  if (f.attr_int("/", "schema_version") != kSweepSchemaVersion)
    throw FileError(fmt::format("{}: sweep schema version {} is not supported (this build reads version {})", path,
                                f.attr_int("/", "schema_version"), kSweepSchemaVersion));
  SweepFile d;
  d.meta = read_meta(f);
  d.packing = read_packing_group(f, "/packing", &d.alpha);
  auto& t = d.table;
  t.G0 = f.attr_double("/sweep", "G0");
  t.points = f.attr_int("/sweep", "points");
  t.time_domain = f.attr_int("/sweep", "time_domain") != 0;
  t.columns = f.attr_strings("/sweep/table", "columns");
  t.units = f.attr_strings("/sweep/table", "column_units");
  t.descriptions = f.attr_strings("/sweep/table", "descriptions");
  t.files = f.attr_strings("/sweep", "files");
  std::vector<std::uint64_t> dims;
  const auto flat = f.read_doubles("/sweep/table", &dims);
  const std::size_t nc = t.columns.size();
  if (dims.size() != 2 || dims[1] != nc || t.units.size() != nc || t.descriptions.size() != nc ||
      t.files.size() != dims[0])
    throw FileError(fmt::format("{}: /sweep/table does not match its column names and files", path));
  for (std::size_t r = 0; r < dims[0]; ++r)
    t.rows.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(r * nc),
                        flat.begin() + static_cast<std::ptrdiff_t>((r + 1) * nc));
  return d;
}

std::vector<double> SweepFile::column(const std::string& name, const std::string& path) const {
  for (std::size_t c = 0; c < table.columns.size(); ++c)
    if (table.columns[c] == name) {
      std::vector<double> v;
      for (const auto& r : table.rows) v.push_back(r[c]);
      return v;
    }
  throw FileError(
      fmt::format("{}: /sweep/table has no column '{}' (columns: {})", path, name, fmt::join(table.columns, ", ")));
}

}  // namespace jamrheo::io
