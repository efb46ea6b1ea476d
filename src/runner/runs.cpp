#include "jamrheo/runner/runs.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/extxyz.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/quasistatic_file.hpp"
#include "jamrheo/protocol/keys.hpp"

namespace jamrheo::runner {

void check_writable(const std::string& output) {
  const std::string probe = output + ".part";
  std::ofstream f(probe);
  if (!f)
    throw FileError(
        fmt::format("{}: cannot write the output here (does the folder exist and is it writable?)", output));
  f.close();
  std::remove(probe.c_str());
}

namespace {

/// Whether two paths name one file: both exist and share device and inode (so symlinks, hard
/// links and relative spellings are seen through), or both are absent and spell the same path.
bool same_file(const std::string& a, const std::string& b) {
  std::error_code ea, eb;
  const bool xa = std::filesystem::exists(a, ea), xb = std::filesystem::exists(b, eb);
  if (xa && xb) {
    std::error_code ec;
    return std::filesystem::equivalent(a, b, ec);
  }
  if (xa || xb) return false;
  std::error_code ec1, ec2;
  return std::filesystem::weakly_canonical(a, ec1) == std::filesystem::weakly_canonical(b, ec2) && !ec1 && !ec2;
}

}  // namespace

void claim_outputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                   ExistingOutput existing, bool resumable) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const std::string& out = outputs[k];
    if (out.empty()) continue;
    for (const auto& in : inputs)
      if (!in.empty() && same_file(out, in))
        throw InputError(fmt::format("the output {} is the input {} (the same file); give the output another name",
                                     out, in));
    for (std::size_t q = 0; q < k; ++q)
      if (!outputs[q].empty() && same_file(out, outputs[q]))
        throw InputError(fmt::format("the outputs {} and {} are the same file", outputs[q], out));
  }
  for (const auto& out : outputs) {
    if (out.empty()) continue;
    std::error_code ec;
    const auto st = std::filesystem::symlink_status(out, ec);
    const bool present = !ec && std::filesystem::exists(st);
    if (present && std::filesystem::is_directory(out, ec))
      throw FileError(fmt::format("{}: is a folder, not an output file", out));
    if (present && existing == ExistingOutput::kKeep)
      throw OutputExistsError(fmt::format("{} exists and is kept; --overwrite replaces it{}", out,
                                          resumable ? ", --resume continues the run it holds" : ""));
    if (existing != ExistingOutput::kResume || !present) check_writable(out);
  }
}

io::Meta new_meta(const protocol::Options& keys, const std::string& argv, std::int64_t seed) {
  return io::Meta{argv, keys.to_toml(), keys.file_text(), seed, io::utc_now(), ""};
}

Prepared prepare_packing(const protocol::Options& keys) {
  Prepared out;
  out.options = protocol::prepare_from(keys);
  out.result = minimize::prepare_packing(out.options);
  out.observables = physics::observe_packing(out.result.state, out.options.alpha);
  return out;
}

void write_prepared(const std::string& output, const Prepared& p, const io::Meta& meta) {
  const auto& r = p.result;
  const auto& o = p.observables;
  io::Summary sum;
  sum.add("pressure_target", p.options.pressure);
  sum.add("p", o.p);
  sum.add("phi", o.phi);
  sum.add("z", o.net.z);
  sum.add("delta_z", o.net.delta_z);
  sum.add("n_rattlers", static_cast<std::int64_t>(o.net.n_rattlers));
  sum.add("energy", o.energy);
  sum.add("max_force", o.max_force);
  sum.add("max_force_rel", o.max_force / o.mean_force);
  sum.add("sigma_xy", o.sigma_xy);
  sum.add("G0", r.modulus.G0);
  sum.add("G_affine", r.modulus.G_affine);
  sum.add("fire_iterations", static_cast<std::int64_t>(r.fire_iterations));
  sum.add("newton_iterations", static_cast<std::int64_t>(r.newton_iterations));
  sum.add("seconds", r.seconds);
  for (bool b : o.net.rattler) sum.rattler.push_back(b ? 1 : 0);
  io::write_packing(output, r.state, p.options.alpha, &sum, meta);
}

Prepared prepare(const protocol::Options& keys, const std::string& output, const std::string& argv) {
  check_writable(output);
  Prepared out = prepare_packing(keys);
  write_prepared(output, out, new_meta(keys, argv, keys.get_int("seed")));
  return out;
}

