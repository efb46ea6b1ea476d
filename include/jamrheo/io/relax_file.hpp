#pragma once
// The run files of every loading (schemas jamrheo/relax, jamrheo/startup, jamrheo/reversal,
// jamrheo/oscillate, jamrheo/creep, version 1; the loading's group is named after its schema):
// their per-sample and event datasets are the tables below, which the writer, the reader and the
// generated layout in docs/file-formats.md (scripts/gen_formats_doc.py) all follow.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "jamrheo/io/group_attributes.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/protocol/oscillation.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::io {

inline constexpr std::int64_t kRelaxSchemaVersion = 1;

/// The per-sample datasets of a run under `loading`, in their file order (the loading's own after
/// the strain); those with a field are read back into it, the others are derived.
std::vector<protocol::SampleColumn> sample_columns(const protocol::Loading& loading, double G0, std::size_t n_disks);

/// The path of the per-sample dataset `column` in the run files of `loading`'s kind
/// ("/relax/G_r"); std::logic_error if those files have no such dataset. Code that reads a few
/// datasets of many files (a study's analysis) names them through this, so that sample_columns
/// stays their one owner.
std::string sample_dataset(const protocol::Loading& loading, const std::string& column);

/// The group of a run's datasets, named after its schema (jamrheo/relax -> "/relax"), for the
/// files of `loading`'s kind or of a schema.
std::string run_group(const protocol::Loading& loading);
std::string run_group(const std::string& schema);

/// One dataset of an oscillation's cycles (the group cycles inside the run's group): its value
/// of a cycle (protocol::CycleResult), for a run whose G0 was given to cycle_columns.
struct CycleColumn {
  std::string name, units, what;
  std::function<double(const protocol::CycleResult&)> real;         ///< a real column, or
  std::function<std::int64_t(const protocol::CycleResult&)> count;  ///< an integer column
};
std::vector<CycleColumn> cycle_columns(double G0);
/// The path of the per-cycle dataset `column` in the run files of `loading`'s kind
/// ("/oscillate/cycles/G_storage"); std::logic_error if the loading has no cycles or
/// cycle_columns has no such column.
std::string cycle_dataset(const protocol::Loading& loading, const std::string& column);

/// One dataset of /events: its value of a crossing and how a reader sets it back.
struct EventColumn {
  std::string name, units, what;
  std::function<double(const protocol::ContactEvent&)> real;         ///< a real column, or
  std::function<std::int64_t(const protocol::ContactEvent&)> count;  ///< an integer column
  std::function<void(protocol::ContactEvent&, double)> set_real;
  std::function<void(protocol::ContactEvent&, std::int64_t)> set_count;
  bool optional = false;  ///< absent in older files (the event keeps its default)
};
std::vector<EventColumn> event_columns();

/// The attributes of the run's group after the loading's own (Loading::attributes), and those of
/// /solver, in their file order.
std::vector<GroupAttribute<protocol::RelaxRun>> run_attributes();
std::vector<GroupAttribute<protocol::RelaxRun>> solver_attributes();

/// Whether `schema` is one that read_relax reads (a run of protocol::relax under any loading).
bool is_relax_schema(const std::string& schema);
/// Those schemas, comma separated, for messages.
std::string relax_schema_names();

/// Written atomically: an existing file is replaced only by a complete one.
void write_relax(const std::string& path, const State& packing, double alpha, const protocol::RelaxRun& run,
                 const Meta& meta);

struct RelaxFile {
  State packing;
  double alpha = 2.0;
  protocol::RelaxRun run;  ///< of its options only the loading (the rest is in meta.protocol)
  Meta meta;
};
RelaxFile read_relax(const std::string& path);

}  // namespace jamrheo::io
