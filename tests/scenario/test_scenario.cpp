// Scenario files: the shipped files load and resolve to the library's own
// default objects, every scenario round-trips bit-exactly, each section builds
// the library struct a hand formula predicts.
#include "compare.hpp"

#include <gtest/gtest.h>

#include <rlc/control/computed_torque_controller.hpp>
#include <rlc/scenario/toml.hpp>

#include "alloc_counter.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

namespace {

using namespace rlc;
using rlc::test::same;
const std::filesystem::path kDir = RLC_SCENARIO_DIR;

/// A scenario with every variant away from its default and awkward doubles.
Scenario kitchen_sink() {
  Scenario s = Scenario::builtin_default();
  s.description = "every variant \"non-default\"\twith escapes \\ and ünïcode";
  s.patient.height_m = 1.6180339887498949;
  s.patient.mass_kg = 57.5;
  s.patient.thigh.mass_kg = 6.1;
  s.patient.shank.com_m = 0.1 + 0.2;  // 0.30000000000000004
  s.patient.gravity_m_s2 = 9.80665;
  s.patient.stiffness_nm_rad << 4.9e-3, 0.0;
  s.patient.neutral_angle_rad << -0.0, 1e-300;
  s.patient.damping_nms_rad << 1.0 / 3.0, 2.0 / 7.0;
  s.patient.end_of_range.enabled = true;
  s.patient.end_of_range.lower_gain_nm << 1.5, 0.25;
  s.trajectory.source = TrajectorySource::kCoefficients;
  s.trajectory.hip_deg = FourierSeries<double, kScenarioHarmonics>{};
  s.trajectory.hip_deg.a0 = -3.25;
  s.trajectory.hip_deg.a[0] = 12.5;
  s.trajectory.hip_deg.b[1] = -4.0 / 3.0;
  s.trajectory.knee_deg = presets::paper_knee_deg<double>();
  s.trajectory.knee_deg.b[7] = 5e-324;  // smallest subnormal
  s.trajectory.omega_rad_s = 1.9;
  s.trajectory.speed_factor = 0.75;
  s.controller.type = "pd";
  s.controller.rlc = presets::paper_table2<double, 2>();  // +inf bounds
  s.controller.rlc.basis_size = 4;
  s.controller.rlc.theta_per_function = {1.0, 2.5, 0.0, 1e6};
  s.controller.rlc.robust = RobustTerm::kSign;
  s.controller.rlc.l_max << 3.0, std::numeric_limits<double>::infinity(), 1.0, 0.5;
  s.controller.rlc.l_initial << 0.5, 1e10, 0.0, 0.125;
  s.controller.rlc.guidance = 0.9;
  s.controller.rlc.freeze_learning_on_saturation = false;
  s.controller.rlc.learning_lead_s = 0.0125;
  s.controller.pd_source = PdGainSource::kExplicit;
  s.controller.pd.kp << 31.0, 29.5;
  s.controller.pd.kd << 19.0, 21.0;
  s.controller.pd.tau_max_nm << 55.0, std::numeric_limits<double>::infinity();
  s.disturbance.type = DisturbanceType::kSmooth;
  s.disturbance.smooth.offset_nm << 3.0, -1.5;
  s.disturbance.smooth.cos_nm.setZero();
  s.disturbance.smooth.sin_nm.setZero();
  s.disturbance.smooth.cos_nm(0, 0) = 1.25;
  s.disturbance.smooth.sin_nm(1, 2) = -0.7;
  s.disturbance.noise.position_sigma_rad << 1e-4, 2e-4;
  s.disturbance.noise.velocity_sigma_rad_s << 1e-3, 0.0;
  s.disturbance.noise.seed = 1234567890123ULL;
  s.ropes.geometry = RopeGeometrySource::kExplicit;
  const auto leg = s.leg_parameters();
  s.ropes.ropes =
      RopeGeometry<double, 6>::default_for(leg.thigh.length_m, leg.shank.length_m, 0.9).ropes;
  s.ropes.ropes[1].anchor_m.x() += 0.01;
  s.ropes.min_rope_length_m = 0.02;
  s.ropes.tension.min_n << 10, 11, 12, 13, 14, 15;
  s.ropes.tension.max_n.setConstant(380.0);
  s.safety.position_limits.lower_rad << -0.6, -0.05;
  s.safety.position_margin_rad << 0.03, 0.02;
  s.safety.max_velocity_rad_s << 3.5, 5.5;
  s.safety.max_torque_nm << 55.0, 35.0;
  s.safety.max_stale_s = 0;
  s.safety.max_infeasible_periods = 100;
  s.safety.check_plc_status = false;
  s.loop.max_speed_factor = 1.5;
  s.loop.max_speed_change_per_s = 0.0125;
  s.loop.io_timeout_us = 750;
  s.loop.max_sequence_lag = 1;
  s.loop.safe_on_infeasible = true;
  s.loop.prediction_horizon_s = 0.0085;
  s.loop.plc_cycle_s = 0.004;
  s.session.ramp_s = 2.5;
  s.session.guidance = 0.75;
  s.session.max_late_s = 0.0125;
  s.session.late_fraction = 0.25;
  s.session.io_periods = 1.5;
  s.transport.kind = TransportKind::kPlc;
  s.transport.s7.client.host = "192.168.0.10";
  s.transport.s7.client.port = 1102;
  s.transport.s7.client.rack = 1;
  s.transport.s7.client.slot = 2;
  s.transport.s7.client.connection_type = s7::ConnectionType::kOP;
  s.transport.s7.client.local_tsap = 0x1000;
  s.transport.s7.client.requested_pdu = 960;
  s.transport.s7.client.connect_timeout = std::chrono::milliseconds(1500);
  s.transport.s7.client.stale_reply_timeout = std::chrono::milliseconds(250);
  s.transport.s7.client.auto_reconnect = false;
  s.transport.s7.client.reconnect_interval = std::chrono::milliseconds(0);
  s.transport.s7.command_db = 7;
  s.transport.s7.command_offset = 64;
  s.transport.s7.feedback_db = 8;
  s.transport.s7.feedback_offset = 2;
  s.simulation.dt_s = 0.0005;
  s.simulation.cycles = 3;
  s.simulation.output_dir = "runs/kitchen sink";
  s.validate();
  return s;
}

/// Resolved → TOML → parsed must equal the original in every bit, and the
/// text must be a fixed point of the round trip.
void expect_round_trip(const Scenario& s, const std::string& name) {
  const std::string text = to_toml(s);
  const Scenario back = parse_scenario(text, name);
  same(s, back, name);
  EXPECT_EQ(to_toml(back), text) << name;
}

TEST(ScenarioFiles, EveryShippedScenarioLoadsAndRoundTrips) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const Scenario s = load_scenario(entry.path());
    EXPECT_FALSE(s.description.empty());
    expect_round_trip(s, entry.path().filename().string());
  }
  EXPECT_GE(files, 2);
}

