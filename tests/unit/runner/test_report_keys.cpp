#include <doctest/doctest.h>

#include <limits>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/runner/draw.hpp"
#include "jamrheo/runner/reports.hpp"

using namespace jamrheo;

TEST_CASE("the events, draw and analyze tables resolve, at their defaults, to their structs' defaults") {
  // Every binding walked, as for the protocols' tables (test_keys.cpp).
  const auto f = runner::event_filter_from(runner::event_filter_keys());
  CHECK(runner::event_filter_key_binder().differing(f, runner::EventFilter{}).empty());
  const auto dr = runner::draw_from(runner::draw_keys());
  CHECK(runner::draw_key_binder().differing(dr, runner::DrawOptions{}).empty());
  auto w = runner::draw_keys();
  w.set("events", "2:5", "test");
  const auto win = runner::draw_from(w);
  CHECK(win.events_t_min == 2.0);
  CHECK(win.events_t_max == 5.0);
  CHECK(runner::draw_key_binder().differing(win, runner::DrawOptions{}) == std::vector<std::string>{"events"});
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
