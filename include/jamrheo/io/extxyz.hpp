#pragma once
// Extended XYZ frames, which OVITO (and ASE, VMD's plugins) open: per frame
//   <N>
//   Lattice="Lx 0 0 s Ly 0 0 0 1" Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3:forces:R:3
//       pbc="T T F" Time=<t> gamma=<gamma> alpha=<alpha>
//   <A|B> x y 0 R vx vy 0 fx fy 0  A the small disks, B the large ones; f the elastic contact force
// The cell vectors are (Lx, 0, 0), (s, Ly, 0) with s the Lees–Edwards offset gamma Ly mod Lx,
// and (0, 0, 1); units: mean diameter, tau0. Numbers with 17 significant digits.
#include <string>
#include <vector>

#include "jamrheo/geometry/state.hpp"

namespace jamrheo::io {

struct XyzFrame {
  State state;
  double time = 0.0;
  Vec2Array force;  ///< the elastic contact force on each disk (empty: zeros)
};

void write_extxyz(const std::string& path, const std::vector<XyzFrame>& frames, double alpha);

}  // namespace jamrheo::io
