#include "jamrheo/io/exchange.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/names.hpp"
#include "jamrheo/io/extxyz.hpp"
#include "jamrheo/io/lammps_data.hpp"
#include "jamrheo/io/text_packing.hpp"
#include "jamrheo/physics/observables.hpp"

namespace jamrheo::io {
namespace {

constexpr NameTable<ExchangeFormat, 3> kFormatNames{{{
    {ExchangeFormat::kText, "text"},
    {ExchangeFormat::kLammps, "lammps"},
    {ExchangeFormat::kXyz, "xyz"},
}}};

}  // namespace

std::string_view name(ExchangeFormat f) { return kFormatNames.name(f); }
std::optional<ExchangeFormat> parse_exchange_format(std::string_view s) { return kFormatNames.parse(s); }
std::string exchange_format_names() { return kFormatNames.list(); }

ExchangeFormat exchange_format_for(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".data" || ext == ".lmp" || ext == ".lammps") return ExchangeFormat::kLammps;
  if (ext == ".xyz" || ext == ".extxyz") return ExchangeFormat::kXyz;
  return ExchangeFormat::kText;
}

ExchangeFormat exchange_format(const std::string& path, const std::string& format) {
  if (format.empty()) return exchange_format_for(path);
  const auto f = parse_exchange_format(format);
  if (!f) throw InputError(fmt::format("--format = '{}' (allowed: {})", format, exchange_format_names()));
  return *f;
}

void export_packing(const std::string& path, const State& s, double alpha, ExchangeFormat f) {
  switch (f) {
    case ExchangeFormat::kText:
      write_text_packing(path, s, alpha);
      return;
    case ExchangeFormat::kLammps:
      write_lammps_data(path, s, alpha);
      return;
    case ExchangeFormat::kXyz:
      write_extxyz(path, {{s, 0.0, physics::elastic_forces(s, alpha)}}, alpha);
      return;
  }
}

PackingData import_packing(const std::string& path, ExchangeFormat f) {
  if (f == ExchangeFormat::kXyz)
    throw InputError(
        fmt::format("{}: extended XYZ is written for viewers and not read back; import text or lammps", path));
  return f == ExchangeFormat::kLammps ? read_lammps_data(path) : read_text_packing(path);
}

}  // namespace jamrheo::io
