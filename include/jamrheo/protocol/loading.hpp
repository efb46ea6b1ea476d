#pragma once
// What is done to the packing in a run: a step strain (relaxation), a constant rate (start-up), an
// oscillation, a shear reversal or an imposed stress (creep). Each loading is one type, and
// everything that differs between them is its own (src/protocol/loadings/): the strain path (the
// offset and its rate at t), the output times, the strain scale of the tolerances, the
// normalisation of G_r, its key table and resolver, the attributes and extra datasets of its run
// file, its summary and its words. The driver (protocol::relax), the run files and the reports ask
// a `Loading`; none of them names one.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "jamrheo/core/types.hpp"
#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/integrate/integrator.hpp"
#include "jamrheo/protocol/options.hpp"

namespace jamrheo::protocol {

struct RelaxSample;
struct RelaxRun;
template <class S>
class Binder;

/// One attribute of a run file's loading group (the loading exactly as it ran).
struct LoadingAttribute {
  std::string name;
  std::variant<double, std::int64_t> value;
};

/// Reads the attributes of a run file's loading group by name (a missing one is the reader's to
/// resolve or refuse).
struct AttributeSource {
  std::function<double(const char*)> real;
  std::function<std::int64_t(const char*)> integer;
};

/// A per-sample dataset a loading adds to its run file, after the strain: its value at a sample,
/// and, for a stored quantity, the field of RelaxSample a reader fills from it (derived columns
/// have none).
struct SampleColumn {
  std::string name, units, what;
  std::function<double(const RelaxSample&)> real;          ///< a real column, or
  std::function<std::int64_t(const RelaxSample&)> count;   ///< an integer column
  double RelaxSample::*real_field = nullptr;
  std::int64_t RelaxSample::*count_field = nullptr;
};

// Each loading below has the same members; Loading documents them once. Its flags:
// kStrainIsUnknown  the strain is an unknown of the dynamics (creep), not a function of time;
// kStrainHeld       the strain is imposed at t = 0 and held (a step strain);
// kHasTurns         the imposed rate jumps at turns (a reversal), where the integrator restarts;
// kHasCycles        the outputs are cycles of equal times (an oscillation), analysed per cycle.

/// Stress relaxation's imposed strain (docs/model.md, protocol 3, the Hatano protocol): at t = 0
/// every disk is displaced affinely, x -> x + gamma0 y, the Lees–Edwards offset shifts by gamma0
/// Ly and stays fixed, and the dynamics run from rest. Outputs at t = 0 and log-spaced in time
/// from t_min to t_end; G_r(t) = (sigma_xy(t) - sigma_xy(pre-step)) / gamma0.
struct StepStrain {
  static constexpr std::string_view kProtocol = "relax", kSchema = "jamrheo/relax", kWhat = "relaxation";
  /// The help line of its subcommand.
  static constexpr std::string_view kCommandHelp =
      "stress relaxation after a step strain (Hatano protocol): G_r(t) over many decades of time";
  static constexpr bool kStrainIsUnknown = false, kStrainHeld = true, kHasTurns = false, kHasCycles = false;
  double gamma0 = 1e-6;  ///< step strain
  double t_min = 0.01;   ///< first output time after t = 0, tau0
  double t_end = 1e5;    ///< last output time, tau0

