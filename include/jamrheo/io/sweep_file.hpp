#pragma once
// The HDF5 schema "jamrheo/oscillate-sweep" (version 1) of a frequency or amplitude sweep:
//   /meta    as in packing files
//   /packing the packing every point ran on
//   /sweep   attrs G0 (Hessian), points, complete (points finished), time_domain (0: the
//            linear response alone); dataset table (points x columns) with attrs columns and
//            units (one per column); dataset files (the run file of each point, relative to
//            the sweep file's folder; "" for the linear response alone) as an attribute list
// Each point's time-domain run is its own "jamrheo/oscillate" file (relax_file.hpp).
#include <string>
#include <vector>

#include "jamrheo/io/packing_file.hpp"

namespace jamrheo::io {

inline constexpr std::int64_t kSweepSchemaVersion = 1;

struct SweepTable {
  std::vector<std::string> columns, units, descriptions;
  std::vector<std::vector<double>> rows;  ///< one per point, a value per column
  std::vector<std::string> files;         ///< one per row
  double G0 = 0.0;
  std::int64_t points = 0;  ///< points of the whole sweep (rows: those finished)
  bool time_domain = true;
};

/// Written atomically.
void write_sweep(const std::string& path, const State& packing, double alpha, const SweepTable& t, const Meta& meta);

struct SweepFile {
  State packing;
  double alpha = 2.0;
  SweepTable table;
  Meta meta;
  /// The values of a column, one per row; FileError naming the columns if there is none.
  std::vector<double> column(const std::string& name, const std::string& path) const;
};
SweepFile read_sweep(const std::string& path);

}  // namespace jamrheo::io
