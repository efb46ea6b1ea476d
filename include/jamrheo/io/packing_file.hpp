#pragma once
// The HDF5 packing schema (version 1):
//   /                 attrs schema = "jamrheo/packing", schema_version = 1
//   /meta             attrs software_version, library_versions, units, seed, argv, protocol,
//                     protocol_file, created
//   /packing          attrs N, Lx, Ly, gamma (Lees–Edwards shear strain), alpha;
//                     datasets position (N x 2), radius (N), velocity (N x 2), omega (N)
//   /summary          (prepared packings) attrs pressure_target, p, phi, z, delta_z, n_rattlers,
//                     energy, max_force, max_force_rel, sigma_xy, G0, G_affine, fire_iterations,
//                     newton_iterations, seconds; dataset rattler (N, 0/1)
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "jamrheo/geometry/state.hpp"

namespace jamrheo::io {

inline constexpr std::int64_t kPackingSchemaVersion = 1;

/// Provenance written to /meta of every output file.
struct Meta {
  std::string argv;
  std::string protocol;       ///< the resolved protocol, as TOML
  std::string protocol_file;  ///< the protocol file's text verbatim, if one was given
  std::int64_t seed = -1;
  /// When the run began (UTC, ISO 8601); "" : now. Kept by every rewrite of a running run's
  /// file and on --resume; /meta/written says when this version of the file was written.
  std::string created;
  std::string written;  ///< read back from a file; write_meta sets it to now
};

/// The time now, UTC, ISO 8601 to the second ("2026-12-21T14:05:03Z").
std::string utc_now();
/// Seconds since a utc_now() text; NaN if it does not parse.
double seconds_since(const std::string& utc);

/// Scalar results of a preparation, written as attributes of /summary.
using SummaryValue = std::variant<double, std::int64_t>;
struct Summary {
  std::vector<std::pair<std::string, SummaryValue>> values;
  std::vector<std::int64_t> rattler;
  void add(const std::string& key, SummaryValue v) { values.emplace_back(key, v); }
};

struct PackingData {
  State state;
  double alpha = 2.0;
  std::optional<std::map<std::string, double>> summary;
  Meta meta;
};

/// Write atomically: the file appears under `path` only when complete.
void write_packing(const std::string& path, const State& s, double alpha, const Summary* summary, const Meta& meta);
PackingData read_packing(const std::string& path);

/// The /schema attribute of a jamrheo HDF5 file ("" if it has none): which reader it is for.
std::string schema_of(const std::string& path);

/// What a jamrheo output file says of itself: its schema, the status of the run it holds ("" for
/// a packing), and when the run began and this version of the file was written.
struct RunStamp {
  std::string schema, status, created, written;
};
RunStamp read_run_stamp(const std::string& path);

class Hdf5File;
/// Pieces shared by every output schema: /meta, a packing group, and atomic writing (the
/// file appears under `path` only when `body` has written all of it).
void write_meta(Hdf5File& f, const Meta& meta);
Meta read_meta(const Hdf5File& f);
void write_packing_group(Hdf5File& f, const std::string& group, const State& s, double alpha);
State read_packing_group(const Hdf5File& f, const std::string& group, double* alpha);
void write_atomically(const std::string& path, const std::function<void(Hdf5File&)>& body);

}  // namespace jamrheo::io