  /// Its own keys, each bound to its member (binder.hpp).
  static const Binder<StepStrain>& key_binder();
  static Options keys();
  static StepStrain from_keys(const Options& o, const std::string& origin);
  static StepStrain from_attributes(const AttributeSource& a);
  std::vector<LoadingAttribute> attributes() const;
  integrate::StrainPath path(double t) const;
  double first_output_time() const { return t_min; }
  double last_output_time() const { return t_end; }
  std::vector<double> output_times(int samples_per_decade) const;
  double strain_scale(double G0) const;
  double modulus(double dsigma, double gamma) const;
  void drive(integrate::Dynamics& dyn, double t) const;
  std::string_view time_meaning() const { return "time since the step strain"; }
  std::string_view modulus_meaning() const { return "relaxation modulus (sigma_xy - sigma_pre) / gamma0"; }
  std::string_view start_text() const { return "relaxation: the packing before the step"; }
  std::vector<double> turns() const { return {}; }
  std::vector<SampleColumn> columns(double /*G0*/, std::size_t /*n_disks*/) const { return {}; }
  void check(integrate::IntegratorKind /*kind*/, const std::string& /*origin*/) const {}
  std::string summary(const RelaxRun& r) const;
  friend bool operator==(const StepStrain& a, const StepStrain& b) {
    return a.gamma0 == b.gamma0 && a.t_min == b.t_min && a.t_end == b.t_end;
  }
};

/// Flow start-up's imposed strain (docs/model.md, protocol 4): gamma = gamma_dot t from rest, every
/// disk starting with the affine velocity; outputs log-spaced in strain from gamma_min to gamma_max.
struct LinearShear {
  static constexpr std::string_view kProtocol = "startup", kSchema = "jamrheo/startup", kWhat = "start-up";
  /// The help line of its subcommand.
  static constexpr std::string_view kCommandHelp =
      "flow start-up: constant strain rate from rest in the affine flow; sigma(gamma), n_cc";
  static constexpr bool kStrainIsUnknown = false, kStrainHeld = false, kHasTurns = false, kHasCycles = false;
  double gamma_dot = 1e-6;  ///< 1 / tau0
  double gamma_min = 1e-6;  ///< first output strain
  double gamma_max = 0.1;   ///< final strain

  /// Its own keys, each bound to its member (binder.hpp).
  static const Binder<LinearShear>& key_binder();
  static Options keys();
  static LinearShear from_keys(const Options& o, const std::string& origin);
  static LinearShear from_attributes(const AttributeSource& a);
  std::vector<LoadingAttribute> attributes() const;
  integrate::StrainPath path(double t) const;
  double first_output_time() const { return gamma_min / gamma_dot; }
  double last_output_time() const { return gamma_max / gamma_dot; }
  std::vector<double> output_times(int samples_per_decade) const;
  double strain_scale(double G0) const;
  double modulus(double dsigma, double gamma) const;
  void drive(integrate::Dynamics& dyn, double t) const;
  std::string_view time_meaning() const { return "time since the start of the flow"; }
  std::string_view modulus_meaning() const { return "(sigma_xy - sigma_pre) / gamma"; }
  std::string_view start_text() const { return "start-up: the packing at rest before the flow"; }
  std::vector<double> turns() const { return {}; }
  std::vector<SampleColumn> columns(double /*G0*/, std::size_t /*n_disks*/) const { return {}; }
  void check(integrate::IntegratorKind /*kind*/, const std::string& /*origin*/) const {}
  std::string summary(const RelaxRun& r) const;
  friend bool operator==(const LinearShear& a, const LinearShear& b) {
    return a.gamma_dot == b.gamma_dot && a.gamma_min == b.gamma_min && a.gamma_max == b.gamma_max;
  }
};

/// Oscillatory shear (SAOS to LAOS): gamma = gamma0 sin(omega t) from rest in the affine flow
/// (every disk starting with the affine velocity gamma0 omega y), for a number of cycles; outputs
/// at points_per_cycle equal times per cycle from t = 0, so that each cycle's harmonics are the
/// discrete Fourier transform of its samples (protocol::cycle_results).
struct Oscillation {
  static constexpr std::string_view kProtocol = "oscillate", kSchema = "jamrheo/oscillate", kWhat = "oscillation";
  /// The help line of its subcommand.
  static constexpr std::string_view kCommandHelp =
      "oscillatory shear gamma0 sin(omega t) from rest in the affine flow: G', G'', harmonics, "
      "Lissajous curves; frequency and amplitude sweeps";
  static constexpr bool kStrainIsUnknown = false, kStrainHeld = false, kHasTurns = false, kHasCycles = true;
  double gamma0 = 1e-6;                ///< strain amplitude
  double omega = 1e-3;                 ///< angular frequency, 1 / tau0
  std::int64_t cycles = 5;             ///< periods 2 pi / omega
  std::int64_t points_per_cycle = 64;  ///< outputs per cycle