namespace {

/// --resume continues only a run of the loading asked for (the schema its runs are written under),
/// and of the packing given (if one is).
void check_resumes_kind(const RelaxRequest& rq, const io::RelaxFile& d) {
  const std::string have = io::schema_of(rq.output);
  const std::string want(protocol::relax_from(rq.keys, rq.keys.protocol() + " options").loading.schema());
  if (have != want)
    throw InputError(fmt::format("{}: --resume of a {} run, but the file is a {} file (schema {}); resume it with "
                                 "its own subcommand, or give another output",
                                 rq.output, rq.keys.protocol(), have.substr(have.find('/') + 1), have));
  if (rq.packing.empty()) return;
  const auto p = io::read_packing(rq.packing);
  const State& a = p.state;
  const State& b = d.packing;
  bool same = a.size() == b.size() && a.box.Lx() == b.box.Lx() && a.box.Ly() == b.box.Ly() &&
              a.box.gamma() == b.box.gamma() && p.alpha == d.alpha;
  for (std::size_t k = 0; same && k < a.size(); ++k)
    same = a.pos[k] == b.pos[k] && a.radius[k] == b.radius[k];
  if (!same)
    throw InputError(fmt::format("{}: --resume with the packing {}, but the run in it is of another packing ({} "
                                 "disks against {}); give the run's own packing, or none",
                                 rq.output, rq.packing, b.size(), a.size()));
}

}  // namespace

Relaxed relax(const RelaxRequest& rq, const RelaxHooks& hooks) {
  Relaxed out;
  State& packing = out.packing;
  double& alpha = out.alpha;
  protocol::RelaxRun& run = out.run;
  protocol::Options keys = rq.keys;
  io::Meta& meta = out.meta;
  if (rq.resume) {
    if (rq.output.empty()) throw InputError("--resume needs the output file of an earlier run");
    if (!std::filesystem::exists(rq.output))
      throw FileError(
          fmt::format("{}: --resume needs the output file of an earlier run, and there is none", rq.output));
    auto d = io::read_relax(rq.output);
    check_resumes_kind(rq, d);
    if (protocol::complete(d.run.status)) {
      out.run = std::move(d.run);
      out.already_complete = true;
      return out;
    }
    if (d.run.y.size() == 0) throw FileError(fmt::format("{}: has no /checkpoint to resume from", rq.output));
    // A run stored before grazing pairs were given back ran without it.
    if (keys.has("reinstate_band")) keys.set("reinstate_band", "0", rq.output + ":/meta/protocol (no such key)");
    // And one stored before the hysteresis of the contact modes, without it.
    if (keys.has("hysteresis")) keys.set("hysteresis", "0", rq.output + ":/meta/protocol (no such key)");
    // And one stored before the choice of factorisation, with the simplicial one.
    if (keys.has("linear_solver"))
      keys.set("linear_solver", "simplicial", rq.output + ":/meta/protocol (no such key)");
    keys.load_text(d.meta.protocol, rq.output + ":/meta/protocol");
    const protocol::Options stored = keys;
    for (const auto& a : rq.overrides) keys.set_assignment(a, "command line");
    protocol::check_resume(stored, keys, rq.output);
    packing = d.packing;
    alpha = d.alpha;
    run = std::move(d.run);
    run.status = protocol::RunStatus::kRunning;
    run.message.clear();
    meta = d.meta;
    meta.argv += " ; resumed: " + rq.argv;
  } else {
    if (!rq.output.empty()) check_writable(rq.output);
    const io::PackingData d = rq.packing_data ? *rq.packing_data : io::read_packing(rq.packing);
    physics::require_jammed(d.state, rq.packing,
                            keys.has("gamma_reverse") ? "reverse"
                            : keys.has("box_inertia") ? "creep"
                            : keys.has("omega")       ? "oscillate"
                            : keys.has("gamma_dot")   ? "startup"
                                                      : "relax");
    packing = d.state;
    alpha = d.alpha;
    meta.argv = rq.argv;
    meta.seed = d.meta.seed;
    meta.created = io::utc_now();
  }
  run.options = protocol::relax_from(keys, rq.resume ? rq.output : "relax options");
  meta.protocol = keys.to_toml();
  if (!rq.resume) meta.protocol_file = keys.file_text();
  if (run.options.integrator == integrate::IntegratorKind::kModes && packing.size() > 1024)
    throw InputError(
        fmt::format("integrator = 'modes' diagonalises a dense {0} x {0} matrix; N = {1} is beyond "
                    "its range (N <= 1024); use cvode with dynamics = 'linearised'",
                    5 * packing.size(), packing.size()));
  if (run.options.integrator == integrate::IntegratorKind::kVerlet && run.options.dt > 0.034 && hooks.warning)
    hooks.warning(fmt::format("Verlet dt = {} is beyond its stability limit (~0.034 tau0)", run.options.dt));

  protocol::RelaxCallbacks cb;
  cb.should_stop = hooks.should_stop;
  cb.progress = hooks.progress;
  if (!rq.output.empty())
    cb.checkpoint = [&](const protocol::RelaxRun& r) { io::write_relax(rq.output, packing, alpha, r, meta); };
  protocol::relax(packing, alpha, run, cb);
  if (run.status == protocol::RunStatus::kInterrupted && !rq.output.empty())
    io::write_relax(rq.output, packing, alpha, run, meta);
  return out;
}

