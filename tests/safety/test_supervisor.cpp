// SafetySupervisor unit tests: every check against limits written here in
// degrees/SI from the issue (not read back from the code), the latch, the
// watchdogs, configuration errors, allocation-free per-period calls.
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/safety/safety.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include "alloc_counter.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <set>
#include <string>

namespace {

template <typename S>
S deg(double d) {
  return S(d * std::numbers::pi / 180.0);
}

template <typename T>
class SupervisorTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SupervisorTyped, Scalars);

template <typename S>
using Sup = rlc::SafetySupervisor<S, 2, 6>;

// A plausible mid-gait sample: hip 5°, knee 20°, moving slowly, on target.
template <typename S>
rlc::SupervisedFeedback<S, 2> sample(std::int32_t echo) {
  rlc::SupervisedFeedback<S, 2> f;
  f.position_rad << deg<S>(5), deg<S>(20);
  f.velocity_rad_s << S(0.5), S(-1.0);
  f.desired_position_rad = f.position_rad;
  f.sequence_echo = echo;
  return f;
}

// Drives `n` good periods (echo advancing with the commands sent).
template <typename S>
void run_good(Sup<S>& s, int n) {
  for (int k = 0; k < n; ++k) {
    const auto seq = s.next_sequence();
    ASSERT_EQ(s.check_feedback(sample<S>(seq - 1)), rlc::SafetyVerdict::kOk) << k;
    ASSERT_EQ(s.on_write(rlc::TransportStatus::kOk), rlc::SafetyVerdict::kOk);
  }
}

TYPED_TEST(SupervisorTyped, LegPresetIsTheHumanRangeOfMotion) {
  using S = TypeParam;
  const auto c = rlc::presets::leg_supervisor<S>();
  // The documented range of motion: hip −30°…120°, knee flexion 0°…120°.
  EXPECT_NEAR(c.position_limits.lower_rad[0], deg<S>(-30), 1e-6);
  EXPECT_NEAR(c.position_limits.upper_rad[0], deg<S>(120), 1e-6);
  EXPECT_NEAR(c.position_limits.lower_rad[1], deg<S>(0), 1e-6);
  EXPECT_NEAR(c.position_limits.upper_rad[1], deg<S>(120), 1e-6);
  EXPECT_NO_THROW(c.validate());
  // The velocity limits sit above the paper gait's peaks (computed here).
  const auto traj = rlc::presets::paper_gait<S>();
  for (int k = 0; k < 4000; ++k) {
    const auto p = traj.at_phase(S(k) / S(4000));
    for (int i = 0; i < 2; ++i) EXPECT_LT(std::abs(p.velocity[i]), c.max_velocity_rad_s[i] / 2);
  }
}

TYPED_TEST(SupervisorTyped, GoodSamplesProceedAndNothingLatches) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  run_good(s, 100);
  EXPECT_FALSE(s.faulted());
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kNone);
  EXPECT_EQ(s.period(), 100);
}

TYPED_TEST(SupervisorTyped, NonFiniteFeedbackLatchesAtOnce) {
  using S = TypeParam;
  const S bad[] = {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                   -std::numeric_limits<S>::infinity()};
  for (int field = 0; field < 4; ++field)
    for (S b : bad) {
      Sup<S> s(rlc::presets::leg_supervisor<S>());
      run_good(s, 5);
      auto f = sample<S>(s.next_sequence() - 1);
      if (field < 2)
        f.position_rad[field] = b;
      else
        f.velocity_rad_s[field - 2] = b;
      EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
      EXPECT_EQ(s.fault().reason, rlc::FaultReason::kNonFiniteFeedback);
      EXPECT_EQ(s.fault().period, 6);  // the very period the sample arrived
      EXPECT_EQ(s.fault().index, field);
    }
}

TYPED_TEST(SupervisorTyped, RangeOfMotionWithRuntimeMargin) {
  using S = TypeParam;
  const auto c = rlc::presets::leg_supervisor<S>();
  const double margin_deg = 5.0;  // documented default
  // {joint, angle just inside, angle just outside} in degrees.
  const double cases[4][3] = {{0, -30 - margin_deg + 0.05, -30 - margin_deg - 0.05},
                              {0, 120 + margin_deg - 0.05, 120 + margin_deg + 0.05},
                              {1, 0 - margin_deg + 0.05, 0 - margin_deg - 0.05},
                              {1, 120 + margin_deg - 0.05, 120 + margin_deg + 0.05}};
  for (const auto& cs : cases) {
    const int j = int(cs[0]);
    for (int outside = 0; outside < 2; ++outside) {
      Sup<S> s(c);
      auto f = sample<S>(0);
      f.position_rad[j] = deg<S>(cs[1 + outside]);
      f.desired_position_rad = f.position_rad;  // tracking is not the issue here
      const auto v = s.check_feedback(f);
      if (outside) {
        EXPECT_EQ(v, rlc::SafetyVerdict::kLatched) << j << " " << cs[2];
        EXPECT_EQ(s.fault().reason, rlc::FaultReason::kPositionLimit);
        EXPECT_EQ(s.fault().index, j);
      } else {
        EXPECT_EQ(v, rlc::SafetyVerdict::kOk) << j << " " << cs[1];
      }
    }
  }
}

