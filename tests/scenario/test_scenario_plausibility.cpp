// Physical plausibility of scenario values: each bound of
// Scenario::validate_plausibility is refused just outside (ScenarioError at
// the key's line, naming the key and the bound) and accepted on / just inside.
#include <gtest/gtest.h>

#include <rlc/scenario/toml.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace rlc;

const std::string kHead = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";

struct Bound {
  std::string table;  ///< "[table]\n" lines after the head ("" = [patient])
  std::string key;    ///< key = value line
  std::string key_path;
  std::string outside, inside;  ///< values
};

// Independent oracle for the gait bounds: T = 2π/(ω s) in [100 dt, 120 s], dt = 1 ms.
const double kOmegaMax = 2 * std::numbers::pi / (100 * 0.001);  // 62.83 rad/s
const double kOmegaMin = 2 * std::numbers::pi / 120.0;          // 0.0524 rad/s

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

const std::vector<Bound>& bounds() {
  static const std::vector<Bound> b = {
      {"", "gravity_m_s2", "patient.gravity_m_s2", "1e5", "30.0"},
      {"", "gravity_m_s2", "patient.gravity_m_s2", "30.03", "30.0"},
      {"", "gravity_m_s2", "patient.gravity_m_s2", "0.999", "1.0"},
      {"", "stiffness_nm_rad", "patient.stiffness_nm_rad[1]", "[5.0, 501.0]", "[500.0, 0.0]"},
      {"", "damping_nms_rad", "patient.damping_nms_rad[0]", "[51.0, 0.5]", "[50.0, 0.5]"},
      {"[trajectory]\npreset = \"paper\"\n", "omega_rad_s", "trajectory.omega_rad_s", "1e6",
       num(kOmegaMax * 0.999)},
      {"[trajectory]\npreset = \"paper\"\n", "omega_rad_s", "trajectory.omega_rad_s",
       num(kOmegaMax * 1.001), num(kOmegaMin * 1.001)},
      {"[trajectory]\npreset = \"paper\"\n", "omega_rad_s", "trajectory.omega_rad_s", "1e-9",
       num(kOmegaMin * 1.001)},
      {"[trajectory]\npreset = \"paper\"\n", "speed_factor", "trajectory.speed_factor", "1e-9",
       num(kOmegaMin / 2.094 * 1.001)},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "kp", "controller.rlc.kp[0]",
       "[1e308, 10.0]", "[10000.0, 10.0]"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "kp", "controller.rlc.kp[1]",
       "[10.0, 10010.0]", "[10.0, 10000.0]"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "ks", "controller.rlc.ks[1]",
       "[20.0, 10001.0]", "[20.0, 10000.0]"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "lambda", "controller.rlc.lambda[0]",
       "[1001.0, 1.0]", "[1000.0, 1.0]"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "theta", "controller.rlc.theta", "1e5",
       "10000.0"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "theta", "controller.rlc.theta",
       "10010.0", "10000.0"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "max_dt_s", "controller.rlc.max_dt_s",
       "1e9", "0.1"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "max_dt_s", "controller.rlc.max_dt_s",
       "0.1001", "0.1"},
      {"[controller]\ntype = \"rlc\"\n[controller.rlc]\n", "tau_max_nm",
       "controller.rlc.tau_max_nm[0]", "[1001.0, 40.0]", "[inf, 40.0]"},
      {"[controller]\ntype = \"rlc\"\n[controller.pd]\ngains = \"explicit\"\nkd = [20.0, 20.0]\n",
       "kp", "controller.pd.kp[0]", "[1e308, 10.0]", "[10000.0, 10.0]"},
      {"[disturbance]\ntype = \"step\"\n[disturbance.step]\n", "amplitude_nm",
       "disturbance.step.amplitude_nm[0]", "[1e308, 0.0]", "[500.0, -500.0]"},
      {"[disturbance]\ntype = \"step\"\n[disturbance.step]\n", "amplitude_nm",
       "disturbance.step.amplitude_nm[0]", "[500.5, 0.0]", "[500.0, -500.0]"},
      {"[disturbance]\ntype = \"step\"\n[disturbance.step]\n", "amplitude_nm",
       "disturbance.step.amplitude_nm[1]", "[5.0, -500.5]", "[5.0, -500.0]"},
      {"[disturbance]\ntype = \"step\"\n[disturbance.noise]\n", "position_sigma_rad",
       "disturbance.noise.position_sigma_rad[0]", "[1e308, 0.0]", "[0.5, 0.0]"},
      {"[disturbance]\ntype = \"step\"\n[disturbance.noise]\n", "position_sigma_rad",
       "disturbance.noise.position_sigma_rad[0]", "[0.5005, 0.0]", "[0.5, 0.0]"},
      {"[disturbance]\ntype = \"step\"\n[disturbance.noise]\n", "velocity_sigma_rad_s",
       "disturbance.noise.velocity_sigma_rad_s[1]", "[0.0, 10.5]", "[0.0, 10.0]"},
      {"[ropes]\ngeometry = \"default\"\n", "tension_max_n", "ropes.tension_max_n[0]", "1e5",
       "10000.0"},
      {"[ropes]\ngeometry = \"default\"\n", "tension_max_n", "ropes.tension_max_n[0]", "10010.0",
       "10000.0"},
      {"[safety]\n", "max_velocity_rad_s", "safety.max_velocity_rad_s[0]", "[51.0, 6.0]",
       "[50.0, 6.0]"},
      {"[loop]\n", "max_speed_factor", "loop.max_speed_factor", "10.5", "10.0"},
      {"[simulation]\n", "dt_s", "simulation.dt_s", "0.000009", "0.00001"},
      {"[simulation]\n", "cycles", "simulation.cycles", "100001", "100000"},
      {"[transport]\nkind = \"stub\"\n[transport.s7]\ncommand_db = 100\n", "feedback_db",
       "transport.s7.feedback_db", "100", "99"},
  };
  return b;
}