protocol::QuasistaticRun quasistatic(const std::string& packing, const protocol::Options& keys,
                                     const std::string& output, const std::string& argv,
                                     const std::function<bool()>& should_stop) {
  check_writable(output);
  const auto d = io::read_packing(packing);
  return quasistatic(d, packing, keys, output, new_meta(keys, argv, d.meta.seed), should_stop);
}

protocol::QuasistaticRun quasistatic(const io::PackingData& d, const std::string& name, const protocol::Options& keys,
                                     const std::string& output, const io::Meta& meta,
                                     const std::function<bool()>& should_stop,
                                     const std::function<void(const protocol::QuasistaticRun&)>& after_step) {
  if (!output.empty()) check_writable(output);
  physics::require_jammed(d.state, name, "quasistatic");
  protocol::QuasistaticRun run;
  run.options = protocol::quasistatic_from(keys, "quasistatic options");
  auto save = [&](const protocol::QuasistaticRun& r) {
    if (!output.empty()) io::write_quasistatic(output, d.state, d.alpha, r, meta);
  };
  // Written before the first strain (status running), then as often as the refresh clock allows.
  protocol::RefreshClock refresh(protocol::RefreshClock::kDefaultInterval);
  refresh.write([&] { save(run); });
  auto step = [&](const protocol::QuasistaticRun& r) {
    if (after_step) after_step(r);
    if (refresh.due()) refresh.write([&] { save(r); });
  };
  try {
    protocol::quasistatic(d.state, d.alpha, run, step, should_stop);
  } catch (const ConvergenceError&) {
    save(run);  // status failed, every strain done so far
    throw;
  }
  save(run);
  return run;
}

void check_modulus_strain(double dgamma, const std::string& what) {
  // NaN fails every comparison: it is refused too.
  if (!(dgamma >= kModulusStrainMin && dgamma <= kModulusStrainMax))
    throw InputError(fmt::format("{} = {} is not a number in {:g} ... {:g}", what, dgamma, kModulusStrainMin,
                                 kModulusStrainMax));
}

Moduli modulus(const std::string& packing, double dgamma) { return modulus(io::read_packing(packing), packing, dgamma); }

Moduli modulus(const io::PackingData& d, const std::string& packing, double dgamma) {
  check_modulus_strain(dgamma, "dgamma");
  const physics::PowerLawContact law{d.alpha, 1.0};
  const auto o = physics::observe_packing(d.state, d.alpha);
  Moduli m;
  m.dgamma = dgamma;
  m.max_force = o.max_force;
  m.off_minimum = o.max_force > 1e-9 * o.mean_force && o.max_force > 1e-12;
  physics::require_jammed(d.state, packing, "modulus");
  m.hessian = physics::shear_modulus_hessian(d.state, law);
  m.step = minimize::shear_modulus_step(d.state, law, dgamma);
  m.soft_modes = physics::soft_modes(d.state, law, physics::kSoftModesReported);
  return m;
}

Exported export_file(const std::string& file, const std::string& output, io::ExchangeFormat format) {
  const std::string schema = io::schema_of(file);
  State packing;
  double alpha = 2.0;
  std::vector<protocol::Frame> frames;
  if (io::is_relax_schema(schema)) {
    auto r = io::read_relax(file);
    packing = std::move(r.packing);
    alpha = r.alpha;
    frames = std::move(r.run.frames);
  } else if (schema == "jamrheo/quasistatic") {
    auto q = io::read_quasistatic_frames(file);
    packing = std::move(q.packing);
    alpha = q.alpha;
    frames = std::move(q.frames);
  } else {
    const auto d = io::read_packing(file);
    io::export_packing(output, d.state, d.alpha, format);
    return {1, d.state.size()};
  }
  if (frames.empty())
    throw FileError(fmt::format("{}: the run stored no frames (run it with --frame-every K to store them)", file));
  if (format != io::ExchangeFormat::kXyz) {
    io::export_packing(output, frames.back().state, alpha, format);
    return {1, packing.size()};
  }
  std::vector<io::XyzFrame> xyz;
  xyz.reserve(frames.size());
  for (const auto& fr : frames) xyz.push_back({fr.state, fr.state.time, physics::elastic_forces(fr.state, alpha)});
  io::write_extxyz(output, xyz, alpha);
  return {xyz.size(), packing.size()};
}

int exit_code(protocol::RunStatus status) {
  return status == protocol::RunStatus::kInterrupted ? kExitInterrupted : kExitOk;
}

}  // namespace jamrheo::runner
