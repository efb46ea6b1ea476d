#include "jamrheo/runner/ensemble.hpp"

#include <fmt/format.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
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
#include <thread>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/folder_lock.hpp"
#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/runner/cost_model.hpp"
#include "jamrheo/runner/reports.hpp"
#include "jamrheo/runner/sample.hpp"
#include "jamrheo/runner/stop_signals.hpp"

#ifdef JAMRHEO_HAVE_MPI
#include <mpi.h>
#endif

namespace fs = std::filesystem;

namespace jamrheo::runner {
namespace {

/// Progress and the final report: to the caller's sink (EnsembleOptions::progress), else stderr.
std::function<void(const std::string&)> g_sink;

template <typename... Args>
void report(fmt::format_string<Args...> f, Args&&... args) {
  const std::string text = fmt::format(f, std::forward<Args>(args)...);
  if (g_sink) {
    g_sink(text);
    return;
  }
  fmt::print(stderr, "{}", text);
  std::fflush(stderr);
}

/// The sink of one run_ensemble call, for its duration.
class SinkScope {
 public:
  explicit SinkScope(std::function<void(const std::string&)> sink) { g_sink = std::move(sink); }
  ~SinkScope() { g_sink = nullptr; }
  SinkScope(const SinkScope&) = delete;
  SinkScope& operator=(const SinkScope&) = delete;
};

using SampleResult = io::SampleMarker;
using Tally = runner::StudyTally;

SampleResult run_sample(const protocol::Study& st, const protocol::Sample& smp, const fs::path& dir) {
  return runner::run_sample(st, smp, dir.string(), [] { return StopSignalGuard::requested(); });
}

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
    if (r.status == "failed" && s != "failed") {
      // A worker killed by a signal (out of memory, a job's processes killed) leaves its sample
      // unfinished, without a marker, so that the next run continues it from its checkpoints;
      // one that exited without a result has failed.
      if (WIFSIGNALED(status)) {
        r.message =
            fmt::format("the worker was killed by signal {}; the next run continues the sample", WTERMSIG(status));
        std::ofstream(io::StudyFolder::log_file(dir.string()), std::ios::app) << "jamrheo: " << r.message << "\n";
      } else {
        r.message = fmt::format("the worker exited with code {} and left no result", r.exit_code);
        io::StudyFolder::write_marker(dir.string(), st, smp, r);
      }
    }
    report("{}", tally.finished(smp.dir(st), r));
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
    report("{}", tally.finished(todo[static_cast<std::size_t>(k)].dir(st), r));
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
  const SinkScope sink(opt.progress);
  const auto st = protocol::load_study(opt.study);
  (void)protocol::sample_options(st, nullptr);  // every protocol key checked before any work starts
  const fs::path out(opt.output);
  const io::StudyFolder folder(out.string());
  if (opt.dry_run) {
    const auto plan = folder.plan(st, opt.retry_failed);
    const std::string text = runner::study_plan_report(st, plan, out.string()) +
                             runner::cost_report(st, plan, out.string(), opt.calibrate_from,
                                                 opt.workers > 0 ? opt.workers : usable_cores());
    if (opt.plan)
      opt.plan(text);
    else
      fmt::print("{}", text);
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
      folder.adopt(st);
    }
#ifdef JAMRHEO_HAVE_MPI
    if (mpi) MPI_Barrier(MPI_COMM_WORLD);
#endif
    const auto plan = folder.plan(st, opt.retry_failed);
    if (rank == 0) report("{}", runner::lost_samples_report(out.string(), plan.lost));
    Tally tally(plan.all.size(), plan.skipped);
    // A signal wakes the wait for the workers (no SA_RESTART).
    std::optional<StopSignalGuard> stop_guard;
    stop_guard.emplace(true);
    int workers = 1;
    if (rank == 0) {
      workers = opt.workers > 0 ? opt.workers : usable_cores();
      report("{}: study '{}', {} conditions, {} samples ({} done before); {} {}\n", out.string(), st.name,
             st.conditions.size(), plan.all.size(), plan.skipped, mpi ? size : workers,
             fmt::format("{}{}", mpi ? "MPI rank" : "local worker", (mpi ? size : workers) == 1 ? "" : "s"));
    }
#ifdef JAMRHEO_HAVE_MPI
    if (mpi) run_mpi(st, plan.todo, out, tally, rank, size);
#endif
    if (!mpi) run_local(st, plan.todo, out, workers, tally);
    stop_guard.reset();
    if (rank == 0) {
      const auto [text, code] = tally.summary(out.string(), StopSignalGuard::requested());
      report("{}", text);
      rc = code;
    }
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

}  // namespace jamrheo::runner
