#include "jamrheo/protocol/study.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/keys.hpp"

namespace jamrheo::protocol {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t bits(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

struct Reader {
  const std::string& path;
  std::string where(const std::string& table, const std::string& key, const toml::node* n) const {
    const auto line = n ? n->source().begin.line : 0;
    return line > 0 ? fmt::format("{}:{}: [{}] {}", path, line, table, key)
                    : fmt::format("{}: [{}] {}", path, table, key);
  }

  /// A number or a list of numbers.
  std::vector<double> reals(const toml::table& t, const std::string& table, const std::string& key, double lo,
                            double hi, bool integer) const {
    const toml::node* n = t.get(key);
    if (!n) return {};
    std::vector<double> out;
    auto take = [&](const toml::node& v) {
      std::optional<double> x;
      if (auto i = v.value_exact<std::int64_t>()) x = static_cast<double>(*i);
      if (!integer)
        if (auto d = v.value_exact<double>()) x = *d;
      if (!x)
        throw InputError(
            fmt::format("{} must be {} or a list of them", where(table, key, n), integer ? "an integer" : "a number"));
      if (!(*x >= lo && *x <= hi))
        throw InputError(fmt::format("{} = {} is out of range (allowed {} ... {})", where(table, key, n), *x, lo, hi));
      out.push_back(*x);
    };
    if (auto* a = n->as_array()) {
      if (a->empty()) throw InputError(fmt::format("{} is an empty list", where(table, key, n)));
      for (const auto& v : *a) take(v);
    } else {
      take(*n);
    }
    return out;
  }

  /// The same for a protocol key: its type and range from the key table.
  std::vector<double> reals(const toml::table& t, const std::string& table, const OptionSpec& spec) const {
    auto out = reals(t, table, spec.key, spec.min, spec.max, spec.type == OptionSpec::Type::kInt);
    for (const double x : out)
      if (spec.min_exclusive && x == spec.min)
        throw InputError(fmt::format("{} = {} is out of range (allowed {})", where(table, spec.key, t.get(spec.key)), x,
                                     interval_text(spec)));
    return out;
  }

  /// Every key of a protocol table as text, exactly as a --set would give it.
  Assignments assignments(const toml::table& t, const std::string& table,
                          const std::vector<std::string>& reserved) const {
    Assignments out;
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (std::find(reserved.begin(), reserved.end(), key) != reserved.end())
        throw InputError(fmt::format("{}: set by the study (the [study] table and the sample's seed), not here",
                                     where(table, key, &v)));
      std::string text;
      if (auto s = v.value_exact<std::string>())
        text = *s;
      else if (auto b = v.value_exact<bool>())
        text = *b ? "true" : "false";
      else if (auto i = v.value_exact<std::int64_t>())
        text = fmt::format("{}", *i);
      else if (auto d = v.value_exact<double>())
        text = fmt::format("{}", *d);
      else
        throw InputError(fmt::format("{} must be a number, a string or true/false", where(table, key, &v)));
      out.emplace_back(key, text);
    }
    return out;
  }
};

}  // namespace

std::string Condition::name() const { return fmt::format("N{}_p{:.3e}_a{:g}", N, pressure, alpha); }

std::string Sample::dir(const Study& s) const {
  return fmt::format("{}/s{:04d}", s.conditions.at(condition).name(), index);
}

std::string startup_file_name(double gamma_dot) { return fmt::format("startup_g{:.3g}.h5", gamma_dot); }

std::string relax_amplitude_file_name(double gamma0) { return fmt::format("relax_g0_{:.3g}.h5", gamma0); }