TYPED_TEST(SupervisorTyped, TighterPatientLimitsApply) {
  using S = TypeParam;
  auto c = rlc::presets::leg_supervisor<S>();
  c.position_limits.upper_rad[1] = deg<S>(60);  // this patient's knee: 60° at most
  Sup<S> s(c);
  auto f = sample<S>(0);
  f.position_rad[1] = deg<S>(66);
  f.desired_position_rad = f.position_rad;
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kPositionLimit);
  EXPECT_NEAR(s.fault().limit, deg<S>(65), 1e-5);  // 60° + 5° margin
}

TYPED_TEST(SupervisorTyped, VelocityLimit) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  run_good(s, 3);
  auto f = sample<S>(s.next_sequence() - 1);
  f.velocity_rad_s[1] = S(-6.1);  // knee limit 6 rad/s
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kVelocityLimit);
  EXPECT_EQ(s.fault().index, 1);
}

// Every per-joint (per-rope) limit against the RIGHT joint's value: with
// different limits per joint, a value between them passes on the joint with
// the looser limit and latches on the tighter one, naming that joint. Both
// orders (hip tighter, knee tighter), so comparing every joint with one
// joint's limit (e.g. max_velocity_rad_s[0]) fails here.
enum class JointLimitKind {
  kVelocity,
  kTrackingError,
  kTorque,
  kUpperPosition,
  kLowerPosition,
  kPositionMargin,
  kSensorJump
};

template <typename S>
struct JointLimitCase {
  rlc::SupervisorConfig<S, 2, 6> config;
  rlc::FaultReason reason;
  S tight_limit;  ///< the limit the latch must report
};

// Config with joint `tight` strictly tighter than the other for `kind`, and
// applies the in-between value to joint `j` of the sample / torque.
template <typename S>
JointLimitCase<S> joint_limit_case(JointLimitKind kind, int tight) {
  auto c = rlc::presets::leg_supervisor<S>();
  c.position_limits.lower_rad.setConstant(deg<S>(-30));
  c.position_limits.upper_rad.setConstant(deg<S>(120));
  const int loose = 1 - tight;
  switch (kind) {
    case JointLimitKind::kVelocity:
      c.max_velocity_rad_s[tight] = S(3);
      c.max_velocity_rad_s[loose] = S(5);
      return {c, rlc::FaultReason::kVelocityLimit, S(3)};
    case JointLimitKind::kTrackingError:
      c.max_tracking_error_rad[tight] = deg<S>(10);
      c.max_tracking_error_rad[loose] = deg<S>(20);
      return {c, rlc::FaultReason::kTrackingError, deg<S>(10)};
    case JointLimitKind::kTorque:
      c.max_torque_nm[tight] = S(30);
      c.max_torque_nm[loose] = S(50);
      return {c, rlc::FaultReason::kTorqueLimit, S(30)};
    case JointLimitKind::kUpperPosition:
      c.position_margin_rad.setZero();
      c.position_limits.upper_rad[tight] = deg<S>(60);
      c.position_limits.upper_rad[loose] = deg<S>(100);
      return {c, rlc::FaultReason::kPositionLimit, deg<S>(60)};
    case JointLimitKind::kLowerPosition:
      c.position_margin_rad.setZero();
      c.position_limits.lower_rad[tight] = deg<S>(-10);
      c.position_limits.lower_rad[loose] = deg<S>(-40);
      return {c, rlc::FaultReason::kPositionLimit, deg<S>(-10)};
    case JointLimitKind::kPositionMargin:
      c.position_limits.upper_rad.setConstant(deg<S>(90));
      c.position_margin_rad[tight] = deg<S>(2);
      c.position_margin_rad[loose] = deg<S>(8);
      return {c, rlc::FaultReason::kPositionLimit, deg<S>(92)};
    case JointLimitKind::kSensorJump:
      // Allowed jump in one 1 ms period: v_max·0.001 + 3°, i.e. 0.0539 rad
      // (v_max 1.5) on the tight joint and 0.1524 rad (v_max 100) on the other.
      c.max_velocity_rad_s[tight] = S(1.5);
      c.max_velocity_rad_s[loose] = S(100);
      c.max_tracking_error_rad.setConstant(S(10));
      return {c, rlc::FaultReason::kSensorJump, S(1.5) * S(0.001) + c.max_position_jump_rad};
  }
  return {c, rlc::FaultReason::kNone, S(0)};
}

