#include "jamrheo/protocol/run_status.hpp"

#include "jamrheo/core/names.hpp"

namespace jamrheo::protocol {
namespace {

constexpr NameTable<RunStatus, 5> kNames{{{
    {RunStatus::kRunning, "running"},
    {RunStatus::kFinished, "finished"},
    {RunStatus::kRelaxed, "relaxed"},
    {RunStatus::kInterrupted, "interrupted"},
    {RunStatus::kFailed, "failed"},
}}};

}  // namespace

std::string_view name(RunStatus s) { return kNames.name(s); }
std::optional<RunStatus> parse_run_status(std::string_view s) { return kNames.parse(s); }
std::string run_status_names() { return kNames.list(); }

}  // namespace jamrheo::protocol
