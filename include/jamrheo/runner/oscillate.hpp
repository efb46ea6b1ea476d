#pragma once
// `jamrheo oscillate`: an oscillation of a packing, or a frequency and amplitude sweep of them,
// in the time domain (each point a "jamrheo/oscillate" run file, the sweep's table in a
// "jamrheo/oscillate-sweep" file), and beside it G*(omega) of the linearised dynamics (or that
// alone, the fast path).
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "jamrheo/analysis/study_analysis.hpp"
#include "jamrheo/io/study_files.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/oscillation.hpp"
#include "jamrheo/runner/runs.hpp"

namespace jamrheo::runner {

struct OscillateRequest {
  std::string packing;
  /// A single point: its run file ("" : none, the run is held in memory only). A sweep: the sweep file, with the points' run files in the
  /// folder of its name less .h5 (osc.h5: osc/000_omega1.000e-03_gamma01.000e-06.h5, ...).
  std::string output;
  protocol::Options keys = protocol::oscillate_keys();  ///< resolved oscillate_keys()
  bool resume = false;  ///< finished points are kept, an interrupted one continues from its checkpoint
  bool linear = false;  ///< G*(omega) of the linearised dynamics alone, no time domain
  std::string argv;
  /// The packing itself (one a program holds in memory) instead of reading the file `packing`.
  const io::PackingData* packing_data = nullptr;
};

struct OscillatePoint {
  protocol::OscillationPoint point;
  std::string file;  ///< its run file ("" for the linear response alone)
  std::vector<protocol::CycleResult> cycles;
  protocol::RunStatus status = protocol::RunStatus::kFinished;
  std::int64_t events = 0, steps = 0;
  double wall = 0.0;
  std::complex<double> linear;  ///< G* of the linearised dynamics at omega (NaN: not computed)
  bool skipped = false;         ///< finished in an earlier run
};

struct Oscillated {
  std::vector<OscillatePoint> points;
  /// A single point's run (the last point's of a sweep), to be written with io::write_relax.
  Relaxed last;
  double G0 = 0.0;
  bool sweep = false;  ///< output is a sweep file
  bool interrupted = false;
};

/// Run, or resume, the oscillation or sweep; `on_point` after each point, with G0. The sweep file is
/// rewritten after every point, so an interrupted sweep keeps the points finished.
Oscillated oscillate(const OscillateRequest& request, const RelaxHooks& hooks = {},
                     const std::function<void(const OscillatePoint&, double G0)>& on_point = {});

/// The report of `jamrheo oscillate`: a header and a line per point (omega, gamma0, G' / G0,
/// G'' / G0 of the last cycle beside the linear response's, I3 / I1, contact changes, work), then
/// where the results are.
std::string oscillation_header();
std::string oscillation_line(const OscillatePoint& p, double G0);
std::string oscillation_report(const std::string& output, const Oscillated& o);

/// The oscillation part of a study's report: per condition and amplitude, the crossover
/// frequency of <G''> = <G'> with its bootstrap error, and <G'>/G0, <G''>/G0 at the lowest and
/// highest frequency; "" when no condition ran the oscillation.
std::string oscillation_study_section(const io::StudyData& d, const analysis::StudyAnalysis& a);

/// The file of sweep point k in the sweep's folder.
std::string sweep_point_file(const std::string& sweep_output, std::size_t k, const protocol::OscillationPoint& p);

}  // namespace jamrheo::runner
