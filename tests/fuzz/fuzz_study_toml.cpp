// Fuzz target: study files (TOML) of `jamrheo ensemble`: the parser, every protocol key of the
// study, and the list of samples (sample folders distinct).
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>

#include "commands.hpp"
#include "fuzz_support.hpp"
#include "jamrheo/protocol/study.hpp"

using namespace jamrheo;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::expect_typed_errors("study", [&] {
    const auto st = protocol::parse_study(text, "fuzz.toml");
    (void)protocol::sample_options(st, nullptr);
    if (static_cast<double>(st.conditions.size()) * static_cast<double>(st.packings) > 1e5) return;
    const auto samples = protocol::study_samples(st);
    std::set<std::string> dirs;
    for (const auto& s : samples) dirs.insert(s.dir(st));
    if (dirs.size() != samples.size()) {
      std::fprintf(stderr, "two samples share a folder\n");
      std::abort();
    }
  });
  return 0;
}