  /// The period 2 pi / omega, tau0.
  double period() const { return 2.0 * kPi / omega; }
  /// Its own keys, each bound to its member (binder.hpp).
  static const Binder<Oscillation>& key_binder();
  static Options keys();
  static Oscillation from_keys(const Options& o, const std::string& origin);
  static Oscillation from_attributes(const AttributeSource& a);
  std::vector<LoadingAttribute> attributes() const;
  integrate::StrainPath path(double t) const;
  double first_output_time() const { return period() / static_cast<double>(points_per_cycle); }
  double last_output_time() const { return period() * static_cast<double>(cycles); }
  std::vector<double> output_times(int samples_per_decade) const;
  double strain_scale(double G0) const;
  double modulus(double dsigma, double gamma) const;
  void drive(integrate::Dynamics& dyn, double t) const;
  std::vector<SampleColumn> columns(double G0, std::size_t n_disks) const;
  void check(integrate::IntegratorKind kind, const std::string& origin) const;
  std::string_view time_meaning() const { return "time since the start of the oscillation"; }
  std::string_view modulus_meaning() const { return "(sigma_xy - sigma_pre) / gamma0, gamma0 the strain amplitude"; }
  std::string_view start_text() const { return "oscillation: the packing before the first cycle"; }
  std::vector<double> turns() const { return {}; }
  std::string summary(const RelaxRun& r) const;
  friend bool operator==(const Oscillation& a, const Oscillation& b) {
    return a.gamma0 == b.gamma0 && a.omega == b.omega && a.cycles == b.cycles &&
           a.points_per_cycle == b.points_per_cycle;
  }
};

/// Shear reversal (the Bauschinger test): a start-up at gamma_dot to gamma_reverse, then the
/// rate reversed until gamma_end, and with legs = 3 back again to gamma_reverse. At each turn the
/// affine flow reverses and carries every disk's velocity with it (the velocities relative to it
/// are continuous), as a start-up starts every disk in the affine flow. Outputs log-spaced in the
/// strain travelled since the leg's start, from gamma_min, and at each leg's end.
struct ShearReversal {
  static constexpr std::string_view kProtocol = "reverse", kSchema = "jamrheo/reversal", kWhat = "shear reversal";
  /// The help line of its subcommand.
  static constexpr std::string_view kCommandHelp =
      "shear reversal: start-up to gamma_reverse, the rate reversed to gamma_end (and back); sigma, "
      "n_cc against the network at the turn";
  static constexpr bool kStrainIsUnknown = false, kStrainHeld = false, kHasTurns = true, kHasCycles = false;
  double gamma_dot = 1e-6;      ///< 1 / tau0, the rate's magnitude
  double gamma_min = 1e-6;      ///< first output, in strain since a leg's start
  double gamma_reverse = 0.01;  ///< where the rate reverses
  double gamma_end = 0.0;       ///< where the reversed leg ends
  std::int64_t legs = 2;        ///< 2, or 3: back to gamma_reverse again

