#pragma once
// One function per subcommand: the runner's call, the terminal (progress, signals) and the
// printing; main only wires them to the command line.
#include <string>
#include <vector>

#include "jamrheo/protocol/options.hpp"
#include "jamrheo/runner/reports.hpp"

namespace jamrheo::cli {

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv);
int run_info(const std::string& path);
int run_modulus(const std::string& path, double dgamma);
int run_export(const std::string& path, const std::string& output);
int run_import(const std::string& path, const std::string& output, const std::string& argv);
/// A relaxation or start-up (runner::RelaxRequest), with a progress line on a terminal.
int run_relax(const runner::RelaxRequest& request);
int run_quasistatic(const std::string& packing, const protocol::Options& opt, const std::string& output,
                    const std::string& argv);
int run_events(const std::string& path, const runner::EventFilter& filter);

}  // namespace jamrheo::cli
