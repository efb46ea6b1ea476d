#pragma once
// One function per subcommand; main only wires them to the command line.
#include <string>
#include <vector>

#include "jamrheo/protocol/options.hpp"

namespace jamrheo::cli {

/// The options of `jamrheo prepare` (keys of protocols/prepare.toml).
protocol::Options prepare_options();

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv);
int run_info(const std::string& path);
int run_modulus(const std::string& path, double dgamma);
int run_export(const std::string& path, const std::string& output);
int run_import(const std::string& path, const std::string& output, const std::string& argv);

}  // namespace jamrheo::cli
