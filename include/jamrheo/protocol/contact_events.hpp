#pragma once
// The bookkeeping of contact events over a run, apart from the integrator: at a crossing the
// pair's mode flips and the crossing is logged with its rate, its grazing flag, the pair's largest
// |delta| since its previous crossing and the step count; a pair that crosses more than a budget
// within a decade of time is given up as grazing (its mode then follows the sign of delta) until
// its overlap leaves a band about zero; and modes that disagree with the sign of their overlap (a
// crossing the root finder could not report, an overlap exactly zero at a restart) are found and
// logged.
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

class ContactEventBook {
 public:
  /// `dyn` outlives the book; `max_pair_events`: crossings of one pair within a decade of time
  /// before it is given up as grazing; `recross_band` (> 0, with the smooth band): a pair is
  /// also given up at a crossing when its |delta| stayed within it since its previous one.
  ContactEventBook(integrate::Dynamics& dyn, std::int64_t max_pair_events, double recross_band = 0.0);

  /// Candidate pair k crossed (make: its overlap rose through zero) at time t and strain gamma,
  /// state y, after `steps` integrator steps: flip its mode and append the crossing to `log`.
  /// Returns true if the pair was given up as grazing by this crossing.
  bool cross(std::size_t k, bool make, double t, double gamma, const double* y, std::int64_t steps,
             std::vector<ContactEvent>& log);
  /// After each accepted step: the excursions of the pairs that have crossed, at (t, y). A pair
  /// given up as grazing whose |delta| exceeds `band` (> 0) has left the switching surface: it
  /// gets its root function back, its mode from the sign of delta, and a fresh crossing budget.
  /// Returns how many pairs were given back (the integrator must then restart). A pair given
  /// back in the other mode than the one it was given up in crossed zero while it had no root
  /// function: that crossing is logged (with `log`) at t (strain gamma, after `steps` steps),
  /// flagged as grazing, so that the log's modes follow the pair.
  std::size_t track(double t, const double* y, double band = 0.0, double gamma = 0.0, std::int64_t steps = -1,
                    std::vector<ContactEvent>* log = nullptr);
  /// Pairs (not grazing) whose mode disagrees with the sign of their overlap at y: each is logged
  /// as a crossing at t and its mode set. Returns how many; `retired` counts those given up.
  std::size_t sweep(double t, double gamma, const double* y, std::int64_t steps, std::vector<ContactEvent>& log,
                    std::int64_t& retired);

 private:
  struct History {
    double window_start = 0.0;
    std::int64_t count = 0;
  };
  integrate::Dynamics* dyn_;
  std::int64_t max_pair_events_;
  double recross_band_;
  std::unordered_map<std::uint64_t, History> history_;
  std::unordered_map<std::uint64_t, double> excursion_;
  std::vector<std::pair<std::size_t, std::uint64_t>> tracked_;  ///< (pair index, key) of crossed pairs
  std::size_t tracked_build_;                                   ///< rebuild count the indices are of
};

}  // namespace jamrheo::protocol
