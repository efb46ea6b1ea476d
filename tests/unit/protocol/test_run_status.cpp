#include <doctest/doctest.h>

#include <chrono>
#include <thread>

#include "jamrheo/protocol/run_status.hpp"

using namespace jamrheo::protocol;
using namespace std::chrono_literals;

TEST_CASE("the refresh clock waits its interval, and 99 times the last write, between rewrites") {
  SUBCASE("interval 0: never due (only the writes at the start and the end)") {
    RefreshClock c(0.0);
    std::this_thread::sleep_for(5ms);
    CHECK_FALSE(c.due());
  }
  SUBCASE("a cheap write: due once the interval has passed") {
    RefreshClock c(0.02);
    c.write([] {});
    CHECK_FALSE(c.due());
    std::this_thread::sleep_for(40ms);
    CHECK(c.due());
  }
  SUBCASE("a slow write holds the next one back by 99 times its duration, far beyond the interval") {
    RefreshClock c(0.001);
    c.write([] { std::this_thread::sleep_for(10ms); });
    CHECK(c.total_write_seconds() >= 0.01);
    std::this_thread::sleep_for(50ms);  // 50 x the interval, but only 5 x the write
    CHECK_FALSE(c.due());
  }
}
