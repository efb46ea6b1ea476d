#include "jamrheo/protocol/contact_events.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jamrheo::protocol {

ContactEventBook::ContactEventBook(integrate::Dynamics& dyn, std::int64_t max_pair_events, double recross_band)
    : dyn_(&dyn),
      max_pair_events_(max_pair_events),
      recross_band_(recross_band),
      tracked_build_(dyn.contacts().builds()) {}

bool ContactEventBook::cross(std::size_t k, bool make, double t, double gamma, const double* y, std::int64_t steps,
                             std::vector<ContactEvent>& log) {
  const auto& p = dyn_->contacts().pairs()[k];
  const auto kk = pair_key(p.i, p.j);
  const auto found = excursion_.find(kk);
  const double excursion = found == excursion_.end() ? std::numeric_limits<double>::quiet_NaN() : found->second;
  if (found == excursion_.end()) tracked_.emplace_back(k, kk);
  excursion_[kk] = 0.0;
  auto& h = history_[kk];
  if (h.count == 0 || t > 10.0 * h.window_start) {
    h.window_start = t;
    h.count = 0;
  }
  ++h.count;
  log.push_back(
      {t, gamma, p.i, p.j, make ? 1 : -1, dyn_->overlap_rate(k, t, y), h.count > 1 ? 1 : 0, excursion, steps});
  dyn_->contacts().set_mode(k, make);
  // With the smooth band a crossing back without leaving the band is the sign of a pair on the
  // switching surface, and the band is cheap: the pair is given up at once.
  const bool recrossed = recross_band_ > 0.0 && !std::isnan(excursion) && excursion <= recross_band_;
  if ((h.count > max_pair_events_ || recrossed) && !dyn_->contacts().sliding(k)) {
    dyn_->contacts().set_sliding(k);
    return true;
  }
  return false;
}

std::size_t ContactEventBook::track(double t, const double* y, double band, double gamma, std::int64_t steps,
                                    std::vector<ContactEvent>* log) {
  std::size_t back = 0;
  if (tracked_build_ != dyn_->contacts().builds()) {
    // The pairs were rebuilt: their indices changed.
    tracked_.clear();
    for (std::size_t k = 0; k < dyn_->contacts().pairs().size(); ++k) {
      const auto kk = pair_key(dyn_->contacts().pairs()[k].i, dyn_->contacts().pairs()[k].j);
      if (excursion_.count(kk) != 0) tracked_.emplace_back(k, kk);
    }
    tracked_build_ = dyn_->contacts().builds();
  }
  for (const auto& [k, kk] : tracked_) {
    double& e = excursion_[kk];
    const double d = std::abs(dyn_->overlap(k, t, y));
    e = std::max(e, d);
    if (band > 0.0 && dyn_->contacts().sliding(k) && d > band) {
      const bool was_in = dyn_->contacts().in(k);
      dyn_->reinstate(k, t, y);
      if (log && dyn_->contacts().in(k) != was_in) {
        const auto& p = dyn_->contacts().pairs()[k];
        log->push_back({t, gamma, p.i, p.j, was_in ? -1 : 1, dyn_->overlap_rate(k, t, y), 1, e, steps});
        e = d;  // since this entry the pair has been at |delta| = d
      }
      history_[kk].count = 0;
      ++back;
    }
  }
  return back;
}

std::size_t ContactEventBook::sweep(double t, double gamma, const double* y, std::int64_t steps,
                                    std::vector<ContactEvent>& log, std::int64_t& retired) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < dyn_->contacts().pairs().size(); ++k) {
    if (dyn_->contacts().sliding(k)) continue;
    const double g = dyn_->switching(k, t, y);
    const bool in = dyn_->contacts().modes()[k] != 0;
    if ((in && g < 0.0) || (!in && g > 0.0)) {
      if (cross(k, !in, t, gamma, y, steps, log)) ++retired;
      ++n;
    }
  }
  return n;
}

}  // namespace jamrheo::protocol
