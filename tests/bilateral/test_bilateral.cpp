// Both legs on one loop, one PLC block, twelve ropes (loop/control_loop.hpp with two legs,
// virtual_plc/simulated_plc.hpp, the bilateral scenario).
//
// Oracles: the one-leg ControlLoop (the left leg of a bilateral loop is that
// loop, bit for bit), the phase clock's fixed point (φ + ½ is exact), the byte
// tables of docs/s7-data-blocks.md, the PD baseline on the same legs.
#include "../transport/doc_table.hpp"
#include "alloc_counter.hpp"
#include "bilateral_rig.hpp"

#include <gtest/gtest.h>
#include <rlc/learning/learned_profile.hpp>
#include <rlc/scenario/toml.hpp>
#include <rlc/transport/s7/big_endian.hpp>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <tuple>

namespace {

using namespace rlc;
using test::BilateralRig;
using test::Pd;
using test::RigLeg;
using test::Rlc;
using Supervised = LoopSafetySupervisor<double>;

/// Per-cycle RMS of the measured θ − θ_d of each leg (at the leg's own phase).
struct LegRms {
  std::vector<Eigen::Vector2d> rms;
  Eigen::Vector2d sq = Eigen::Vector2d::Zero();
  int n = 0;
  std::int64_t cycle = 0;
  void add(const LoopReport<double>& r) {
    if (r.cycle != cycle && n > 0) close();
    cycle = r.cycle;
    sq += (r.position_rad - r.desired_position_rad).cwiseAbs2();
    ++n;
  }
  void close() {
    rms.push_back((sq / double(n)).cwiseSqrt());
    sq.setZero();
    n = 0;
  }
};

template <typename Rig>
std::array<LegRms, 2> run_cycles(Rig& rig, int cycles) {
  std::array<LegRms, 2> out;
  // Whole cycles of the left leg (the right leg's cycles start half a period later).
  while (rig.loop->clock().cycle() < cycles) {
    const auto b = rig.loop->step();
    EXPECT_EQ(b.status, LoopStatus::kOk) << to_string(b.status) << " at " << b.leg[0].period;
    if (b.status != LoopStatus::kOk) break;
    for (int i = 0; i < 2; ++i) out[std::size_t(i)].add(b.leg[std::size_t(i)]);
  }
  for (auto& leg : out) leg.close();
  return out;
}

// The right leg walks φ + ½, exactly, period by period and across cycle
// boundaries; 0.25 too; and the right plant's own true phase agrees.
TEST(Bilateral, RightPhaseIsTheLeftPhasePlusTheOffsetExactly) {
  for (const double offset : {0.5, 0.25}) {
    SCOPED_TRACE(offset);
    BilateralRig<Rlc> rig({}, {}, offset);
    long wraps = 0;
    for (int k = 0; k < 3500; ++k) {  // 1.17 gait cycles
      const auto b = rig.loop->step();
      // The right plant has just integrated up to this period's start (its read_feedback).
      const double plant_phase = rig.plc.leg(kRightLeg).clock().phase();
      const double l = b.leg[0].phase, r = b.leg[1].phase;
      // Both sums exact: the clock's phases are multiples of 2^-53 (Sterbenz for l − (1 − offset)).
      const double expected = l < 1.0 - offset ? l + offset : l - (1.0 - offset);
      ASSERT_EQ(r, expected) << "period " << k;
      ASSERT_EQ(b.leg[1].cycle, b.leg[0].cycle + (l >= 1.0 - offset ? 1 : 0)) << k;
      ASSERT_EQ(plant_phase, r) << "the right plant's disturbance phase, period " << k;
      wraps += l >= 1.0 - offset;
    }
    EXPECT_GT(wraps, 0);  // the right leg crossed its cycle boundary first
  }
}

// The clock's offset phase in float and double: offset 0 is phase() itself,
// ½ is exact, any offset stays in [0, 1).
TEST(Bilateral, PhaseClockOffsetIsExactInFloatAndDouble) {
  const auto check = [](auto scalar) {
    using S = decltype(scalar);
    GaitPhaseClock<S> c(S(2.094));
    for (int k = 0; k < 5000; ++k) {
      const S p = c.phase();
      ASSERT_EQ(c.phase_at_offset(S(0)), p);
      const S half = c.phase_at_offset(S(0.5));
      ASSERT_EQ(half, p < S(0.5) ? p + S(0.5) : p - S(0.5)) << k;
      const S odd = c.phase_at_offset(S(0.3));
      ASSERT_TRUE(odd >= S(0) && odd < S(1));
      ASSERT_EQ(c.cycle_at_offset(S(0.5)), c.cycle() + (p >= S(0.5) ? 1 : 0));
      ASSERT_EQ(c.advance(S(0.001)), ClockStatus::kOk);
    }
  };
  check(0.0);
  check(0.0f);
}

// The left leg of a bilateral loop is the one-leg ControlLoop on the same
// plant, bit for bit: the split into LegChannel and the two-leg block change
// nothing for leg 0.
TEST(Bilateral, LeftLegIsBitIdenticalToTheOneLegLoop) {
  BilateralRig<Rlc> rig;
  using OneLeg = ControlLoop<Rlc, test::Solver, SimulatedPlc<double>>;
  Rlc controller(rig.gait, presets::tuned_default<double>());
  test::Solver solver;
  SimulatedPlc<double> plc(BilateralRig<Rlc>::plc_config(rig.gait, RigLeg{}, 0.0));
  OneLeg one(controller, solver, plc, rig.geometry[0]);
  for (int k = 0; k < 6000; ++k) {
    const auto b = rig.loop->step();
    const auto r = one.step();
    ASSERT_EQ(b.leg[0].status, r.status) << k;
    ASSERT_EQ(b.leg[0].tension_n, r.tension_n) << k;
    ASSERT_EQ(b.leg[0].torque_nm, r.torque_nm) << k;
    ASSERT_EQ(b.leg[0].position_rad, r.position_rad) << k;
    ASSERT_EQ(b.leg[0].phase, r.phase) << k;
  }
  EXPECT_EQ(rig.left_controller.disturbance_learner().coefficients(),
            controller.disturbance_learner().coefficients());
}

// Hemiparetic patient (left leg: 3× the periodic disturbance, 1.70 m / 65 kg
// segments): each leg's RLC reaches ≤ 5 % of its own PD error by cycle 20.
TEST(Bilateral, EachLegsRlcReachesFivePercentOfItsPdByCycleTwenty) {
  const auto legs = test::hemiparetic_legs();
  BilateralRig<Rlc> rlc(legs[0], legs[1]);
  BilateralRig<Pd> pd(legs[0], legs[1]);
  const auto rlc_rms = run_cycles(rlc, 20);
  const auto pd_rms = run_cycles(pd, 20);
  for (int i = 0; i < 2; ++i) {
    const auto& a = rlc_rms[std::size_t(i)].rms;
    const auto& b = pd_rms[std::size_t(i)].rms;
    ASSERT_GE(a.size(), 20u);
    ASSERT_GE(b.size(), 20u);
    for (int j = 0; j < 2; ++j) {
      const double ratio = a[19][j] / b[19][j];
      std::printf("%s leg joint %d: cycle-20 RMS RLC %.5f deg, PD %.5f deg, ratio %.4f\n",
                  i == 0 ? "left" : "right", j, a[19][j] * 180 / M_PI, b[19][j] * 180 / M_PI,
                  ratio);
      EXPECT_LE(ratio, 0.05) << "leg " << i << " joint " << j;
    }
  }
  // The asymmetry is real: the affected leg's PD error is the larger one.
  EXPECT_GT(pd_rms[0].rms[19].norm(), pd_rms[1].rms[19].norm());
}

// A sensor spike on one leg (supervisor: sensor_jump): both legs get the
// safe output in that very period, neither controller runs, the other leg's
// learned state stays bit-identical, and both supervisors stay latched.
template <int FaultyLeg>
void fault_on_one_leg_stops_both() {
  BilateralRig<Rlc, Supervised> rig;
  const int other = 1 - FaultyLeg;
  Rlc& other_ctl = other == 0 ? rig.left_controller : rig.right_controller;
  const double t_min = rig.left_solver.limits().min_n[0];
  for (int k = 0; k < 4500; ++k) ASSERT_EQ(rig.loop->step().status, LoopStatus::kOk) << k;
  const auto k_before = other_ctl.disturbance_learner().coefficients().eval();
  const auto l_before = other_ctl.impedance_law().estimate().eval();
  ASSERT_GT(k_before.cwiseAbs().maxCoeff(), 0.0);  // it has learned something

  rig.plc.leg(FaultyLeg).inject_spike(0, 0.2);  // 0.2 rad in one period: a sensor jump
  const auto b = rig.loop->step();
  EXPECT_TRUE(b.leg[0].safe_output && b.leg[1].safe_output);
  EXPECT_TRUE(b.safe_output);
  EXPECT_EQ(b.failed_leg, FaultyLeg);
  EXPECT_EQ(b.leg[std::size_t(FaultyLeg)].status, LoopStatus::kSupervisorFeedback);
  EXPECT_EQ(b.leg[std::size_t(other)].status, LoopStatus::kOtherLegFault);
  EXPECT_FALSE(b.leg[0].controller_ran || b.leg[1].controller_ran);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(b.leg[0].tension_n[i], t_min);
    EXPECT_EQ(b.leg[1].tension_n[i], t_min);
    EXPECT_EQ(rig.loop->command().tension_n[0][i], t_min);
    EXPECT_EQ(rig.loop->command().tension_n[1][i], t_min);
  }
  const auto& faulty = rig.loop->leg(FaultyLeg);
  const auto& calm = rig.loop->leg(1 - FaultyLeg);
  EXPECT_EQ(faulty.supervisor().fault().reason, FaultReason::kSensorJump)
      << faulty.supervisor().fault().message();
  EXPECT_EQ(calm.supervisor().fault().reason, FaultReason::kOtherLegFault);
  EXPECT_EQ(calm.supervisor().fault().detail, FaultyLeg);  // which leg it followed
  // And later: still both safe, nothing learned on the healthy leg.
  for (int k = 0; k < 500; ++k) {
    const auto later = rig.loop->step();
    ASSERT_TRUE(later.leg[0].safe_output && later.leg[1].safe_output) << k;
  }
  EXPECT_EQ(other_ctl.disturbance_learner().coefficients(), k_before);
  EXPECT_EQ(other_ctl.impedance_law().estimate(), l_before);
}
TEST(Bilateral, FaultOnTheLeftLegStopsBothAndKeepsTheRightLegsLearning) {
  fault_on_one_leg_stops_both<0>();
}
TEST(Bilateral, FaultOnTheRightLegStopsBothAndKeepsTheLeftLegsLearning) {
  fault_on_one_leg_stops_both<1>();
}