SampleOptions sample_options(const Study& st, const Sample* smp) {
  auto apply = [](Options& opt, const Assignments& a, const std::string& origin) {
    for (const auto& [k, v] : a) opt.set(k, v, origin);
  };
  SampleOptions o;
  apply(o.prepare, st.prepare, st.path + " [prepare]");
  if (smp) {
    const auto& c = st.conditions[smp->condition];
    o.prepare.set("N", fmt::format("{}", c.N), st.path + " [study] N");
    o.prepare.set("pressure", fmt::format("{}", c.pressure), st.path + " [study] pressure");
    o.prepare.set("alpha", fmt::format("{}", c.alpha), st.path + " [study] alpha");
    o.prepare.set("seed", fmt::format("{}", smp->seed), "the sample's seed");
  }
  apply(o.relax, st.relax, st.path + " [relax]");
  for (std::size_t k = 0; k < st.gamma0s.size(); ++k) {
    auto r = o.relax;
    r.set("gamma0", fmt::format("{}", st.gamma0s[k]), st.path + " [relax] gamma0");
    if (k == 0)
      o.relax = std::move(r);
    else
      o.relax_amplitudes.push_back(std::move(r));
  }
  for (std::size_t k = 0; k < st.gamma_dots.size(); ++k) {
    const double g = st.gamma_dots[k];
    auto s = startup_keys();
    apply(s, st.startup, st.path + " [startup]");
    if (k < st.startup_per_rate.size())
      apply(s, st.startup_per_rate[k], fmt::format("{} [startup] (the value for gamma_dot = {})", st.path, g));
    s.set("gamma_dot", fmt::format("{}", g), st.path + " [startup] gamma_dot");
    o.startup.push_back(std::move(s));
  }
  apply(o.quasistatic, st.quasistatic, st.path + " [quasistatic]");
  apply(o.oscillate, st.oscillate, st.path + " [oscillate]");
  if (!st.oscillate.empty()) oscillation_sweep_from(o.oscillate, st.path + " [oscillate]");
  apply(o.creep, st.creep, st.path + " [creep]");
  if (!st.creep.empty()) static_cast<void>(relax_from(o.creep, st.path + " [creep]"));
  return o;
}

std::uint64_t sample_seed(std::uint64_t study_seed, const Condition& c, std::int64_t index) {
  std::uint64_t h = splitmix64(study_seed);
  h = splitmix64(h ^ static_cast<std::uint64_t>(c.N));
  h = splitmix64(h ^ bits(c.pressure));
  h = splitmix64(h ^ bits(c.alpha));
  h = splitmix64(h ^ static_cast<std::uint64_t>(index));
  return h >> 11;  // 53 bits
}

std::uint64_t retry_seed(std::uint64_t seed) { return splitmix64(seed ^ 0x5eedULL) >> 11; }

Study load_study(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the study file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_study(ss.str(), path);
}