constexpr const char* kRegenerate =
    "after a change of a library default, regenerate the shipped files: cmake --build <build> "
    "--target write_builtin_scenarios && <build>/tests/scenario/write_builtin_scenarios "
    "examples/scenarios";

TEST(ScenarioFiles, DefaultTomlResolvesToTheLibraryDefaults) {
  SCOPED_TRACE(kRegenerate);
  const Scenario s = load_scenario(kDir / "default.toml");
  // Every object against the library's own constructors and presets.
  const auto leg = LegParameters<double>::from_anthropometry(1.75, 70.0);
  same(s.leg_parameters(), leg, "leg");
  // The controllers' |e_f| guard follows safety.max_tracking_error_rad (15° on both joints).
  auto rlc = presets::tuned_default<double>();
  rlc.max_tracking_error_rad = deg_to_rad(15.0);
  same(s.rlc_gains(), rlc, "rlc");
  same(s.pd_gains(), pd_gains_matching(rlc), "pd");
  EXPECT_EQ(s.controller.type, "rlc");
  const auto gait = presets::paper_gait<double>();
  const auto traj = s.joint_trajectory();
  same(traj.omega_rad_s(), gait.omega_rad_s(), "omega");
  for (int i = 0; i < 2; ++i) same(traj.joint(i), gait.joint(i), "joint" + std::to_string(i));
  const PeriodicStepDisturbance<double> step;
  const auto d = s.disturbance_model();
  ASSERT_EQ(d.type(), DisturbanceType::kStep);
  same(d.step().parameters().amplitude_nm, step.parameters().amplitude_nm, "step.amplitude");
  same(d.step().parameters().duty_fraction, step.parameters().duty_fraction, "step.duty");
  same(d.step().parameters().start_phase, step.parameters().start_phase, "step.start");
  for (int k = 0; k <= 1000; ++k)
    same(d(k / 1000.0), step(k / 1000.0), "D(" + std::to_string(k) + "/1000)");
  EXPECT_FALSE(s.measurement_noise().enabled());
  const SimulationSettings<double> sim;
  const auto settings = s.simulation_settings();
  same(settings.dt_s, sim.dt_s, "dt_s");
  same(settings.cycles, sim.cycles, "cycles");
  same(settings.speed_factor, sim.speed_factor, "speed_factor");
  EXPECT_EQ(s.simulation.output_dir, "out");
  same(s.rope_geometry(),
       RopeGeometry<double, 6>::default_for(leg.thigh.length_m, leg.shank.length_m, 0.530 * 1.75),
       "ropes");
  TensionLimits<double, 6> tension;  // [10, 400] N about the documented T_ref = 50 N (README)
  tension.reference_n = Eigen::Matrix<double, 6, 1>::Constant(50.0);
  same(s.tension_limits(), tension, "tension");
  EXPECT_EQ(s.transport.kind, TransportKind::kStub);
  same(s.s7_transport_config(), S7TransportConfig{}, "s7");
  auto supervisor = presets::leg_supervisor<double>();
  supervisor.tension = tension;  // the scenario's ropes are the supervisor's tension bounds
  same(s.supervisor_config(), supervisor, "supervisor");
  ControlLoopConfig<double> loop;
  loop.tension_limits = tension;  // the loop's bounds are the scenario's ropes too
  same(s.control_loop_config(), loop, "loop");
  // And the whole scenario equals the built-in one.
  same(s, Scenario::builtin_default(), "default.toml");
}

