#pragma once
// LAMMPS data files (read_data / write_data), atom style sphere, for handing packings to LAMMPS
// and taking them from it:
//   <title line>                      jamrheo writes "... jamrheo alpha <alpha> gamma <gamma>"
//   <N> atoms
//   <T> atom types                    1 for the small disks, 2 for the large ones
//   <xlo> <xhi> xlo xhi               Lx = xhi - xlo
//   <ylo> <yhi> ylo yhi               Ly = yhi - ylo
//   -0.5 0.5 zlo zhi                  (a 2D run: `dimension 2` in the LAMMPS input)
//   <xy> 0 0 xy xz yz                 the triclinic tilt: the Lees–Edwards offset gamma Ly mod Lx
//   Atoms # sphere
//   <id> <type> <diameter> <density> <x> <y> <z> [<ix> <iy> <iz>]
// Units: mean diameter, k0, tau0 (LAMMPS `units lj` with these as its sigma, epsilon, tau). The
// density is mass / (4/3 pi R^3), LAMMPS's sphere convention, chosen so that the mass is the
// disk's pi R^2 (docs/model.md); on import the model's mass is used whatever the file's density. The
// tilt gives the offset only mod Lx: the accumulated strain gamma comes back exactly from the
// title's "jamrheo ... gamma" when it is consistent with xy, and as xy / Ly otherwise. Numbers
// are written with 17 significant digits, so a round trip is exact.
#include <string>

#include "jamrheo/io/packing_file.hpp"

namespace jamrheo::io {

void write_lammps_data(const std::string& path, const State& s, double alpha);
/// FileError naming the file, line and what was expected for anything this reader cannot take
/// (another atom style, a tilt in xz or yz, a z extent with z != 0 particles, missing atoms).
PackingData read_lammps_data(const std::string& path);

}  // namespace jamrheo::io
