#include "jamrheo/protocol/loading.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {
namespace {

template <class F, std::size_t... I>
void for_each_kind(F& f, std::index_sequence<I...> /*kinds*/) {
  static_cast<void>((f(std::variant_alternative_t<I, Loading::Variant>{}) || ...));
}
/// f(L{}) for each kind of loading, in the order of Loading::Variant, until f returns true.
template <class F>
void for_each_kind(F&& f) {
  for_each_kind(f, std::make_index_sequence<std::variant_size_v<Loading::Variant>>{});
}

}  // namespace

std::vector<double> log_output_times(double t_min, double t_end, int samples_per_decade, bool with_zero) {
  std::vector<double> t;
  if (with_zero) t.push_back(0.0);
  const double dec = std::log10(t_end / t_min);
  const auto n = static_cast<long>(std::floor(dec * samples_per_decade + 1e-9));
  for (long k = 0; k <= n; ++k) t.push_back(t_min * std::pow(10.0, static_cast<double>(k) / samples_per_decade));
  if (t.back() < t_end * (1.0 - 1e-12)) t.push_back(t_end);
  return t;
}

std::string_view Loading::protocol() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kProtocol; }, v_);
}
std::string_view Loading::schema() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kSchema; }, v_);
}
std::string_view Loading::command_help() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kCommandHelp; }, v_);
}
std::vector<Loading> Loading::kinds() {
  std::vector<Loading> k;
  for_each_kind([&](auto kind) {
    k.emplace_back(kind);
    return false;
  });
  return k;
}
std::string_view Loading::what() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kWhat; }, v_);
}
bool Loading::strain_is_unknown() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kStrainIsUnknown; }, v_);
}
bool Loading::strain_held() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kStrainHeld; }, v_);
}
bool Loading::has_turns() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kHasTurns; }, v_);
}
bool Loading::has_cycles() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kHasCycles; }, v_);
}

Options Loading::keys() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::keys(); }, v_);
}

Loading Loading::from_keys(const Options& o, const std::string& origin) {
  std::optional<Loading> out;
  for_each_kind([&](auto kind) {
    using L = decltype(kind);
    if (o.protocol() != L::kProtocol) return false;
    out = L::from_keys(o, origin);
    return true;
  });
  if (!out) throw std::invalid_argument(fmt::format("Loading::from_keys: '{}' is not a loading's key table", o.protocol()));
  return *out;
}

Options Loading::keys_of_schema(std::string_view schema) {
  std::optional<Options> out;
  for_each_kind([&](auto kind) {
    using L = decltype(kind);
    if (schema != L::kSchema) return false;
    out = L::keys();
    return true;
  });
  if (!out) throw std::invalid_argument(fmt::format("Loading::keys_of_schema: '{}' is not a run's schema", schema));
  return *out;
}

Loading Loading::from_attributes(std::string_view schema, const AttributeSource& a) {
  std::optional<Loading> out;
  for_each_kind([&](auto kind) {
    using L = decltype(kind);
    if (schema != L::kSchema) return false;
    out = L::from_attributes(a);
    return true;
  });
  if (!out) throw std::invalid_argument(fmt::format("Loading::from_attributes: '{}' is not a run's schema", schema));
  return *out;
}

std::vector<std::string_view> Loading::schemas() {
  std::vector<std::string_view> s;
  for_each_kind([&](auto kind) {
    s.push_back(decltype(kind)::kSchema);
    return false;
  });
  return s;
}

std::vector<LoadingAttribute> Loading::attributes() const {
  return std::visit([](const auto& l) { return l.attributes(); }, v_);
}
integrate::StrainPath Loading::path(double t) const {
  return std::visit([t](const auto& l) { return l.path(t); }, v_);
}
double Loading::strain_at(double t) const {
  if (strain_is_unknown())
    throw std::logic_error(fmt::format("strain_at: the strain of a {} run is an unknown (see its samples)", what()));
  return path(t).gamma_at(t);
}
std::vector<double> Loading::turns() const {
  return std::visit([](const auto& l) { return l.turns(); }, v_);
}
double Loading::first_output_time() const {
  return std::visit([](const auto& l) { return l.first_output_time(); }, v_);
}
double Loading::last_output_time() const {
  return std::visit([](const auto& l) { return l.last_output_time(); }, v_);
}
std::vector<double> Loading::output_times(int samples_per_decade) const {
  return std::visit([samples_per_decade](const auto& l) { return l.output_times(samples_per_decade); }, v_);
}
double Loading::strain_scale(double G0) const {
  return std::visit([G0](const auto& l) { return l.strain_scale(G0); }, v_);
}
double Loading::modulus(double dsigma, double gamma) const {
  return std::visit([=](const auto& l) { return l.modulus(dsigma, gamma); }, v_);
}
void Loading::drive(integrate::Dynamics& dyn, double t) const {
  std::visit([&](const auto& l) { l.drive(dyn, t); }, v_);
}
std::vector<SampleColumn> Loading::columns(double G0, std::size_t n_disks) const {
  return std::visit([=](const auto& l) { return l.columns(G0, n_disks); }, v_);
}
void Loading::check(integrate::IntegratorKind kind, const std::string& origin) const {
  std::visit([&](const auto& l) { l.check(kind, origin); }, v_);
}
std::string_view Loading::time_meaning() const {
  return std::visit([](const auto& l) { return l.time_meaning(); }, v_);
}
std::string_view Loading::modulus_meaning() const {
  return std::visit([](const auto& l) { return l.modulus_meaning(); }, v_);
}
std::string_view Loading::start_text() const {
  return std::visit([](const auto& l) { return l.start_text(); }, v_);
}
std::string Loading::summary(const RelaxRun& r) const {
  return std::visit([&](const auto& l) { return l.summary(r); }, v_);
}

}  // namespace jamrheo::protocol