TEST(ScenarioFiles, BilateralTomlIsTheBuiltinHemipareticPatient) {
  SCOPED_TRACE(kRegenerate);
  const Scenario s = load_scenario(kDir / "bilateral.toml");
  ASSERT_TRUE(s.is_bilateral());
  EXPECT_EQ(s.disturbance_scale(LegSide::kLeft), 3.0);
  EXPECT_EQ(s.disturbance_scale(LegSide::kRight), 1.0);
  EXPECT_EQ(s.bilateral.right_phase_offset, 0.5);
  // The right leg is the one-leg default patient.
  same(s.leg_scenario(LegSide::kRight).leg_parameters(),
       Scenario::builtin_default().leg_parameters(), "right leg");
  same(s, Scenario::builtin_bilateral(), "bilateral.toml");
}

TEST(ScenarioFiles, PaperTable2TomlHasTheTable2GainsExactly) {
  SCOPED_TRACE(kRegenerate);
  const Scenario s = load_scenario(kDir / "paper_table2.toml");
  const auto g = s.rlc_gains();
  auto table2 = presets::paper_table2<double, 2>();
  table2.max_tracking_error_rad = deg_to_rad(15.0);  // from [safety], not a gain of Table 2
  same(g, table2, "rlc");
  // Table 2 itself, by hand: Λ = 1, K_p = 10, K_s = 20, N = 20, ψ = 2e-7, Θ = 5, sgn, no bounds.
  EXPECT_EQ(g.lambda, Eigen::Vector2d(1, 1));
  EXPECT_EQ(g.kp, Eigen::Vector2d(10, 10));
  EXPECT_EQ(g.ks, Eigen::Vector2d(20, 20));
  EXPECT_EQ(g.basis_size, 20);
  EXPECT_EQ(g.psi, 2e-7);
  EXPECT_EQ(g.theta, 5.0);
  EXPECT_EQ(g.robust, RobustTerm::kSign);
  EXPECT_TRUE(std::isinf(g.k_max_nm[0]) && std::isinf(g.l_max[3]) && std::isinf(g.tau_max_nm[1]));
  // Matched PD of Table 2: K_p' = K_p + K_s Λ = 30, K_d = K_s = 20.
  EXPECT_EQ(s.pd_gains().kp, Eigen::Vector2d(30, 30));
  EXPECT_EQ(s.pd_gains().kd, Eigen::Vector2d(20, 20));
  same(s, Scenario::paper_table2(), "paper_table2.toml");
}