// The verdict for the in-between value of `kind` on joint `j`.
template <typename S>
rlc::SafetyVerdict apply_between(Sup<S>& s, JointLimitKind kind, int j) {
  using V = typename Sup<S>::Vector;
  if (kind == JointLimitKind::kTorque) {
    V tau(S(1), S(-1));
    tau[j] = S(-40);  // between 30 and 50 N·m
    return s.check_torque(tau);
  }
  if (kind == JointLimitKind::kSensorJump) run_good(s, 1);  // a previous sample
  auto f = sample<S>(s.next_sequence() - 1);
  switch (kind) {
    case JointLimitKind::kVelocity:
      f.velocity_rad_s[j] = S(-4);  // between 3 and 5 rad/s
      break;
    case JointLimitKind::kTrackingError:
      f.desired_position_rad[j] = f.position_rad[j] + deg<S>(15);  // between 10° and 20°
      break;
    case JointLimitKind::kUpperPosition:
      f.position_rad[j] = deg<S>(80);  // between 60° and 100°
      f.desired_position_rad = f.position_rad;
      break;
    case JointLimitKind::kLowerPosition:
      f.position_rad[j] = deg<S>(-25);  // between −40° and −10°
      f.desired_position_rad = f.position_rad;
      break;
    case JointLimitKind::kPositionMargin:
      f.position_rad[j] = deg<S>(95);  // between 90° + 2° and 90° + 8°
      f.desired_position_rad = f.position_rad;
      break;
    case JointLimitKind::kSensorJump:
      f.position_rad[j] += S(0.1);  // between 0.0539 and 0.1524 rad
      f.desired_position_rad = f.position_rad;
      break;
    case JointLimitKind::kTorque:
      break;
  }
  return s.check_feedback(f);
}

TYPED_TEST(SupervisorTyped, EveryPerJointLimitUsesItsOwnJointsLimit) {
  using S = TypeParam;
  for (const auto kind :
       {JointLimitKind::kVelocity, JointLimitKind::kTrackingError, JointLimitKind::kTorque,
        JointLimitKind::kUpperPosition, JointLimitKind::kLowerPosition,
        JointLimitKind::kPositionMargin, JointLimitKind::kSensorJump}) {
    for (int tight = 0; tight < 2; ++tight) {
      const auto cs = joint_limit_case<S>(kind, tight);
      const int loose = 1 - tight;
      {  // legal for the looser joint
        Sup<S> s(cs.config);
        EXPECT_EQ(apply_between(s, kind, loose), rlc::SafetyVerdict::kOk)
            << "kind " << int(kind) << ", tight joint " << tight;
        EXPECT_FALSE(s.faulted()) << s.fault().message();
      }
      {  // the mirror case: the same value on the tighter joint latches, naming it
        Sup<S> s(cs.config);
        EXPECT_EQ(apply_between(s, kind, tight), rlc::SafetyVerdict::kLatched)
            << "kind " << int(kind) << ", tight joint " << tight;
        EXPECT_EQ(s.fault().reason, cs.reason) << s.fault().message();
        EXPECT_EQ(s.fault().index, tight) << s.fault().message();
        EXPECT_NEAR(double(s.fault().limit), double(cs.tight_limit), 1e-5) << s.fault().message();
        EXPECT_EQ(s.check_feedback(sample<S>(s.next_sequence() - 1)), rlc::SafetyVerdict::kLatched);
      }
    }
  }
}

