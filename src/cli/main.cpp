// jamrheo: one command, one subcommand per protocol. main only wires subcommands to runners and
// turns typed errors into one line on stderr and a distinct exit code.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <map>

#include "commands.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/core/version.hpp"
#include "jamrheo/io/exchange.hpp"
#include "jamrheo/protocol/contact_episodes.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/runner/ensemble.hpp"

using namespace jamrheo;
namespace fs = std::filesystem;

namespace {

runner::ExistingOutput existing(bool resume, bool overwrite) {
  return resume ? runner::ExistingOutput::kResume
         : overwrite ? runner::ExistingOutput::kOverwrite
                     : runner::ExistingOutput::kKeep;
}

/// --overwrite on a subcommand that writes files.
CLI::Option* overwrite_flag(CLI::App* sub, bool& flag) {
  return sub->add_flag("--overwrite", flag, "replace the outputs if they exist (without it existing outputs are kept)");
}

/// A --flag for every key of a table, with its type, units, default and range in the help.
struct KeyFlags {
  CLI::App* sub;
  protocol::Options keys;
  std::map<std::string, std::string> values;

  KeyFlags(CLI::App* app, protocol::Options table) : sub(app), keys(std::move(table)) {
    for (const auto& s : keys.specs()) {
      std::string help = s.help;
      if (!s.units.empty()) help += " [" + s.units + "]";
      help += " (default " + s.default_value;
      if (const auto range = protocol::interval_text(s); !range.empty()) help += ", in " + range;
      if (s.fixed_on_resume) help += "; kept on --resume";
      help += ")";
      sub->add_option(protocol::flag_name(s.key), values[s.key], help)->type_name(protocol::type_label(s.type));
    }
  }
  /// Set the keys whose flags were given; returns them as key=value.
  std::vector<std::string> apply() {
    std::vector<std::string> given;
    for (const auto& s : keys.specs())
      if (const auto flag = protocol::flag_name(s.key); sub->count(flag) > 0) {
        keys.set(s.key, values.at(s.key), "command line " + flag);
        given.push_back(s.key + "=" + values.at(s.key));
      }
    return given;
  }
};

/// A subcommand that runs a protocol: [packing] [protocol file], -o, --set, its key flags and,
/// for the dynamics, --resume.
struct ProtocolCommand {
  CLI::App* sub = nullptr;
  std::string packing, file, output;
  std::vector<std::string> sets;
  bool resume = false;
  bool overwrite = false;
  bool resumable = false;
  KeyFlags flags;

  /// Its output is <name>.h5 unless `default_output` says otherwise.
  ProtocolCommand(CLI::App& app, const std::string& name, std::string_view what, protocol::Options table,
                  bool takes_packing, bool can_resume, const std::string& default_output = "")
      : sub(app.add_subcommand(name, std::string(what))),
        output(default_output.empty() ? name + ".h5" : default_output),
        resumable(can_resume),
        flags(common_options(name, takes_packing, can_resume), std::move(table)) {}
  /// The options before the key flags (the members they bind are initialised by then).
  CLI::App* common_options(const std::string& name, bool takes_packing, bool can_resume) {
    if (takes_packing) {
      auto* o = sub->add_option("packing", packing, "packing HDF5 file (from prepare or import)");
      if (!can_resume) o->required();
    }
    sub->add_option("protocol", file, fmt::format("protocol file (TOML), e.g. protocols/{}.toml", name));
    sub->add_option("-o,--output", output, fmt::format("output HDF5 file (default {})", output));
    sub->add_option("--set", sets, "override a protocol key: --set key=value (repeatable)");
    sub->add_flag("--overwrite", overwrite, "replace the output if it exists (without it an existing output is kept)");
    if (can_resume)
      sub->add_flag("--resume", resume,
                    "continue the interrupted run in the output file (its options, overridden by the flags given)");
    return sub;
  }
  const protocol::Options& keys() const { return flags.keys; }

