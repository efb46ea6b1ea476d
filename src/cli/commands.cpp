#include "commands.hpp"

#include <fmt/format.h>
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/json.hpp"
#include "jamrheo/io/exchange.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/quasistatic_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/runner/stop_signals.hpp"

namespace jamrheo::cli {

using runner::StopSignalGuard;

std::string key_table_json(const std::string& command, const protocol::Options& table) {
  std::string out;
  for (const auto& s : table.specs())
    out += fmt::format(
        "{{\"command\": {}, \"key\": {}, \"flag\": {}, \"type\": {}, \"default\": {}, \"min\": {}, \"max\": {}, "
        "\"min_exclusive\": {}, \"units\": {}, \"fixed_on_resume\": {}, \"help\": {}}}\n",
        json_string(command), json_string(s.key), json_string(protocol::flag_name(s.key)),
        json_string(protocol::type_label(s.type)), json_string(s.default_value), json_number(s.min), json_number(s.max),
        s.min_exclusive ? "true" : "false", json_string(s.units), s.fixed_on_resume ? "true" : "false",
        json_string(s.help));
  return out;
}

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv) {
  fmt::print("{}", runner::prepare_report(output, runner::prepare(opt, output, argv)));
  return kExitOk;
}

int run_info(const std::string& path) {
  const std::string schema = io::schema_of(path);
  if (io::is_relax_schema(schema)) {
    fmt::print("{}", runner::run_info_report(path, io::read_relax(path)));
    return kExitOk;
  }
  if (schema == "jamrheo/quasistatic") {
    const auto q = io::read_quasistatic_frames(path);
    io::PackingData d;
    d.state = q.packing;
    d.alpha = q.alpha;
    fmt::print("{}the packing it began from:\n{}", runner::run_stamp_line(path, io::read_run_stamp(path)),
               runner::info_report(path, d));
    return kExitOk;
  }
  fmt::print("{}", runner::info_report(path, io::read_packing(path)));
  return kExitOk;
}

int run_modulus(const std::string& path, double dgamma) {
  const auto m = runner::modulus(path, dgamma);
  if (m.off_minimum)
    fmt::print(stderr, "warning: {} is not at a force minimum (max|F| = {:.3e}); G0 assumes one\n", path, m.max_force);
  fmt::print("{}", runner::modulus_report(path, m));
  if (!m.step.converged) {
    fmt::print(stderr, "error: re-minimisation after the strain step did not converge (max|F| = {:.3e})\n",
               m.step.max_force);
    return kExitConvergence;
  }
  return kExitOk;
}

int run_export(const std::string& path, const std::string& output, const std::string& format) {
  const auto f = io::exchange_format(output, format);
  const auto e = runner::export_file(path, output, f);
  fmt::print("wrote {} disks{} to {} ({})\n", e.disks, e.frames == 1 ? "" : fmt::format(" in {} frames", e.frames),
             output, name(f));
  return kExitOk;
}

int run_import(const std::string& path, const std::string& output, const std::string& format, const std::string& argv) {
  runner::check_writable(output);
  const auto f = io::exchange_format(path, format);
  const auto d = io::import_packing(path, f);
  io::Meta meta;
  meta.argv = argv;
  io::write_packing(output, d.state, d.alpha, nullptr, meta);
  fmt::print("imported {} disks from {} ({}) into {}\n", d.state.size(), path, name(f), output);
  return kExitOk;
}

int run_relax(const runner::RelaxRequest& request) {
  const StopSignalGuard stop_guard;
  const bool tty = isatty(STDERR_FILENO) != 0;
  runner::RelaxHooks hooks;
  hooks.should_stop = [] { return StopSignalGuard::requested(); };
  hooks.warning = [](const std::string& w) { fmt::print(stderr, "warning: {}\n", w); };
  if (tty) {
    hooks.progress = [&](const protocol::RelaxRun& r) {
      const double t_min = r.options.loading.first_output_time();
      const double lt = std::log10(std::max(r.t, t_min) / t_min);
      const double lt_end = std::log10(r.options.loading.last_output_time() / t_min);
      const double eta = lt > 0 ? r.wall * (lt_end - lt) / lt : 0.0;
      fmt::print(stderr, "\rrelax: t = {:.3e} tau0 (decade {:.1f} of {:.1f}), {} events, {:.0f} s, ETA {:.0f} s   ",
                 r.t, lt, lt_end, r.events.size(), r.wall, eta);
    };
  }
  runner::Relaxed done;
  try {
    done = runner::relax(request, hooks);
  } catch (const ConvergenceError&) {
    if (tty) fmt::print(stderr, "\n");
    fmt::print(stderr, "the data computed so far are in {} (status failed)\n", request.output);
    throw;
  }
  if (tty) fmt::print(stderr, "\n");
  const auto& run = done.run;
  if (done.already_complete) {
    fmt::print("{}: already {}; nothing to resume\n", request.output, name(run.status));
    return kExitOk;
  }
  if (run.status == protocol::RunStatus::kInterrupted) {
    fmt::print(stderr, "jamrheo: interrupted at t = {:.6e}; {} holds everything so far; continue with --resume\n",
               run.t, request.output);
    return kExitInterrupted;
  }
  fmt::print("{}", runner::relax_report(request.output, run));
  return kExitOk;
}