// The same for the per-rope tension limits: a tension between two ropes'
// upper (lower) limits passes on the looser rope and latches on the tighter.
TYPED_TEST(SupervisorTyped, EveryPerRopeTensionLimitUsesItsOwnRopesLimit) {
  using S = TypeParam;
  using T = typename Sup<S>::Tensions;
  for (int tight = 0; tight < 6; ++tight) {
    const int loose = (tight + 3) % 6;
    for (const bool upper : {true, false}) {
      auto c = rlc::presets::leg_supervisor<S>();
      if (upper) {
        c.tension.max_n[tight] = S(200);  // others 400 N
      } else {
        c.tension.min_n[tight] = S(50);  // others 10 N
      }
      const S between = upper ? S(300) : S(30);
      T t = T::Constant(S(100));
      t[loose] = between;
      Sup<S> ok(c);
      EXPECT_EQ(ok.check_tensions(t, rlc::TensionStatus::kOk), rlc::SafetyVerdict::kOk)
          << "rope " << loose << " " << ok.fault().message();
      t = T::Constant(S(100));
      t[tight] = between;
      Sup<S> bad(c);
      EXPECT_EQ(bad.check_tensions(t, rlc::TensionStatus::kOk), rlc::SafetyVerdict::kLatched)
          << "rope " << tight;
      EXPECT_EQ(bad.fault().reason, rlc::FaultReason::kTensionLimit);
      EXPECT_EQ(bad.fault().index, tight);
      EXPECT_EQ(bad.fault().limit, upper ? S(200) : S(50));
    }
  }
}

TYPED_TEST(SupervisorTyped, ThirtyDegreeSpikeIsASensorJump) {
  using S = TypeParam;
  for (int j = 0; j < 2; ++j)
    for (double sign : {1.0, -1.0}) {
      auto c = rlc::presets::leg_supervisor<S>();
      c.max_tracking_error_rad.setConstant(S(10));  // isolate the jump check
      Sup<S> s(c);
      run_good(s, 5);
      auto f = sample<S>(s.next_sequence() - 1);
      f.position_rad[j] += S(sign) * deg<S>(30);
      f.desired_position_rad = f.position_rad;
      if (j == 1 && sign < 0) f.position_rad[j] = deg<S>(-1);  // stay in the ROM margin
      EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
      EXPECT_EQ(s.fault().reason, rlc::FaultReason::kSensorJump) << j << " " << sign;
      EXPECT_EQ(s.fault().index, j);
    }
  // A change a moving joint can make in 1 ms (plus noise) is not a jump:
  // v_max·dt + 3° = 4·0.001 rad + 3°.
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  run_good(s, 5);
  auto f = sample<S>(s.next_sequence() - 1);
  f.position_rad[0] += deg<S>(3) + S(0.0039);
  f.desired_position_rad = f.position_rad;
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kOk);
}

TYPED_TEST(SupervisorTyped, TrackingErrorLimit) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  auto f = sample<S>(0);
  f.desired_position_rad[0] = f.position_rad[0] - deg<S>(14.9);
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kOk);
  s.next_sequence();
  f = sample<S>(1);
  f.desired_position_rad[1] = f.position_rad[1] + deg<S>(15.1);
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kTrackingError);
  EXPECT_EQ(s.fault().index, 1);
  EXPECT_NEAR(s.fault().value, -deg<S>(15.1), 1e-5);
}

TYPED_TEST(SupervisorTyped, FrozenEchoHoldsThenLatchesStale) {
  using S = TypeParam;
  for (int k : {0, 1, 2, 5}) {
    auto c = rlc::presets::leg_supervisor<S>();
    c.max_stale_periods = k;
    Sup<S> s(c);
    run_good(s, 10);
    const std::int32_t frozen_echo = s.last_sequence() - 1;
    // From now on the echo never advances although commands keep going out.
    for (int p = 1; p <= k + 1; ++p) {
      s.next_sequence();
      const auto v = s.check_feedback(sample<S>(frozen_echo));
      if (p <= k) {
        EXPECT_EQ(v, rlc::SafetyVerdict::kSafeOutput) << "k=" << k << " p=" << p;
        EXPECT_FALSE(s.faulted());
      } else {
        EXPECT_EQ(v, rlc::SafetyVerdict::kLatched) << "k=" << k;
        EXPECT_EQ(s.fault().reason, rlc::FaultReason::kFeedbackStale);
        EXPECT_EQ(s.fault().period, 10 + k + 1);
      }
    }
  }
}

TYPED_TEST(SupervisorTyped, ShortStaleGapRecoversWithoutFault) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());  // 2 periods bridged
  run_good(s, 10);
  const std::int32_t e = s.last_sequence() - 1;
  s.next_sequence();
  EXPECT_EQ(s.check_feedback(sample<S>(e)), rlc::SafetyVerdict::kSafeOutput);
  s.next_sequence();
  EXPECT_EQ(s.check_feedback(sample<S>(e)), rlc::SafetyVerdict::kSafeOutput);
  s.next_sequence();
  EXPECT_EQ(s.check_feedback(sample<S>(s.last_sequence() - 1)), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.stale_periods(), 0);
  run_good(s, 10);
  EXPECT_FALSE(s.faulted());
}

