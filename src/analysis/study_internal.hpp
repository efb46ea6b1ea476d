#pragma once
// What the study analysis (study_analysis.cpp) and its exponents (exponents.cpp) share.
#include <cstdio>
#include <limits>
#include <string>

#include "jamrheo/analysis/study_analysis.hpp"

namespace jamrheo::analysis::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The harmonic contact law (alpha = 2), whose exponents the paper's Table and figures give first.
inline bool harmonic(const ConditionData& c) { return c.alpha == 2.0; }

/// x in %g with `digits` significant digits.
inline std::string fmt_g(double x, int digits = 6) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

}  // namespace jamrheo::analysis::detail
