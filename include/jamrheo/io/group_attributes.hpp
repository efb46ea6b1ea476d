#pragma once
// The attributes of a file kind's group as a table (the run files' run group and /solver, the
// quasistatic group): each is named once, with its value in the record a writer writes and how a
// reader sets it back, so that the writer, the reader and the Python module follow one list.
#include <fmt/format.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/protocol/run_status.hpp"

namespace jamrheo::io {

using AttributeValue = std::variant<double, std::int64_t, std::string>;

/// One attribute of a group, for records of type R. `set` is empty for an attribute that is
/// written only (derived from the record, or read from elsewhere, such as /meta/protocol); it
/// throws std::invalid_argument for a value it does not accept.
template <class R>
struct GroupAttribute {
  std::string name;
  std::function<AttributeValue(const R&)> get;
  std::function<void(R&, const AttributeValue&)> set;
  bool optional = false;                  ///< absent in older files (the record keeps its default)
  std::function<bool(const R&)> present;  ///< written only where this holds (empty: always)
};

/// An attribute stored as the member m of R (double, std::int64_t or std::string).
template <class R, class T>
GroupAttribute<R> member_attribute(std::string name, T R::*m, bool optional = false) {
  return {std::move(name),
          [m](const R& r) { return AttributeValue(r.*m); },
          [m](R& r, const AttributeValue& v) { r.*m = std::get<T>(v); },
          optional,
          {}};
}

/// An attribute stored as the name of an enumerator: field(r) is the member (a generic lambda,
/// for const and non-const R), parse gives the value of a name (nullopt: refused, with the names
/// of allowed()).
template <class R, class Field, class Parse>
GroupAttribute<R> enum_attribute(std::string attr, Field field, Parse parse, std::string (*allowed)()) {
  return {std::move(attr),
          [field](const R& r) { return AttributeValue(std::string(name(field(r)))); },
          [field, parse, allowed](R& r, const AttributeValue& v) {
            const auto& text = std::get<std::string>(v);
            const auto e = parse(text);
            if (!e) throw std::invalid_argument(fmt::format("'{}' is not allowed (allowed: {})", text, allowed()));
            field(r) = *e;
          },
          false,
          {}};
}

/// The run status (R::status, a protocol::RunStatus) as its name.
template <class R>
GroupAttribute<R> status_attribute() {
  return enum_attribute<R>(
      "status", [](auto& r) -> auto& { return r.status; }, protocol::parse_run_status, protocol::run_status_names);
}

template <class R>
void write_attributes(Hdf5File& f, const std::string& group, const std::vector<GroupAttribute<R>>& table, const R& r) {
  for (const auto& a : table) {
    if (a.present && !a.present(r)) continue;
    std::visit([&](const auto& v) { f.set_attr(group, a.name, v); }, a.get(r));
  }
}

/// Every settable attribute of the table into r, as the type its get gives; FileError naming the
/// file, group and attribute for a missing (not optional) or refused one.
template <class R>
void read_attributes(const Hdf5File& f, const std::string& group, const std::vector<GroupAttribute<R>>& table, R& r) {
  for (const auto& a : table) {
    if (!a.set) continue;
    if (a.optional && !f.has_attr(group, a.name)) continue;
    const AttributeValue v = std::visit(
        [&](const auto& current) -> AttributeValue {
          using T = std::decay_t<decltype(current)>;
          if constexpr (std::is_same_v<T, double>) return f.attr_double(group, a.name);
          if constexpr (std::is_same_v<T, std::int64_t>) return f.attr_int(group, a.name);
          if constexpr (std::is_same_v<T, std::string>) return f.attr_string(group, a.name);
        },
        a.get(r));
    try {
      a.set(r, v);
    } catch (const std::invalid_argument& e) {
      throw FileError(fmt::format("{}: {} attribute {}: {}", f.path(), group, a.name, e.what()));
    }
  }
}

}  // namespace jamrheo::io