std::string file_with(const Bound& b, const std::string& value) {
  return kHead + b.table + b.key + " = " + value + "\n";
}

TEST(ScenarioPlausibility, EachBoundRefusedJustOutsideAtItsKey) {
  for (const auto& b : bounds()) {
    const std::string text = file_with(b, b.outside);
    SCOPED_TRACE(text);
    try {
      (void)parse_scenario(text, "p.toml");
      ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.key_path(), b.key_path) << e.what();
      // Located at the key's line (the last line of the file).
      EXPECT_EQ(e.line(), static_cast<int>(std::count(text.begin(), text.end(), '\n'))) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("p.toml:", 0), 0u) << e.what();
      EXPECT_TRUE(std::string(e.what()).find("must ") != std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioPlausibility, EachBoundAcceptsItsEdgeInside) {
  for (const auto& b : bounds()) {
    const std::string text = file_with(b, b.inside);
    SCOPED_TRACE(text);
    EXPECT_NO_THROW((void)parse_scenario(text, "p.toml"));
  }
}

TEST(ScenarioPlausibility, GaitPeriodBoundFollowsTheControlPeriod) {
  // With dt = 2 ms the fastest gait is half as fast: ω = 0.9 · 2π/(100 · 0.002) is
  // accepted at dt = 1 ms but refused at 2 ms (here only omega and dt change).
  const double omega = 0.9 * kOmegaMax;
  const std::string base = kHead + "[trajectory]\npreset = \"paper\"\nomega_rad_s = " + num(omega) +
                           "\n[simulation]\ndt_s = ";
  EXPECT_NO_THROW((void)parse_scenario(base + "0.001\n", "p.toml"));
  EXPECT_THROW((void)parse_scenario(base + "0.002\n", "p.toml"), ScenarioError);
}

TEST(ScenarioPlausibility, ShippedScenariosArePlausible) {
  EXPECT_NO_THROW(Scenario::builtin_default().validate());
  EXPECT_NO_THROW(Scenario::paper_table2().validate());
}

}  // namespace