// A NaN REAL in the right leg's angles: the codec refuses the whole block, so
// both legs see a transport error in that period, neither controller runs and
// nothing is learned; without a latching supervisor the next good block drives
// both again.
TEST(Bilateral, ACorruptBlockOnOneLegIsRefusedForBoth) {
  BilateralRig<Rlc> rig;
  for (int k = 0; k < 3000; ++k) ASSERT_EQ(rig.loop->step().status, LoopStatus::kOk);
  const auto k_left = rig.left_controller.disturbance_learner().coefficients().eval();
  const auto k_right = rig.right_controller.disturbance_learner().coefficients().eval();
  rig.plc.inject_nan(1, rlc::kRightLeg);
  const auto b = rig.loop->step();
  for (const auto& r : b.leg) {
    EXPECT_EQ(r.read_status, TransportStatus::kBadBlock);
    EXPECT_EQ(r.feedback_check, FeedbackCheck::kTransportError);
    EXPECT_EQ(r.status, LoopStatus::kFeedbackFault);
    EXPECT_TRUE(r.safe_output);
    EXPECT_FALSE(r.controller_ran);
  }
  EXPECT_EQ(rig.left_controller.disturbance_learner().coefficients(), k_left);
  EXPECT_EQ(rig.right_controller.disturbance_learner().coefficients(), k_right);
  const auto next = rig.loop->step();
  EXPECT_EQ(next.status, LoopStatus::kOk);
  EXPECT_FALSE(next.leg[0].safe_output || next.leg[1].safe_output);
}

