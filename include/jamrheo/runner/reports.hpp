#pragma once
// The text reports of runs, as the command line prints them and a study's sample logs keep
// them: what was computed, in the units of docs/model.md, with enough digits to compare runs.
#include <string>

#include "jamrheo/analysis/study_analysis.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/io/study_files.hpp"
#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/options.hpp"
#include "jamrheo/runner/runs.hpp"

namespace jamrheo::runner {

/// N, box, pressure, stress, packing fraction, contacts, z, rattlers, energy, residual force.
std::string packing_report(const State& s, const physics::PackingObservables& o);
/// A prepared packing: the packing report, the pressure reached, G0 and the minimiser's work.
std::string prepare_report(const std::string& output, const Prepared& p);
/// A packing file: its packing report and what its summary holds.
std::string info_report(const std::string& path, const io::PackingData& d);
/// The first line `info`, `events` and `draw` print of a run's file: what it is, its status and,
/// while it runs, when it was last written and how long ago.
std::string run_stamp_line(const std::string& path, const io::RunStamp& stamp);
/// `info` of a relaxation-family file: the stamp, how far the run got, and the packing it began from.
std::string run_info_report(const std::string& path, const io::RelaxFile& d);
/// G0 both ways, their relative difference, and whether the strain step changed contacts.
std::string modulus_report(const std::string& path, const Moduli& m);
/// G_r or sigma / (G0 gamma) at the first and last outputs, contact events, the integrator's work.
std::string relax_report(const std::string& output, const protocol::RelaxRun& run);
/// Stress, n_cc, plastic events and the minimiser's work of a quasistatic run.
std::string quasistatic_report(const std::string& output, const protocol::QuasistaticRun& run);

/// Which contact changes of a relaxation file `jamrheo events` lists.
struct EventFilter {
  std::string kind = "all";  ///< all, make, break
  double t_min = 0.0, t_max = 1e300;
  long particle = -1;
  long limit = 50;
  std::string view = "crossings";  ///< crossings (every root-found crossing) or episodes
  double band = -1.0;              ///< episodes: |delta| band; < 0: kGrazingBandFraction x mean overlap
};
/// The flags of `jamrheo events`, with EventFilter's defaults, ranges and help.
protocol::Options event_filter_keys();
/// The filter's keys bound to EventFilter's members (protocol/binder.hpp).
const protocol::Binder<EventFilter>& event_filter_key_binder();
EventFilter event_filter_from(const protocol::Options& keys);
/// The contact-change log of a relaxation file as a table, and a summary; InputError for a
/// filter outside its allowed values.
std::string events_report(const std::string& path, const io::RelaxFile& d, const EventFilter& filter);
/// Whether a crossing passes the filter's kind, time and particle (not its limit).
bool event_matches(const EventFilter& filter, double t, std::int32_t i, std::int32_t j, int kind);
/// The crossings view's column header, and one crossing as a line of it (`events`, `events --follow`).
std::string crossing_header();
std::string crossing_line(const protocol::ContactEvent& e);

/// `ensemble --dry-run`: the study's conditions, protocols and what is done in `folder`.
std::string study_plan_report(const protocol::Study& st, const io::StudyPlan& plan, const std::string& folder);
/// The samples an earlier run left without a result, which are redone now; "" if none.
std::string lost_samples_report(const std::string& folder, const std::vector<std::string>& lost);

/// The Markdown report of a study's analysis: conditions, crossovers, exponents against the paper.
std::string study_report(const io::StudyData& d, const analysis::StudyAnalysis& a, const analysis::AnalysisOptions& o);

/// The keys of the analysis (AnalysisOptions but for the list of Deltas), with the struct's
/// defaults, their ranges and help: the flags of `jamrheo analyze`.
protocol::Options analysis_keys();
/// The analysis keys bound to AnalysisOptions' members (protocol/binder.hpp).
const protocol::Binder<analysis::AnalysisOptions>& analysis_key_binder();
analysis::AnalysisOptions analysis_from(const protocol::Options& keys);

/// What `jamrheo analyze` wrote.
struct Analysed {
  std::string folder, h5, report_md, exponents_json;
  std::string report;  ///< the Markdown report's text
};
/// The exponents of an analysis as JSON: the study's name and packings, and for each exponent its
/// stable id, whether it is the paper's estimator, value, se, systematic, interval, packings, the
/// paper's value and the estimator in one line (null where not determined).
std::string exponents_json(const io::StudyData& d, const analysis::StudyAnalysis& a);
/// Analyse the finished samples of a study folder and write analysis.h5 and report.md to
/// `output` (default <study_dir>/analysis); FileError if no sample has finished.
Analysed analyze(const std::string& study_dir, const std::string& output, const analysis::AnalysisOptions& o);

}  // namespace jamrheo::runner