TEST(ScenarioRoundTrip, BuiltinsAndEveryVariantAreBitExact) {
  expect_round_trip(Scenario::builtin_default(), "builtin_default");
  expect_round_trip(Scenario::paper_table2(), "paper_table2");
  expect_round_trip(kitchen_sink(), "kitchen_sink");
  Scenario none = Scenario::builtin_default();
  none.disturbance.type = DisturbanceType::kNone;
  none.patient.shank.inertia_com_kgm2 = 0.05;
  none.ropes.hip_height_m = 0.95;
  none.ropes.tension.min_n[5] = 0.0;
  expect_round_trip(none, "none");
}

TEST(ScenarioRoundTrip, RandomDoublesReadBackBitExactly) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::uint64_t> bits;
  Scenario s = Scenario::builtin_default();
  s.trajectory.source = TrajectorySource::kCoefficients;
  // Wide (finite) safety limits so that any finite gait is accepted.
  s.safety.position_limits.lower_rad.setConstant(-1e300);
  s.safety.position_limits.upper_rad.setConstant(1e300);
  for (int trial = 0; trial < 40; ++trial) {
    // Random finite bit patterns of moderate magnitude for the 17 coefficients of the hip.
    auto& f = s.trajectory.hip_deg;
    const auto draw = [&] {
      for (;;) {
        const double v = std::bit_cast<double>(bits(rng));
        if (std::isfinite(v) && std::abs(v) < 1e250) return v;
      }
    };
    f.a0 = draw();
    for (int k = 0; k < kScenarioHarmonics; ++k) f.a[k] = draw(), f.b[k] = draw();
    s.patient.neutral_angle_rad << draw(), draw();
    const Scenario back = parse_scenario(to_toml(s), "random");
    same(back.trajectory.hip_deg, f, "hip_deg");
    same(back.patient.neutral_angle_rad, s.patient.neutral_angle_rad, "neutral");
  }
}

TEST(ScenarioParse, MinimalFileTakesTheBuiltinDefaults) {
  const Scenario s = parse_scenario(
      "format_version = 1\n[patient]\nheight_m = 1.8\nmass_kg = 80  # an integer is a number\n",
      "minimal.toml");
  Scenario expected = Scenario::builtin_default();
  expected.description.clear();
  expected.patient.height_m = 1.8;
  expected.patient.mass_kg = 80.0;
  same(s, expected, "minimal");
  // Winter's fractions by hand (docs/anthropometry.md): thigh 0.245 H, 0.100 M.
  const auto leg = s.leg_parameters();
  EXPECT_DOUBLE_EQ(leg.thigh.length_m, 0.245 * 1.8);
  EXPECT_DOUBLE_EQ(leg.thigh.mass_kg, 0.100 * 80.0);
  EXPECT_DOUBLE_EQ(leg.shank.mass_kg, 0.061 * 80.0);
  // Default rope layout at the hip height 0.530 H.
  EXPECT_DOUBLE_EQ(s.hip_height_m(), 0.530 * 1.8);
}

TEST(ScenarioParse, PresetBaseThenOverrides) {
  const Scenario s = parse_scenario(R"(
format_version = 1
[patient]
height_m = 1.75
mass_kg = 70
[controller]
type = "rlc"
[controller.rlc]
preset = "paper_table2"
theta = 7.5
)",
                                    "preset.toml");
  RlcGains<double, 2> g = presets::paper_table2<double, 2>();
  g.theta = 7.5;
  g.max_tracking_error_rad = deg_to_rad(15.0);  // the guard follows [safety] (15° default)
  same(s.rlc_gains(), g, "rlc");
}

