#include "jamrheo/runner/sample.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/runner/oscillate.hpp"
#include "jamrheo/runner/reports.hpp"
#include "jamrheo/runner/runs.hpp"

namespace fs = std::filesystem;

namespace jamrheo::runner {
namespace {

struct KeptPacking {
  std::uint64_t seed = 0;
  int attempts = 1;
  double seconds = 0.0;
};

/// The packing an earlier attempt of `smp` prepared, if `file` holds one: a readable prepared
/// packing whose seed is the sample's or one of its retry seeds.
std::optional<KeptPacking> kept_packing(const protocol::Study& st, const protocol::Sample& smp,
                                        const std::string& file) {
  if (!fs::exists(file)) return std::nullopt;
  try {
    const auto d = io::read_packing(file);
    if (!d.summary || d.meta.seed < 0) return std::nullopt;
    KeptPacking k;
    k.seed = smp.seed;
    while (k.seed != static_cast<std::uint64_t>(d.meta.seed) && k.attempts < st.prepare_attempts) {
      k.seed = protocol::retry_seed(k.seed);
      ++k.attempts;
    }
    if (k.seed != static_cast<std::uint64_t>(d.meta.seed) ||
        d.state.size() != static_cast<std::size_t>(st.conditions[smp.condition].N))
      return std::nullopt;
    const auto it = d.summary->find("seconds");
    k.seconds = it == d.summary->end() ? 0.0 : it->second;
    return k;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// Whether relax() is to resume the run in `file`: a finished one, or one with a checkpoint after
/// at least `min_seconds` of wall time (protocol::Study::continue_after). Anything else (a shorter
/// run, an unreadable file) is removed and run again.
bool resumable_run(const std::string& file, double min_seconds) {
  if (!fs::exists(file)) return false;
  try {
    const auto d = io::read_relax(file);
    if (protocol::complete(d.run.status) || (d.run.y.size() > 0 && d.run.wall >= min_seconds)) return true;
  } catch (const std::exception&) {
  }
  fs::remove(file);
  return false;
}

/// The stored wall seconds of a finished quasistatic run in `file`; nullopt if there is none.
std::optional<double> finished_quasistatic_seconds(const std::string& file) {
  if (!fs::exists(file)) return std::nullopt;
  try {
    io::Hdf5File f(file, io::Hdf5File::Mode::kRead);
    if (f.attr_string("/", "schema") != "jamrheo/quasistatic" ||
        protocol::parse_run_status(f.attr_string("/quasistatic", "status")) != protocol::RunStatus::kFinished)
      return std::nullopt;
    return f.attr_double("/quasistatic", "wall_seconds");
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

io::SampleMarker run_sample(const protocol::Study& st, const protocol::Sample& smp, const std::string& dir,
                            const std::function<bool()>& should_stop) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  io::SampleMarker r;
  // A folder with a marker is a failed sample being retried: it starts again. A folder without
  // one holds an unfinished earlier attempt (interrupted or killed): it is continued once it has
  // a prepared packing (an attempt stopped while preparing starts again).
  // Its runs are kept only with the packing they were run on.
  const bool retried = !io::StudyFolder::status(dir).empty();
  const std::string packing = io::StudyFolder::packing_file(dir);
  const auto kept = fs::exists(dir) && !retried ? kept_packing(st, smp, packing) : std::nullopt;
  const bool continuing = kept.has_value();
  if (fs::exists(dir) && !continuing) fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream log(io::StudyFolder::log_file(dir), continuing ? std::ios::app : std::ios::trunc);
  if (!log) throw FileError(fmt::format("{}: cannot write the sample's log", io::StudyFolder::log_file(dir)));
  auto note = [&](const std::string& text) { log << text << std::flush; };
  if (continuing) note(fmt::format("jamrheo: continuing the unfinished sample in {}\n", dir));
  const std::string argv = fmt::format("jamrheo ensemble {} (sample {}, seed {})", st.path, smp.dir(st), smp.seed);
  try {
    auto o = protocol::sample_options(st, &smp);
    r.seed_used = smp.seed;
    // The wall time of each protocol, for the cost model of `ensemble --dry-run`.
    auto clock = Clock::now();
    auto timed = [&](std::string what) {
      const auto now = Clock::now();
      r.protocol_seconds.emplace_back(std::move(what), std::chrono::duration<double>(now - clock).count());
      clock = now;
    };
    // A protocol kept or continued from the earlier attempt: its seconds are the ones its file
    // stores (summed over the attempts), not this attempt's.
    auto stored = [&](std::string what, double seconds) {
      r.protocol_seconds.emplace_back(std::move(what), seconds);
      clock = Clock::now();
    };
    auto prepare_with_retries = [&] {
      for (r.prepare_attempts = 1;; ++r.prepare_attempts) {
        try {
          note(prepare_report(packing, prepare(o.prepare, packing, argv)));
          timed("prepare");
          return;
        } catch (const ConvergenceError& e) {
          if (r.prepare_attempts >= st.prepare_attempts) throw;
          note(fmt::format("jamrheo: seed {} not prepared ({}); trying the next seed\n", r.seed_used, e.what()));
          r.seed_used = protocol::retry_seed(r.seed_used);
          o.prepare.set("seed", fmt::format("{}", r.seed_used), "the sample's seed");
        }
      }
    };
    if (kept) {
      r.seed_used = kept->seed;
      r.prepare_attempts = kept->attempts;
      note(fmt::format("jamrheo: kept the packing {} (seed {})\n", packing, kept->seed));
      stored("prepare", kept->seconds);
    } else {
      prepare_with_retries();
    }
    RelaxHooks hooks;
    hooks.should_stop = should_stop;
    hooks.warning = [&](const std::string& w) { note("warning: " + w + "\n"); };
    // A relaxation, start-up or creep: continued from the checkpoint an earlier attempt left.
    auto relax_to = [&](const protocol::Options& keys, const std::string& output, const std::string& what) {
      const bool resume = continuing && resumable_run(output, st.continue_after);
      const auto done = relax({packing, output, keys, resume, {}, argv}, hooks);
      const int rc = exit_code(done.run.status);
      if (done.already_complete) note(fmt::format("jamrheo: kept the finished run {}\n", output));
      if (resume && !done.already_complete) note(fmt::format("jamrheo: {} continued from its checkpoint\n", output));
      if (rc == kExitOk) note(relax_report(output, done.run));
      if (resume)
        stored(what, done.run.wall);
      else
        timed(what);
      return rc;
    };
    for (const auto& p : protocol::sample_protocols(st, smp)) {
      if (r.exit_code != kExitOk) break;
      if (p == "relax") {
        r.exit_code = relax_to(o.relax, io::StudyFolder::relax_file(dir), p);
        for (std::size_t k = 0; k < o.relax_amplitudes.size() && r.exit_code == kExitOk; ++k) {
          const std::string file = io::StudyFolder::relax_amplitude_file(dir, st.gamma0s[k + 1]);
          r.exit_code = relax_to(o.relax_amplitudes[k], file, fs::path(file).stem().string());
        }
      }
      if (p == "creep") r.exit_code = relax_to(o.creep, io::StudyFolder::creep_file(dir), p);
      if (p == "startup")
        for (std::size_t k = 0; k < o.startup.size() && r.exit_code == kExitOk; ++k) {
          const std::string file = io::StudyFolder::startup_file(dir, st.gamma_dots[k]);
          r.exit_code = relax_to(o.startup[k], file, fs::path(file).stem().string());
        }
      if (p == "oscillate") {
        // Finished points of an earlier attempt are kept, an interrupted one continues; the
        // seconds recorded are this attempt's.
        const std::string output = io::StudyFolder::oscillate_file(dir);
        const auto done = oscillate({packing, output, o.oscillate, continuing, false, argv}, hooks);
        r.exit_code = done.interrupted ? kExitInterrupted : kExitOk;
        if (r.exit_code == kExitOk) {
          std::string text = oscillation_header() + "\n";
          for (const auto& pt : done.points) text += oscillation_line(pt, done.G0) + "\n";
          note(text + oscillation_report(output, done));
        }
      }
      if (p == "quasistatic") {
        // A finished run is kept; an unfinished one starts again (it has no checkpoint).
        const std::string output = io::StudyFolder::quasistatic_file(dir);
        const auto seconds = continuing ? finished_quasistatic_seconds(output) : std::nullopt;
        if (seconds) {
          note(fmt::format("jamrheo: kept the finished run {}\n", output));
          stored(p, *seconds);
        } else {
          const auto run = quasistatic(packing, o.quasistatic, output, argv, should_stop);
          r.exit_code = exit_code(run.status);
          if (r.exit_code == kExitOk) note(quasistatic_report(output, run));
          timed(p);
        }
      }
      if (p == "oscillate") timed(p);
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
