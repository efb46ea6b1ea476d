// Fuzz target: the HDF5 files jamrheo reads. The first byte picks the reader, the rest is the
// file: 0 a packing (`info`), 1 a relaxation or start-up file (`events`), 2 the same resumed
// (`relax --resume` / `startup --resume`, a few steps), 3 a sample of a study (`analyze`: the
// file stands for one of the sample's packing, relax, quasistatic or start-up files, the others
// valid). Seeds: tests/fuzz/make_seeds.sh.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "commands.hpp"
#include "fuzz_support.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/study.hpp"
#include "jamrheo/runner/reports.hpp"
#include "jamrheo/runner/runs.hpp"

using namespace jamrheo;
namespace fs = std::filesystem;

namespace {

// A one-sample study whose files are valid copies of the seeds, but for the one fuzzed.
void analyze_with(const std::uint8_t* data, std::size_t size, int which) {
  const fs::path base = fs::path(JAMRHEO_FUZZ_SEEDS) / "study";
  const fs::path dir = fuzz::scratch() / "study";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(base / "study.toml", dir / "study.toml");
  const auto st = protocol::load_study((dir / "study.toml").string());
  const fs::path sample = dir / protocol::Sample{0, 0, 0}.dir(st);
  fs::create_directories(sample);
  const char* files[] = {"packing.h5", "relax.h5", "quasistatic.h5", "startup_g0.001.h5"};
  for (const char* f : files) fs::copy_file(base / f, sample / f);
  std::ofstream(sample / "done") << "status = \"done\"\n";
  fs::remove(sample / files[which]);
  std::ofstream(sample / files[which], std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  cli::AnalyzeOptions o;
  o.study_dir = dir.string();
  o.output = (dir / "analysis").string();
  o.plots = false;
  o.analysis.bootstrap = 4;
  cli::run_analyze(o);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int selector = data[0];
  ++data;
  --size;
  switch (selector % 4) {
    case 0: {
      const auto path = fuzz::write_input("packing.h5", data, size);
      fuzz::expect_typed_errors("info", [&] { (void)runner::info_report(path, io::read_packing(path)); });
      break;
    }
    case 1: {
      const auto path = fuzz::write_input("relax.h5", data, size);
      fuzz::expect_typed_errors(
          "events", [&] { (void)runner::events_report(path, io::read_relax(path), runner::EventFilter{}); });
      break;
    }
    case 2: {
      const auto path = fuzz::write_input("resume.h5", data, size);
      fuzz::expect_typed_errors("resume", [&] {
        const auto d = io::read_relax(path);
        if (d.packing.size() > 256) return;
        (void)runner::relax({"",
                             path,
                             d.run.options.loading.keys(),
                             true,
                             {"max_steps=50", "checkpoint_interval=0"},
                             "fuzz"});
      });
      break;
    }
    default:
      fuzz::expect_typed_errors("analyze", [&] { analyze_with(data, size, (selector / 4) % 4); });
  }
  return 0;
}