// One home for the tracking-error limit: [safety] per joint; every controller's
// |e_f| guard is its largest value, so the supervisor's per-joint check is never
// pre-empted by the guard, and the old controller keys are refused by name.
TEST(ScenarioParse, TrackingErrorLimitHasOneHome) {
  const std::string head = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";
  const std::string safety = "[safety]\nmax_tracking_error_rad = [0.125, 0.375]\n";
  for (const char* pd : {"gains = \"matched\"\n",
                         "gains = \"explicit\"\nkp = [30.0, 30.0]\n"
                         "kd = [20.0, 20.0]\n"}) {
    SCOPED_TRACE(pd);
    const Scenario s =
        parse_scenario(head + "[controller]\ntype = \"pd\"\n[controller.pd]\n" + pd + safety);
    EXPECT_EQ(s.supervisor_config().max_tracking_error_rad, Eigen::Vector2d(0.125, 0.375));
    EXPECT_EQ(s.tracking_error_guard_rad(), 0.375);
    EXPECT_EQ(s.rlc_gains().max_tracking_error_rad, 0.375);
    EXPECT_EQ(s.pd_gains().max_tracking_error_rad, 0.375);
    EXPECT_EQ(computed_torque_gains_matching(s.rlc_gains()).max_tracking_error_rad, 0.375);
  }
  const std::string type = "[controller]\ntype = \"rlc\"\n";
  for (const std::string& table : {type + "[controller.rlc]\n",
                                   type + "[controller.pd]\ngains = \"explicit\"\n"
                                          "kp = [30.0, 30.0]\nkd = [20.0, 20.0]\n",
                                   type + "[controller.pd]\ngains = \"matched\"\n"}) {
    SCOPED_TRACE(table);
    try {
      (void)parse_scenario(head + table + "max_tracking_error_rad = 0.5\n");
      ADD_FAILURE() << "the old key was accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.key_path()).find("max_tracking_error_rad"), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("moved to safety.max_tracking_error_rad"),
                std::string::npos)
          << e.what();
    }
  }
}

// The [safety] windows are set in seconds: the supervisor counts the whole
// periods within each, so a change of period keeps its time. Values on and
// just off a whole number of periods; a window under one period refused
// naming its key (at 10 ms the 1 kHz defaults would bridge nothing); out of
// range and the old counts refused by name.
TEST(ScenarioParse, SafetyWindowsAreTheWholePeriodsWithinTheirTime) {
  const std::string head = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";
  // dt and the three windows (stale, hold, write failures), in seconds.
  const auto parse = [&](double dt, double stale, double hold, double write) {
    return parse_scenario(
        head + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nlearning_lead_s = " +
        std::to_string(0.8 * dt) + "\n[simulation]\ndt_s = " + std::to_string(dt) +
        "\n[safety]\nmax_stale_s = " + std::to_string(stale) +
        "\nhold_last_command_s = " + std::to_string(hold) +
        "\nmax_write_failure_s = " + std::to_string(write) + "\n[session]\nmax_late_s = 0.0\n");
  };
  const auto defaults = Scenario::builtin_default().supervisor_config();
  EXPECT_EQ(defaults.max_stale_periods, 2);
  EXPECT_EQ(defaults.max_write_failures, 2);
  for (const auto& [dt, window, periods] : {std::tuple{0.001, 0.002, 2},
                                            {0.001, 0.001999, 1},
                                            {0.01, 0.02, 2},
                                            {0.01, 0.03, 3},
                                            {0.01, 0.0299, 2},
                                            {0.01, 0.015, 1},
                                            {0.01, 0.01, 1},
                                            {0.002, 0.1, 50},
                                            {0.005, 0.0, 0}}) {
    const auto stale = parse(dt, window, 0, 0).supervisor_config();
    EXPECT_EQ(stale.max_stale_periods, periods) << dt << " " << window;
    const auto write = parse(dt, 0, 0, window).supervisor_config();
    EXPECT_EQ(write.max_write_failures, periods) << dt << " " << window;
  }
  // Under one period: refused, whichever window, naming it.
  for (const double under : {0.0099, 1e-6}) {
    const std::array<std::pair<const char*, std::array<double, 3>>, 3> cases = {{
        {"safety.max_stale_s", {under, 0, 0}},
        {"safety.hold_last_command_s", {0.02, under, 0}},
        {"safety.max_write_failure_s", {0, 0, under}},
    }};
    for (const auto& [key, w] : cases) {
      try {
        (void)parse(0.01, w[0], w[1], w[2]);
        ADD_FAILURE() << key << " = " << under << " was accepted at dt 0.01";
      } catch (const ConfigError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(key), std::string::npos) << what;
        EXPECT_NE(what.find("shorter than one period (simulation.dt_s = 0.01 s)"),
                  std::string::npos)
            << what;
      }
    }
  }
  for (const char* key : {"max_stale_s", "max_write_failure_s"})
    for (const char* bad : {"-0.001", "nan", "61.0"}) {
      try {
        (void)parse_scenario(head + "[safety]\n" + key + " = " + std::string(bad) + "\n");
        ADD_FAILURE() << key << " = " << bad << " was accepted";
      } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(std::string("safety.") + key), std::string::npos)
            << e.what();
      }
    }
  for (const auto& [old_key, moved] :
       {std::pair{"max_stale_periods = 2", "moved to safety.max_stale_s"},
        {"max_write_failures = 2", "moved to safety.max_write_failure_s"}}) {
    try {
      (void)parse_scenario(head + "[safety]\n" + old_key + "\n");
      ADD_FAILURE() << old_key << " was accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(moved), std::string::npos) << e.what();
    }
  }
}

