#include <doctest/doctest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/options.hpp"

using namespace jamrheo;
using protocol::OptionSpec;

namespace {
protocol::Options make() {
  return protocol::Options("prepare", {{"N", OptionSpec::Type::kInt, "256", 2, 1e7, "", ""},
                                       {"pressure", OptionSpec::Type::kReal, "1e-3", 0, 1, "", "", true},
                                       {"t_end", OptionSpec::Type::kReal, "10", 0, 1e12, "", ""}});
}
using test::input_error_of;
std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/jamrheo_opt_" + name;
  test::write_text(path, text);
  return path;
}
}  // namespace

TEST_CASE("flags use the words of the keys") { CHECK(protocol::flag_name("t_end") == "--t-end"); }

TEST_CASE("values resolve default < file < set, and errors name key, value and range") {
  auto o = make();
  CHECK(o.get_int("N") == 256);
  const auto f = write_file("a.toml", "[prepare]\nN = 64\npressure = 1e-4\n");
  o.load_file(f);
  CHECK(o.get_int("N") == 64);
  CHECK(o.get_real("pressure") == 1e-4);
  o.set_assignment("N=32", "--set");
  CHECK(o.get_int("N") == 32);
  const auto e1 = input_error_of([&] { o.set("N", "1", "cli"); });
  CHECK(e1.find("N = '1'") != std::string::npos);
  CHECK(e1.find("2 ... 10000000") != std::string::npos);
  CHECK(input_error_of([&] { o.set("pressure", "0", "cli"); }).find("out of range") != std::string::npos);
  CHECK(input_error_of([&] { o.set("pressure", "abc", "cli"); }).find("not a number") != std::string::npos);
  CHECK(input_error_of([&] { o.set("N", "2.5", "cli"); }).find("not an integer") != std::string::npos);
  CHECK(input_error_of([&] { o.set("bogus", "1", "cli"); }).find("unknown key 'bogus'") != std::string::npos);
  std::remove(f.c_str());
}

TEST_CASE("protocol files: unknown keys, wrong types and syntax errors name the file and line") {
  auto o = make();
  const auto f1 = write_file("b.toml", "[prepare]\nN = 64\ncolour = 3\n");
  const auto e1 = input_error_of([&] { o.load_file(f1); });
  CHECK(e1.find("b.toml:3") != std::string::npos);
  CHECK(e1.find("unknown key 'colour'") != std::string::npos);
  const auto f2 = write_file("c.toml", "N = \"many\"\n");
  CHECK(input_error_of([&] { o.load_file(f2); }).find("must be an integer") != std::string::npos);
  const auto f3 = write_file("d.toml", "N = = 3\n");
  CHECK(input_error_of([&] { o.load_file(f3); }).find("d.toml:1") != std::string::npos);
  CHECK(input_error_of([&] { o.load_file("/tmp/jamrheo_no_such_file.toml"); }).find("cannot open") !=
        std::string::npos);
  for (const auto& f : {f1, f2, f3}) std::remove(f.c_str());
}

TEST_CASE("the resolved protocol is valid TOML that reads back to the same values") {
  auto o = make();
  o.set("pressure", "3.5e-5", "cli");
  const auto f = write_file("e.toml", o.to_toml());
  auto p = make();
  p.load_file(f);
  CHECK(p.get_real("pressure") == 3.5e-5);
  CHECK(p.get_int("N") == 256);
  std::remove(f.c_str());
}