  /// Its own keys, each bound to its member (binder.hpp).
  static const Binder<ShearReversal>& key_binder();
  static Options keys();
  static ShearReversal from_keys(const Options& o, const std::string& origin);
  static ShearReversal from_attributes(const AttributeSource& a);
  std::vector<LoadingAttribute> attributes() const;
  /// The leg that contains t (a turn belongs to the leg it starts).
  integrate::StrainPath path(double t) const;
  /// The times the rate reverses (legs of zero length left out).
  std::vector<double> turns() const;
  double first_output_time() const { return gamma_min / gamma_dot; }
  double last_output_time() const;
  std::vector<double> output_times(int samples_per_decade) const;
  double strain_scale(double G0) const;
  double modulus(double dsigma, double gamma) const;
  void drive(integrate::Dynamics& dyn, double t) const;
  std::vector<SampleColumn> columns(double G0, std::size_t n_disks) const;
  std::string_view time_meaning() const { return "time since the start of the flow"; }
  std::string_view modulus_meaning() const { return "(sigma_xy - sigma_pre) / gamma_reverse"; }
  std::string_view start_text() const { return "start-up: the packing at rest before the flow"; }
  void check(integrate::IntegratorKind /*kind*/, const std::string& /*origin*/) const {}
  std::string summary(const RelaxRun& r) const;
  friend bool operator==(const ShearReversal& a, const ShearReversal& b) {
    return a.gamma_dot == b.gamma_dot && a.gamma_min == b.gamma_min && a.gamma_reverse == b.gamma_reverse &&
           a.gamma_end == b.gamma_end && a.legs == b.legs;
  }
};

/// Creep: at t = 0 a shear stress sigma beyond the packing's own is imposed on the box and held;
/// the strain is an unknown, driven by the box law of integrate::StressControl (a plate of moment
/// of inertia box_inertia times the sample's). From rest; outputs at t = 0 and log-spaced in time
/// from t_min to t_end. Below the yield stress the strain arrests, at sigma / G0 in linear
/// response; above it the packing flows.
struct Creep {
  static constexpr std::string_view kProtocol = "creep", kSchema = "jamrheo/creep", kWhat = "creep";
  /// The help line of its subcommand.
  static constexpr std::string_view kCommandHelp =
      "creep: a shear stress imposed on the box from rest, the strain an unknown of the dynamics; "
      "gamma(t), the compliance, arrest or flow";
  static constexpr bool kStrainIsUnknown = true, kStrainHeld = false, kHasTurns = false, kHasCycles = false;
  double sigma = 1e-7;       ///< imposed shear stress, k0
  double box_inertia = 1.0;  ///< the box's moment of inertia in units of the sample's
  double t_min = 0.01;       ///< first output time after t = 0, tau0
  double t_end = 1e5;        ///< last output time, tau0

  /// Its own keys, each bound to its member (binder.hpp).
  static const Binder<Creep>& key_binder();
  static Options keys();
  static Creep from_keys(const Options& o, const std::string& origin);
  static Creep from_attributes(const AttributeSource& a);
  std::vector<LoadingAttribute> attributes() const;
  /// None (a zero path): the strain is an unknown.
  integrate::StrainPath path(double t) const;
  double first_output_time() const { return t_min; }
  double last_output_time() const { return t_end; }
  std::vector<double> output_times(int samples_per_decade) const;
  /// The strain of linear response, |sigma| / G0 (|sigma| where G0 is not a positive number).
  double strain_scale(double G0) const;
  double modulus(double dsigma, double gamma) const;
  void drive(integrate::Dynamics& dyn, double t) const;
  std::vector<SampleColumn> columns(double G0, std::size_t n_disks) const;
  void check(integrate::IntegratorKind kind, const std::string& origin) const;
  std::string_view time_meaning() const { return "time since the stress was imposed"; }
  std::string_view modulus_meaning() const { return "(sigma_xy - sigma_pre) / gamma"; }
  std::string_view start_text() const { return "creep: the packing before the stress"; }
  std::vector<double> turns() const { return {}; }
  std::string summary(const RelaxRun& r) const;
  friend bool operator==(const Creep& a, const Creep& b) {
    return a.sigma == b.sigma && a.box_inertia == b.box_inertia && a.t_min == b.t_min && a.t_end == b.t_end;
  }
};

/// Any of the loadings. Everything a run needs to know of its loading is a member here; the
/// loadings' own types are reached (as<L>) only by code that belongs to one, such as an
/// oscillation's cycle analysis.
class Loading {
 public:
  using Variant = std::variant<StepStrain, LinearShear, Oscillation, ShearReversal, Creep>;

