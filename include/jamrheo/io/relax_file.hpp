#pragma once
// The HDF5 relaxation schema "jamrheo/relax" (version 1), and its kin for the other loadings of
// the same loop ("jamrheo/startup", "jamrheo/reversal", "jamrheo/oscillate", "jamrheo/creep",
// with the group named alike):
//   /meta        as in packing files (argv, resolved protocol, versions, units, created)
//   /packing     the reference packing (before the step)
//   /relax       attrs gamma0, sigma_pre, p_pre, G0, G_affine, G_r_final, status, message,
//                integrator, scene; datasets t, G_r, sigma_xy, sigma_xx, sigma_yy,
//                sigma_xy_viscous, p, energy, kinetic, contacts, events, steps, wall
//   /events      datasets t, gamma, i, j, kind (+1 make, -1 break), rate (d delta/dt), graze
//   /solver      attrs: CVODE or Verlet statistics
//   /checkpoint  what --resume needs: t, y, pair_i, pair_j, pair_n, pair_d0, mode, sliding,
//                u_build, attrs next_sample, last_step
#include <string>

#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::io {

inline constexpr std::int64_t kRelaxSchemaVersion = 1;

/// The schema a run of these options is written under ("jamrheo/relax", "jamrheo/startup", ...):
/// its loading's.
std::string relax_schema(const protocol::RelaxOptions& options);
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
