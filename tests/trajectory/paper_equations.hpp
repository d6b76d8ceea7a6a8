// The paper's eqs. (1) and (2), typed out term by term from the text — the
// independent oracle for the gait preset. Degrees, t in s.
#pragma once

#include <cmath>

namespace rlc::test {

// Eqs. (1) and (2) of the paper typed out term by term, in degrees, t in s.
inline double paper_knee_deg(double t) {
  const double w = 2.094;
  return 14.38 - 7.089 * std::cos(w * t) - 16.19 * std::sin(w * t) - 8.119 * std::cos(2 * w * t) +
         9.122 * std::sin(2 * w * t) + 4.434 * std::cos(3 * w * t) + 3.721 * std::sin(3 * w * t) +
         0.02693 * std::cos(4 * w * t) - 0.842 * std::sin(4 * w * t) +
         0.3988 * std::cos(5 * w * t) + 0.7564 * std::sin(5 * w * t) +
         0.4781 * std::cos(6 * w * t) - 0.146 * std::sin(6 * w * t) - 0.182 * std::cos(7 * w * t) +
         0.08417 * std::sin(7 * w * t) - 0.008469 * std::cos(8 * w * t) +
         0.06557 * std::sin(8 * w * t);
}

inline double paper_hip_deg(double t) {
  const double w = 2.094;
  return -5.081 - 13.95 * std::cos(w * t) - 4.602 * std::sin(w * t) - 1.944 * std::cos(2 * w * t) +
         3.305 * std::sin(2 * w * t) + 1.96 * std::cos(3 * w * t) + 0.5971 * std::sin(3 * w * t) -
         0.2532 * std::cos(4 * w * t) - 1.001 * std::sin(4 * w * t) -
         0.3967 * std::cos(5 * w * t) - 0.01045 * std::sin(5 * w * t) +
         0.1376 * std::cos(6 * w * t) + 0.04932 * std::sin(6 * w * t) -
         0.08074 * std::cos(7 * w * t) - 0.05228 * std::sin(7 * w * t) -
         0.2824 * std::cos(8 * w * t) - 0.02406 * std::sin(8 * w * t);
}

}  // namespace rlc::test
