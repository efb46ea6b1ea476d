#include "jamrheo/protocol/options.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "jamrheo/core/error.hpp"

namespace jamrheo::protocol {
namespace {

std::string type_name(OptionSpec::Type t) {
  switch (t) {
    case OptionSpec::Type::kInt:
      return "an integer";
    case OptionSpec::Type::kReal:
      return "a number";
    case OptionSpec::Type::kBool:
      return "true or false";
    case OptionSpec::Type::kString:
      return "a string";
  }
  return "";
}

}  // namespace

std::string range_text(const OptionSpec& s) {
  const bool lo = s.min > -1e308, hi = s.max < 1e308;
  if (lo && hi)
    return fmt::format("{} {} ... {}", s.min_exclusive ? "allowed range (exclusive below)" : "allowed range", s.min,
                       s.max);
  if (lo) return fmt::format("allowed: {} {}", s.min_exclusive ? ">" : ">=", s.min);
  if (hi) return fmt::format("allowed: <= {}", s.max);
  return "";
}

std::string interval_text(const OptionSpec& s) {
  const bool lo = s.min > -1e308, hi = s.max < 1e308;
  auto num = [&](double x) {
    return s.type == OptionSpec::Type::kInt ? fmt::format("{:.0f}", x) : fmt::format("{:.6g}", x);
  };
  if (lo && hi) return fmt::format("{}{}, {}]", s.min_exclusive ? "(" : "[", num(s.min), num(s.max));
  if (lo) return fmt::format("{} {}", s.min_exclusive ? ">" : ">=", num(s.min));
  if (hi) return fmt::format("<= {}", num(s.max));
  return "";
}

std::string type_label(OptionSpec::Type t) {
  switch (t) {
    case OptionSpec::Type::kInt:
      return "INT";
    case OptionSpec::Type::kReal:
      return "FLOAT";
    case OptionSpec::Type::kBool:
      return "BOOL";
    case OptionSpec::Type::kString:
      return "TEXT";
  }
  return "";
}

std::string flag_name(const std::string& key) {
  std::string f = "--" + key;
  for (auto& c : f)
    if (c == '_') c = '-';
  return f;
}

Options::Options(std::string protocol, std::vector<OptionSpec> specs)
    : protocol_(std::move(protocol)), specs_(std::move(specs)) {
  for (const auto& s : specs_) {
    values_[s.key] = s.default_value;
    origins_[s.key] = "default";
  }
}

bool Options::has(const std::string& key) const {
  for (const auto& s : specs_)
    if (s.key == key) return true;
  return false;
}

const OptionSpec& Options::spec(const std::string& key, const std::string& origin) const {
  for (const auto& s : specs_)
    if (s.key == key) return s;
  std::string allowed;
  for (const auto& s : specs_) allowed += (allowed.empty() ? "" : ", ") + s.key;
  throw InputError(fmt::format("{}: unknown key '{}' for '{}' (allowed keys: {})", origin, key, protocol_, allowed));
}

void Options::set(const std::string& key, const std::string& value, const std::string& origin) {
  const auto& s = spec(key, origin);
  auto fail = [&](const std::string& why) {
    const std::string range = range_text(s);
    return InputError(fmt::format("{}: {} = '{}' {}{}{}", origin, key, value, why, range.empty() ? "" : "; ", range));
  };
  if (s.type == OptionSpec::Type::kInt || s.type == OptionSpec::Type::kReal) {
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    if (value.empty() || end == nullptr || *end != '\0' || errno == ERANGE || !std::isfinite(x))
      throw fail("is not " + type_name(s.type));
    if (s.type == OptionSpec::Type::kInt && (x != std::floor(x) || std::abs(x) > 9007199254740992.0))
      throw fail("is not an integer");
    if (x < s.min || x > s.max || (s.min_exclusive && x == s.min)) throw fail("is out of range");
    if (x == 0.0) {  // -0 is 0: one text for one value
      values_[key] = "0";
      origins_[key] = origin;
      return;
    }
  } else if (s.type == OptionSpec::Type::kBool) {
    if (value != "true" && value != "false") throw fail("is not true or false");
  }
  values_[key] = value;
  origins_[key] = origin;
}

void Options::set_assignment(const std::string& assignment, const std::string& origin) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("{}: '{}' is not of the form key=value", origin, assignment));
  set(assignment.substr(0, eq), assignment.substr(eq + 1), origin);
}

void Options::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the protocol file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  file_text_ = ss.str();
  load_text(file_text_, path);
}

void Options::load_text(const std::string& document, const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse(document, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: {}", path, b.line, b.column, e.description()));
  }
  const toml::table* t = &tbl;
  if (auto* sub = tbl[protocol_].as_table()) {
    for (const auto& [k, v] : tbl)
      if (std::string(k.str()) != protocol_)
        throw InputError(fmt::format("{}: key '{}' outside the [{}] table", path, k.str(), protocol_));
    t = sub;
  }
  for (const auto& [k, v] : *t) {
    const std::string key(k.str());
    const auto line = v.source().begin.line;
    const std::string origin = fmt::format("{}:{}", path, line);
    const auto& s = spec(key, origin);
    std::string text;
    if (s.type == OptionSpec::Type::kInt && v.is_integer()) {
      text = std::to_string(v.as_integer()->get());
    } else if (s.type == OptionSpec::Type::kReal && (v.is_floating_point() || v.is_integer())) {
      text = v.is_integer() ? std::to_string(v.as_integer()->get()) : fmt::format("{}", v.as_floating_point()->get());
    } else if (s.type == OptionSpec::Type::kBool && v.is_boolean()) {
      text = v.as_boolean()->get() ? "true" : "false";
    } else if (s.type == OptionSpec::Type::kString && v.is_string()) {
      text = v.as_string()->get();
    } else {
      throw InputError(fmt::format("{}: key '{}' must be {}", origin, key, type_name(s.type)));
    }
    set(key, text, origin);
  }
}

std::int64_t Options::get_int(const std::string& key) const {
  return static_cast<std::int64_t>(std::strtod(values_.at(key).c_str(), nullptr));
}
double Options::get_real(const std::string& key) const { return std::strtod(values_.at(key).c_str(), nullptr); }
bool Options::get_bool(const std::string& key) const { return values_.at(key) == "true"; }
std::string Options::get_string(const std::string& key) const { return values_.at(key); }

namespace {
/// A TOML basic string holding exactly `v`.
std::string toml_quoted(const std::string& v) {
  std::string out = "\"";
  for (const char ch : v) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\u{:04x}", c);
    } else {
      out += ch;
    }
  }
  return out + "\"";
}
}  // namespace

std::string Options::to_toml() const {
  std::string out = fmt::format("[{}]\n", protocol_);
  for (const auto& s : specs_) {
    const auto& v = values_.at(s.key);
    if (s.type == OptionSpec::Type::kString)
      out += fmt::format("{} = {}\n", s.key, toml_quoted(v));
    else if (s.type == OptionSpec::Type::kInt)
      out += fmt::format("{} = {}\n", s.key, get_int(s.key));
    else if (s.type == OptionSpec::Type::kReal)
      out += fmt::format("{} = {}\n", s.key, get_real(s.key));  // shortest text that reads back exactly
    else
      out += fmt::format("{} = {}\n", s.key, v);
  }
  return out;
}

}  // namespace jamrheo::protocol