int run_events(const std::string& path, const runner::EventFilter& filter, const std::string& plot) {
  fmt::print("{}", runner::events_report(path, io::read_relax(path), filter));
  if (!plot.empty() && run_plot_script("plot_events.py", path, plot)) fmt::print("# drew {}\n", plot);
  return kExitOk;
}

int follow_events(const std::string& path, const runner::EventFilter& filter) {
  if (filter.view != "crossings")
    throw InputError("events --follow prints crossings as they come (--view crossings); episodes need the whole log");
  const StopSignalGuard stop_guard;
  using namespace std::chrono_literals;
  // A run writes its file at its start; give a run that is starting a little time to appear.
  for (int k = 0; k < 100 && !std::filesystem::exists(path); ++k) std::this_thread::sleep_for(100ms);
  std::size_t printed = 0;
  std::filesystem::file_time_type seen{};
  bool header = false;
  for (;;) {
    const auto stamp = std::filesystem::last_write_time(path);
    if (!header || stamp != seen) {
      const auto d = io::read_relax(path);  // each version of the file is whole: it is renamed into place
      seen = stamp;
      if (!header) {
        fmt::print("# following {}", runner::run_stamp_line(path, io::read_run_stamp(path)));
        fmt::print("{}", runner::crossing_header());
        header = true;
      }
      const auto& E = d.run.events;
      for (; printed < E.size(); ++printed) {
        const auto& e = E[printed];
        if (runner::event_matches(filter, e.t, e.i, e.j, e.kind)) fmt::print("{}", runner::crossing_line(e));
      }
      std::fflush(stdout);
      if (d.run.status != protocol::RunStatus::kRunning) {
        fmt::print("# {}: status {} at t = {:.6e} tau0, {} contact crossings\n", path, name(d.run.status), d.run.t,
                   E.size());
        return kExitOk;
      }
    }
    if (StopSignalGuard::requested()) return kExitInterrupted;
    std::this_thread::sleep_for(200ms);
  }
}

int run_oscillate(const runner::OscillateRequest& request, const std::string& plot) {
  const StopSignalGuard stop_guard;
  runner::RelaxHooks hooks;
  hooks.should_stop = [] { return StopSignalGuard::requested(); };
  hooks.warning = [](const std::string& w) { fmt::print(stderr, "warning: {}\n", w); };
  bool header = false;
  auto line = [&](const runner::OscillatePoint& p, double G0) {
    if (!header) {
      fmt::print("{}\n", runner::oscillation_header());
      header = true;
    }
    fmt::print("{}\n", runner::oscillation_line(p, G0));
    std::fflush(stdout);
  };
  const auto done = runner::oscillate(request, hooks, line);
  if (done.interrupted) {
    fmt::print(stderr, "jamrheo: interrupted; {} holds the points finished; continue with --resume\n", request.output);
    return kExitInterrupted;
  }
  fmt::print("{}", runner::oscillation_report(request.output, done));
  if (!plot.empty() && run_plot_script("plot_oscillation.py", request.output, plot)) fmt::print("# drew {}\n", plot);
  return kExitOk;
}

int run_quasistatic(const std::string& packing, const protocol::Options& opt, const std::string& output,
                    const std::string& argv) {
  const StopSignalGuard stop_guard;
  const auto run = runner::quasistatic(packing, opt, output, argv, [] { return StopSignalGuard::requested(); });
  if (run.status == protocol::RunStatus::kInterrupted) {
    fmt::print(stderr, "jamrheo: {}; {} holds the steps so far\n", run.message, output);
    return kExitInterrupted;
  }
  fmt::print("{}", runner::quasistatic_report(output, run));
  return kExitOk;
}

}  // namespace jamrheo::cli