  /// The keys resolved from the protocol file, the --flags and the --set assignments (on
  /// --resume the file is not read); returns the flags and assignments given, as key=value.
  std::vector<std::string> resolve() {
    if (!file.empty() && !resume) flags.keys.load_file(file);
    auto given = flags.apply();
    for (const auto& a : sets) {
      flags.keys.set_assignment(a, "command line --set");
      given.push_back(a);
    }
    if (sub->get_option_no_throw("--resume") && packing.empty() && !resume)
      throw InputError(fmt::format("{}: give the packing file (or --resume)", sub->get_name()));
    if (resume && overwrite)
      throw InputError(fmt::format("{}: --resume continues the output and --overwrite replaces it; give one of them",
                                   sub->get_name()));
    return given;
  }
  /// The outputs checked against the inputs and against replacement, before any work.
  void claim(const std::vector<std::string>& more_outputs = {}) const {
    std::vector<std::string> outputs{output};
    outputs.insert(outputs.end(), more_outputs.begin(), more_outputs.end());
    runner::claim_outputs(outputs, {packing, file}, existing(resume, overwrite), resumable);
  }

  /// What a relaxation or start-up is asked to do; on --resume the stored keys, with `given` over them.
  runner::RelaxRequest relax_request(const std::string& argv, const protocol::Options& fresh) {
    const auto given = resolve();
    claim();
    return {packing, output, resume ? fresh : keys(), resume, given, argv};
  }
};

int run(int argc, char** argv) {
  // Past a file-size limit (ulimit -f) a write then fails with EFBIG, which the HDF5 wrapper
  // reports as a file error naming the file, instead of the signal killing the process; the
  // previous output stays whole (every file is written to a .part and renamed).
  std::signal(SIGXFSZ, SIG_IGN);
  std::string argline;
  for (int i = 0; i < argc; ++i) argline += (i ? " " : "") + std::string(argv[i]);

  CLI::App app{"jamrheo: jammed soft disks under shear (Durian bubble model, 2D)"};
  app.set_version_flag("--version", software_version() + " (" + library_versions() + ")");
  app.require_subcommand(1);

  ProtocolCommand prep(app, "prepare", "random disks minimised to a shear-stabilised packing at a target pressure",
                       protocol::prepare_keys(), false, false, "packing.h5");

  std::string info_in;
  auto* info = app.add_subcommand("info", "summary of a packing file: p, phi, z, rattlers, energy, residual force, G0");
  info->add_option("file", info_in, "packing HDF5 file")->required();

  std::string mod_in;
  double dgamma = runner::kModulusStrain;
  auto* mod = app.add_subcommand("modulus", "G0 by strain step and re-minimisation, and from the Hessian");
  mod->add_option("file", mod_in, "packing HDF5 file")->required();
  mod->add_option("--dgamma", dgamma,
                  fmt::format("strain step of the re-minimisation (default {:g})", runner::kModulusStrain));

  std::string exp_in, exp_out, exp_format, imp_in, imp_out, imp_format;
  const std::string formats = fmt::format(
      "{} (default: by the file name: .data, .lmp, .lammps LAMMPS data; .xyz, .extxyz extended XYZ; else text)",
      io::exchange_format_names());
  auto* exp = app.add_subcommand(
      "export", "write a packing for other codes: text (x y radius), LAMMPS data (atom style sphere), extended XYZ");
  exp->add_option("file", exp_in, "packing HDF5 file")->required();
  exp->add_option("-o,--output", exp_out, "output file")->required();
  exp->add_option("--format", exp_format, formats);
  bool exp_overwrite = false, imp_overwrite = false;
  overwrite_flag(exp, exp_overwrite);
  auto* imp = app.add_subcommand("import", "read a packing from text or a LAMMPS data file into a packing HDF5 file");
  imp->add_option("file", imp_in, "text packing or LAMMPS data file")->required();
  imp->add_option("-o,--output", imp_out, "output HDF5 file")->required();
  imp->add_option("--format", imp_format, formats);
  overwrite_flag(imp, imp_overwrite);

  // One subcommand per loading, each the loading's own table; an oscillation runs a sweep of them.
  const auto loadings = protocol::Loading::kinds();
  std::vector<std::unique_ptr<ProtocolCommand>> runs;
  ProtocolCommand* osc_cmd = nullptr;
  for (const auto& l : loadings) {
    runs.push_back(std::make_unique<ProtocolCommand>(app, std::string(l.protocol()), l.command_help(), l.keys(),
                                                     true, true));
    if (l.has_cycles()) osc_cmd = runs.back().get();
  }
  ProtocolCommand& osc = *osc_cmd;
  bool osc_linear = false;
  std::string osc_plot;
  osc.sub->add_flag("--linear", osc_linear,
                    "G'(omega), G''(omega) of the linearised dynamics alone (frequency domain, exact; no time domain)");
  osc.sub->add_option("--plot", osc_plot,
                      "also draw G', G'' against omega (a sweep) or the Lissajous curves (one run) into this picture");
  ProtocolCommand qs(app, "quasistatic",
                     "quasistatic shear: strain steps, each followed by re-minimisation; sigma, n_cc",
                     protocol::quasistatic_keys(), true, false);

  std::string ev_in, ev_plot;
  auto* ev = app.add_subcommand("events", "print the contact-change log of a relaxation file, with a summary");
  ev->add_option("file", ev_in, "relaxation or start-up HDF5 file")->required();
  ev->add_option("--plot", ev_plot,
                 "also draw the cumulative makes and breaks, the grazing crossings and n_cc against time (strain "
                 "in a start-up) into this picture (.png, .pdf, .svg)");
  KeyFlags ev_flags(ev, runner::event_filter_keys());
  bool ev_overwrite = false, ev_follow = false;
  overwrite_flag(ev, ev_overwrite);
  ev->add_flag("--follow", ev_follow,
               "on a running run: print every matching contact crossing as it is written (as tail -f does; --limit does "
               "not apply), until the run stops");

  std::string draw_in, draw_out;
  auto* drw =
      app.add_subcommand("draw",
                         "picture of a packing, relaxation, start-up or quasistatic run: disks, contact forces, "
                         "rattlers, contact changes");
  drw->add_option("file", draw_in, "packing, relaxation, start-up or quasistatic HDF5 file")->required();
  drw->add_option("-o,--output", draw_out,
                  "picture (.png, .pdf or .svg; default <file stem>.png); its data go to <stem>.drawing.h5");
  KeyFlags draw_flags(drw, runner::draw_keys());
  bool draw_u = false;
  drw->add_flag("--displacements", draw_u, "arrows of the non-affine displacement since the start");
  bool draw_overwrite = false;
  overwrite_flag(drw, draw_overwrite);

  runner::EnsembleOptions ens_opt;
  bool ens_skip_failed = false;
  auto* ens = app.add_subcommand(
      "ensemble", "run a study (conditions x packings x protocols) over local worker processes or MPI ranks");
  ens->add_option("study", ens_opt.study, "study file (TOML), e.g. protocols/smoke.toml")->required();
  ens->add_option("-o,--output", ens_opt.output, "study folder (one folder per sample inside)")->required();
  ens->add_option("--workers", ens_opt.workers,
                  "local worker processes (default: the cores this process may run on; ignored under mpirun)")
      ->check(CLI::Range(0, 4096));
  ens->add_flag("--dry-run", ens_opt.dry_run,
                "check the study, list its conditions and what is done, and estimate its cost in core-hours; run "
                "nothing");
  ens->add_option("--calibrate-from", ens_opt.calibrate_from,
                  "with --dry-run: study folders whose measured runs calibrate the cost model (beside the study's "
                  "own)")
      ->check(CLI::ExistingDirectory);
  ens->add_flag("--skip-failed", ens_skip_failed, "do not retry samples that failed in an earlier run");

  cli::AnalyzeOptions an_opt;
  bool an_no_plots = false;
  auto* an = app.add_subcommand("analyze", "ensemble averages, crossovers, scaling collapses and exponents of a study");
  an->add_option("study_dir", an_opt.study_dir, "study folder written by `jamrheo ensemble`")->required();
  an->add_option("-o,--output", an_opt.output, "output folder (default <study_dir>/analysis)");
  an->add_option(
        "--deltas", an_opt.analysis.deltas,
        fmt::format("gamma-dagger(Delta) for these Delta (default {})", fmt::join(an_opt.analysis.deltas, " ")))
      ->check(CLI::Range(1e-6, 0.999));
  KeyFlags an_flags(an, runner::analysis_keys());
  an->add_flag("--no-plots", an_no_plots, "write the analysis file and the report only");
  overwrite_flag(an, an_opt.overwrite);

  auto* keys_cmd = app.add_subcommand(
      "keys", "the key table of every subcommand (name, type, default, range, units, help) as JSON, one object a key");
  std::vector<std::pair<std::string, protocol::Options>> key_tables{{"prepare", protocol::prepare_keys()}};
  for (const auto& l : loadings) key_tables.emplace_back(l.protocol(), l.keys());
  key_tables.insert(key_tables.end(), {{"quasistatic", protocol::quasistatic_keys()},
                                       {"events", runner::event_filter_keys()},
                                       {"draw", runner::draw_keys()},
                                       {"analyze", runner::analysis_keys()}});

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitInput;
  }