// The command and feedback blocks of both legs, byte by byte, at the offsets
// the documentation gives (docs/s7-data-blocks.md), big-endian REALs.
TEST(Bilateral, BlockBytesForBothLegsFollowTheDocumentedLayout) {
  BilateralRig<Rlc> rig;
  const auto cmd = test::doc_table("<!-- rlc:command-block -->");
  const auto fbk = test::doc_table("<!-- rlc:feedback-block -->");
  const std::size_t leg0 = test::doc_offset(cmd, "leg[0].tension_n");
  const std::size_t leg1 = test::doc_offset(cmd, "leg[1].tension_n");
  const std::size_t mask = test::doc_offset(cmd, "leg_enable_mask");
  const std::size_t seq = test::doc_offset(cmd, "sequence");
  const std::size_t angle1 = test::doc_offset(fbk, "leg[1].joint_angle_rad");
  const std::size_t angle0 = test::doc_offset(fbk, "leg[0].joint_angle_rad");
  const std::size_t valid = test::doc_offset(fbk, "leg_valid_mask");
  for (int k = 0; k < 1500; ++k) {
    const auto b = rig.loop->step();
    ASSERT_EQ(b.status, LoopStatus::kOk);
    const auto& bytes = rig.plc.command_bytes();
    ASSERT_EQ(be::get_u16(&bytes[mask]), 0x3u);
    ASSERT_EQ(be::get_i32(&bytes[seq]), b.leg[0].sequence);
    for (std::size_t i = 0; i < 6; ++i) {
      ASSERT_EQ(be::get_f32(&bytes[leg0 + 4 * i]), float(b.leg[0].tension_n[int(i)])) << k;
      ASSERT_EQ(be::get_f32(&bytes[leg1 + 4 * i]), float(b.leg[1].tension_n[int(i)])) << k;
    }
    // What each PLC leg took over is its own leg's tensions.
    ASSERT_EQ(rig.plc.leg(kLeftLeg).applied_tensions_n(),
              b.leg[0].tension_n.cast<float>().cast<double>());
    ASSERT_EQ(rig.plc.leg(kRightLeg).applied_tensions_n(),
              b.leg[1].tension_n.cast<float>().cast<double>());
    // The feedback block: leg k's angles are plant k's.
    const auto& fb = rig.plc.feedback_bytes();
    ASSERT_EQ(be::get_u16(&fb[valid]), 0x3u);
    for (std::size_t j = 0; j < 2; ++j) {
      ASSERT_EQ(be::get_f32(&fb[angle0 + 4 * j]),
                float(rig.plc.leg(kLeftLeg).position_rad()[int(j)]));
      ASSERT_EQ(be::get_f32(&fb[angle1 + 4 * j]),
                float(rig.plc.leg(kRightLeg).position_rad()[int(j)]));
    }
  }
  // The legs really differ (half a cycle apart), so a swap would show.
  EXPECT_GT((rig.plc.leg(kLeftLeg).position_rad() - rig.plc.leg(kRightLeg).position_rad()).norm(),
            0.1);
}