// Above a 5 ms period the RLC's D-hat must be read 0.7..1.2 periods ahead
// (measured: the learned profile drifts outside that window): on and just off
// both ends, the 5 ms edge itself, and no learning (theta 0) free of it.
TEST(ScenarioParse, LearningLeadAboveFiveMillisecondsLiesInItsWindow) {
  const std::string head = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";
  const auto parse = [&](double dt, double lead, double theta = 40) {
    return parse_scenario(head +
                          "[controller]\ntype = \"rlc\"\n[controller.rlc]\nlearning_lead_s = " +
                          std::to_string(lead) + "\ntheta = " + std::to_string(theta) +
                          "\n[simulation]\ndt_s = " + std::to_string(dt) +
                          "\n[safety]\nmax_stale_s = 0.0\nhold_last_command_s = 0.0\n"
                          "max_write_failure_s = 0.0\n[session]\nmax_late_s = 0.0\n");
  };
  for (const auto& [dt, lead] :
       {std::pair{0.005, 0.0}, {0.01, 0.007}, {0.01, 0.012}, {0.0075, 0.00525}, {0.0075, 0.009}})
    EXPECT_NO_THROW((void)parse(dt, lead)) << dt << " " << lead;
  EXPECT_NO_THROW((void)parse(0.01, 0.0, 0.0)) << "no learning, no lead needed";
  for (const auto& [dt, lead] :
       {std::pair{0.0051, 0.0}, {0.01, 0.00699}, {0.01, 0.01201}, {0.01, 0.005}, {0.01, 0.015}}) {
    try {
      (void)parse(dt, lead);
      ADD_FAILURE() << dt << " " << lead << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("controller.rlc.learning_lead_s"), std::string::npos)
          << e.what();
    }
  }
}

// Timed commands need a horizon (the delay from a sample to its command).
TEST(ScenarioParse, TimedCommandsNeedAPredictionHorizon) {
  const std::string head = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";
  try {
    (void)parse_scenario(head + "[loop]\ntimed_commands = true\n");
    ADD_FAILURE() << "timed commands without a horizon were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("loop.timed_commands"), std::string::npos) << e.what();
  }
  const Scenario s =
      parse_scenario(head + "[loop]\ntimed_commands = true\nprediction_horizon_s = 0.005\n");
  EXPECT_TRUE(s.predictor_config().timed_commands);
  EXPECT_DOUBLE_EQ(s.predictor_config().period_s, s.simulation.dt_s);
}