  try {
    if (prep.sub->parsed()) {
      prep.resolve();
      prep.claim();
      return cli::run_prepare(prep.keys(), prep.output, argline);
    }
    for (std::size_t k = 0; k < loadings.size(); ++k)
      if (runs[k].get() != osc_cmd && runs[k]->sub->parsed())
        return cli::run_relax(runs[k]->relax_request(argline, loadings[k].keys()));
    if (osc.sub->parsed()) {
      osc.resolve();
      if (!osc_plot.empty()) cli::check_picture_format(osc_plot);
      osc.claim({osc_plot});
      return cli::run_oscillate({osc.packing, osc.output, osc.keys(), osc.resume, osc_linear, argline}, osc_plot);
    }
    if (qs.sub->parsed()) {
      qs.resolve();
      qs.claim();
      return cli::run_quasistatic(qs.packing, qs.keys(), qs.output, argline);
    }
    if (ev->parsed()) {
      ev_flags.apply();
      if (ev_follow && !ev_plot.empty()) throw InputError("events: --follow prints as the run goes; --plot draws once: give one of them");
      if (!ev_plot.empty()) cli::check_picture_format(ev_plot);
      runner::claim_outputs({ev_plot}, {ev_in}, existing(false, ev_overwrite));
      return ev_follow ? cli::follow_events(ev_in, runner::event_filter_from(ev_flags.keys))
                       : cli::run_events(ev_in, runner::event_filter_from(ev_flags.keys), ev_plot);
    }
    if (an->parsed()) {
      for (const double d : an_opt.analysis.deltas)
        if (!std::isfinite(d)) throw InputError(fmt::format("--deltas: {} is not a number in 1e-06 ... 0.999", d));
      an_opt.plots = !an_no_plots;
      an_flags.apply();
      const auto deltas = an_opt.analysis.deltas;
      an_opt.analysis = runner::analysis_from(an_flags.keys);
      an_opt.analysis.deltas = deltas;
      return cli::run_analyze(an_opt);
    }
    if (ens->parsed()) {
      ens_opt.retry_failed = !ens_skip_failed;
      return runner::run_ensemble(ens_opt);
    }
    if (drw->parsed()) {
      draw_flags.apply();
      auto o = runner::draw_from(draw_flags.keys);
      o.displacements = draw_u;
      const std::string picture = draw_out.empty() ? fs::path(draw_in).stem().string() + ".png" : draw_out;
      cli::check_picture_format(picture);
      runner::claim_outputs({picture, cli::drawing_data_path(picture)}, {draw_in}, existing(false, draw_overwrite));
      return cli::run_draw(draw_in, picture, o);
    }
    if (keys_cmd->parsed()) {
      for (const auto& [command, table] : key_tables) fmt::print("{}", cli::key_table_json(command, table));
      return kExitOk;
    }
    if (info->parsed()) return cli::run_info(info_in);
    if (mod->parsed()) {
      runner::check_modulus_strain(dgamma, "--dgamma");
      return cli::run_modulus(mod_in, dgamma);
    }
    if (exp->parsed()) {
      runner::claim_outputs({exp_out}, {exp_in}, existing(false, exp_overwrite));
      return cli::run_export(exp_in, exp_out, exp_format);
    }
    if (imp->parsed()) {
      runner::claim_outputs({imp_out}, {imp_in}, existing(false, imp_overwrite));
      return cli::run_import(imp_in, imp_out, imp_format, argline);
    }
  } catch (const std::exception& e) {
    const auto c = classify(e);
    fmt::print(stderr, "jamrheo: {}: {}\n", c.kind, e.what());
    if (c.exit_code == kExitFile) {
      // An HDF5 file whose close failed (disk full, file-size limit) stays half-open inside the
      // library, and HDF5's exit handler then crashes on it: leave without the exit handlers.
      std::fflush(nullptr);
      std::_Exit(kExitFile);
    }
    return c.exit_code;
  }
  return kExitInternal;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // setting up the command line itself failed
    std::fprintf(stderr, "jamrheo: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "jamrheo: internal error\n");
  }
  return kExitInternal;
}
