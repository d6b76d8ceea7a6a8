// Consumer of rlc::mujoco: the MJCF of the default leg is generated and the
// MuJoCo library links.
#include <rlc/mujoco/mujoco.hpp>

int main() {
  const std::string xml = rlc::make_leg_mjcf(rlc::LegParameters<double>::default_scenario());
  return (!xml.empty() && mj_version() > 0) ? 0 : 1;
}