TYPED_TEST(SupervisorTyped, CallerStaleFlagAndEchoFromTheFuture) {
  using S = TypeParam;
  auto c = rlc::presets::leg_supervisor<S>();
  c.max_stale_periods = 0;
  {
    Sup<S> s(c);
    run_good(s, 3);
    auto f = sample<S>(s.next_sequence() - 1);
    f.stale = true;
    EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
    EXPECT_EQ(s.fault().reason, rlc::FaultReason::kFeedbackStale);
  }
  {
    Sup<S> s(c);
    run_good(s, 3);
    s.next_sequence();
    // Echo of a sequence never sent: not fresh.
    EXPECT_EQ(s.check_feedback(sample<S>(s.last_sequence() + 5)), rlc::SafetyVerdict::kLatched);
  }
}

TYPED_TEST(SupervisorTyped, TransportTimeoutsLatchAfterTheWindow) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  run_good(s, 10);
  for (int p = 1; p <= 3; ++p) {
    s.next_sequence();
    auto f = sample<S>(0);
    f.read_status = rlc::TransportStatus::kTimeout;
    f.position_rad.setConstant(std::numeric_limits<S>::quiet_NaN());  // not looked at
    const auto v = s.check_feedback(f);
    EXPECT_EQ(v, p <= 2 ? rlc::SafetyVerdict::kSafeOutput : rlc::SafetyVerdict::kLatched) << p;
  }
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kFeedbackTimeout);
  EXPECT_EQ(s.fault().detail, int(rlc::TransportStatus::kTimeout));
}

TYPED_TEST(SupervisorTyped, CorruptBlockAndPlcFaultLatchAtOnce) {
  using S = TypeParam;
  {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    run_good(s, 4);
    auto f = sample<S>(s.next_sequence() - 1);
    f.read_status = rlc::TransportStatus::kBadBlock;
    EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
    EXPECT_EQ(s.fault().reason, rlc::FaultReason::kCorruptFeedback);
  }
  for (std::uint16_t bit : {rlc::plc_status::kEmergencyStop, rlc::plc_status::kFault,
                            rlc::plc_status::kWatchdogExpired}) {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    auto f = sample<S>(0);
    f.plc_status_word = std::uint16_t(rlc::plc_status::kReady | bit);
    EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
    EXPECT_EQ(s.fault().reason, rlc::FaultReason::kPlcFault);
  }
  {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    auto f = sample<S>(0);
    f.data_invalid = true;
    EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
    EXPECT_EQ(s.fault().reason, rlc::FaultReason::kPlcFault);
  }
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  auto f = sample<S>(0);
  f.plc_fault_bits = rlc::plc_fault::kOverTension;
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kPlcFault);
  // Ready/enabled/torque/clamped bits are not faults.
  Sup<S> ok(rlc::presets::leg_supervisor<S>());
  f = sample<S>(0);
  f.plc_status_word = rlc::plc_status::kReady | rlc::plc_status::kDrivesEnabled |
                      rlc::plc_status::kTorqueActive | rlc::plc_status::kSetpointClamped |
                      rlc::plc_status::kReferenced;
  EXPECT_EQ(ok.check_feedback(f), rlc::SafetyVerdict::kOk);
}

TYPED_TEST(SupervisorTyped, LatchKeepsTheFirstFaultUntilReset) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  run_good(s, 5);
  auto f = sample<S>(s.next_sequence() - 1);
  f.velocity_rad_s[0] = S(9);
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
  const auto first = s.fault();
  ASSERT_EQ(first.reason, rlc::FaultReason::kVelocityLimit);
  // Perfect data afterwards changes nothing, another violation neither.
  for (int k = 0; k < 20; ++k) {
    const auto seq = s.next_sequence();
    EXPECT_EQ(s.check_feedback(sample<S>(seq - 1)), rlc::SafetyVerdict::kLatched);
    typename Sup<S>::Vector tau(S(1), S(1));
    EXPECT_EQ(s.check_torque(tau), rlc::SafetyVerdict::kLatched);
    EXPECT_EQ(s.check_tensions(s.safe_tensions_n(), rlc::TensionStatus::kOk),
              rlc::SafetyVerdict::kLatched);
  }
  auto g = sample<S>(s.last_sequence() - 1);
  g.position_rad[1] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(s.check_feedback(g), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, first.reason);
  EXPECT_EQ(s.fault().period, first.period);
  // The safe output: every rope at its preload T_min = 10 N.
  for (int r = 0; r < 6; ++r) EXPECT_EQ(s.safe_tensions_n()[r], S(10));
  s.reset();
  EXPECT_FALSE(s.faulted());
  run_good(s, 10);
  EXPECT_FALSE(s.faulted());
}

