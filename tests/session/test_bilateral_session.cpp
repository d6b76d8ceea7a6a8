// The two-leg TherapySession on the two-leg stand-in PLC of the built-in
// bilateral scenario (affected left leg, 3x the disturbance): each leg soft
// starts from its own posture, both train together, a fault on one leg stops
// both in the same period, soft stop brings both to rest, each leg keeps its
// own learned profile, the log has a column block per leg, and the real-time
// path allocates nothing.
#include "alloc_counter.hpp"
#include "session_fixture.hpp"

#include <fstream>
#include <sstream>

namespace {

using namespace rlc;
using rlc::test::command;
using rlc::test::periods_to;
using rlc::test::quick_session;
using rlc::test::ScratchDir;
using rlc::test::start_training;
using rlc::test::with_rlc_session;
using K = OperatorCommandKind;
using BilateralPlc = SimulatedPlc<double, ScenarioDisturbance, 2>;
using Joints = JointVector<double>;

BilateralPlc make_plc(const Scenario& sc, const std::array<Joints, 2>& posture) {
  return bilateral_simulated_plc(sc, posture);
}

/// Each leg on its own gait posture (phase 0 and the right leg's offset).
std::array<Joints, 2> gait_postures(const Scenario& sc) {
  const auto gait = sc.joint_trajectory();
  return {Joints(gait.at_phase(0.0).position),
          Joints(gait.at_phase(sc.bilateral.right_phase_offset).position)};
}

/// Per leg and joint, the RMS of θ − θ_d over each of the first `cycles`
/// training cycles of that leg (the right leg's cycles begin half a gait
/// cycle later), from the periods' reports; then a soft stop to done.
template <typename Session>
std::array<std::vector<Joints>, 2> train(Session& s, int cycles) {
  std::array<std::vector<Joints>, 2> out;
  EXPECT_TRUE(start_training(s));
  std::array<Joints, 2> sq{Joints::Zero(), Joints::Zero()};
  std::array<int, 2> n{0, 0};
  std::array<std::int64_t, 2> cycle{-1, -1};
  std::array<bool, 2> whole{false, false};  // past the leg's first cycle boundary in training
  for (long k = 0; k < 40L * 3000 &&
                   (out[0].size() < std::size_t(cycles) || out[1].size() < std::size_t(cycles));
       ++k) {
    const auto r = s.step();
    EXPECT_NE(r.state, SessionState::kFault) << s.status().fault().message();
    if (r.state == SessionState::kFault) break;
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& l = r.loop.leg[i];
      if (l.cycle != cycle[i]) {
        if (whole[i] && out[i].size() < std::size_t(cycles))
          out[i].push_back((sq[i] / double(n[i])).cwiseSqrt());
        // Only whole cycles count: the first begins at the leg's first boundary.
        whole[i] = cycle[i] >= 0;
        sq[i].setZero();
        n[i] = 0;
        cycle[i] = l.cycle;
      }
      sq[i] += (l.position_rad - l.desired_position_rad).cwiseAbs2();
      ++n[i];
    }
  }
  EXPECT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);
  EXPECT_GT(periods_to(s, SessionState::kDone), 0);
  return out;
}

template <typename Report>
bool all_ropes_at(const Report& r, double t) {
  return (r.tension_n.array() == t).all();
}

