// Built against the installed package: proves that find_package(rlc) and the
// umbrella header work outside this source tree.
#include <rlc/rlc.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const auto gait = rlc::presets::paper_gait<double>();
  const auto point = gait.evaluate(0.0);
  const rlc::PeriodicHatBasis<double, 20> basis;
  const auto active = basis.active(0.25);
  const double sum = active.weight[0] + active.weight[1];
  std::printf("hip %.6f rad, knee %.6f rad, hat sum %.3f\n", point.position[0], point.position[1],
              sum);
  return (std::isfinite(point.position[0]) && std::abs(sum - 1.0) < 1e-12) ? 0 : 1;
}
