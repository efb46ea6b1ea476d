#include "jamrheo/io/study_folder.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/text_packing.hpp"

namespace fs = std::filesystem;

namespace jamrheo::io {
namespace {

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string in(const std::string& dir, const std::string& name) { return (fs::path(dir) / name).string(); }

std::string read_text_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw FileError(fmt::format("{}: cannot read", path));
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

std::string StudyFolder::study_file() const { return in(folder_, "study.toml"); }
std::string StudyFolder::sample_dir(const protocol::Study& st, const protocol::Sample& s) const {
  return in(folder_, s.dir(st));
}
StudyPlan StudyFolder::plan(const protocol::Study& st, bool retry_failed) const {
  StudyPlan p;
  p.all = protocol::study_samples(st);
  for (const auto& s : p.all) {
    const std::string dir = sample_dir(st, s);
    const auto st_now = status(dir);
    p.done += st_now == "done";
    p.failed += st_now == "failed";
    if (st_now == "done" || (st_now == "failed" && !retry_failed))
      ++p.skipped;
    else
      p.todo.push_back(s);
    if (st_now.empty() && fs::exists(dir)) p.lost.push_back(s.dir(st));
  }
  return p;
}

std::string StudyFolder::packing_file(const std::string& d) { return in(d, "packing.h5"); }
std::string StudyFolder::relax_file(const std::string& d) { return in(d, "relax.h5"); }
std::string StudyFolder::relax_amplitude_file(const std::string& d, double gamma0) {
  return in(d, protocol::relax_amplitude_file_name(gamma0));
}

std::string StudyFolder::startup_file(const std::string& d, double gamma_dot) {
  return in(d, protocol::startup_file_name(gamma_dot));
}
std::string StudyFolder::quasistatic_file(const std::string& d) { return in(d, "quasistatic.h5"); }
std::string StudyFolder::oscillate_file(const std::string& d) { return in(d, "oscillate.h5"); }
std::string StudyFolder::creep_file(const std::string& d) { return in(d, "creep.h5"); }
std::string StudyFolder::log_file(const std::string& d) { return in(d, "log.txt"); }

void StudyFolder::adopt(const protocol::Study& st) const {
  fs::create_directories(folder_);
  const std::string copy = study_file();
  if (fs::exists(copy)) {
    if (read_text_file(copy) != st.text)
      throw InputError(fmt::format("{}: holds another study ({} differs from {}); choose another output folder",
                                   folder_, copy, st.path));
  } else {
    write_text_atomically(copy, st.text);
  }
}

std::string StudyFolder::status(const std::string& d) {
  if (fs::exists(in(d, "done"))) return "done";
  if (fs::exists(in(d, "failed"))) return "failed";
  return "";
}

SampleMarker StudyFolder::read_marker(const std::string& d) {
  SampleMarker m;
  m.status = status(d);
  if (m.status.empty()) return m;
  try {
    const auto t = toml::parse_file(in(d, m.status));
    m.exit_code = static_cast<int>(t["exit_code"].value_or(std::int64_t{kExitInternal}));
    m.message = t["message"].value_or(std::string());
    m.seconds = t["seconds"].value_or(0.0);
    m.seed_used = static_cast<std::uint64_t>(t["seed_used"].value_or(std::int64_t{0}));
    m.prepare_attempts = static_cast<int>(t["prepare_attempts"].value_or(std::int64_t{1}));
    if (const auto* ps = t["protocol_seconds"].as_table())
      for (const auto& [k, v] : *ps)
        if (const auto x = v.value<double>()) m.protocol_seconds.emplace_back(std::string(k.str()), *x);
  } catch (const toml::parse_error&) {
    m.message = fmt::format("{}: unreadable marker", in(d, m.status));
    m.status = "failed";
  }
  return m;
}

void StudyFolder::write_marker(const std::string& d, const protocol::Study& st, const protocol::Sample& smp,
                               const SampleMarker& m) {
  const auto& c = st.conditions[smp.condition];
  std::string t;
  t += fmt::format("status = {}\n", toml_string(m.status));
  t += fmt::format("exit_code = {}\n", m.exit_code);
  t += fmt::format("message = {}\n", toml_string(m.message));
  t += fmt::format("condition = {}\nN = {}\npressure = {}\nalpha = {}\n", toml_string(c.name()), c.N, c.pressure,
                   c.alpha);
  t += fmt::format("index = {}\nseed = {}\nseed_used = {}\nprepare_attempts = {}\nseconds = {:.3f}\n", smp.index,
                   smp.seed, m.seed_used, m.prepare_attempts, m.seconds);
  if (!m.protocol_seconds.empty()) {
    t += "\n[protocol_seconds]\n";
    for (const auto& [k, v] : m.protocol_seconds) t += fmt::format("{} = {:.3f}\n", toml_string(k), v);
  }
  write_text_atomically(in(d, m.status == "done" ? "done" : "failed"), t);
}

}  // namespace jamrheo::io