TEST(ScenarioParse, SegmentOverridesReplaceOnlyTheirField) {
  const Scenario s = parse_scenario(R"(
format_version = 1
[patient]
height_m = 1.70
mass_kg = 60.0
[patient.thigh]
mass_kg = 7.0
[patient.shank]
length_m = 0.40
inertia_com_kgm2 = 0.06
)",
                                    "overrides.toml");
  const auto leg = s.leg_parameters();
  EXPECT_EQ(leg.thigh.mass_kg, 7.0);
  EXPECT_DOUBLE_EQ(leg.thigh.length_m, 0.245 * 1.70);
  EXPECT_DOUBLE_EQ(leg.thigh.com_m, 0.433 * 0.245 * 1.70);
  EXPECT_EQ(leg.shank.length_m, 0.40);
  EXPECT_EQ(leg.shank.inertia_com_kgm2, 0.06);
  EXPECT_DOUBLE_EQ(leg.shank.mass_kg, 0.061 * 60.0);
  // The ropes follow the overridden shank length.
  EXPECT_EQ(s.rope_geometry().shank_length_m, 0.40);
}

TEST(ScenarioParse, CustomTrajectoryMatchesTheSeriesByHand) {
  const Scenario s = parse_scenario(R"(
format_version = 1
[patient]
height_m = 1.75
mass_kg = 70
[trajectory]
preset = "custom"
omega_rad_s = 2.0
[trajectory.hip]
a0_deg = 10.0
a_deg = [20.0, 0.0, 5.0]
b_deg = [-8.0]
[trajectory.knee]
a0_deg = 30
a_deg = []
b_deg = [0.0, 12.0]
)",
                                    "custom.toml");
  const auto traj = s.joint_trajectory();
  const double deg = std::numbers::pi / 180.0;
  for (double t = 0.0; t < 4.0; t += 0.137) {
    const double w = 2.0 * t;
    const double hip = (10 + 20 * std::cos(w) + 5 * std::cos(3 * w) - 8 * std::sin(w)) * deg;
    const double knee = (30 + 12 * std::sin(2 * w)) * deg;
    const double dhip = (-20 * std::sin(w) - 15 * std::sin(3 * w) - 8 * std::cos(w)) * 2.0 * deg;
    const auto p = traj.evaluate(t);
    EXPECT_NEAR(p.position[0], hip, 1e-13);
    EXPECT_NEAR(p.position[1], knee, 1e-13);
    EXPECT_NEAR(p.velocity[0], dhip, 1e-12);
  }
}

TEST(ScenarioParse, SmoothDisturbanceMatchesTheSeriesByHand) {
  const Scenario s = parse_scenario(R"(
format_version = 1
[patient]
height_m = 1.75
mass_kg = 70
[disturbance]
type = "smooth"
[disturbance.smooth]
offset_nm = [3.0, -1.5]
cos_nm = [[1.0, 0.5], [0.0]]
sin_nm = [[], [0.0, 0.0, -2.0]]
)",
                                    "smooth.toml");
  const auto d = s.disturbance_model();
  for (double phi = -0.5; phi < 2.0; phi += 0.0371) {
    const double x = 2 * std::numbers::pi * phi;
    const auto v = d(phi);
    EXPECT_NEAR(v[0], 3.0 + std::cos(x) + 0.5 * std::cos(2 * x), 1e-12);
    EXPECT_NEAR(v[1], -1.5 - 2.0 * std::sin(3 * x), 1e-12);
  }
}

TEST(ScenarioParse, NoneDisturbanceIsZeroAndNoiseIsOnWhenASigmaIs) {
  const Scenario s = parse_scenario(R"(
format_version = 1
[patient]
height_m = 1.75
mass_kg = 70
[disturbance]
type = "none"
[disturbance.noise]
position_sigma_rad = [0.001, 0]
seed = 9
)",
                                    "none.toml");
  const auto d = s.disturbance_model();
  for (double phi = 0; phi < 1; phi += 0.1) EXPECT_EQ(d(phi), Eigen::Vector2d::Zero());
  auto noise = s.measurement_noise();
  EXPECT_TRUE(noise.enabled());
  EXPECT_EQ(noise.parameters().seed, 9u);
}

