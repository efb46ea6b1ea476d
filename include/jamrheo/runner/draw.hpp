#pragma once
// The content of `jamrheo draw`: a configuration from a packing, relaxation or start-up file, its
// contact network with forces, rattlers, the images of the disks that cross the cell's faces,
// and, for a run, the contacts made and broken and the non-affine displacements since its start.
#include <string>
#include <utility>

#include "jamrheo/io/drawing_file.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/options.hpp"

namespace jamrheo::runner {

struct DrawOptions {
  /// Which configuration of a run: "last" (its checkpoint: where it ended or was interrupted)
  /// or "start" (the packing before t = 0). A packing file has only one.
  std::string at = "last";
  /// >= 0: a run's stored frame nearest this time (RelaxOptions::frame_every) instead.
  double time = -1.0;
  bool displacements = false;  ///< the non-affine displacement field since the start
  /// When t_max > t_min: instead of the net changes since the start, the pairs whose contact
  /// made or broke (root-found crossings of the event log) at times in [t_min, t_max], each with
  /// its last crossing's kind, drawn where the pair sits in the drawn configuration.
  double events_t_min = 0.0, events_t_max = 0.0;
};

/// The valued flags of `jamrheo draw` (DrawOptions but for the switch `displacements`), with
/// their defaults, ranges and help ("events" as text, T1:T2), and the options they give.
protocol::Options draw_keys();
DrawOptions draw_from(const protocol::Options& keys);
/// The draw keys bound to DrawOptions' members (protocol/binder.hpp).
const protocol::Binder<DrawOptions>& draw_key_binder();

/// "T1:T2" as the window of DrawOptions (InputError unless 0 <= T1 < T2, naming `what`).
std::pair<double, double> parse_time_window(const std::string& text, const std::string& what);

/// InputError for an option outside its values; FileError for a file that is none of these, or
/// a run without a checkpoint when `at` is "last".
io::Drawing drawing(const std::string& file, const DrawOptions& o);

}  // namespace jamrheo::runner
