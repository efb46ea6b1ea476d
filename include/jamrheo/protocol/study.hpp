#pragma once
// A study: conditions (N, p, alpha), a number of packings per condition, and the protocols run
// on each packing. Every sample (condition, index) is independent: its seed is derived from the
// study seed, the condition and the index alone, so results do not depend on how the samples are
// spread over workers or ranks.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "jamrheo/protocol/keys.hpp"

namespace jamrheo::protocol {

struct Condition {
  std::int64_t N = 256;
  double pressure = 1e-3;              ///< target pressure [k0]
  double alpha = 2.0;                  ///< contact-law exponent
  std::int64_t packings = 0;           ///< its packings ([[conditions]] packings; 0: the study's)
  std::vector<std::string> protocols;  ///< its protocols ([[conditions]] protocols; empty: the study's)
  /// Folder name of the condition, e.g. "N256_p1.000e-03_a2".
  std::string name() const;
};

/// Key-value pairs of one protocol table, values as text (the words a --set would take).
using Assignments = std::vector<std::pair<std::string, std::string>>;

struct Study {
  std::string path;            ///< where it was read from (for messages)
  std::string text;            ///< the file verbatim
  std::string name = "study";  ///< [study] name
  std::uint64_t seed = 1;      ///< [study] seed
  std::int64_t packings = 1;   ///< packings per condition
  int prepare_attempts = 3;    ///< seeds tried per sample before its preparation counts as failed
  /// A relaxation, start-up or creep left unfinished by an earlier attempt of a sample continues
  /// from its checkpoint when it had run this many wall seconds; a shorter one is run again from
  /// the start, so that the files of a study stopped and rerun are bit-identical to an
  /// uninterrupted one wherever little is lost ([study] continue_after).
  double continue_after = 60.0;
  std::vector<Condition> conditions;
  std::vector<std::string> protocols;  ///< subset of relax, startup, quasistatic, oscillate, creep, in this order
  Assignments prepare, relax, startup, quasistatic, oscillate, creep;
  std::vector<double> gamma_dots;  ///< [startup] gamma_dot: one start-up run per rate
  /// [startup] keys given as a list, one value per rate of gamma_dots (in its order): entry k
  /// holds rate k's values, applied over Study::startup. Empty when no key is a list.
  std::vector<Assignments> startup_per_rate;
  /// [relax] gamma0 given as a list: one relaxation per strain amplitude (Fig. 2). The first is
  /// the sample's relaxation (relax.h5, the one behind tau*, theta and lambda); each further
  /// one goes to relax_amplitude_file_name. Empty: gamma0 as one value, or the default.
  std::vector<double> gamma0s;
  /// [<protocol>] packings = K: that protocol runs on the first K packings of a condition only
  /// (the same packings as the others: a subset of the ensemble).
  std::map<std::string, std::int64_t> protocol_packings;
};

/// The packings of condition `c` of `st`.
std::int64_t condition_packings(const Study& st, std::size_t c);

/// One packing of one condition.
struct Sample {
  std::size_t condition = 0;  ///< index into Study::conditions
  std::int64_t index = 0;     ///< 0 .. packings - 1
  std::uint64_t seed = 0;     ///< seed of its preparation
  /// Relative folder "<condition>/s<index>", e.g. "N256_p1.000e-03_a2/s0007".
  std::string dir(const Study& s) const;
};

/// Parse a study file. Unknown keys, wrong types and out-of-range values are InputErrors naming
/// the file, table and key; protocol keys are checked later against the protocols' own options.
Study load_study(const std::string& path);
Study parse_study(const std::string& text, const std::string& path);

/// The seed of sample `index` of condition `c`: a hash of the study seed, N, p, alpha and the
/// index (SplitMix64 rounds), below 2^53 so that it survives any text round trip.
std::uint64_t sample_seed(std::uint64_t study_seed, const Condition& c, std::int64_t index);

/// The seed tried after `seed` when a preparation does not converge.
std::uint64_t retry_seed(std::uint64_t seed);

/// The protocols sample `smp` runs, in the study's order: its condition's, less those limited to
/// fewer packings than its index.
std::vector<std::string> sample_protocols(const Study& st, const Sample& smp);

/// All samples, round by round: packing 0 of every condition, then packing 1, and so on, within a
/// round the costliest conditions first (larger N, then lower p). A run stopped part way has
/// packings of every condition (an analysis and a cost calibration across them), the long
/// samples of a round start early and the short ones fill the gaps.
std::vector<Sample> study_samples(const Study& s);

/// Start-up output file name of a rate, e.g. "startup_g1e-08.h5".
std::string startup_file_name(double gamma_dot);
/// Output file name of a further relaxation amplitude (Study::gamma0s), e.g. "relax_g0_1e-05.h5".
std::string relax_amplitude_file_name(double gamma0);

/// The options of every protocol of one sample, resolved and checked: the protocol tables of
/// the study over the defaults, and the sample's condition (N, pressure, alpha) and seed.
struct SampleOptions {
  Options prepare = prepare_keys();
  Options relax = relax_keys();
  std::vector<Options> startup;  ///< one per rate of Study::gamma_dots
  /// One per further amplitude of Study::gamma0s (all but the first: that one is `relax`).
  std::vector<Options> relax_amplitudes;
  Options quasistatic = quasistatic_keys();
  Options oscillate = oscillate_keys();  ///< a frequency and amplitude sweep per packing
  Options creep = creep_keys();          ///< one imposed stress per packing
};
/// The options of sample `smp`; with none, the study's protocol tables alone (every key is
/// checked: InputError naming the study file, table and key).
SampleOptions sample_options(const Study& st, const Sample* smp);

}  // namespace jamrheo::protocol
