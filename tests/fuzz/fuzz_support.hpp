#pragma once
// Shared by the fuzz targets: inputs as files (the readers take paths), and the rule that a
// reader may refuse an input only with one of jamrheo's typed errors. Anything else (another
// exception, a sanitizer report, a crash, a hang) is a finding.
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "jamrheo/core/error.hpp"

namespace jamrheo::fuzz {

/// A scratch folder of this process, removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("jamrheo-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(
          std::filesystem::temp_directory_path() / ("jamrheo-fuzz-" + std::to_string(::getpid())), ec);
    });
    // The subcommands print; a fuzzer runs them millions of times.
    if (!std::getenv("JAMRHEO_FUZZ_VERBOSE")) {
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0) ::dup2(null, 1);
    }
    return d;
  }();
  return dir;
}

inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const auto path = (scratch() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Run f; a refusal by a typed jamrheo error is the expected answer to bad input.
template <class F>
void expect_typed_errors(const char* what, F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const FileError&) {
  } catch (const ConvergenceError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: untyped exception: %s\n", what, e.what());
    std::abort();
  }
}

}  // namespace jamrheo::fuzz