// Legs at different postures, off their gait: when the ramp begins each leg's
// reference is its own measured posture; the ramp takes ramp_s for both;
// learning is frozen on both until both are on the gait; then each tracks the
// gait at its own phase (the right leg half a cycle on).
TEST(BilateralSession, EachLegSoftStartsFromItsOwnPostureAndBothTrainOnTheGaitTogether) {
  const Scenario sc = Scenario::builtin_bilateral();
  auto posture = gait_postures(sc);
  posture[0] += Joints(0.20, -0.10);
  posture[1] += Joints(-0.15, 0.25);
  BilateralPlc plc = make_plc(sc, posture);
  with_rlc_session(sc, plc, quick_session(1.0), [&](auto& s) {
    static_assert(std::remove_reference_t<decltype(s)>::kLegs == 2);
    (void)s.step();
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    long k = 0;
    auto r = s.step();
    for (; !r.loop.leg[0].controller_ran && k < 10; ++k) r = s.step();
    ASSERT_TRUE(r.loop.leg[0].controller_ran && r.loop.leg[1].controller_ran);
    for (int i = 0; i < 2; ++i) {
      const auto& l = r.loop.leg[std::size_t(i)];
      EXPECT_LE((l.desired_position_rad - s.rest_position_rad(i)).cwiseAbs().maxCoeff(), 1e-12)
          << "leg " << i;
      // The measured posture: within a few periods' droop of where the leg was put.
      EXPECT_LE((s.rest_position_rad(i) - posture[std::size_t(i)]).cwiseAbs().maxCoeff(), 1e-3)
          << "leg " << i;
      EXPECT_TRUE(s.controller(i).learning_frozen()) << "leg " << i;
    }
    EXPECT_GT((s.rest_position_rad(0) - s.rest_position_rad(1)).cwiseAbs().maxCoeff(), 0.1);
    long to_training = 0;
    for (; r.state != SessionState::kTraining && to_training < 5000; ++to_training) {
      r = s.step();
      ASSERT_NE(r.state, SessionState::kFault) << s.status().fault().message();
      if (r.state != SessionState::kTraining) {
        EXPECT_TRUE(s.controller(0).learning_frozen());
        EXPECT_TRUE(s.controller(1).learning_frozen());
      }
    }
    EXPECT_EQ(to_training + 1, 1000);  // ramp_s = 1 s at 1 ms, counting the first period
    r = s.step();
    const auto gait = sc.joint_trajectory();
    for (int i = 0; i < 2; ++i) {
      const auto& l = r.loop.leg[std::size_t(i)];
      EXPECT_FALSE(s.controller(i).learning_frozen()) << "leg " << i;
      const Joints on_gait = gait.at_phase(l.phase).position;
      EXPECT_LE((l.desired_position_rad - on_gait).cwiseAbs().maxCoeff(), 1e-9) << "leg " << i;
    }
    EXPECT_NEAR(r.loop.leg[1].phase - r.loop.leg[0].phase + (r.loop.leg[1].phase < 0.5 ? 1 : 0),
                sc.bilateral.right_phase_offset, 1e-12);
    const auto st = s.status();
    EXPECT_EQ(st.legs, 2);
    EXPECT_EQ(st.leg[1].phase, double(r.loop.leg[1].phase));
  });
}

