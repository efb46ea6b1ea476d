// Fuzz target: LAMMPS data files (`jamrheo import x.data`). Property: an accepted packing is
// written as LAMMPS data and read back to the same bits, and the contact analysis of `info` runs
// on it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "jamrheo/io/lammps_data.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/rattlers.hpp"

using namespace jamrheo;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz::write_input("packing.data", data, size);
  fuzz::expect_typed_errors("LAMMPS data", [&] {
    const auto d = io::read_lammps_data(path);
    const auto back_path = (fuzz::scratch() / "back.data").string();
    io::write_lammps_data(back_path, d.state, d.alpha);
    const auto back = io::read_lammps_data(back_path);
    bool same = back.alpha == d.alpha && back.state.size() == d.state.size() &&
                back.state.box.Lx() == d.state.box.Lx() && back.state.box.Ly() == d.state.box.Ly() &&
                back.state.box.gamma() == d.state.box.gamma();
    for (std::size_t i = 0; same && i < d.state.size(); ++i)
      same = back.state.pos[i] == d.state.pos[i] && back.state.radius[i] == d.state.radius[i];
    if (!same) {
      std::fprintf(stderr, "LAMMPS export/import changed the packing\n");
      std::abort();
    }
    if (d.state.size() > 4096) return;
    neighbor::VerletCache nl;
    nl.update(d.state);
    (void)physics::analyze_contacts(d.state.size(), physics::contact_pairs(d.state, nl.list()));
  });
  return 0;
}
