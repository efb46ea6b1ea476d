#pragma once
// One function per subcommand; main only wires them to the command line.
#include <string>
#include <vector>

#include "jamrheo/protocol/options.hpp"

namespace jamrheo::cli {

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv);
int run_info(const std::string& path);
int run_modulus(const std::string& path, double dgamma);
int run_export(const std::string& path, const std::string& output);
int run_relax(const std::string& packing, protocol::Options opt, const std::string& output, bool resume,
              const std::string& argv, const std::vector<std::string>& cli_overrides);

int run_quasistatic(const std::string& packing, const protocol::Options& opt, const std::string& output,
                    const std::string& argv);

struct EventFilter {
  std::string kind = "all";  ///< all, make, break
  double t_min = 0.0, t_max = 1e300;
  long particle = -1;
  long limit = 50;
  std::string view = "crossings";  ///< crossings (every root-found crossing) or episodes
  double band = -1.0;              ///< episodes: |delta| band; < 0: kGrazingBandFraction x mean overlap
};
int run_events(const std::string& path, const EventFilter& filter);

int run_import(const std::string& path, const std::string& output, const std::string& argv);

}  // namespace jamrheo::cli
