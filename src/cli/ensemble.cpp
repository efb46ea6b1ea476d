#include "ensemble.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/io/folder_lock.hpp"
#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "stop_signals.hpp"

#ifdef JAMRHEO_HAVE_MPI
#include <mpi.h>
#endif

namespace fs = std::filesystem;

namespace jamrheo::cli {
namespace {

using Clock = std::chrono::steady_clock;

/// Progress and the final report go to the terminal's stderr even while a sample running in
/// this process has its output redirected to its log.
int g_report_fd = 2;

template <typename... Args>
void report(fmt::format_string<Args...> f, Args&&... args) {
  const std::string s = fmt::format(f, std::forward<Args>(args)...);
  std::size_t off = 0;
  while (off < s.size()) {
    const auto n = ::write(g_report_fd, s.data() + off, s.size() - off);
    if (n <= 0) break;
    off += static_cast<std::size_t>(n);
  }
}

using SampleResult = io::SampleMarker;

/// Redirects stdout and stderr of this process to a file while it lives.
class Redirect {
 public:
  explicit Redirect(const fs::path& log) {
    std::fflush(stdout);
    std::fflush(stderr);
    fd_ = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd_ < 0) throw FileError(fmt::format("{}: cannot write the sample's log", log.string()));
    out_ = ::dup(1);
    err_ = ::dup(2);
    ::dup2(fd_, 1);
    ::dup2(fd_, 2);
  }
  ~Redirect() {
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(out_, 1);
    ::dup2(err_, 2);
    ::close(out_);
    ::close(err_);
    ::close(fd_);
  }
  Redirect(const Redirect&) = delete;
  Redirect& operator=(const Redirect&) = delete;

