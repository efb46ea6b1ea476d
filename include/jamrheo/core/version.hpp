#pragma once
#include <string>

namespace jamrheo {

/// The software version, e.g. "0.1.0".
std::string software_version();
/// One line naming the versions of every library linked in (SUNDIALS, Eigen, HDF5, fmt, toml++).
std::string library_versions();

}  // namespace jamrheo
