#include "jamrheo/core/version.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <sundials/sundials_config.h>
#include <toml++/toml.h>
#include <Eigen/Core>

namespace jamrheo {

std::string software_version() { return JAMRHEO_VERSION; }

std::string library_versions() {
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return fmt::format("SUNDIALS {}; Eigen {}.{}.{}; HDF5 {}.{}.{}; fmt {}; toml++ {}.{}.{}", SUNDIALS_VERSION,
                     EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, maj, min, rel, FMT_VERSION,
                     TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH);
}

}  // namespace jamrheo