// A slack rope on the right leg: the right leg's supervisor latches a fault of
// its own and, in that same period, the left leg's latches kOtherLegFault;
// both legs get the preload in that period, and the session shows the right
// leg's cause.
TEST(BilateralSession, AFaultOnOneLegStopsBothLegsInTheSamePeriod) {
  const Scenario sc = Scenario::builtin_bilateral();
  BilateralPlc plc = make_plc(sc, gait_postures(sc));
  with_rlc_session(sc, plc, quick_session(0.5), [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    for (int k = 0; k < 500; ++k) ASSERT_EQ(s.step().state, SessionState::kTraining);
    for (int rope = 0; rope < kRopesPerLeg; ++rope) plc.set_rope_slack(rope, true, kRightLeg);
    const double t_min_left = sc.leg_scenario(LegSide::kLeft).tension_limits().min_n[0];
    const double t_min_right = sc.leg_scenario(LegSide::kRight).tension_limits().min_n[0];
    long k = 0;
    auto r = s.step();
    for (; r.state != SessionState::kFault && k < 20000; ++k) {
      EXPECT_FALSE(s.supervisor(0).faulted());
      EXPECT_FALSE(s.supervisor(1).faulted());
      r = s.step();
    }
    ASSERT_EQ(r.state, SessionState::kFault) << "no fault within 20 s of slack ropes";
    EXPECT_TRUE(s.supervisor(0).faulted());
    EXPECT_TRUE(s.supervisor(1).faulted());
    EXPECT_NE(s.supervisor(1).fault().reason, FaultReason::kOtherLegFault);
    EXPECT_EQ(s.supervisor(0).fault().reason, FaultReason::kOtherLegFault);
    EXPECT_EQ(s.supervisor(0).fault().detail, kRightLeg);
    EXPECT_TRUE(r.loop.safe_output);
    EXPECT_TRUE(all_ropes_at(r.loop.leg[0], t_min_left));
    EXPECT_TRUE(all_ropes_at(r.loop.leg[1], t_min_right));
    const auto st = s.status();
    EXPECT_EQ(st.fault_leg, kRightLeg);
    EXPECT_EQ(st.fault_reason, s.supervisor(1).fault().reason);
    EXPECT_EQ(st.leg[0].fault_reason, FaultReason::kOtherLegFault);
    // Stop on fault: mode idle goes out, then the session is finished; both at the preload.
    const auto after = s.step();
    EXPECT_TRUE(all_ropes_at(after.loop.leg[0], t_min_left));
    EXPECT_TRUE(all_ropes_at(after.loop.leg[1], t_min_right));
    EXPECT_TRUE(s.finished());
  });
}

// The operator's e-stop latches both legs at once; one fault reset clears both
// (and the PLC's), and the session can start again.
TEST(BilateralSession, EmergencyStopLatchesBothLegsAndOneResetClearsBoth) {
  const Scenario sc = Scenario::builtin_bilateral();
  BilateralPlc plc = make_plc(sc, gait_postures(sc));
  SessionConfig cfg = quick_session(0.5);
  cfg.stop_on_fault = false;
  with_rlc_session(sc, plc, cfg, [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    ASSERT_EQ(s.handle(command(K::kEmergencyStop)), CommandStatus::kOk);
    EXPECT_EQ(s.state(), SessionState::kFault);
    EXPECT_EQ(s.supervisor(0).fault().reason, FaultReason::kExternalStop);
    EXPECT_EQ(s.supervisor(1).fault().reason, FaultReason::kExternalStop);
    const auto r = s.step();
    EXPECT_TRUE(r.loop.safe_output);
    ASSERT_EQ(s.handle(command(K::kResetFault)), CommandStatus::kOk);
    EXPECT_FALSE(s.supervisor(0).faulted());
    EXPECT_FALSE(s.supervisor(1).faulted());
    EXPECT_GT(periods_to(s, SessionState::kIdle, 100), -1);
    for (int k = 0; k < 20; ++k) (void)s.step();
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    EXPECT_GT(periods_to(s, SessionState::kTraining, 5000), 0) << s.status().fault().message();
  });
}

// A soft stop brings both legs back to their resting postures together: at
// done both write the preload with mode idle.
TEST(BilateralSession, SoftStopBringsBothLegsToRestTogether) {
  const Scenario sc = Scenario::builtin_bilateral();
  BilateralPlc plc = make_plc(sc, gait_postures(sc));
  with_rlc_session(sc, plc, quick_session(0.5), [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    for (int k = 0; k < 1000; ++k) (void)s.step();
    ASSERT_EQ(s.post(command(K::kSoftStop)), CommandStatus::kOk);  // as Ctrl-C does
    auto r = s.step();
    EXPECT_EQ(r.state, SessionState::kSoftStop);
    long k = 1;
    for (; r.state == SessionState::kSoftStop && k < 2000; ++k) r = s.step();
    EXPECT_EQ(k, 500);  // ramp_s = 0.5 s for both legs
    ASSERT_EQ(r.state, SessionState::kDone);
    // The last ramp period's reference is the leg's rest posture but for
    // β(dt/ramp_s) ≈ 10 (0.002)³ = 8e-8 of the way to the gait (< 1 rad away).
    for (int i = 0; i < 2; ++i)
      EXPECT_LE((r.loop.leg[std::size_t(i)].desired_position_rad - s.rest_position_rad(i))
                    .cwiseAbs()
                    .maxCoeff(),
                1e-7)
          << "leg " << i;
    const auto after = s.step();
    EXPECT_TRUE(after.loop.safe_output);
    EXPECT_EQ(s.loop().command().mode, PlcMode::kIdle);
    EXPECT_TRUE(s.finished());
    EXPECT_FALSE(s.supervisor(0).faulted() || s.supervisor(1).faulted());
  });
}

