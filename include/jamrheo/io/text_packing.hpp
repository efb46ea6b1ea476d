#pragma once
// The plain-text packing format, for exchanging packings with other codes:
//   # any header line starts with '#'
//   # box <Lx> <Ly> <gamma>        (required; gamma = Lees–Edwards shear strain, offset = gamma Ly)
//   # alpha <alpha>                (optional, default 2)
//   x y radius                     (one line per disk, whitespace-separated)
// Written with 17 significant digits, so a round trip is exact. Positions outside the box are
// wrapped on import.
#include <string>

#include "jamrheo/io/packing_file.hpp"

namespace jamrheo::io {

void write_text_packing(const std::string& path, const State& s, double alpha);
PackingData read_text_packing(const std::string& path);

}  // namespace jamrheo::io