  Loading() = default;
  template <class L, class = std::enable_if_t<std::is_constructible_v<Variant, L> &&
                                              !std::is_same_v<std::decay_t<L>, Loading>>>
  Loading(L l) : v_(std::move(l)) {}  // NOLINT(google-explicit-constructor): a loading is each of its kinds

  template <class L>
  const L* as() const {
    return std::get_if<L>(&v_);
  }
  template <class L>
  L* as() {
    return std::get_if<L>(&v_);
  }

  /// The protocol's name (its key table and subcommand: relax, startup, oscillate, reverse, creep).
  std::string_view protocol() const;
  /// The run file's schema (jamrheo/relax, ...); its loading group is the part after "jamrheo".
  std::string_view schema() const;
  /// In words: relaxation, start-up, oscillation, shear reversal, creep.
  std::string_view what() const;
  /// The help line of its subcommand.
  std::string_view command_help() const;
  /// Each kind of loading at its defaults, in the order of Variant (the subcommands, `jamrheo keys`).
  static std::vector<Loading> kinds();
  bool strain_is_unknown() const;
  bool strain_held() const;
  bool has_turns() const;
  bool has_cycles() const;

  /// The key table of its protocol (its own keys, the integrator's and the scene's).
  Options keys() const;
  /// The loading of a resolved key table, chosen by the table's protocol name, with the checks
  /// across its keys (InputError naming `origin`).
  static Loading from_keys(const Options& o, const std::string& origin);
  /// The key table of the protocol that writes `schema` (std::invalid_argument for another).
  static Options keys_of_schema(std::string_view schema);
  /// The loading stored in a run file of `schema`.
  static Loading from_attributes(std::string_view schema, const AttributeSource& a);
  /// Every loading's run-file schema, in the order of Variant.
  static std::vector<std::string_view> schemas();

  /// The loading's parameters as attributes of its run file's group.
  std::vector<LoadingAttribute> attributes() const;
  /// The imposed strain path in effect at t (a reversal: the leg that contains t).
  integrate::StrainPath path(double t) const;
  /// The imposed strain at t; std::logic_error where the strain is an unknown.
  double strain_at(double t) const;
  /// The imposed strain rate at t = 0.
  double strain_rate() const { return path(0.0).rate_at(0.0); }
  /// The strain the dynamics start at (0 where it is an unknown).
  double initial_strain() const { return strain_is_unknown() ? 0.0 : strain_at(0.0); }
  /// The times the imposed rate jumps, in (0, last_output_time); none for most.
  std::vector<double> turns() const;
  double first_output_time() const;
  double last_output_time() const;
  /// The output times (samples_per_decade per decade where they are log-spaced).
  std::vector<double> output_times(int samples_per_decade) const;
  /// The strain that displacements and velocities scale with (for the absolute tolerance).
  double strain_scale(double G0) const;
  /// G_r of a sample from the pair-resolved stress change dsigma_xy and the strain gamma.
  double modulus(double dsigma, double gamma) const;
  /// Impose the loading on `dyn` at t (the strain path of t, or the stress).
  void drive(integrate::Dynamics& dyn, double t) const;
  /// Its extra per-sample datasets.
  std::vector<SampleColumn> columns(double G0, std::size_t n_disks) const;
  /// InputError if `kind` cannot integrate it.
  void check(integrate::IntegratorKind kind, const std::string& origin) const;
  std::string_view time_meaning() const;
  std::string_view modulus_meaning() const;
  std::string_view start_text() const;
  /// The summary lines of a run with samples.
  std::string summary(const RelaxRun& r) const;

  friend bool operator==(const Loading& a, const Loading& b) { return a.v_ == b.v_; }

 private:
  Variant v_;
};

/// Outputs at t = 0 (with_zero) and then samples_per_decade per decade from t_min to t_end
/// (included), the grid of relaxation, start-up and creep.
std::vector<double> log_output_times(double t_min, double t_end, int samples_per_decade, bool with_zero);

}  // namespace jamrheo::protocol