// Each leg saves its own profile (its own file, its side in the patient id);
// a second session loads both, and each leg's first training cycle is at most
// 10 % of the first session's (per joint). The two legs learned different
// coefficients (the left leg has 3x the disturbance).
TEST(BilateralSession, EachLegKeepsItsOwnProfileAndTheSecondSessionStartsFromIt) {
  const Scenario sc = Scenario::builtin_bilateral();
  ScratchDir dir("rlc_bilateral_profile");
  SessionConfig cfg = quick_session(1.0);
  cfg.profile_path = dir.file("patient.rlcprof");
  cfg.patient_id = "P-21";
  std::array<std::vector<Joints>, 2> first, second;
  {
    BilateralPlc plc = make_plc(sc, gait_postures(sc));
    with_rlc_session(sc, plc, cfg, [&](auto& s) {
      EXPECT_FALSE(s.profile_loaded());
      first = train(s, 12);
      EXPECT_TRUE(s.save_profile_if_ready(36.0));
    });
  }
  const std::string left = dir.file("patient.left.rlcprof"),
                    right = dir.file("patient.right.rlcprof");
  ASSERT_TRUE(std::filesystem::exists(left));
  ASSERT_TRUE(std::filesystem::exists(right));
  EXPECT_FALSE(std::filesystem::exists(cfg.profile_path));
  const LearnedProfile pl = load_profile(left), pr = load_profile(right);
  EXPECT_EQ(pl.patient_id, "P-21/left");
  EXPECT_EQ(pr.patient_id, "P-21/right");
  double differ = 0;
  for (std::size_t i = 0; i < pl.k_hat.size(); ++i)
    differ = std::max(differ, std::abs(pl.k_hat[i] - pr.k_hat[i]));
  EXPECT_GT(differ, 1.0) << "both legs learned the same coefficients";
  {
    BilateralPlc plc = make_plc(sc, gait_postures(sc));
    with_rlc_session(sc, plc, cfg, [&](auto& s) {
      EXPECT_TRUE(s.profile_loaded());
      EXPECT_TRUE(s.status().leg[0].profile_loaded && s.status().leg[1].profile_loaded);
      second = train(s, 2);
    });
  }
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(first[std::size_t(i)].size(), 12u);
    ASSERT_EQ(second[std::size_t(i)].size(), 2u);
    for (int j = 0; j < 2; ++j) {
      const double a = first[std::size_t(i)][0][j], b = second[std::size_t(i)][0][j];
      EXPECT_LE(b, 0.10 * a) << "leg " << i << " joint " << j;
      std::printf(
          "leg %d joint %d: session 1 cycle 1 RMS %.4f deg, cycle %zu %.4f deg; session 2 cycle 1 "
          "%.4f deg, cycle 2 %.4f deg\n",
          i, j, rad_to_deg(a), first[std::size_t(i)].size(),
          rad_to_deg(first[std::size_t(i)].back()[j]), rad_to_deg(b),
          rad_to_deg(second[std::size_t(i)][1][j]));
    }
  }
}