TYPED_TEST(SupervisorTyped, ExternalStopLatches) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  run_good(s, 2);
  EXPECT_EQ(s.trip(), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kExternalStop);
  EXPECT_EQ(s.check_feedback(sample<S>(s.next_sequence() - 1)), rlc::SafetyVerdict::kLatched);
}

TYPED_TEST(SupervisorTyped, CommandChecks) {
  using S = TypeParam;
  using V = typename Sup<S>::Vector;
  {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    EXPECT_EQ(s.check_torque(V(S(59.9), S(-39.9))), rlc::SafetyVerdict::kOk);
    EXPECT_EQ(s.check_torque(V(S(1), S(-40.1))), rlc::SafetyVerdict::kLatched);  // knee 40 N·m
    EXPECT_EQ(s.fault().reason, rlc::FaultReason::kTorqueLimit);
    EXPECT_EQ(s.fault().index, 1);
  }
  {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    EXPECT_EQ(s.check_torque(V(std::numeric_limits<S>::quiet_NaN(), S(0))),
              rlc::SafetyVerdict::kLatched);
    EXPECT_EQ(s.fault().reason, rlc::FaultReason::kNonFiniteCommand);
  }
  for (auto st : {rlc::ControlStatus::kInvalidInput, rlc::ControlStatus::kInvalidStep,
                  rlc::ControlStatus::kTrackingErrorLimit}) {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    rlc::ControlOutput<S, 2> out;
    out.status = st;
    EXPECT_EQ(s.check_command(out), rlc::SafetyVerdict::kLatched);
    EXPECT_EQ(s.fault().reason, rlc::FaultReason::kControllerFault);
    EXPECT_EQ(s.fault().detail, int(st));
  }
  for (auto st :
       {rlc::ControlStatus::kOk, rlc::ControlStatus::kSaturated, rlc::ControlStatus::kFrozen}) {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    rlc::ControlOutput<S, 2> out;
    out.status = st;
    EXPECT_EQ(s.check_command(out), rlc::SafetyVerdict::kOk);
  }
}

TYPED_TEST(SupervisorTyped, TensionChecks) {
  using S = TypeParam;
  using T = typename Sup<S>::Tensions;
  const T mid = T::Constant(S(205));
  for (int r = 0; r < 6; ++r)
    for (S bad : {S(9.99), S(400.01), std::numeric_limits<S>::quiet_NaN()}) {
      Sup<S> s(rlc::presets::leg_supervisor<S>());
      T t = mid;
      t[r] = bad;
      EXPECT_EQ(s.check_tensions(t, rlc::TensionStatus::kOk), rlc::SafetyVerdict::kLatched);
      EXPECT_EQ(s.fault().reason, std::isfinite(bad) ? rlc::FaultReason::kTensionLimit
                                                     : rlc::FaultReason::kNonFiniteCommand);
    }
  {
    Sup<S> s(rlc::presets::leg_supervisor<S>());
    EXPECT_EQ(s.check_tensions(T::Constant(S(10)), rlc::TensionStatus::kAtBound),
              rlc::SafetyVerdict::kOk);
    EXPECT_EQ(s.check_tensions(T::Constant(S(400)), rlc::TensionStatus::kAtBound),
              rlc::SafetyVerdict::kOk);
  }
  // Infeasible τ: 20 periods tolerated, the 21st latches; a feasible one resets.
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  for (int k = 0; k < 20; ++k)
    EXPECT_EQ(s.check_tensions(mid, rlc::TensionStatus::kInfeasible), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.check_tensions(mid, rlc::TensionStatus::kOk), rlc::SafetyVerdict::kOk);
  for (int k = 0; k < 20; ++k)
    EXPECT_EQ(s.check_tensions(mid, rlc::TensionStatus::kDegenerate), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.check_tensions(mid, rlc::TensionStatus::kInfeasible), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kTensionInfeasible);
}

TYPED_TEST(SupervisorTyped, CommandHeartbeat) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  std::int32_t prev = s.last_sequence();
  for (int k = 0; k < 50; ++k) {
    const auto seq = s.next_sequence();
    EXPECT_EQ(seq, prev + 1);
    prev = seq;
  }
  // Two failed writes tolerated, the third in a row latches.
  EXPECT_EQ(s.on_write(rlc::TransportStatus::kTimeout), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.on_write(rlc::TransportStatus::kDisconnected), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.on_write(rlc::TransportStatus::kOk), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.on_write(rlc::TransportStatus::kTimeout), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.on_write(rlc::TransportStatus::kTimeout), rlc::SafetyVerdict::kOk);
  EXPECT_EQ(s.on_write(rlc::TransportStatus::kTimeout), rlc::SafetyVerdict::kLatched);
  EXPECT_EQ(s.fault().reason, rlc::FaultReason::kCommandHeartbeat);
}

