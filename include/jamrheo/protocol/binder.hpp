#pragma once
// Each option declared once: a Binder<S> binds a key to a member of the options struct S, with its
// range, units and help. From that one declaration come the key's spec in the table (its default
// read from a default S), the resolver that sets the member from a resolved table (the TOML
// file, the --flags and --set all resolve into the table first), and the check that the table's
// defaults are S's own (tests walk every binding). Keys a table does not hold leave their
// member at its default.
#include <fmt/format.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/key_specs.hpp"
#include "jamrheo/protocol/options.hpp"

namespace jamrheo::protocol {

template <class S>
class Binder {
 public:
  /// One binding: the key's spec, how a resolved table sets the member, and whether two values
  /// of S agree in it.
  struct Binding {
    OptionSpec spec;
    std::function<void(const Options&, S&, const std::string& origin)> set;
    std::function<bool(const S&, const S&)> same;
  };

  /// A real key bound to the member `get` reaches (a member pointer, or a callable S& -> double&).
  template <class Get>
  Binder& real(const char* key, Get get, double lo, double hi, const char* units, std::string help,
               bool lo_exclusive = false) {
    S d{};
    return add(real_key(key, static_cast<double>(ref(get, d)), lo, hi, units, std::move(help), lo_exclusive), get,
               [](const Options& o, const std::string& k, const std::string&) { return o.get_real(k); });
  }
  /// An integer key (any integral member).
  template <class Get>
  Binder& integer(const char* key, Get get, double lo, double hi, std::string help) {
    S d{};
    using T = std::decay_t<decltype(ref(get, d))>;
    return add(int_key(key, static_cast<std::int64_t>(ref(get, d)), lo, hi, std::move(help)), get,
               [](const Options& o, const std::string& k, const std::string&) { return static_cast<T>(o.get_int(k)); });
  }
  template <class Get>
  Binder& boolean(const char* key, Get get, std::string help) {
    S d{};
    return add(bool_key(key, ref(get, d), std::move(help)), get,
               [](const Options& o, const std::string& k, const std::string&) { return o.get_bool(k); });
  }
  /// A key of named values (an enum, or a flag spelt as words): `name` gives a value's word,
  /// `parse` the value of a word (none: InputError naming the allowed words, `allowed`).
  template <class Get, class Name, class Parse>
  Binder& choice(const char* key, Get get, Name name, Parse parse, const std::string& allowed, std::string help) {
    S d{};
    return add(text_key(key, name(ref(get, d)), std::move(help)), get,
               [parse, allowed](const Options& o, const std::string& k, const std::string& origin) {
                 const std::string v = o.get_string(k);
                 const auto parsed = parse(v);
                 if (!parsed) throw InputError(fmt::format("{}: {} = '{}' (allowed: {})", origin, k, v, allowed));
                 return *parsed;
               });
  }
  /// A text key (free words; its reader checks them).
  template <class Get>
  Binder& text(const char* key, Get get, std::string help) {
    S d{};
    return add(text_key(key, ref(get, d), std::move(help)), get,
               [](const Options& o, const std::string& k, const std::string&) { return o.get_string(k); });
  }
  /// A key whose table entry is not the member's default as it reads (a sentinel such as the
  /// largest double standing for infinity): its spec as given, and `read(options, key, origin)`.
  template <class Get, class Read>
  Binder& custom(OptionSpec spec, Get get, Read read) {
    return add(std::move(spec), get, std::move(read));
  }
  /// The last key defines the run: --resume keeps its stored value.
  Binder& fixed() {
    b_.back().spec.fixed_on_resume = true;
    return *this;
  }

  const std::vector<Binding>& bindings() const { return b_; }
  /// The specs in their order.
  std::vector<OptionSpec> specs() const {
    std::vector<OptionSpec> s;
    for (const auto& x : b_) s.push_back(x.spec);
    return s;
  }
  const OptionSpec& spec(std::string_view key) const {
    for (const auto& x : b_)
      if (x.spec.key == key) return x.spec;
    throw std::invalid_argument(fmt::format("Binder: no key '{}'", key));
  }
  /// Set every bound member the table holds.
  void resolve(const Options& o, S& out, const std::string& origin) const {
    for (const auto& x : b_)
      if (o.has(x.spec.key)) x.set(o, out, origin);
  }
  /// The keys whose members differ between a and b (tests: the defaults of a table against S{}).
  std::vector<std::string> differing(const S& a, const S& b) const {
    std::vector<std::string> keys;
    for (const auto& x : b_)
      if (!x.same(a, b)) keys.push_back(x.spec.key);
    return keys;
  }

 private:
  template <class Get>
  static decltype(auto) ref(Get get, S& s) {
    if constexpr (std::is_member_object_pointer_v<Get>)
      return (s.*get);
    else
      return get(s);
  }
  template <class Get, class Read>
  Binder& add(OptionSpec spec, Get get, Read read) {
    const std::string key = spec.key;
    b_.push_back({std::move(spec),
                  [get, read, key](const Options& o, S& s, const std::string& origin) {
                    ref(get, s) = read(o, key, origin);
                  },
                  [get](const S& a, const S& b) {
                    S x = a, y = b;
                    return ref(get, x) == ref(get, y);
                  }});
    return *this;
  }
  std::vector<Binding> b_;
};

}  // namespace jamrheo::protocol