// A profile file of one leg in the other leg's place is refused (patient id).
TEST(BilateralSession, AProfileOfTheOtherLegIsRefused) {
  const Scenario sc = Scenario::builtin_bilateral();
  ScratchDir dir("rlc_bilateral_swap");
  SessionConfig cfg = quick_session(0.5);
  cfg.profile_path = dir.file("p.rlcprof");
  cfg.patient_id = "P-3";
  {
    BilateralPlc plc = make_plc(sc, gait_postures(sc));
    with_rlc_session(sc, plc, cfg, [&](auto& s) {
      (void)s.handle(command(K::kEmergencyStop));
      (void)s.step();
      ASSERT_TRUE(s.save_profile_if_ready());
    });
  }
  std::filesystem::rename(dir.file("p.left.rlcprof"), dir.file("tmp"));
  std::filesystem::rename(dir.file("p.right.rlcprof"), dir.file("p.left.rlcprof"));
  std::filesystem::rename(dir.file("tmp"), dir.file("p.right.rlcprof"));
  BilateralPlc plc = make_plc(sc, gait_postures(sc));
  try {
    with_rlc_session(sc, plc, cfg, [&](auto&) { FAIL() << "the swapped profiles were accepted"; });
    FAIL() << "no ProfileError";
  } catch (const ProfileError& e) {
    EXPECT_EQ(e.code(), ProfileError::Code::kPatientMismatch);
  }
}

// Each leg's profile file: the side before the extension, in the same
// folder; a one-leg session and an empty path are left as they are.
TEST(BilateralSession, EachLegsProfileFileNamesItsSide) {
  EXPECT_EQ(leg_profile_path("p/anna.rlcprof", 2, kLeftLeg), "p/anna.left.rlcprof");
  EXPECT_EQ(leg_profile_path("p/anna.rlcprof", 2, kRightLeg), "p/anna.right.rlcprof");
  EXPECT_EQ(leg_profile_path("anna", 2, kRightLeg), "anna.right");
  EXPECT_EQ(leg_profile_path("/a.b/anna.v1.rlcprof", 2, kLeftLeg), "/a.b/anna.v1.left.rlcprof");
  EXPECT_EQ(leg_profile_path("p/anna.rlcprof", 1, 0), "p/anna.rlcprof");
  EXPECT_EQ(leg_profile_path("", 2, kLeftLeg), "");
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

// The log of a two-leg session: one column block per leg, prefixed by its
// side; each row's values are that period's report of that leg.
TEST(BilateralSession, TheLogHasAColumnBlockPerLegWithThatLegsValues) {
  const Scenario sc = Scenario::builtin_bilateral();
  BilateralPlc plc = make_plc(sc, gait_postures(sc));
  ScratchDir dir("rlc_bilateral_log");
  SessionConfig cfg = quick_session(0.5);
  cfg.log_path = dir.file("session.csv");
  std::vector<std::array<double, 4>> expected;  // left θ_hip, right θ_knee, left T_0, right T_5
  with_rlc_session(sc, plc, cfg, [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    for (int k = 0; k < 200; ++k) {
      const auto r = s.step();
      expected.push_back({r.loop.leg[0].position_rad[0], r.loop.leg[1].position_rad[1],
                          r.loop.leg[0].tension_n[0], r.loop.leg[1].tension_n[5]});
    }
    s.close();
  });
  std::ifstream f(cfg.log_path);
  std::string line;
  ASSERT_TRUE(std::getline(f, line));
  const auto header = split(line);
  ASSERT_EQ(header.size(), 4u + 2u * 20u + 3u);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : int(it - header.begin());
  };
  const int a = col("left_theta_hip_rad"), b = col("right_theta_knee_rad"),
            c = col("left_tension_0_n"), d = col("right_tension_5_n");
  ASSERT_TRUE(a > 0 && b > 0 && c > 0 && d > 0) << line;
  EXPECT_GE(col("right_tension_status"), 0);
  EXPECT_EQ(col("theta_hip_rad"), -1);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(f, line)) rows.push_back(split(line));
  ASSERT_GE(rows.size(), expected.size());
  const std::size_t first = rows.size() - expected.size();
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const auto& row = rows[first + k];
    ASSERT_EQ(row.size(), header.size());
    EXPECT_NEAR(std::stod(row[std::size_t(a)]), expected[k][0],
                1e-8 * (1 + std::abs(expected[k][0])));
    EXPECT_NEAR(std::stod(row[std::size_t(b)]), expected[k][1],
                1e-8 * (1 + std::abs(expected[k][1])));
    EXPECT_NEAR(std::stod(row[std::size_t(c)]), expected[k][2], 1e-8 * expected[k][2]);
    EXPECT_NEAR(std::stod(row[std::size_t(d)]), expected[k][3], 1e-8 * expected[k][3]);
  }
}