TYPED_TEST(SupervisorTyped, SequenceWrapsAndEchoFreshnessSurvivesTheWrap) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  s.on_sequence_sent(std::numeric_limits<std::int32_t>::max() - 3);
  ASSERT_EQ(s.check_feedback(sample<S>(s.last_sequence() - 1)), rlc::SafetyVerdict::kOk);
  for (int k = 0; k < 10; ++k) {
    const auto seq = s.next_sequence();
    const auto echo = static_cast<std::int32_t>(static_cast<std::uint32_t>(seq) - 1u);
    ASSERT_EQ(s.check_feedback(sample<S>(echo)), rlc::SafetyVerdict::kOk) << k;
  }
  EXPECT_LT(s.last_sequence(), 0);  // wrapped
}

TYPED_TEST(SupervisorTyped, PaperGaitPassesOnlyThroughTheDocumentedKneeTolerance) {
  using S = TypeParam;
  const auto traj = rlc::presets::paper_gait<S>();
  // Independent fact: the paper's knee dips just below 0° near φ = 0.93.
  S min_knee = S(1);
  S at = S(0);
  for (int k = 0; k < 36000; ++k) {
    const S ph = S(k) / S(36000);
    const S q = traj.at_phase(ph).position[1];
    if (q < min_knee) {
      min_knee = q;
      at = ph;
    }
  }
  EXPECT_LT(min_knee, S(0));
  EXPECT_GT(min_knee, -deg<S>(0.05));
  EXPECT_NEAR(at, S(0.93), S(0.01));
  auto c = rlc::presets::leg_supervisor<S>();
  EXPECT_NO_THROW(Sup<S>(c).check_trajectory(traj));  // 0.1° tolerance
  c.trajectory_tolerance_rad = S(0);
  try {
    Sup<S>(c).check_trajectory(traj);
    ADD_FAILURE() << "no ConfigError with zero tolerance";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("supervisor.trajectory.joint[1]"), std::string::npos)
        << e.what();
  }
}

TYPED_TEST(SupervisorTyped, TrajectoryOutsideTheRangeIsRefused) {
  using S = TypeParam;
  const S k = deg<S>(1);
  auto hip = rlc::presets::paper_hip_deg<S>().scaled(k);
  auto knee = rlc::presets::paper_knee_deg<S>().scaled(k);
  auto knee_low = knee;
  knee_low.a0 -= deg<S>(5);  // 5° of hyperextension
  const rlc::JointTrajectory<S, 2, 8> bad({hip, knee_low}, rlc::presets::kPaperOmegaRadS<S>);
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  try {
    s.check_trajectory(bad);
    ADD_FAILURE() << "hyperextending gait accepted";
  } catch (const rlc::ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("supervisor.trajectory.joint[1]"), std::string::npos) << w;
    EXPECT_NE(w.find("range of motion"), std::string::npos) << w;
  }
  // A tighter patient limit refuses the unmodified gait (knee peaks ~50.7°).
  auto c = rlc::presets::leg_supervisor<S>();
  c.position_limits.upper_rad[1] = deg<S>(45);
  const rlc::JointTrajectory<S, 2, 8> good({hip, knee}, rlc::presets::kPaperOmegaRadS<S>);
  EXPECT_THROW(Sup<S>(c).check_trajectory(good), rlc::ConfigError);
  // Postures.
  EXPECT_NO_THROW(s.check_posture("rest", typename Sup<S>::Vector(S(0), deg<S>(5))));
  EXPECT_THROW(s.check_posture("rest", typename Sup<S>::Vector(S(0), -deg<S>(1))),
               rlc::ConfigError);
}

template <typename S, typename Mutate>
std::string config_error(Mutate m) {
  auto c = rlc::presets::leg_supervisor<S>();
  m(c);
  try {
    Sup<S> s(c);
  } catch (const rlc::ConfigError& e) {
    return e.what();
  }
  return "";
}

