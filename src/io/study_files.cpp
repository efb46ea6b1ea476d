#include "jamrheo/io/study_files.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <variant>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/h5md.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/quasistatic_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/io/sweep_file.hpp"
#include "jamrheo/protocol/run_status.hpp"

namespace fs = std::filesystem;

namespace jamrheo::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

analysis::Curve curve(const std::vector<double>& x, const std::vector<double>& y) { return {x, y}; }

std::vector<double> ratio(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r(a.size(), kNaN);
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (b[i] != 0.0) r[i] = a[i] / b[i];
  return r;
}

/// The datasets the analysis reads, named through the writers' tables (sample_dataset,
/// step_dataset).
const protocol::Loading kRelax{protocol::StepStrain{}}, kStartup{protocol::LinearShear{}}, kCreep{protocol::Creep{}},
    kOscillate{protocol::Oscillation{}};

std::string status_of(const Hdf5File& f, const protocol::Loading& l) {
  return f.attr_string(std::string(l.schema().substr(7)), "status");
}

std::vector<double> per_N(const std::vector<std::int64_t>& v, double N) {
  std::vector<double> r;
  r.reserve(v.size());
  for (auto x : v) r.push_back(static_cast<double>(x) / N);
  return r;
}

analysis::SampleData read_sample(const fs::path& dir, const protocol::Study& st, const protocol::Sample& smp) {
  analysis::SampleData s;
  {
    Hdf5File f(StudyFolder::packing_file(dir.string()), Hdf5File::Mode::kRead);
    s.G0 = f.attr_double("/summary", "G0");
    s.p = f.attr_double("/summary", "p");
    s.z = f.attr_double("/summary", "z");
    s.delta_z = f.attr_double("/summary", "delta_z");
  }
  for (const auto& p : protocol::sample_protocols(st, smp)) {
    if (p == "relax") {
      Hdf5File f(StudyFolder::relax_file(dir.string()), Hdf5File::Mode::kRead);
      s.relax = curve(f.read_doubles(sample_dataset(kRelax, "t")), f.read_doubles(sample_dataset(kRelax, "G_r")));
      s.relax_settled = protocol::parse_run_status(status_of(f, kRelax)) == protocol::RunStatus::kRelaxed;
      for (std::size_t k = 0; k < st.gamma0s.size(); ++k) {
        const double g0 = st.gamma0s[k];
        if (k == 0) {
          s.relax_amplitudes[g0] = {s.relax, s.relax_settled};
          continue;
        }
        Hdf5File a(StudyFolder::relax_amplitude_file(dir.string(), g0), Hdf5File::Mode::kRead);
        s.relax_amplitudes[g0] = {
            curve(a.read_doubles(sample_dataset(kRelax, "t")), a.read_doubles(sample_dataset(kRelax, "G_r"))),
            protocol::parse_run_status(status_of(a, kRelax)) == protocol::RunStatus::kRelaxed};
      }
    }
    if (p == "quasistatic") {
      Hdf5File f(StudyFolder::quasistatic_file(dir.string()), Hdf5File::Mode::kRead);
      const auto g = f.read_doubles(step_dataset("gamma"));
      const double N = static_cast<double>(f.attr_int("/packing", "N"));
      s.qs = curve(g, ratio(f.read_doubles(step_dataset("dsigma_xy")), g));
      s.qs_ncc = curve(g, f.read_doubles(step_dataset("n_cc")));
      s.qs_make = curve(g, per_N(f.read_ints(step_dataset("n_make")), N));
      s.qs_break = curve(g, per_N(f.read_ints(step_dataset("n_break")), N));
      const double fc = f.attr_double("/quasistatic", "first_change_gamma");
      if (fc > 0.0) s.first_change = fc;
    }
    if (p == "oscillate") {
      const std::string file = StudyFolder::oscillate_file(dir.string());
      Hdf5File f(file, Hdf5File::Mode::kRead);
      if (f.attr_string("/", "schema") == "jamrheo/oscillate") {  // one point: its last cycle
        const auto gs = f.read_doubles(cycle_dataset(kOscillate, "G_storage")),
                   gl = f.read_doubles(cycle_dataset(kOscillate, "G_loss"));
        if (!gs.empty() && gl.size() == gs.size())
          s.osc.push_back(
              {f.attr_double("/oscillate", "omega"), f.attr_double("/oscillate", "gamma0"), gs.back(), gl.back()});
      } else {
        f.close();
        const auto sw = read_sweep(file);
        const auto w = sw.column("omega", file), g0 = sw.column("gamma0", file), gs = sw.column("G_storage", file),
                   gl = sw.column("G_loss", file);
        for (std::size_t k = 0; k < w.size(); ++k) s.osc.push_back({w[k], g0[k], gs[k], gl[k]});
      }
    }
    if (p == "creep") {
      Hdf5File f(StudyFolder::creep_file(dir.string()), Hdf5File::Mode::kRead);
      const auto t = f.read_doubles(sample_dataset(kCreep, "t")),
                 jg = f.read_doubles(sample_dataset(kCreep, "compliance_times_G0")),
                 g = f.read_doubles(sample_dataset(kCreep, "gamma")),
                 gd = f.read_doubles(sample_dataset(kCreep, "gamma_dot"));
      std::vector<double> tp, jp;
      for (std::size_t k = 0; k < t.size() && k < jg.size(); ++k)
        if (t[k] > 0.0) {
          tp.push_back(t[k]);
          jp.push_back(jg[k]);
        }
      s.creep = curve(tp, jp);
      if (!t.empty() && g.size() == t.size() && gd.size() == t.size()) {
        s.creep_t = t.back();
        s.creep_gamma = g.back();
        s.creep_rate = gd.back();
      }
      const auto status = protocol::parse_run_status(status_of(f, kCreep));
      s.creep_complete = status && protocol::complete(*status);
    }
    if (p == "startup")
      for (double rate : st.gamma_dots) {
        Hdf5File f(StudyFolder::startup_file(dir.string(), rate), Hdf5File::Mode::kRead);
        const auto g = f.read_doubles(sample_dataset(kStartup, "gamma")),
                   t = f.read_doubles(sample_dataset(kStartup, "t")),
                   G = f.read_doubles(sample_dataset(kStartup, "G_r"));
        s.startup[rate] = curve(g, G);
        s.startup_t[rate] = curve(t, G);
      }
  }
  return s;
}

}  // namespace

