#include "jamrheo/integrate/contact_set.hpp"

#include <stdexcept>

namespace jamrheo::integrate {

void ContactSet::set_mode(std::size_t k, bool in_contact) {
  mode_[k] = in_contact ? 1 : 0;
  ++version_;
}

void ContactSet::set_sliding(std::size_t k) {
  sliding_[k] = 1;
  ++version_;
}

void ContactSet::reinstate(std::size_t k, bool in_contact) {
  sliding_[k] = 0;
  mode_[k] = in_contact ? 1 : 0;
  ++version_;
}

std::vector<int> ContactSet::root_directions() const {
  std::vector<int> d(pairs_.size());
  for (std::size_t k = 0; k < pairs_.size(); ++k) d[k] = mode_[k] ? -1 : 1;
  return d;
}

void ContactSet::restore(std::vector<ReferencePair> pairs, std::vector<std::uint8_t> modes,
                         std::vector<std::uint8_t> sliding, Vec2Array u_build) {
  if (modes.size() != pairs.size() || sliding.size() != pairs.size())
    throw std::invalid_argument("ContactSet::restore: inconsistent sizes");
  pairs_ = std::move(pairs);
  mode_ = std::move(modes);
  sliding_ = std::move(sliding);
  u_build_ = std::move(u_build);
  ++version_;
}

}  // namespace jamrheo::integrate