Study parse_study(const std::string& text, const std::string& path) {
  toml::table tbl;
  try {
    tbl = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: {}", path, b.line, b.column, e.description()));
  }
  const Reader r{path};
  Study s;
  s.path = path;
  s.text = text;
  static const std::set<std::string> tables{"study",       "prepare",   "relax", "startup",
                                            "quasistatic", "oscillate", "creep"};
  for (const auto& [k, v] : tbl) {
    if (k.str() == "conditions") continue;
    if (!tables.count(std::string(k.str())) || !v.is_table())
      throw InputError(
          fmt::format("{}:{}: '{}' is not a table of a study (allowed: [study], [[conditions]], [prepare], [relax], "
                      "[startup], [quasistatic], [oscillate], [creep])",
                      path, v.source().begin.line, k.str()));
  }
  const toml::table* st = tbl["study"].as_table();
  if (!st) throw InputError(fmt::format("{}: a study needs a [study] table (name, seed, packings, N, pressure)", path));
  static const std::set<std::string> study_keys{
      "name", "seed", "packings", "N", "pressure", "alpha", "prepare_attempts", "continue_after", "protocols"};
  for (const auto& [k, v] : *st)
    if (!study_keys.count(std::string(k.str())))
      throw InputError(
          fmt::format("{}: unknown key (allowed: name, seed, packings, N, pressure, alpha, "
                      "prepare_attempts, continue_after, protocols)",
                      r.where("study", std::string(k.str()), &v)));
  if (auto n = (*st)["name"].value<std::string>()) s.name = *n;
  if (const auto v = r.reals(*st, "study", "seed", 0, 9.0e15, true); !v.empty()) {
    if (v.size() > 1)
      throw InputError(fmt::format("{} must be one integer", r.where("study", "seed", st->get("seed"))));
    s.seed = static_cast<std::uint64_t>(v[0]);
  }
  if (const auto v = r.reals(*st, "study", "packings", 1, 1e7, true); !v.empty()) {
    if (v.size() > 1)
      throw InputError(fmt::format("{} must be one integer", r.where("study", "packings", st->get("packings"))));
    s.packings = static_cast<std::int64_t>(v[0]);
  }
  if (const auto v = r.reals(*st, "study", "prepare_attempts", 1, 100, true); !v.empty()) {
    if (v.size() > 1)
      throw InputError(
          fmt::format("{} must be one integer", r.where("study", "prepare_attempts", st->get("prepare_attempts"))));
    s.prepare_attempts = static_cast<int>(v[0]);
  }
  if (const auto v = r.reals(*st, "study", "continue_after", 0, 1e9, false); !v.empty()) {
    if (v.size() > 1)
      throw InputError(fmt::format("{} must be one number of seconds",
                                   r.where("study", "continue_after", st->get("continue_after"))));
    s.continue_after = v[0];
  }
  // A list of protocols, kept in the one order they run in.
  auto protocol_list = [&](const toml::node* n, const std::string& table) {
    const auto* a = n->as_array();
    if (!a) throw InputError(fmt::format("{} must be a list of strings", r.where(table, "protocols", n)));
    std::set<std::string> want;
    for (const auto& v : *a) {
      auto w = v.value<std::string>();
      if (!w || (*w != "relax" && *w != "startup" && *w != "quasistatic" && *w != "oscillate" && *w != "creep"))
        throw InputError(
            fmt::format("{}: '{}' is not a protocol of a study (allowed: relax, startup, quasistatic, oscillate, "
                        "creep; prepare always runs)",
                        r.where(table, "protocols", n), w ? *w : std::string("?")));
      want.insert(*w);
    }
    std::vector<std::string> out;
    for (const char* p : {"relax", "startup", "quasistatic", "oscillate", "creep"})
      if (want.count(p)) out.emplace_back(p);
    return out;
  };
  // Conditions: the product of [study] N x pressure x alpha, and of each [[conditions]] entry,
  // each in the range of its prepare key; an entry may set its own packings and protocols.
  const Options prepare = prepare_keys();
  std::set<std::string> names;
  auto product = [&](const toml::table& t, const std::string& table) {
    std::int64_t packings = 0;
    std::vector<std::string> protocols;
    if (table == "conditions") {
      if (const auto v = r.reals(t, table, "packings", 1, 1e7, true); !v.empty()) {
        if (v.size() > 1)
          throw InputError(fmt::format("{} must be one integer", r.where(table, "packings", t.get("packings"))));
        packings = static_cast<std::int64_t>(v[0]);
      }
      if (const toml::node* n = t.get("protocols")) protocols = protocol_list(n, table);
    }
    auto Ns = r.reals(t, table, prepare.spec("N"));
    auto ps = r.reals(t, table, prepare.spec("pressure"));
    auto as = r.reals(t, table, prepare.spec("alpha"));
    if (Ns.empty() != ps.empty())
      throw InputError(fmt::format("{}: [{}] needs both N and pressure (a value or a list each)", path, table));
    if (as.empty()) as = {minimize::PrepareOptions{}.alpha};
    for (double a : as)
      for (double N : Ns)
        for (double p : ps) {
          Condition c{static_cast<std::int64_t>(N), p, a, packings, protocols};
          if (!names.insert(c.name()).second)
            throw InputError(
                fmt::format("{}: condition {} is listed twice (pressures must differ in the first four "
                            "digits)",
                            path, c.name()));
          s.conditions.push_back(c);
        }
  };
  product(*st, "study");
  if (const toml::node* n = tbl.get("conditions")) {
    const auto* arr = n->as_array();
    if (!arr || !arr->is_array_of_tables())
      throw InputError(fmt::format("{}:{}: conditions must be [[conditions]] tables (N, pressure, alpha)", path,
                                   n->source().begin.line));
    for (const auto& e : *arr) {
      const auto& t = *e.as_table();
      for (const auto& [k, v] : t)
        if (k.str() != "N" && k.str() != "pressure" && k.str() != "alpha" && k.str() != "packings" &&
            k.str() != "protocols")
          throw InputError(fmt::format("{}: unknown key (allowed: N, pressure, alpha, packings, protocols)",
                                       r.where("conditions", std::string(k.str()), &v)));
      if (!t.get("N") || !t.get("pressure"))
        throw InputError(fmt::format("{}:{}: [[conditions]] needs N and pressure", path, e.source().begin.line));
      product(t, "conditions");
    }
  }
  if (s.conditions.empty())
    throw InputError(
        fmt::format("{}: [study] needs N and pressure (a value or a list each), or [[conditions]] tables", path));

  s.protocols = {"relax"};
  if (const toml::node* n = st->get("protocols")) s.protocols = protocol_list(n, "study");

  auto table = [&](const char* name) -> const toml::table* { return tbl[name].as_table(); };
  if (auto* t = table("prepare")) s.prepare = r.assignments(*t, "prepare", {"N", "pressure", "alpha", "seed"});
  // A protocol table's own keys, less `packings` (the study's: on how many packings it runs).
  auto protocol_table = [&](const char* name, const toml::table& t) {
    toml::table rest = t;
    if (const auto v = r.reals(t, name, "packings", 1, 1e7, true); !v.empty()) {
      if (v.size() > 1)
        throw InputError(fmt::format("{} must be one integer", r.where(name, "packings", t.get("packings"))));
      s.protocol_packings[name] = static_cast<std::int64_t>(v[0]);
      rest.erase("packings");
    }
    return rest;
  };
  if (auto* t = table("relax")) {
    toml::table rest = protocol_table("relax", *t);
    if (const toml::node* g = t->get("gamma0"); g && g->is_array()) {
      s.gamma0s = r.reals(*t, "relax", relax_keys().spec("gamma0"));
      rest.erase("gamma0");
      std::set<std::string> amp_files;
      for (double g0 : s.gamma0s)
        if (!amp_files.insert(relax_amplitude_file_name(g0)).second)
          throw InputError(fmt::format("{}: [relax] gamma0 {} is listed twice", path, g0));
    }
    s.relax = r.assignments(rest, "relax", {});
  }
  if (auto* t = table("quasistatic"))
    s.quasistatic = r.assignments(protocol_table("quasistatic", *t), "quasistatic", {});
  if (auto* t = table("oscillate")) s.oscillate = r.assignments(protocol_table("oscillate", *t), "oscillate", {});
  if (auto* t = table("creep")) s.creep = r.assignments(protocol_table("creep", *t), "creep", {});
  s.gamma_dots = {startup_keys().get_real("gamma_dot")};  // the start-up's own default rate
  if (auto* t = table("startup")) {
    toml::table rest = protocol_table("startup", *t);
    if (auto v = r.reals(*t, "startup", startup_keys().spec("gamma_dot")); !v.empty()) s.gamma_dots = std::move(v);
    rest.erase("gamma_dot");
    // Any other key given as a list has one value per rate (a final strain per rate, say).
    std::vector<toml::table> per_rate(s.gamma_dots.size());
    std::vector<std::string> listed;
    for (const auto& [k, v] : rest) {
      const auto* a = v.as_array();
      if (!a) continue;
      const std::string key(k.str());
      if (a->size() != s.gamma_dots.size())
        throw InputError(fmt::format("{} is a list of {}; give one value, or a list of {}, one per rate of gamma_dot",
                                     r.where("startup", key, t->get(key)), a->size(), s.gamma_dots.size()));
      for (std::size_t i = 0; i < a->size(); ++i) per_rate[i].insert(key, *a->get(i));
      listed.push_back(key);
    }
    for (const auto& key : listed) rest.erase(key);
    if (!listed.empty())
      for (const auto& one : per_rate) s.startup_per_rate.push_back(r.assignments(one, "startup", {}));
    s.startup = r.assignments(rest, "startup", {});
  }
  std::set<std::string> files;
  for (double g : s.gamma_dots)
    if (!files.insert(startup_file_name(g)).second)
      throw InputError(fmt::format("{}: [startup] gamma_dot {} is listed twice", path, g));
  return s;
}