// 10 000 periods of both legs through start, soft start and training, with
// the log on: the real-time thread allocates nothing.
TEST(BilateralSession, RealTimeThreadAllocatesNothing) {
  const Scenario sc = Scenario::builtin_bilateral();
  BilateralPlc plc = make_plc(sc, gait_postures(sc));
  ScratchDir dir("rlc_bilateral_alloc");
  SessionConfig cfg = quick_session(2.0);
  cfg.log_path = dir.file("session.csv");
  cfg.log_capacity = std::size_t(1) << 15;
  with_rlc_session(sc, plc, cfg, [&](auto& s) {
    ASSERT_EQ(s.post(command(K::kStart)), CommandStatus::kOk);
    std::size_t allocations = 0;
    {
      test::AllocationCounter counter;
      for (int k = 0; k < 10000; ++k) {
        if (k == 5000) (void)s.post(command(K::kSetSpeed, 1.1));
        (void)s.step();
        (void)s.status();
      }
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0u);
    EXPECT_EQ(s.state(), SessionState::kTraining);
    s.close();
  });
}

// A one-leg scenario, a state predictor, and a leg's supervisor bounds that
// are not its solver's: refused at construction, naming the field and leg.
TEST(BilateralSession, ConfigurationErrorsNameTheFieldAndTheLeg) {
  const Scenario bilateral = Scenario::builtin_bilateral();
  BilateralPlc plc = make_plc(bilateral, gait_postures(bilateral));
  const auto message = [&](const Scenario& sc) -> std::string {
    try {
      with_bilateral_session(sc, plc, quick_session(), [](auto&) {});
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(message(Scenario::builtin_default()).find("patient.left"), std::string::npos);
  Scenario predicted = bilateral;
  predicted.loop.prediction_horizon_s = 0.002;
  EXPECT_NE(message(predicted).find("loop.prediction_horizon_s"), std::string::npos);

  // By hand: the right leg's supervisor with another T_max than its solver's.
  const Scenario right = bilateral.leg_scenario(LegSide::kRight);
  const Scenario left = bilateral.leg_scenario(LegSide::kLeft);
  using Gait = ScenarioGait;
  using Trajectory = SoftStartTrajectory<double, 2, Gait>;
  using Controller = PdController<double, 2, Trajectory>;
  using Solver = BoundedTensionSolver<double>;
  auto wrong = right.supervisor_config();
  wrong.tension.max_n[3] += 1;
  try {
    BilateralTherapySession<Gait, Controller, Solver, BilateralPlc> s(
        bilateral.joint_trajectory(),
        [&](const Trajectory& t, LegSide) { return Controller(t, bilateral.pd_gains()); },
        {Solver(left.tension_limits()), Solver(right.tension_limits())}, plc,
        {left.rope_geometry(), right.rope_geometry()}, bilateral.control_loop_config(),
        {left.supervisor_config(), wrong}, quick_session());
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bilateral.right.supervisor.tension.max_n[3]"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
