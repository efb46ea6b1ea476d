#pragma once
// The formats `jamrheo export` writes and `jamrheo import` reads, for exchanging packings with
// other codes: jamrheo's plain text (text_packing.hpp), LAMMPS data (lammps_data.hpp) and
// extended XYZ for viewers (extxyz.hpp, export only).
#include <optional>
#include <string>
#include <string_view>

#include "jamrheo/io/packing_file.hpp"

namespace jamrheo::io {

enum class ExchangeFormat { kText, kLammps, kXyz };

std::string_view name(ExchangeFormat f);
std::optional<ExchangeFormat> parse_exchange_format(std::string_view s);
std::string exchange_format_names();

/// The format a file name asks for: .data, .lmp or .lammps LAMMPS data; .xyz or .extxyz
/// extended XYZ; anything else jamrheo's text.
ExchangeFormat exchange_format_for(const std::string& path);
/// `format` if given (InputError for an unknown name), else the one the file name asks for.
ExchangeFormat exchange_format(const std::string& path, const std::string& format);

void export_packing(const std::string& path, const State& s, double alpha, ExchangeFormat f);
/// InputError for extended XYZ (which holds no contact law and is written for viewers only).
PackingData import_packing(const std::string& path, ExchangeFormat f);

}  // namespace jamrheo::io
