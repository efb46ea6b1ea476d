#pragma once
// A stored configuration of a run (RelaxOptions::frame_every, QuasistaticOptions::frame_every),
// written in the H5MD layout (io/h5md.hpp).
#include <cstdint>

#include "jamrheo/geometry/state.hpp"

namespace jamrheo::protocol {

struct Frame {
  std::int64_t sample = 0;  ///< the output (relaxation, start-up) or strain step (quasistatic) it is of
  State state;              ///< positions wrapped into the box, velocities in the lab frame, spins
};

}  // namespace jamrheo::protocol