TYPED_TEST(SupervisorTyped, ConfigurationErrorsNameTheField) {
  using S = TypeParam;
  using C = rlc::SupervisorConfig<S, 2, 6>;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const std::pair<std::string, std::string> cases[] = {
      {"supervisor.period_s", config_error<S>([](C& c) { c.period_s = S(0); })},
      {"supervisor.position_limits.lower_rad[1]",
       config_error<S>([](C& c) { c.position_limits.lower_rad[1] = S(3); })},
      {"supervisor.position_limits.upper_rad[0]",
       config_error<S>([=](C& c) { c.position_limits.upper_rad[0] = nan; })},
      {"supervisor.position_margin_rad[0]",
       config_error<S>([](C& c) { c.position_margin_rad[0] = S(-1); })},
      {"supervisor.max_velocity_rad_s[1]",
       config_error<S>([](C& c) { c.max_velocity_rad_s[1] = S(0); })},
      {"supervisor.max_tracking_error_rad[0]",
       config_error<S>([](C& c) { c.max_tracking_error_rad[0] = S(-0.1); })},
      {"supervisor.max_torque_nm[1]", config_error<S>([=](C& c) { c.max_torque_nm[1] = nan; })},
      {"supervisor.trajectory_tolerance_rad",
       config_error<S>([](C& c) { c.trajectory_tolerance_rad = S(-1); })},
      {"supervisor.max_position_jump_rad",
       config_error<S>([](C& c) { c.max_position_jump_rad = S(0); })},
      {"tension_limits.max_n[3]", config_error<S>([](C& c) { c.tension.max_n[3] = S(5); })},
      {"supervisor.max_stale_periods", config_error<S>([](C& c) { c.max_stale_periods = -1; })},
      {"supervisor.max_write_failures", config_error<S>([](C& c) { c.max_write_failures = -2; })},
      {"supervisor.max_infeasible_periods",
       config_error<S>([](C& c) { c.max_infeasible_periods = -1; })},
  };
  for (const auto& [field, what] : cases) {
    EXPECT_NE(what.find(field), std::string::npos) << field << " -> '" << what << "'";
  }
}

TYPED_TEST(SupervisorTyped, PerPeriodCallsDoNotAllocate) {
  using S = TypeParam;
  Sup<S> s(rlc::presets::leg_supervisor<S>());
  typename Sup<S>::Vector tau(S(3), S(-2));
  typename Sup<S>::Tensions t = Sup<S>::Tensions::Constant(S(100));
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    const auto seq = s.next_sequence();
    (void)s.check_feedback(sample<S>(seq - 1));
    (void)s.check_torque(tau);
    (void)s.check_tensions(t, rlc::TensionStatus::kOk);
    (void)s.on_write(rlc::TransportStatus::kOk);
  }
  auto f = sample<S>(0);
  f.position_rad[0] = std::numeric_limits<S>::quiet_NaN();
  (void)s.check_feedback(f);  // the latch path too
  (void)s.check_feedback(sample<S>(0));
  s.reset();
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_FALSE(s.faulted());
}

TEST(Supervisor, ReasonsHaveDistinctTextAndTheRecordExplainsItself) {
  std::set<std::string> names, texts;
  for (int r = 0; r <= int(rlc::FaultReason::kOtherLegFault); ++r) {
    const auto n = std::string(rlc::to_string(rlc::FaultReason(r)));
    const auto t = std::string(rlc::describe(rlc::FaultReason(r)));
    EXPECT_NE(n, "unknown") << r;
    EXPECT_NE(t, "unknown") << r;
    // to_string: snake_case identifiers (status convention); describe: a sentence.
    EXPECT_EQ(n.find_first_not_of("abcdefghijklmnopqrstuvwxyz_"), std::string::npos) << n;
    names.insert(n);
    texts.insert(t);
  }
  EXPECT_EQ(names.size(), std::size_t(rlc::FaultReason::kOtherLegFault) + 1);
  EXPECT_EQ(texts.size(), std::size_t(rlc::FaultReason::kOtherLegFault) + 1);
  for (int v = 0; v <= int(rlc::SafetyVerdict::kLatched); ++v)
    EXPECT_NE(rlc::to_string(rlc::SafetyVerdict(v)), "unknown") << v;
  rlc::SafetySupervisor<double, 2> s(rlc::presets::leg_supervisor<double>());
  auto f = sample<double>(0);
  f.desired_position_rad[0] += 0.5;
  EXPECT_EQ(s.check_feedback(f), rlc::SafetyVerdict::kLatched);
  const std::string m = s.fault().message();
  EXPECT_NE(m.find("tracking error"), std::string::npos) << m;
  EXPECT_NE(m.find("index 0"), std::string::npos) << m;
  EXPECT_NE(m.find("at period 1"), std::string::npos) << m;
}

}  // namespace
