#pragma once
// One sample of a study, run in this process: its packing prepared (a seed that does not reach
// a stable packing is replaced by the next seed derived from it, protocol::retry_seed), then its
// protocols in the study's order, each file in the sample's folder (io::StudyFolder), every
// report and message in its log.
#include <functional>
#include <string>

#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/protocol/study.hpp"

namespace jamrheo::runner {

/// Run sample `smp` of `st` in folder `dir` (an unfinished earlier attempt there is removed
/// first) and write its marker, unless a stop was requested (status "interrupted": no marker,
/// so that the next run redoes it). Every error is caught and becomes a "failed" marker with the
/// error's exit code and message.
io::SampleMarker run_sample(const protocol::Study& st, const protocol::Sample& smp, const std::string& dir,
                            const std::function<bool()>& should_stop = {});

}  // namespace jamrheo::runner
