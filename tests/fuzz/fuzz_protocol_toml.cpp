// Fuzz target: protocol files (TOML) of prepare, relax, startup, reverse, oscillate and quasistatic. Property: what
// loads is written back by to_toml() as a file that loads to the same values.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "commands.hpp"
#include "fuzz_support.hpp"
#include "jamrheo/protocol/keys.hpp"

using namespace jamrheo;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (auto make : {protocol::prepare_keys, protocol::relax_keys, protocol::startup_keys, protocol::reverse_keys,
                    protocol::oscillate_keys, protocol::creep_keys, protocol::quasistatic_keys}) {
    std::string once;
    bool loaded = false;
    fuzz::expect_typed_errors("protocol", [&] {
      auto o = make();
      o.load_text(text, "fuzz.toml");
      once = o.to_toml();
      loaded = true;
    });
    if (!loaded) continue;
    try {
      auto again = make();
      again.load_text(once, "to_toml");
      if (again.to_toml() == once) continue;
      std::fprintf(stderr, "to_toml does not round-trip:\n%s\n---\n%s\n", once.c_str(), again.to_toml().c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "what to_toml wrote does not load: %s\n%s\n", e.what(), once.c_str());
    }
    std::abort();
  }
  return 0;
}
