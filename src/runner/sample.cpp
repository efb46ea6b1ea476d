#include "jamrheo/runner/sample.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/runner/oscillate.hpp"
#include "jamrheo/runner/reports.hpp"
#include "jamrheo/runner/runs.hpp"

namespace fs = std::filesystem;

namespace jamrheo::runner {

io::SampleMarker run_sample(const protocol::Study& st, const protocol::Sample& smp, const std::string& dir,
                            const std::function<bool()>& should_stop) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  io::SampleMarker r;
  // A folder without a marker holds at most an unfinished earlier attempt.
  if (fs::exists(dir)) fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream log(io::StudyFolder::log_file(dir));
  if (!log) throw FileError(fmt::format("{}: cannot write the sample's log", io::StudyFolder::log_file(dir)));
  auto note = [&](const std::string& text) { log << text << std::flush; };
  const std::string argv = fmt::format("jamrheo ensemble {} (sample {}, seed {})", st.path, smp.dir(st), smp.seed);
  try {
    auto o = protocol::sample_options(st, &smp);
    const std::string packing = io::StudyFolder::packing_file(dir);
    r.seed_used = smp.seed;
    // The wall time of each protocol, for the cost model of `ensemble --dry-run`.
    auto clock = Clock::now();
    auto timed = [&](std::string what) {
      const auto now = Clock::now();
      r.protocol_seconds.emplace_back(std::move(what), std::chrono::duration<double>(now - clock).count());
      clock = now;
    };
    for (r.prepare_attempts = 1;; ++r.prepare_attempts) {
      try {
        note(prepare_report(packing, prepare(o.prepare, packing, argv)));
        timed("prepare");
        break;
      } catch (const ConvergenceError& e) {
        if (r.prepare_attempts >= st.prepare_attempts) throw;
        note(fmt::format("jamrheo: seed {} not prepared ({}); trying the next seed\n", r.seed_used, e.what()));
        r.seed_used = protocol::retry_seed(r.seed_used);
        o.prepare.set("seed", fmt::format("{}", r.seed_used), "the sample's seed");
      }
    }
    RelaxHooks hooks;
    hooks.should_stop = should_stop;
    hooks.warning = [&](const std::string& w) { note("warning: " + w + "\n"); };
    auto relax_to = [&](const protocol::Options& keys, const std::string& output) {
      const auto done = relax({packing, output, keys, false, {}, argv}, hooks);
      const int rc = exit_code(done.run.status);
      if (rc == kExitOk) note(relax_report(output, done.run));
      return rc;
    };
    for (const auto& p : protocol::sample_protocols(st, smp)) {
      if (r.exit_code != kExitOk) break;
      if (p == "relax") r.exit_code = relax_to(o.relax, io::StudyFolder::relax_file(dir));
      if (p == "creep") r.exit_code = relax_to(o.creep, io::StudyFolder::creep_file(dir));
      if (p == "startup")
        for (std::size_t k = 0; k < o.startup.size() && r.exit_code == kExitOk; ++k) {
          const std::string file = io::StudyFolder::startup_file(dir, st.gamma_dots[k]);
          r.exit_code = relax_to(o.startup[k], file);
          timed(fs::path(file).stem().string());
        }
      if (p == "oscillate") {
        const std::string output = io::StudyFolder::oscillate_file(dir);
        const auto done = oscillate({packing, output, o.oscillate, false, false, argv}, hooks);
        r.exit_code = done.interrupted ? kExitInterrupted : kExitOk;
        if (r.exit_code == kExitOk) {
          std::string text = oscillation_header() + "\n";
          for (const auto& pt : done.points) text += oscillation_line(pt, done.G0) + "\n";
          note(text + oscillation_report(output, done));
        }
      }
      if (p == "quasistatic") {
        const std::string output = io::StudyFolder::quasistatic_file(dir);
        const auto run = quasistatic(packing, o.quasistatic, output, argv, should_stop);
        r.exit_code = exit_code(run.status);
        if (r.exit_code == kExitOk) note(quasistatic_report(output, run));
      }
      if (p != "startup") timed(p);
    }
    if (r.exit_code == kExitInterrupted) r.message = "interrupted by a signal";
  } catch (const std::exception& e) {
    const auto c = classify(e);
    r.exit_code = c.exit_code;
    r.message = fmt::format("{}: {}", c.kind, e.what());
  }
  if (!r.message.empty()) note(fmt::format("jamrheo: {}\n", r.message));
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.status = r.exit_code == kExitOk ? "done" : r.exit_code == kExitInterrupted ? "interrupted" : "failed";
  if (r.status != "interrupted") io::StudyFolder::write_marker(dir, st, smp, r);
  return r;
}

StudyTally::StudyTally(std::size_t total, std::size_t skipped)
    : total_(total), skipped_(skipped), start_(std::chrono::steady_clock::now()) {}

double StudyTally::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string StudyTally::finished(const std::string& name, const io::SampleMarker& r) {
  --running_;
  if (r.status == "done") ++done_;
  if (r.status == "failed") {
    ++failed_;
    failures_.emplace_back(name, r.message);
  }
  if (r.status == "interrupted") ++interrupted_;
  const double el = elapsed();
  const std::size_t finished_now = done_ + failed_;
  const std::size_t left = total_ - skipped_ - finished_now;
  const double eta = finished_now > 0 ? el / static_cast<double>(finished_now) * static_cast<double>(left) : 0.0;
  return fmt::format("[{}/{}] {} {} in {:.1f} s{} | running {}, failed {}, elapsed {:.0f} s, ETA {:.0f} s\n",
                     skipped_ + finished_now, total_, name, r.status, r.seconds,
                     r.status == "failed" ? ": " + r.message : std::string(), running_, failed_, el, eta);
}

std::pair<std::string, int> StudyTally::summary(const std::string& folder, bool stopped) const {
  std::string text = fmt::format("{}: {} samples: {} done now, {} done before, {} failed, {} interrupted; {:.1f} s\n",
                                 folder, total_, done_, skipped_, failed_, interrupted_, elapsed());
  for (const auto& [n, m] : failures_) text += fmt::format("  failed {}: {}\n", n, m);
  if (interrupted_ > 0 || stopped) {
    text += "jamrheo: interrupted; rerun the same command to finish (completed samples are kept)\n";
    return {text, kExitInterrupted};
  }
  return {text, failed_ > 0 ? kExitSamplesFailed : kExitOk};
}

}  // namespace jamrheo::runner
