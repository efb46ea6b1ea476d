#pragma once
// The plain-text packing format, for exchanging packings with other codes:
//   # any header line starts with '#'
//   # box <Lx> <Ly> <gamma>        (required; gamma = Lees–Edwards shear strain, offset = gamma Ly)
//   # alpha <alpha>                (optional, default 2)
//   x y radius                     (one line per disk, whitespace-separated)
// Written with 17 significant digits, so a round trip is exact. Positions outside the box are
// wrapped on import.
#include <string>
#include <vector>

#include "jamrheo/io/packing_file.hpp"

namespace jamrheo::io {

/// Write `text` to `path` through a .part file and a rename, so that the file is whole or absent.
void write_text_atomically(const std::string& path, const std::string& text);

void write_text_packing(const std::string& path, const State& s, double alpha);
PackingData read_text_packing(const std::string& path);

/// The checks and normalisation every imported packing gets, once its box, positions and radii
/// are set: each disk within physics::kMaxBoxesAway boxes of the box (FileError naming the line
/// in `disk_line`), wrapped into it, at rest, and no two disks coincident.
void finish_import(PackingData& d, const std::string& path, const std::vector<std::size_t>& disk_line);

}  // namespace jamrheo::io