// Profiles are saved per leg ("<patient>/left", "/right"); loading one into
// the other leg is refused whole, the right one loads bit-exactly.
TEST(Bilateral, SwappedProfilesAreRefused) {
  const auto legs = test::hemiparetic_legs();
  BilateralRig<Rlc> rig(legs[0], legs[1]);
  (void)run_cycles(rig, 3);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rlc_bilateral_profiles." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string left_file = (dir / "left.rlcprof").string();
  const std::string right_file = (dir / "right.rlcprof").string();
  save_profile(left_file,
               capture_profile(rig.left_controller, leg_profile_id("P-9", LegSide::kLeft)));
  save_profile(right_file,
               capture_profile(rig.right_controller, leg_profile_id("P-9", LegSide::kRight)));
  ASSERT_NE(rig.left_controller.disturbance_learner().coefficients(),
            rig.right_controller.disturbance_learner().coefficients());

  Rlc left(rig.gait, presets::tuned_default<double>()),
      right(rig.gait, presets::tuned_default<double>());
  const auto untouched = left.disturbance_learner().coefficients().eval();
  for (const auto& [ctl, file, side] : {std::tuple{&left, right_file, LegSide::kLeft},
                                        std::tuple{&right, left_file, LegSide::kRight}}) {
    try {
      (void)load_profile_into(*ctl, file, leg_profile_id("P-9", side));
      ADD_FAILURE() << "the " << to_string(other(side)) << " profile loaded into the "
                    << to_string(side) << " leg";
    } catch (const ProfileError& e) {
      EXPECT_EQ(e.code(), ProfileError::Code::kPatientMismatch);
      EXPECT_NE(std::string(e.what()).find("P-9/" + std::string(to_string(other(side)))),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(ctl->disturbance_learner().coefficients(), untouched);  // never half-loaded
  }
  (void)load_profile_into(left, left_file, leg_profile_id("P-9", LegSide::kLeft));
  (void)load_profile_into(right, right_file, leg_profile_id("P-9", LegSide::kRight));
  EXPECT_EQ(left.disturbance_learner().coefficients(),
            rig.left_controller.disturbance_learner().coefficients());
  EXPECT_EQ(right.disturbance_learner().coefficients(),
            rig.right_controller.disturbance_learner().coefficients());
  std::filesystem::remove_all(dir);
}

// Bad settings: the message names the leg and the field.
TEST(Bilateral, BadSettingsNameTheLegAndTheField) {
  const auto message = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  test::Gait gait = presets::paper_gait<double>();
  Rlc l(gait, presets::tuned_default<double>()), r(gait, presets::tuned_default<double>());
  test::Solver s;
  test::TwoLegPlc plc(
      {BilateralRig<Rlc>::plc_config(gait, {}, 0.0), BilateralRig<Rlc>::plc_config(gait, {}, 0.5)},
      {});
  std::array<RopeGeometry<double, 6>, 2> geo{
      winter_rope_geometry(LegParameters<double>::default_scenario()),
      winter_rope_geometry(LegParameters<double>::default_scenario())};
  using Loop = BilateralControlLoop<Rlc, test::Solver, test::TwoLegPlc>;
  for (const double bad : {1.0, -1e-9, std::numeric_limits<double>::quiet_NaN()}) {
    ControlLoopConfig<double> cfg;
    cfg.right_phase_offset = bad;
    EXPECT_NE(message([&] {
                (void)Loop({l, r}, {s, s}, plc, geo, cfg);
              }).find("bilateral.right_phase_offset"),
              std::string::npos)
        << bad;
  }
  auto bad_geo = geo;
  bad_geo[1].ropes[2].anchor_m.x() = std::numeric_limits<double>::infinity();
  const std::string g = message([&] { (void)Loop({l, r}, {s, s}, plc, bad_geo); });
  EXPECT_NE(g.find("bilateral.right.rope_geometry.ropes[2]"), std::string::npos) << g;
  // Two gait clocks would drift apart: both legs must share ω.
  const test::Gait other_gait({gait.joint(0), gait.joint(1)}, 2.0);
  Rlc slow(other_gait, presets::tuned_default<double>());
  const std::string w = message([&] { (void)Loop({l, slow}, {s, s}, plc, geo); });
  EXPECT_NE(w.find("bilateral.right.trajectory.omega_rad_s"), std::string::npos) << w;
}

// One period of both legs: no heap allocation (10 000 periods).
TEST(Bilateral, StepDoesNotAllocate) {
  BilateralRig<Rlc, Supervised> rig;
  (void)rig.loop->step();
  test::AllocationCounter counter;
  for (int k = 0; k < 10000; ++k) {
    const auto b = rig.loop->step();
    ASSERT_EQ(b.status, LoopStatus::kOk);
  }
  EXPECT_EQ(counter.count(), 0u);
}

// The scenario: [patient.left] / [patient.right] make a bilateral scenario;
// each leg's scenario takes [patient] for what it leaves out; a one-leg file
// is unchanged; half a bilateral file, or [bilateral] alone, is refused.
TEST(Bilateral, ScenarioSidesResolveAndRoundTrip) {
  const std::string head = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";
  const std::string sides =
      "[patient.left]\nheight_m = 1.70\nmass_kg = 65.0\ndisturbance_scale = 3.0\n"
      "[patient.right]\nstiffness_nm_rad = [6.0, 2.0]\n";
  const Scenario s = parse_scenario(head + sides + "[bilateral]\nright_phase_offset = 0.25\n");
  ASSERT_TRUE(s.is_bilateral());
  EXPECT_EQ(s.bilateral.right_phase_offset, 0.25);
  const Scenario left = s.leg_scenario(LegSide::kLeft), right = s.leg_scenario(LegSide::kRight);
  EXPECT_EQ(left.patient.height_m, 1.70);
  EXPECT_EQ(left.patient.mass_kg, 65.0);
  EXPECT_EQ(right.patient.height_m, 1.75);
  EXPECT_EQ(right.patient.stiffness_nm_rad, Eigen::Vector2d(6.0, 2.0));
  EXPECT_EQ(left.patient.stiffness_nm_rad, s.patient.stiffness_nm_rad);
  EXPECT_EQ(s.disturbance_scale(LegSide::kLeft), 3.0);
  EXPECT_EQ(s.disturbance_scale(LegSide::kRight), 1.0);
  // Each side's legs and ropes are those of its own anthropometry.
  const auto l = LegParameters<double>::from_anthropometry(1.70, 65.0);
  EXPECT_EQ(left.leg_parameters().thigh.length_m, l.thigh.length_m);
  EXPECT_EQ(left.rope_geometry().thigh_length_m, l.thigh.length_m);
  EXPECT_EQ(right.rope_geometry().thigh_length_m,
            LegParameters<double>::from_anthropometry(1.75, 70.0).thigh.length_m);
  // Round trip of the bilateral file; a one-leg scenario writes no side.
  EXPECT_EQ(to_toml(parse_scenario(to_toml(s))), to_toml(s));
  EXPECT_EQ(to_toml(Scenario::builtin_default()).find("[patient.left]"), std::string::npos);
  EXPECT_FALSE(Scenario::builtin_default().is_bilateral());

  const auto refused = [&](const std::string& text, const std::string& key) {
    try {
      (void)parse_scenario(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused(head + "[patient.left]\nmass_kg = 65.0\n", "patient.right");
  refused(head + "[bilateral]\nright_phase_offset = 0.5\n", "bilateral");
  refused(head + sides + "[bilateral]\nright_phase_offset = 1.0\n", "bilateral.right_phase_offset");
  refused(head + "[patient.left]\ndisturbance_scale = 11.0\n[patient.right]\n",
          "patient.left.disturbance_scale");
  refused(head + "[patient.left]\nheight_m = 0.5\n[patient.right]\n", "patient.left.height_m");
}

}  // namespace

// --- the two-leg stand-in PLC: one program, two legs -----------------------

namespace {

/// A torque command for both legs: `mask` enables the legs, leg k at `t[k]` N.
BasicCommandBlock<double> torque_command(std::uint16_t mask, double left_n, double right_n,
                                         std::int32_t sequence = 1) {
  BasicCommandBlock<double> c;
  c.mode = PlcMode::kTorque;
  c.sequence = sequence;
  c.leg_enable_mask = mask;
  c.watchdog_ms = 100;
  c.tension_n[0].setConstant(left_n);
  c.tension_n[1].setConstant(right_n);
  return c;
}

test::TwoLegPlc two_leg_plc() {
  const test::Gait gait = presets::paper_gait<double>();
  return test::TwoLegPlc(
      {BilateralRig<Rlc>::plc_config(gait, {}, 0.0), BilateralRig<Rlc>::plc_config(gait, {}, 0.5)},
      {});
}

}  // namespace

// Torque only on the legs the command enables; the other leg's drives hold
// the preload; "torque active" only when every leg is in torque.
TEST(BilateralPlc, OnlyTheEnabledLegTakesTorque) {
  test::TwoLegPlc plc = two_leg_plc();
  const double preload = plc.leg(kLeftLeg).config().preload_n;
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.write_command(torque_command(0b10, 50, 60), Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_EQ(plc.leg(kLeftLeg).applied_tensions_n(), test::TwoLegPlc::Ropes::Constant(preload));
  EXPECT_EQ(plc.leg(kRightLeg).applied_tensions_n(), test::TwoLegPlc::Ropes::Constant(60));
  EXPECT_EQ(fb.status_word & plc_status::kTorqueActive, 0);
  EXPECT_EQ(fb.leg_valid_mask, 0b11);
  ASSERT_EQ(plc.write_command(torque_command(0b11, 50, 60, 2), Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_EQ(plc.leg(kLeftLeg).applied_tensions_n(), test::TwoLegPlc::Ropes::Constant(50));
  EXPECT_NE(fb.status_word & plc_status::kTorqueActive, 0);
}

// A setpoint above the drive limit on one leg is clamped on that leg only and
// raises the one clamp bit; exactly at the limit it is not clamped.
TEST(BilateralPlc, AClampOnOneLegIsThatLegsAndSetsTheOneBit) {
  test::TwoLegPlc plc = two_leg_plc();
  const double max_n = plc.leg(kRightLeg).config().max_tension_n;
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.write_command(torque_command(0b11, max_n, max_n), Deadline{}),
            TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_FALSE(plc.setpoint_clamped());
  EXPECT_EQ(fb.status_word & plc_status::kSetpointClamped, 0);
  ASSERT_EQ(plc.write_command(torque_command(0b11, 50, max_n + 1, 2), Deadline{}),
            TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_TRUE(plc.setpoint_clamped());
  EXPECT_NE(fb.status_word & plc_status::kSetpointClamped, 0);
  EXPECT_EQ(plc.leg(kLeftLeg).applied_tensions_n(), test::TwoLegPlc::Ropes::Constant(50));
  EXPECT_EQ(plc.leg(kRightLeg).applied_tensions_n(), test::TwoLegPlc::Ropes::Constant(max_n));
}

// NaN on the right leg's hip angle makes the block undecodable (kBadBlock,
// the caller's block untouched); the next block is good again.
TEST(BilateralPlc, NanOnTheRightLegsAngleIsABadBlockOnce) {
  test::TwoLegPlc plc = two_leg_plc();
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.write_command(torque_command(0b11, 50, 50), Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  const BasicFeedbackBlock<double> before = fb;
  plc.inject_nan(1, kRightLeg);
  EXPECT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kBadBlock);
  EXPECT_EQ(fb.cycle_counter, before.cycle_counter);
  EXPECT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_TRUE(fb.leg[1].joint_angle_rad.allFinite());
}

// Each leg of the two-leg stand-in is the one-leg stand-in of that leg's
// config fed that leg's tensions: angles, velocities and rope forces bit for
// bit over 2000 periods of different, time-varying tensions.
TEST(BilateralPlc, EachLegIsTheOneLegPlcOfItsConfig) {
  const test::Gait gait = presets::paper_gait<double>();
  RigLeg light;
  light.leg = LegParameters<double>::from_anthropometry(1.60, 50.0);
  const std::array<SimulatedPlcConfig<double>, 2> cfg{
      BilateralRig<Rlc>::plc_config(gait, {}, 0.0),
      BilateralRig<Rlc>::plc_config(gait, light, 0.5)};
  test::TwoLegPlc both(cfg, {});
  SimulatedPlc<double> left(cfg[0]), right(cfg[1]);
  BasicFeedbackBlock<double> fb2, fl, fr;
  for (int k = 0; k < 2000; ++k) {
    const double a = 40 + 20 * std::sin(0.01 * k), b = 45 + 25 * std::cos(0.013 * k);
    BasicCommandBlock<double> c = torque_command(0b11, a, b, k + 1);
    c.tension_n[0][2] = a + 5;
    c.tension_n[1][4] = b - 5;
    BasicCommandBlock<double> cl = c, cr = c;
    cl.leg_enable_mask = 1;
    cr.leg_enable_mask = 1;
    cr.tension_n[0] = c.tension_n[1];
    ASSERT_EQ(both.write_command(c, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(left.write_command(cl, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(right.write_command(cr, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(both.read_feedback(fb2, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(left.read_feedback(fl, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(right.read_feedback(fr, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(fb2.leg[0].joint_angle_rad, fl.leg[0].joint_angle_rad) << k;
    ASSERT_EQ(fb2.leg[0].joint_velocity_rad_s, fl.leg[0].joint_velocity_rad_s) << k;
    ASSERT_EQ(fb2.leg[1].joint_angle_rad, fr.leg[0].joint_angle_rad) << k;
    ASSERT_EQ(fb2.leg[1].joint_velocity_rad_s, fr.leg[0].joint_velocity_rad_s) << k;
    ASSERT_EQ(fb2.leg[1].rope_force_n, fr.leg[0].rope_force_n) << k;
    ASSERT_EQ(fb2.leg[1].rope_length_m, fr.leg[0].rope_length_m) << k;
  }
  EXPECT_GT((both.leg(kLeftLeg).position_rad() - both.leg(kRightLeg).position_rad()).norm(), 0.01);
}

// One program, one period: legs of different periods are refused naming the
// leg; the same period (and leg 0's own bad period, its own field) as before.
TEST(BilateralPlc, LegsOfDifferentPeriodsAreRefusedNamingTheLeg) {
  const test::Gait gait = presets::paper_gait<double>();
  std::array<SimulatedPlcConfig<double>, 2> cfg{BilateralRig<Rlc>::plc_config(gait, {}, 0.0),
                                                BilateralRig<Rlc>::plc_config(gait, {}, 0.5)};
  EXPECT_NO_THROW(test::TwoLegPlc(cfg, {}));
  cfg[1].period_s = 0.002;
  try {
    test::TwoLegPlc plc(cfg, {});
    ADD_FAILURE() << "legs of 1 ms and 2 ms accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("simulated_plc.leg[1].period_s"), std::string::npos)
        << e.what();
  }
  cfg[1].period_s = cfg[0].period_s;
  cfg[0].period_s = -1;
  try {
    test::TwoLegPlc plc(cfg, {});
    ADD_FAILURE() << "a negative period accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("simulated_plc.period_s"), std::string::npos) << what;
    EXPECT_EQ(what.find("leg[1]"), std::string::npos) << what;
  }
}