std::optional<RelaxFields> relax_fields(const std::string& file, const std::string& sample) {
  const auto d = read_relax(file);
  const protocol::Loading& loading = d.run.options.loading;
  std::vector<const protocol::Frame*> after;
  for (const auto& fr : d.run.frames)
    if (fr.state.time > 0.0) after.push_back(&fr);
  if (!loading.strain_held() || after.size() < 3) return std::nullopt;
  const double t_mid = std::sqrt(after.front()->state.time * after.back()->state.time);
  const protocol::Frame* mid = after[1];
  for (std::size_t k = 1; k + 1 < after.size(); ++k)
    if (std::abs(std::log(after[k]->state.time / t_mid)) < std::abs(std::log(mid->state.time / t_mid))) mid = after[k];
  RelaxFields out;
  out.sample = sample;
  out.gamma0 = loading.initial_strain();
  const State& p = d.packing;
  out.Lx = p.box.Lx();
  out.Ly = p.box.Ly();
  out.gamma = p.box.gamma();
  for (std::size_t i = 0; i < p.size(); ++i) {
    out.x.push_back(p.pos[i].x());
    out.y.push_back(p.pos[i].y());
    out.r.push_back(p.radius[i]);
  }
  for (const auto* fr : {after.front(), mid, after.back()}) {
    out.t.push_back(fr->state.time);
    const State& s = fr->state;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2& r0 = p.pos[i];
      const Vec2 u = s.box.separation(r0, s.pos[i]).dr;
      const Vec2 na = s.box.separation(Vec2(r0.x() + out.gamma0 * r0.y(), r0.y()), s.pos[i]).dr;
      out.ux.push_back(u.x());
      out.uy.push_back(u.y());
      out.nonaffine_ux.push_back(na.x());
      out.nonaffine_uy.push_back(na.y());
    }
  }
  return out;
}

StudyData read_study_data(const std::string& dir, std::int64_t max_packings) {
  const StudyFolder folder(dir);
  if (!fs::exists(folder.study_file()))
    throw FileError(fmt::format("{}: not a study folder (no study.toml; run `jamrheo ensemble` first)", dir));
  StudyData data;
  data.study = protocol::load_study(folder.study_file());
  for (std::size_t ci = 0; ci < data.study.conditions.size(); ++ci) {
    const auto& c = data.study.conditions[ci];
    analysis::ConditionData cd;
    cd.N = c.N;
    cd.pressure = c.pressure;
    cd.alpha = c.alpha;
    cd.name = c.name();
    std::size_t failed = 0, missing = 0;
    std::optional<RelaxFields> fields;
    bool fields_tried = false;
    const std::int64_t packings = protocol::condition_packings(data.study, ci);
    for (std::int64_t i = 0; i < (max_packings > 0 ? std::min(packings, max_packings) : packings); ++i) {
      const protocol::Sample smp{ci, i, 0};
      const fs::path sd = folder.sample_dir(data.study, smp);
      const std::string status = StudyFolder::status(sd.string());
      if (status == "done") {
        cd.samples.push_back(read_sample(sd, data.study, smp));
        const auto protocols = protocol::sample_protocols(data.study, smp);
        if (!fields_tried && std::find(protocols.begin(), protocols.end(), "relax") != protocols.end()) {
          fields_tried = true;
          // Only a relaxation that stored frames has fields to draw; the others are not read whole.
          const std::string rf = StudyFolder::relax_file(sd.string());
          if (has_frames(Hdf5File(rf, Hdf5File::Mode::kRead), run_group(kRelax)))
            fields = relax_fields(rf, smp.dir(data.study));
        }
      } else if (status == "failed") {
        ++failed;
      } else {
        ++missing;
      }
    }
    data.conditions.push_back(std::move(cd));
    data.fields.push_back(std::move(fields));
    data.failed.push_back(failed);
    data.missing.push_back(missing);
  }
  return data;
}

}  // namespace jamrheo::io
