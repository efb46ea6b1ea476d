#pragma once
// The HDF5 quasistatic-shear schema "jamrheo/quasistatic" (version 1):
//   /meta, /packing   as in packing files (/packing: the packing at gamma = 0)
//   /quasistatic      attrs G0 (Hessian), first_change_gamma, plastic_events, status, message,
//                     wall_seconds, schedule; datasets gamma, sigma_xy, dsigma_xy (sigma_xy minus
//                     its value at gamma = 0), sigma_over_G0_gamma, p, energy, z, contacts, n_make,
//                     n_break, n_cc, changed, fire_iterations, newton_iterations, max_force, plastic
//   /events           step, gamma, i, j, kind (+1 made, -1 broken since the previous step)
//   /h5md, /particles frames with frame_every (h5md.hpp; time = the strain), and
//                     /quasistatic/frame_sample, frame_gamma
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "jamrheo/io/group_attributes.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/protocol/quasistatic.hpp"

namespace jamrheo::io {

inline constexpr std::int64_t kQuasistaticSchemaVersion = 1;

/// One dataset of /quasistatic, a value per strain: a field of the step (real or count), or one
/// derived from it and G0. The writer, the reader and the Python module follow this table.
struct StepColumn {
  std::string name, units, what;
  double protocol::QuasistaticStep::*real = nullptr;
  std::int64_t protocol::QuasistaticStep::*count = nullptr;
  std::function<double(const protocol::QuasistaticStep&, double G0)> derived;
};
std::vector<StepColumn> step_columns();
/// "/quasistatic/<column>"; std::logic_error if step_columns() has no such column.
std::string step_dataset(const std::string& column);

/// The attributes of /quasistatic, in their file order.
std::vector<GroupAttribute<protocol::QuasistaticRun>> quasistatic_attributes();

void write_quasistatic(const std::string& path, const State& packing, double alpha, const protocol::QuasistaticRun& run,
                       const Meta& meta);

/// What a quasistatic file holds of configurations: its packing (gamma = 0) and the frames
/// stored with QuasistaticOptions::frame_every (h5md.hpp; none without).
struct QuasistaticFrames {
  State packing;
  double alpha = 2.0;
  std::vector<protocol::Frame> frames;
};
QuasistaticFrames read_quasistatic_frames(const std::string& path);

/// The whole file: the run (of its options only the schedule; the rest is in meta.protocol).
struct QuasistaticFile {
  State packing;
  double alpha = 2.0;
  protocol::QuasistaticRun run;
  Meta meta;
};
QuasistaticFile read_quasistatic(const std::string& path);

}  // namespace jamrheo::io
