#include <doctest/doctest.h>

#include <limits>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/runner/reports.hpp"

using namespace jamrheo;

TEST_CASE("the events and analyze tables resolve, at their defaults, to their structs' defaults") {
  // Every binding walked, as for the protocols' tables (test_keys.cpp).
  const auto f = runner::event_filter_from(runner::event_filter_keys());
  CHECK(runner::event_filter_key_binder().differing(f, runner::EventFilter{}).empty());
  const auto a = runner::analysis_from(runner::analysis_keys());
  CHECK(runner::analysis_key_binder().differing(a, analysis::AnalysisOptions{}).empty());
  // The table's largest double stands for no upper end of the collapse window.
  CHECK(a.collapse_x_max == std::numeric_limits<double>::infinity());
  auto k = runner::analysis_keys();
  k.set("collapse_x_max", "1e4", "test");
  CHECK(runner::analysis_from(k).collapse_x_max == 1e4);
  k.set("collapse_x_min", "2e4", "test");
  CHECK(test::input_error_of([&] { runner::analysis_from(k); }).find("--collapse-x-max") != std::string::npos);
}