TEST(ScenarioParse, ExplicitRopesAndPlcTransport) {
  const auto leg = LegParameters<double>::from_anthropometry(1.75, 70.0);
  const auto g = RopeGeometry<double, 6>::default_for(leg.thigh.length_m, leg.shank.length_m, 0.93);
  std::string text =
      "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70\n"
      "[ropes]\ngeometry = \"explicit\"\ntension_max_n = [400, 400, 390, 400, 400, 300]\n";
  for (const auto& r : g.ropes)
    text += "[[ropes.rope]]\nanchor_m = [" + std::to_string(r.anchor_m.x()) + ", " +
            std::to_string(r.anchor_m.y()) + "]\nsegment = \"" +
            (r.segment == LegSegment::kThigh ? "thigh" : "shank") +
            "\"\nalong_m = " + std::to_string(r.along_m) +
            "\nacross_m = " + std::to_string(r.across_m) + "\n";
  text += "[transport]\nkind = \"plc\"\n[transport.s7]\nhost = \"10.0.0.2\"\nrack = 0\nslot = 2\n";
  const Scenario s = parse_scenario(text, "explicit.toml");
  const auto geo = s.rope_geometry();
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(geo.ropes[i].anchor_m.x(), g.ropes[i].anchor_m.x(), 1e-6);
    EXPECT_NEAR(geo.ropes[i].along_m, g.ropes[i].along_m, 1e-6);
    EXPECT_EQ(geo.ropes[i].segment, g.ropes[i].segment);
  }
  EXPECT_EQ(s.tension_limits().max_n[2], 390.0);
  EXPECT_EQ(s.tension_limits().min_n, (Eigen::Matrix<double, 6, 1>::Constant(10.0)));
  EXPECT_EQ(s.transport.kind, TransportKind::kPlc);
  EXPECT_EQ(s.s7_transport_config().client.host, "10.0.0.2");
  EXPECT_EQ(s.s7_transport_config().client.slot, 2);
  EXPECT_EQ(s.s7_transport_config().client.port, 102);  // default kept
}

TEST(ScenarioValidate, InCodeErrorsNameTheScenarioKeyPath) {
  const auto message = [](auto edit) {
    Scenario s = Scenario::builtin_default();
    edit(s);
    try {
      s.validate();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([](Scenario& s) { s.controller.rlc.kp[1] = -1; }).find("controller.rlc.kp[1]"),
            std::string::npos);
  EXPECT_NE(message([](Scenario& s) { s.patient.mass_kg = 500; }).find("patient.mass_kg"),
            std::string::npos);
  EXPECT_NE(
      message([](Scenario& s) { s.ropes.tension.min_n[3] = -1; }).find("ropes.tension_min_n[3]"),
      std::string::npos);
  EXPECT_NE(message([](Scenario& s) {
              s.disturbance.step.duty_fraction = 2;
            }).find("disturbance.step.duty_fraction"),
            std::string::npos);
  EXPECT_NE(message([](Scenario& s) { s.ropes.hip_height_m = 2.5; }).find("ropes.hip_height_m"),
            std::string::npos);
  EXPECT_EQ(message([](Scenario&) {}), "no error");
}

TEST(ScenarioFiles, MissingFileIsAScenarioError) {
  try {
    (void)load_scenario(kDir / "does_not_exist.toml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.toml"), std::string::npos);
    EXPECT_EQ(e.line(), 0);
  }
}

TEST(ScenarioDisturbanceModel, EvaluationDoesNotAllocate) {
  Scenario s = kitchen_sink();
  for (auto type : {DisturbanceType::kNone, DisturbanceType::kStep, DisturbanceType::kSmooth}) {
    s.disturbance.type = type;
    const auto d = s.disturbance_model();
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    rlc::test::AllocationCounter counter;
    for (int k = 0; k < 10000; ++k) sum += d(k * 1e-3);
    EXPECT_EQ(counter.count(), 0u);
    EXPECT_TRUE(sum.allFinite());
  }
  static_assert(noexcept(std::declval<const ScenarioDisturbance&>()(0.5)));
}

}  // namespace
