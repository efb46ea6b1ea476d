#pragma once
// One function per subcommand: the runner's call, the terminal (progress, signals) and the
// printing; main only wires them to the command line.
#include <string>
#include <vector>

#include "jamrheo/analysis/study_analysis.hpp"
#include "jamrheo/protocol/options.hpp"
#include "jamrheo/runner/draw.hpp"
#include "jamrheo/runner/oscillate.hpp"
#include "jamrheo/runner/reports.hpp"

namespace jamrheo::cli {

/// `jamrheo keys`: one JSON object a line for each key of `table`, the subcommand `command`'s.
std::string key_table_json(const std::string& command, const protocol::Options& table);

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv);
int run_info(const std::string& path);
int run_modulus(const std::string& path, double dgamma);
/// `format`: an io::ExchangeFormat name, or "" for the one the file name asks for.
int run_export(const std::string& path, const std::string& output, const std::string& format);
int run_import(const std::string& path, const std::string& output, const std::string& format, const std::string& argv);
/// A relaxation or start-up (runner::RelaxRequest), with a progress line on a terminal.
int run_relax(const runner::RelaxRequest& request);
/// An oscillation or sweep (runner::oscillate), a line per point; with `plot` also the picture
/// of plot_oscillation.py.
int run_oscillate(const runner::OscillateRequest& request, const std::string& plot);
int run_quasistatic(const std::string& packing, const protocol::Options& opt, const std::string& output,
                    const std::string& argv);
/// The event table; with `plot` also the picture of plot_events.py.
int run_events(const std::string& path, const runner::EventFilter& filter, const std::string& plot);
/// `events --follow`: the crossings of a running run as they are written (polling its file, which
/// a run rewrites atomically), until its status is no longer running or a signal stops it.
int follow_events(const std::string& path, const runner::EventFilter& filter);

/// `jamrheo analyze`: the study folder's analysis (runner::analyze) and, with `plots`, the
/// paper's figures drawn by plot_study.py.
struct AnalyzeOptions {
  std::string study_dir;
  std::string output;  ///< folder (default <study_dir>/analysis)
  analysis::AnalysisOptions analysis;
  bool plots = true;
  bool overwrite = false;  ///< replace an earlier analysis in the output folder
};

int run_analyze(const AnalyzeOptions& opt);

/// InputError unless `picture` ends in a format the plot scripts draw (.png, .pdf, .svg).
void check_picture_format(const std::string& picture);
/// Where `draw` puts the data of the picture `picture`: <stem>.drawing.h5 beside it.
std::string drawing_data_path(const std::string& picture);

/// Run src/analysis/<script> on `input` with `-o output`; false (and a note on stderr) if the
/// script or /usr/bin/python3 is missing. If it fails: FileError with the last line the script
/// wrote to stderr, and no `output` left behind.
bool run_plot_script(const char* script, const std::string& input, const std::string& output);

/// `jamrheo draw`: the drawing's data (runner::drawing) next to `output` as <stem>.drawing.h5,
/// drawn by draw.py into `output` (.png, .pdf or .svg).
int run_draw(const std::string& file, const std::string& output, const runner::DrawOptions& opt);

}  // namespace jamrheo::cli