 private:
  int fd_ = -1, out_ = -1, err_ = -1;
};

/// Run every protocol of one sample in this process; its output goes to <dir>/log.txt.
SampleResult run_sample(const protocol::Study& st, const protocol::Sample& smp, const fs::path& dir) {
  const auto t0 = Clock::now();
  SampleResult r;
  // A folder without a 'done' marker holds at most an unfinished earlier attempt.
  if (fs::exists(dir)) fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string d = dir.string();
  {
    Redirect red(io::StudyFolder::log_file(d));
    const std::string argv = fmt::format("jamrheo ensemble {} (sample {}, seed {})", st.path, smp.dir(st), smp.seed);
    try {
      auto o = protocol::sample_options(st, &smp);
      const std::string packing = io::StudyFolder::packing_file(d);
      // A seed whose random start does not reach a stable packing is replaced by the next seed
      // derived from it: deterministic, and the same whichever worker runs the sample.
      r.seed_used = smp.seed;
      for (r.prepare_attempts = 1;; ++r.prepare_attempts) {
        try {
          r.exit_code = run_prepare(o.prepare, packing, argv);
          break;
        } catch (const ConvergenceError& e) {
          if (r.prepare_attempts >= st.prepare_attempts) throw;
          fmt::print(stderr, "jamrheo: seed {} not prepared ({}); trying the next seed\n", r.seed_used, e.what());
          r.seed_used = protocol::retry_seed(r.seed_used);
          o.prepare.set("seed", fmt::format("{}", r.seed_used), "the sample's seed");
        }
      }
      for (const auto& p : st.protocols) {
        if (r.exit_code != kExitOk) break;
        if (p == "relax") r.exit_code = run_relax(packing, o.relax, io::StudyFolder::relax_file(d), false, argv, {});
        if (p == "startup")
          for (std::size_t k = 0; k < o.startup.size() && r.exit_code == kExitOk; ++k)
            r.exit_code =
                run_relax(packing, o.startup[k], io::StudyFolder::startup_file(d, st.gamma_dots[k]), false, argv, {});
        if (p == "quasistatic")
          r.exit_code = run_quasistatic(packing, o.quasistatic, io::StudyFolder::quasistatic_file(d), argv);
      }
      if (r.exit_code == kExitInterrupted) r.message = "interrupted by a signal";
    } catch (const std::exception& e) {
      const auto c = classify(e);
      r.exit_code = c.exit_code;
      r.message = fmt::format("{}: {}", c.kind, e.what());
    }
    if (!r.message.empty()) fmt::print(stderr, "jamrheo: {}\n", r.message);
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.status = r.exit_code == kExitOk ? "done" : r.exit_code == kExitInterrupted ? "interrupted" : "failed";
  if (r.status != "interrupted") io::StudyFolder::write_marker(d, st, smp, r);
  return r;
}

/// Counts and the progress line.
class Tally {
 public:
  Tally(std::size_t total, std::size_t skipped) : total_(total), skipped_(skipped), start_(Clock::now()) {}
  void started() { ++running_; }
  void finished(const std::string& name, const SampleResult& r) {
    --running_;
    if (r.status == "done") ++done_;
    if (r.status == "failed") {
      ++failed_;
      failures_.emplace_back(name, r.message);
    }
    if (r.status == "interrupted") ++interrupted_;
    const double el = std::chrono::duration<double>(Clock::now() - start_).count();
    const std::size_t finished_now = done_ + failed_;
    const std::size_t left = total_ - skipped_ - finished_now;
    const double eta = finished_now > 0 ? el / static_cast<double>(finished_now) * static_cast<double>(left) : 0.0;
    report("[{}/{}] {} {} in {:.1f} s{} | running {}, failed {}, elapsed {:.0f} s, ETA {:.0f} s\n",
           skipped_ + finished_now, total_, name, r.status, r.seconds,
           r.status == "failed" ? ": " + r.message : std::string(), running_, failed_, el, eta);
  }
  int summary(const std::string& out) const {
    const double el = std::chrono::duration<double>(Clock::now() - start_).count();
    report("{}: {} samples: {} done now, {} done before, {} failed, {} interrupted; {:.1f} s\n", out, total_, done_,
           skipped_, failed_, interrupted_, el);
    for (const auto& [n, m] : failures_) report("  failed {}: {}\n", n, m);
    if (interrupted_ > 0 || StopSignalGuard::requested()) {
      report("jamrheo: interrupted; rerun the same command to finish (completed samples are kept)\n");
      return kExitInterrupted;
    }
    return failed_ > 0 ? kExitSamplesFailed : kExitOk;
  }

 private:
  std::size_t total_, skipped_, running_ = 0, done_ = 0, failed_ = 0, interrupted_ = 0;
  std::vector<std::pair<std::string, std::string>> failures_;
  Clock::time_point start_;
};

void run_local(const protocol::Study& st, const std::vector<protocol::Sample>& todo, const fs::path& out, int workers,
               Tally& tally) {
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  while (next < todo.size() || !running.empty()) {
    while (!StopSignalGuard::requested() && next < todo.size() && static_cast<int>(running.size()) < workers) {
      std::fflush(stdout);
      std::fflush(stderr);
      const pid_t pid = ::fork();
      if (pid < 0) throw FileError("ensemble: cannot start a worker process (fork failed)");
      if (pid == 0) {
        StopSignalGuard::reset_in_worker();
        int rc = kExitInternal;
        try {
          rc = run_sample(st, todo[next], out / todo[next].dir(st)).exit_code;
        } catch (...) {
        }
        std::fflush(stdout);
        std::fflush(stderr);
        std::_Exit(rc);
      }
      running[pid] = next++;
      tally.started();
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        // Forward a stop to the workers (a terminal's Ctrl-C reaches them already).
        for (const auto& [p, k] : running) ::kill(p, SIGTERM);
        continue;
      }
      throw FileError("ensemble: lost track of the worker processes (waitpid failed)");
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto& smp = todo[it->second];
    const fs::path dir = out / smp.dir(st);
    running.erase(it);
    SampleResult r = io::StudyFolder::read_marker(dir.string());
    const std::string s = r.status;
    if (WIFEXITED(status)) {
      r.exit_code = WEXITSTATUS(status);
      r.status = s.empty() ? (r.exit_code == kExitInterrupted ? "interrupted" : "failed") : s;
    } else {
      r.exit_code = kExitInternal;
      r.status = StopSignalGuard::requested() ? "interrupted" : "failed";
    }
    if (r.status == "failed") {
      if (s != "failed") {
        r.message = WIFSIGNALED(status) ? fmt::format("the worker was killed by signal {}", WTERMSIG(status))
                                        : fmt::format("the worker exited with code {} and left no result", r.exit_code);
        io::StudyFolder::write_marker(dir.string(), st, smp, r);
      }
    }
    tally.finished(smp.dir(st), r);
  }
}

/// The cores this process may run on (its affinity mask: a batch allocation, taskset), not the
/// machine's.
int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

bool under_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef JAMRHEO_HAVE_MPI
constexpr int kTagRequest = 1, kTagWork = 2;

/// Dynamic load balancing: rank 0 hands out one sample at a time, from a thread of its own so
/// that rank 0 computes samples as well. Only that thread calls MPI between init and finalize.
void run_mpi(const protocol::Study& st, const std::vector<protocol::Sample>& todo, const fs::path& out, Tally& tally,
             int rank, int size) {
  std::mutex mu;
  std::size_t next = 0;
  bool stop = false;
  auto take = [&]() -> long {
    std::lock_guard<std::mutex> lk(mu);
    if (stop || StopSignalGuard::requested() || next >= todo.size()) return -1;
    tally.started();
    return static_cast<long>(next++);
  };
  auto done = [&](long k, const SampleResult& r) {
    std::lock_guard<std::mutex> lk(mu);
    if (r.status == "interrupted") stop = true;
    tally.finished(todo[static_cast<std::size_t>(k)].dir(st), r);
  };
  auto result_of = [&](long k, int rc) {
    SampleResult r = io::StudyFolder::read_marker((out / todo[static_cast<std::size_t>(k)].dir(st)).string());
    r.exit_code = rc;
    if (r.status.empty()) r.status = "interrupted";
    return r;
  };
  if (rank == 0) {
    std::thread server([&] {
      int active = size - 1;
      while (active > 0) {
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status);
        if (!flag) {
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
          continue;
        }
        long msg[2];
        MPI_Recv(msg, 2, MPI_LONG, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (msg[0] >= 0) done(msg[0], result_of(msg[0], static_cast<int>(msg[1])));
        long k = take();
        MPI_Send(&k, 1, MPI_LONG, status.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
        if (k < 0) --active;
      }
    });
    for (long k = take(); k >= 0; k = take()) {
      const auto& smp = todo[static_cast<std::size_t>(k)];
      const auto r = run_sample(st, smp, out / smp.dir(st));
      done(k, r);
    }
    server.join();
  } else {
    long msg[2] = {-1, 0};
    while (true) {
      MPI_Send(msg, 2, MPI_LONG, 0, kTagRequest, MPI_COMM_WORLD);
      long k = -1;
      MPI_Recv(&k, 1, MPI_LONG, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (k < 0) break;
      const auto& smp = todo[static_cast<std::size_t>(k)];
      const auto r = run_sample(st, smp, out / smp.dir(st));
      msg[0] = k;
      msg[1] = r.exit_code;
    }
  }
}
#endif

}  // namespace

int run_ensemble(const EnsembleOptions& opt) {
  const auto st = protocol::load_study(opt.study);
  (void)protocol::sample_options(st, nullptr);  // every protocol key checked before any work starts
  const fs::path out(opt.output);
  if (opt.dry_run) {
    const auto all = protocol::study_samples(st);
    std::size_t done = 0, failed = 0;
    for (const auto& s : all) {
      const auto status = io::StudyFolder::status((out / s.dir(st)).string());
      done += status == "done";
      failed += status == "failed";
    }
    fmt::print("study '{}' ({}): {} conditions x {} packings = {} samples; {} done, {} failed in {}\n", st.name,
               st.path, st.conditions.size(), st.packings, all.size(), done, failed, out.string());
    fmt::print("  protocols: prepare");
    for (const auto& p : st.protocols) {
      fmt::print(", {}", p);
      if (p == "startup") {
        std::string rates;
        for (double g : st.gamma_dots) rates += fmt::format("{}{:g}", rates.empty() ? "" : ", ", g);
        fmt::print(" (gamma_dot {})", rates);
      }
    }
    fmt::print("\n");
    for (const auto& c : st.conditions)
      fmt::print("  {}: N = {}, p = {:g}, alpha = {:g}\n", c.name(), c.N, c.pressure, c.alpha);
    return kExitOk;
  }

  const bool mpi = under_mpi();
  int rank = 0, size = 1;
#ifdef JAMRHEO_HAVE_MPI
  if (mpi) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (provided < MPI_THREAD_SERIALIZED && size > 1) {
      if (rank == 0) report("jamrheo: this MPI library offers no MPI_THREAD_SERIALIZED; cannot balance the load\n");
      MPI_Finalize();
      return kExitInternal;
    }
  }
#else
  if (mpi)
    throw InputError(
        "ensemble: started under mpirun, but this jamrheo was built without MPI (install libopenmpi-dev and "
        "rebuild); run it without mpirun to use local worker processes (--workers)");
#endif

  int rc = kExitOk;
  std::unique_ptr<io::FolderLock> lock;
  try {
    if (rank == 0) {
      fs::create_directories(out);
      lock = std::make_unique<io::FolderLock>(out.string());
      io::StudyFolder(out.string()).adopt(st);
    }
#ifdef JAMRHEO_HAVE_MPI
    if (mpi) MPI_Barrier(MPI_COMM_WORLD);
#endif
    const auto all = protocol::study_samples(st);
    std::vector<protocol::Sample> todo;
    std::size_t skipped = 0;
    std::vector<std::string> lost;  // folders without a marker: in flight when an earlier run ended
    for (const auto& s : all) {
      const auto status = io::StudyFolder::status((out / s.dir(st)).string());
      if (status == "done" || (status == "failed" && !opt.retry_failed))
        ++skipped;
      else
        todo.push_back(s);
      if (status.empty() && fs::exists(out / s.dir(st))) lost.push_back(s.dir(st));
    }
    if (rank == 0 && !lost.empty()) {
      std::string list;
      for (std::size_t k = 0; k < lost.size() && k < 10; ++k) list += (k ? ", " : "") + lost[k];
      if (lost.size() > 10) list += fmt::format(", and {} more", lost.size() - 10);
      report(
          "{}: {} sample{} of an earlier run ended without a result (interrupted, killed, or on a lost MPI rank): {}; "
          "redone now\n",
          out.string(), lost.size(), lost.size() == 1 ? "" : "s", list);
    }
    g_report_fd = ::dup(2);
    Tally tally(all.size(), skipped);
    // A signal wakes the wait for the workers (no SA_RESTART).
    std::optional<StopSignalGuard> stop_guard;
    stop_guard.emplace(true);
    int workers = 1;
    if (rank == 0) {
      workers = opt.workers > 0 ? opt.workers : usable_cores();
      report("{}: study '{}', {} conditions x {} packings = {} samples ({} done before); {} {}\n", out.string(),
             st.name, st.conditions.size(), st.packings, all.size(), skipped, mpi ? size : workers,
             fmt::format("{}{}", mpi ? "MPI rank" : "local worker", (mpi ? size : workers) == 1 ? "" : "s"));
    }
#ifdef JAMRHEO_HAVE_MPI
    if (mpi) run_mpi(st, todo, out, tally, rank, size);
#endif
    if (!mpi) run_local(st, todo, out, workers, tally);
    stop_guard.reset();
    if (rank == 0) rc = tally.summary(out.string());
    ::close(g_report_fd);
    g_report_fd = 2;
  } catch (const std::exception& e) {
#ifdef JAMRHEO_HAVE_MPI
    if (mpi) {
      // One rank cannot go on alone: say why, then stop the others.
      report("jamrheo: rank {}: {}\n", rank, e.what());
      MPI_Abort(MPI_COMM_WORLD, classify(e).exit_code == kExitInput ? kExitInput : kExitFile);
    }
#endif
    throw;
  }
#ifdef JAMRHEO_HAVE_MPI
  if (mpi) {
    MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Finalize();
  }
#endif
  return rc;
}

}  // namespace jamrheo::cli