std::int64_t condition_packings(const Study& st, std::size_t c) {
  const auto n = st.conditions.at(c).packings;
  return n > 0 ? n : st.packings;
}

std::vector<std::string> sample_protocols(const Study& st, const Sample& smp) {
  const auto& c = st.conditions.at(smp.condition);
  std::vector<std::string> out;
  for (const auto& p : c.protocols.empty() ? st.protocols : c.protocols) {
    const auto it = st.protocol_packings.find(p);
    if (it == st.protocol_packings.end() || smp.index < it->second) out.push_back(p);
  }
  return out;
}

std::vector<Sample> study_samples(const Study& s) {
  std::vector<std::size_t> order(s.conditions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto &ca = s.conditions[a], &cb = s.conditions[b];
    if (ca.N != cb.N) return ca.N > cb.N;
    return ca.pressure < cb.pressure;
  });
  std::int64_t rounds = 0;
  for (std::size_t c = 0; c < s.conditions.size(); ++c) rounds = std::max(rounds, condition_packings(s, c));
  std::vector<Sample> out;
  for (std::int64_t i = 0; i < rounds; ++i)
    for (std::size_t c : order)
      if (i < condition_packings(s, c)) out.push_back({c, i, sample_seed(s.seed, s.conditions[c], i)});
  return out;
}

}  // namespace jamrheo::protocol
