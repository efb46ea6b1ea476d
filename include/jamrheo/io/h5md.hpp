#pragma once
// Configuration frames in the H5MD layout (H5MD 1.1, https://www.nongnu.org/h5md/), inside a
// jamrheo file, so that H5MD readers load them:
//   /h5md                       attrs version = [1, 1]; groups author (name), creator (name, version)
//   /particles/all/box          attrs dimension = 2, boundary = ["periodic", "periodic"]
//   /particles/all/box/edges/   step, time, value (F x 2 x 2): the cell's vectors as rows,
//                               (Lx, 0) and (s, Ly), s the Lees–Edwards offset gamma Ly mod Lx:
//                               the image one box up sits at (x + s, y + Ly)
//   /particles/all/position/    step, time, value (F x N x 2), positions in [0, Lx) x [0, Ly)
//   /particles/all/velocity/    step, time, value (F x N x 2), lab frame (the affine flow included)
//   /particles/all/angular_velocity/  step, time, value (F x N), with spins
//   /particles/all/radius       N, time-independent
// `step` is the integrator's step count at the frame, `time` the time in tau0 (for quasistatic
// shear: the strain step and the strain, without a unit); every value
// carries its unit (attribute `unit`: "mean diameter", "mean diameter / tau0", "1 / tau0").
#include <cstdint>
#include <string>
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/protocol/frame.hpp"

namespace jamrheo::io {

/// A run's frames (the same disks in each): the H5MD elements above, `step[k]` the H5MD step of
/// frame k, `spins` whether to write the angular velocities, `time_unit` the unit of the frames'
/// times (nullptr: none, as for the strain that labels quasistatic frames); and, in the run's
/// group, frame_sample (each frame's output or strain step) and frame_gamma (its box's
/// accumulated strain).
void write_frames(Hdf5File& f, const std::string& group, const std::vector<protocol::Frame>& frames,
                  const std::vector<std::int64_t>& step, bool spins, const char* time_unit = "tau0");
/// Whether the run's group holds frames written by write_frames.
bool has_frames(const Hdf5File& f, const std::string& group);
/// The frames written by write_frames, each a copy of `packing` (radii) with its positions,
/// velocities, spins and box (strain rate `gamma_dot`); none if the group has no frame_sample.
/// FileError for frames that do not fit `n_outputs` outputs or each other.
std::vector<protocol::Frame> read_frames(const Hdf5File& f, const std::string& group, const State& packing,
                                         double gamma_dot, std::size_t n_outputs);

}  // namespace jamrheo::io
