#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "helpers.hpp"
#include "jamrheo/analysis/study_analysis.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/io/study_files.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/study.hpp"
#include "jamrheo/runner/draw.hpp"
#include "jamrheo/runner/reports.hpp"
#include "jamrheo/runner/runs.hpp"
#include "jamrheo/runner/sample.hpp"

using namespace jamrheo;
namespace fs = std::filesystem;

namespace {

/// A fresh scratch folder for one test.
fs::path scratch(const char* name) {
  const fs::path d = fs::temp_directory_path() / (std::string("jamrheo_runner_") + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A packing file: N = 32, p = 1e-3.
std::string packing_file(const fs::path& dir) {
  auto keys = protocol::prepare_keys();
  keys.set("N", "32", "test");
  keys.set("pressure", "1e-3", "test");
  keys.set("seed", "5", "test");
  const std::string path = (dir / "packing.h5").string();
  runner::prepare(keys, path, "test");
  return path;
}

}  // namespace

TEST_CASE("a relaxation interrupted by the runner resumes from its file to the uninterrupted result") {
  const auto dir = scratch("resume");
  const std::string packing = packing_file(dir);
  for (const bool startup : {false, true}) {
    CAPTURE(startup);
    auto keys = startup ? protocol::startup_keys() : protocol::relax_keys();
    keys.set("rtol", "1e-10", "test");
    keys.set("frame_every", "7", "test");
    if (startup) {
      keys.set("gamma_dot", "1e-5", "test");
      keys.set("gamma_max", "1e-2", "test");
    } else {
      keys.set("gamma0", "1e-3", "test");
      keys.set("t_end", "1e3", "test");
    }
    const std::string whole_path = (dir / "whole.h5").string(), part_path = (dir / "part.h5").string();
    const auto whole = runner::relax({packing, whole_path, keys, false, {}, "test"}).run;
    REQUIRE(whole.status == protocol::RunStatus::kFinished);

    long polls = 0;
    runner::RelaxHooks stop_early;
    stop_early.should_stop = [&] { return ++polls == 100; };
    const auto part = runner::relax({packing, part_path, keys, false, {}, "test"}, stop_early).run;
    REQUIRE(part.status == protocol::RunStatus::kInterrupted);
    // The file holds what the interrupted run computed, and the loading exactly.
    const auto stored = io::read_relax(part_path);
    CHECK(stored.run.status == protocol::RunStatus::kInterrupted);
    CHECK(stored.run.samples.size() == part.samples.size());
    CHECK(stored.run.options.loading == part.options.loading);

    const auto fresh = startup ? protocol::startup_keys() : protocol::relax_keys();
    // A key that defines the run cannot change on resume; the message names it.
    const std::string defining = startup ? "gamma_dot" : "gamma0";
    const std::string msg = test::input_error_of([&] {
      runner::relax({"", part_path, fresh, true, {defining + "=2e-3"}, "test"});
    });
    CHECK(msg.find(defining) != std::string::npos);

    const auto resumed = runner::relax({"", part_path, fresh, true, {"checkpoint_interval=0"}, "test"}).run;
    REQUIRE(resumed.status == protocol::RunStatus::kFinished);
    CHECK(resumed.options.loading == whole.options.loading);
    REQUIRE(resumed.samples.size() == whole.samples.size());
    double worst = 0.0;
    for (std::size_t k = 1; k < whole.samples.size(); ++k)
      worst = std::max(worst, std::abs(resumed.samples[k].G_r - whole.samples[k].G_r) / std::abs(whole.samples[k].G_r));
    MESSAGE("resumed vs uninterrupted, largest relative difference of G_r: " << worst);
    CHECK(worst < 1e-6);
    // Frames: every 7th output and the last, the same whether the run was interrupted or not;
    // those of the first segment come back from the file's H5MD frames.
    REQUIRE(resumed.frames.size() == whole.frames.size());
    CHECK(resumed.frames.back().sample + 1 == static_cast<std::int64_t>(whole.samples.size()));
    double worst_pos = 0.0;
    for (std::size_t k = 0; k < whole.frames.size(); ++k) {
      CHECK(resumed.frames[k].sample == whole.frames[k].sample);
      CHECK((resumed.frames[k].sample % 7 == 0 || k + 1 == whole.frames.size()));
      CHECK(resumed.frames[k].state.time == whole.frames[k].state.time);
      CHECK(resumed.frames[k].state.box.gamma() == whole.frames[k].state.box.gamma());
      for (std::size_t i = 0; i < whole.frames[k].state.size(); ++i)
        worst_pos = std::max(worst_pos, (resumed.frames[k].state.pos[i] - whole.frames[k].state.pos[i]).norm());
    }
    MESSAGE("frames of the resumed run vs uninterrupted, largest position difference: " << worst_pos);
    CHECK(worst_pos < 1e-9);
    // The frames of the interrupted part are read back exactly.
    for (std::size_t k = 0; k < part.frames.size(); ++k)
      CHECK(stored.run.frames[k].state.pos == part.frames[k].state.pos);
    // A finished run is not resumed again.
    CHECK(runner::relax({"", part_path, fresh, true, {}, "test"}).already_complete);
    // The report names the file, the status and the integrator.
    const auto text = runner::relax_report(part_path, resumed);
    CHECK(text.find(part_path + ": finished (cvode)") == 0);
  }
  fs::remove_all(dir);
}

TEST_CASE("a run stored before grazing pairs were given back resumes without giving them back") {
  const auto dir = scratch("resume_old_rule");
  const std::string packing = packing_file(dir);
  auto keys = protocol::startup_keys();
  keys.set("gamma_dot", "1e-5", "test");
  keys.set("gamma_max", "1e-2", "test");
  const std::string path = (dir / "part.h5").string();
  long polls = 0;
  runner::RelaxHooks stop_early;
  stop_early.should_stop = [&] { return ++polls == 50; };
  REQUIRE(runner::relax({packing, path, keys, false, {}, "test"}, stop_early).run.status ==
          protocol::RunStatus::kInterrupted);
  const auto fresh = protocol::startup_keys();
  // A stored protocol that has the key keeps its value.
  {
    auto f = io::read_relax(path);
    REQUIRE(f.meta.protocol.find("reinstate_band = 10") != std::string::npos);
  }
  // Take the key out of the stored protocol, as in a file written before it existed.
  auto f = io::read_relax(path);
  std::string text;
  std::istringstream lines(f.meta.protocol);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("reinstate_band", 0) != 0) text += line + "\n";
  f.meta.protocol = text;
  io::write_relax(path, f.packing, f.alpha, f.run, f.meta);
  // Giving the key on the command line is a change of a key that defines the run.
  const std::string msg = test::input_error_of([&] {
    runner::relax({"", path, fresh, true, {"reinstate_band=10"}, "test"});
  });
  CHECK(msg.find("reinstate_band = 0 defines it") != std::string::npos);
  const auto resumed = runner::relax({"", path, fresh, true, {}, "test"}).run;
  CHECK(resumed.status == protocol::RunStatus::kFinished);
  CHECK(resumed.options.reinstate_band == 0.0);
  CHECK(resumed.reinstated_pairs == 0);
  CHECK(io::read_relax(path).meta.protocol.find("reinstate_band = 0") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("the runner refuses an unwritable output and a missing resume file before any work") {
  const auto dir = scratch("refuse");
  const std::string packing = packing_file(dir);
  const std::string nowhere = (dir / "no" / "such" / "folder" / "r.h5").string();
  CHECK_THROWS_AS(runner::relax({packing, nowhere, protocol::relax_keys(), false, {}, "test"}), FileError);
  CHECK_THROWS_AS(runner::relax({"", (dir / "none.h5").string(), protocol::relax_keys(), true, {}, "test"}), FileError);
  CHECK_THROWS_AS(runner::quasistatic(packing, protocol::quasistatic_keys(), nowhere, "test"), FileError);
  fs::remove_all(dir);
}

TEST_CASE("the events report refuses a filter outside its allowed values, naming them") {
  const auto dir = scratch("events");
  const std::string packing = packing_file(dir);
  auto keys = protocol::relax_keys();
  keys.set("gamma0", "1e-2", "test");
  keys.set("t_end", "100", "test");
  const std::string out = (dir / "r.h5").string();
  runner::relax({packing, out, keys, false, {}, "test"});
  const auto d = io::read_relax(out);
  runner::EventFilter f;
  f.kind = "sideways";
  CHECK(test::input_error_of([&] { runner::events_report(out, d, f); }).find("make, break") != std::string::npos);
  f = {};
  f.view = "movie";
  CHECK(test::input_error_of([&] { runner::events_report(out, d, f); }).find("episodes") != std::string::npos);
  f = {};
  f.limit = 3;
  const auto text = runner::events_report(out, d, f);
  CHECK(text.find(std::to_string(d.run.events.size()) + " contact crossings") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("a study's sample runs its protocols into its folder, logs their reports and leaves a marker") {
  const auto dir = scratch("sample");
  const auto st = protocol::parse_study(R"(
[study]
name = "one"
seed = 2
packings = 1
N = 16
pressure = 1e-2
protocols = ["relax", "quasistatic"]
[relax]
t_end = 100
[quasistatic]
schedule = "log"
gamma_min = 1e-6
gamma_max = 1e-3
steps = 4
)",
                                        (dir / "one.toml").string());
  const auto samples = protocol::study_samples(st);
  REQUIRE(samples.size() == 1);
  const std::string sdir = (dir / samples[0].dir(st)).string();
  const auto m = runner::run_sample(st, samples[0], sdir);
  CHECK(m.status == "done");
  CHECK(m.exit_code == kExitOk);
  CHECK(io::StudyFolder::status(sdir) == "done");
  const auto back = io::StudyFolder::read_marker(sdir);
  CHECK(back.seed_used == samples[0].seed);
  // Each protocol's wall time, adding up to the sample's.
  REQUIRE(back.protocol_seconds.size() == 3);
  double sum = 0.0;
  std::set<std::string> keys;
  for (const auto& [k, v] : back.protocol_seconds) {
    keys.insert(k);
    sum += v;
  }
  CHECK(keys == std::set<std::string>{"prepare", "relax", "quasistatic"});
  CHECK(sum <= back.seconds + 4e-3);
  CHECK(sum >= 0.5 * back.seconds);
  for (const auto& f : {io::StudyFolder::packing_file(sdir), io::StudyFolder::relax_file(sdir),
                        io::StudyFolder::quasistatic_file(sdir)})
    CHECK(fs::exists(f));
  const std::string log = test::read_text(io::StudyFolder::log_file(sdir));
  CHECK(log.find("prepared ") != std::string::npos);
  CHECK(log.find(io::StudyFolder::relax_file(sdir) + ": finished") != std::string::npos);
  CHECK(log.find(io::StudyFolder::quasistatic_file(sdir) + ": finished") != std::string::npos);

  // A folder left without its marker (a worker killed after its runs) is continued: the packing
  // and the finished runs are kept as they are, with their stored wall times.
  const auto mtime = [&](const std::string& f) { return fs::last_write_time(f); };
  const auto t_packing = mtime(io::StudyFolder::packing_file(sdir));
  const auto t_qs = mtime(io::StudyFolder::quasistatic_file(sdir));
  fs::remove(fs::path(sdir) / "done");
  const auto again = runner::run_sample(st, samples[0], sdir);
  CHECK(again.status == "done");
  CHECK(mtime(io::StudyFolder::packing_file(sdir)) == t_packing);
  CHECK(mtime(io::StudyFolder::quasistatic_file(sdir)) == t_qs);
  CHECK(again.seed_used == samples[0].seed);
  REQUIRE(again.protocol_seconds.size() == 3);
  // prepare: the minimiser's seconds that the packing's /summary stores; the runs: their files'.
  CHECK(again.protocol_seconds[0].second ==
        doctest::Approx(io::read_packing(io::StudyFolder::packing_file(sdir)).summary->at("seconds")));
  CHECK(again.protocol_seconds[1].second ==
        doctest::Approx(io::read_relax(io::StudyFolder::relax_file(sdir)).run.wall));
  const std::string log2 = test::read_text(io::StudyFolder::log_file(sdir));
  CHECK(log2.find("prepared ") != std::string::npos);  // the first attempt's log is kept
  CHECK(log2.find("continuing the unfinished sample") != std::string::npos);
  CHECK(log2.find("kept the packing") != std::string::npos);
  CHECK(log2.find("kept the finished run " + io::StudyFolder::relax_file(sdir)) != std::string::npos);
  CHECK(log2.find("kept the finished run " + io::StudyFolder::quasistatic_file(sdir)) != std::string::npos);
  // An unreadable run file is run again; the rest is kept.
  fs::remove(fs::path(sdir) / "done");
  {
    std::ofstream bad(io::StudyFolder::relax_file(sdir));
    bad << "not HDF5";
  }
  CHECK(runner::run_sample(st, samples[0], sdir).status == "done");
  CHECK(io::read_relax(io::StudyFolder::relax_file(sdir)).run.status == protocol::RunStatus::kFinished);
  CHECK(mtime(io::StudyFolder::packing_file(sdir)) == t_packing);
  CHECK(mtime(io::StudyFolder::quasistatic_file(sdir)) == t_qs);
  // A packing that is not this sample's (another seed): everything is run again on a new one.
  fs::remove(fs::path(sdir) / "done");
  auto other = samples[0];
  other.seed += 1;
  const auto redone = runner::run_sample(st, other, sdir);
  CHECK(redone.status == "done");
  CHECK(redone.seed_used == other.seed);
  CHECK(mtime(io::StudyFolder::packing_file(sdir)) != t_packing);
  CHECK(mtime(io::StudyFolder::quasistatic_file(sdir)) != t_qs);
  CHECK(test::read_text(io::StudyFolder::log_file(sdir)).find("continuing") == std::string::npos);

  // A stop requested before the first step leaves no marker, so that the next run redoes it.
  const auto stopped = runner::run_sample(st, samples[0], sdir, [] { return true; });
  CHECK(stopped.status == "interrupted");
  CHECK(io::StudyFolder::status(sdir).empty());
  fs::remove_all(dir);
}

TEST_CASE("a study's relaxation amplitudes and one packing's displacement fields reach the analysis") {
  const auto dir = scratch("amplitudes");
  const std::string text = R"(
[study]
name = "amp"
seed = 3
packings = 2
N = 32
pressure = 1e-3
protocols = ["relax"]
[relax]
gamma0 = [1e-6, 1e-4]
t_end = 1e4
frame_every = 4
)";
  { std::ofstream(dir / "amp.toml") << text; }
  const auto st = protocol::load_study((dir / "amp.toml").string());
  const io::StudyFolder folder((dir / "run").string());
  folder.adopt(st);
  for (const auto& smp : protocol::study_samples(st))
    REQUIRE(runner::run_sample(st, smp, folder.sample_dir(st, smp)).status == "done");
  const auto data = io::read_study_data((dir / "run").string());
  REQUIRE(data.conditions.size() == 1);
  const auto& c = data.conditions[0];
  REQUIRE(c.samples.size() == 2);
  for (const auto& s : c.samples) {
    REQUIRE(s.relax_amplitudes.size() == 2);
    CHECK(s.relax_amplitudes.at(1e-6).G_r.y == s.relax.y);  // the sample's own relaxation is the first
  }
  // The larger step relaxes on its own run, in its own file.
  const auto sd = folder.sample_dir(st, protocol::study_samples(st)[0]);
  CHECK(io::read_relax(io::StudyFolder::relax_amplitude_file(sd, 1e-4)).run.status == protocol::RunStatus::kFinished);
  CHECK(c.samples[0].relax_amplitudes.at(1e-4).G_r.y != c.samples[0].relax.y);
  // The averages, one per amplitude.
  const auto res = analysis::analyse_condition(c, {0, 1}, analysis::AnalysisOptions{});
  REQUIRE(res.relax_amplitudes.size() == 2);
  const auto& a6 = res.relax_amplitudes.at(1e-6);
  REQUIRE(a6.mean.size() == res.relax.mean.size());
  for (std::size_t k = 0; k < a6.mean.size(); ++k) CHECK(a6.mean[k] == doctest::Approx(res.relax.mean[k]));
  analysis::AnalysisOptions quick;
  quick.bootstrap = 0;
  const std::string report = runner::study_report(data, analysis::analyse_study(data.conditions, quick), quick);
  CHECK(report.find("### Relaxation at several strain amplitudes") != std::string::npos);
  CHECK(report.find("| N32_p1.000e-03_a2 | 0.0001 | 2 |") != std::string::npos);
  // The fields: u = the affine step + the non-affine part, exactly; affine just after the step,
  // non-affine once relaxed.
  REQUIRE(data.fields.size() == 1);
  REQUIRE(data.fields[0].has_value());
  const auto& fl = *data.fields[0];
  const std::size_t n = fl.x.size();
  REQUIRE(n == 32);
  REQUIRE(fl.t.size() == 3);
  CHECK(fl.t[0] < fl.t[1]);
  CHECK(fl.t[1] < fl.t[2]);
  CHECK(fl.gamma0 == 1e-6);
  auto share = [&](std::size_t k) {
    double na = 0.0, all = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      // To the rounding of u = r(t) - r(0-) (positions of order Ly): epsilon times gamma0 Ly.
      CHECK(fl.ux[k * n + i] - fl.nonaffine_ux[k * n + i] ==
            doctest::Approx(fl.gamma0 * fl.y[i]).epsilon(1e-8).scale(fl.gamma0 * fl.Ly));
      CHECK(fl.uy[k * n + i] == fl.nonaffine_uy[k * n + i]);
      na += fl.nonaffine_ux[k * n + i] * fl.nonaffine_ux[k * n + i] +
            fl.nonaffine_uy[k * n + i] * fl.nonaffine_uy[k * n + i];
      all += fl.gamma0 * fl.gamma0 * fl.y[i] * fl.y[i];
    }
    return na / all;
  };
  CHECK(share(0) < 1e-2);
  CHECK(share(2) > 10.0 * share(0));
  fs::remove_all(dir);
}

TEST_CASE("a study's tally counts samples and gives the run's exit code") {
  runner::StudyTally t(4, 1);
  io::SampleMarker done, failed;
  done.status = "done";
  failed.status = "failed";
  failed.message = "not converged: FIRE budget";
  t.started();
  t.started();
  CHECK(t.finished("c/s1", done).find("[2/4] c/s1 done") == 0);
  const auto line = t.finished("c/s2", failed);
  CHECK(line.find("[3/4] c/s2 failed") == 0);
  CHECK(line.find("FIRE budget") != std::string::npos);
  const auto [text, code] = t.summary("f", false);
  CHECK(code == kExitSamplesFailed);
  CHECK(text.find("failed c/s2: not converged: FIRE budget") != std::string::npos);
  CHECK(t.summary("f", true).second == kExitInterrupted);
  runner::StudyTally ok(1, 0);
  ok.started();
  ok.finished("c/s0", done);
  CHECK(ok.summary("f", false).second == kExitOk);
}

TEST_CASE("the flag tables of events, draw and analyze give their structs' defaults") {
  const runner::EventFilter ed;
  const auto e = runner::event_filter_from(runner::event_filter_keys());
  CHECK(e.kind == ed.kind);
  CHECK(e.t_min == ed.t_min);
  CHECK(e.t_max == ed.t_max);
  CHECK(e.particle == ed.particle);
  CHECK(e.limit == ed.limit);
  CHECK(e.view == ed.view);
  CHECK(e.band == ed.band);
  const runner::DrawOptions dd;
  const auto d = runner::draw_from(runner::draw_keys());
  CHECK(d.at == dd.at);
  CHECK(d.time == dd.time);
  CHECK(d.events_t_max == dd.events_t_max);
  const analysis::AnalysisOptions ad;
  const auto a = runner::analysis_from(runner::analysis_keys());
  CHECK(a.bootstrap == ad.bootstrap);
  CHECK(a.delta_tau == ad.delta_tau);
  CHECK(a.delta_star == ad.delta_star);
  CHECK(a.bins_per_decade == ad.bins_per_decade);
  CHECK(a.theta_t_min == ad.theta_t_min);
  CHECK(a.theta_s_max == ad.theta_s_max);
  CHECK(a.seed == ad.seed);
  auto bad = runner::draw_keys();
  bad.set("events", "3:1", "test");
  CHECK(test::input_error_of([&] { runner::draw_from(bad); }).find("0 <= T1 < T2") != std::string::npos);
}

TEST_CASE("an output is never an input, and an existing one is kept unless the caller says otherwise") {
  const fs::path d = scratch("claim");
  const std::string in = (d / "in.h5").string(), out = (d / "out.h5").string();
  std::ofstream(in) << "packing";
  fs::create_symlink("in.h5", d / "link.h5");
  fs::create_hard_link(in, d / "hard.h5");
  using runner::ExistingOutput;
  for (const auto* o : {"in.h5", "link.h5", "hard.h5", "sub/../in.h5"}) {
    fs::create_directories(d / "sub");
    CHECK_THROWS_AS(runner::claim_outputs({(d / o).string()}, {in}, ExistingOutput::kOverwrite), InputError);
  }
  // A relative spelling of the same path, the file not yet there: the same file all the same.
  CHECK_THROWS_AS(runner::claim_outputs({(d / "new.h5").string()}, {(d / "sub" / ".." / "new.h5").string()},
                                        ExistingOutput::kKeep),
                  InputError);
  CHECK_THROWS_AS(runner::claim_outputs({out, (d / "sub/../out.h5").string()}, {in}, ExistingOutput::kKeep),
                  InputError);
  CHECK_NOTHROW(runner::claim_outputs({out, ""}, {in, ""}, ExistingOutput::kKeep));
  CHECK_FALSE(fs::exists(out + ".part"));
  std::ofstream(out) << "result";
  CHECK_THROWS_AS(runner::claim_outputs({out}, {in}, ExistingOutput::kKeep), OutputExistsError);
  CHECK_NOTHROW(runner::claim_outputs({out}, {in}, ExistingOutput::kOverwrite));
  CHECK_NOTHROW(runner::claim_outputs({out}, {in}, ExistingOutput::kResume));
  std::ifstream kept(out);
  std::string text;
  kept >> text;
  CHECK(text == "result");
  CHECK(classify(OutputExistsError("x")).exit_code == kExitOutputExists);
  CHECK_THROWS_AS(runner::claim_outputs({d.string()}, {in}, ExistingOutput::kOverwrite), FileError);
  fs::remove_all(d);
}
