// Every row of the session's transition table (session/state_machine.hpp),
// driven on the stub PLC by the cause a real session meets: the operator's
// command, the PLC executing torque, the blend's end, a latched fault. Each
// case reaches the row's stage the way a session does, causes the event and
// checks the stage it lands in and the action's effect. Every operator command
// the table does not list for a stage is refused and changes nothing; the
// session's rate limits (guidance, speed) hold period by period.
#include "session_fixture.hpp"

#include <rlc/session/state_machine.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace rlc;
using rlc::test::command;
using rlc::test::Plc;
using rlc::test::quick_session;
using K = OperatorCommandKind;
using St = SessionStage;
using Ev = SessionEvent;

namespace {

constexpr double kRampS = 0.5;

template <typename S>
bool step_while(S& s, St stage, long max_periods) {
  for (long k = 0; k < max_periods && s.stage() == stage; ++k) (void)s.step();
  return s.stage() != stage;
}

/// From a fresh session, the way a session gets there.
template <typename S>
void reach(S& s, St stage) {
  (void)s.step();
  if (stage == St::kIdle) return;
  if (stage == St::kFault) {
    ASSERT_EQ(s.handle(command(K::kEmergencyStop)), CommandStatus::kOk);
    return;
  }
  ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
  if (stage == St::kAwaitingPlc) return;
  ASSERT_TRUE(step_while(s, St::kAwaitingPlc, 1000));
  if (stage == St::kRampingUp) return;
  ASSERT_TRUE(step_while(s, St::kRampingUp, 100000));
  if (stage == St::kTraining) return;
  ASSERT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);
  if (stage == St::kRampingDown) return;
  ASSERT_TRUE(step_while(s, St::kRampingDown, 100000));
}

std::optional<K> operator_command(Ev e) {
  switch (e) {
    case Ev::kStart:
      return K::kStart;
    case Ev::kSoftStop:
      return K::kSoftStop;
    case Ev::kResetFault:
      return K::kResetFault;
    case Ev::kEmergencyStop:
      return K::kEmergencyStop;
    default:
      return std::nullopt;
  }
}

/// Causes `e` in the session's current stage.
template <typename S>
void cause(S& s, Plc& plc, Ev e) {
  const St from = s.stage();
  if (const auto k = operator_command(e)) {
    EXPECT_EQ(s.handle(command(*k)), CommandStatus::kOk);
  } else if (e == Ev::kFault) {
    plc.set_emergency_stop(true);  // the PLC reports its chain open: the supervisor latches
    (void)s.step();
  } else {  // kTorqueActive, kOnGait, kAtRest: what the next periods bring
    EXPECT_TRUE(step_while(s, from, 100000)) << to_string(e);
  }
}

/// The effect of the row's action, right after it fired.
template <typename S>
void expect_action(S& s, SessionAction a) {
  const auto mode = s.transition().mode();
  switch (a) {
    case SessionAction::kAwaitPlc:
    case SessionAction::kCancel:
      EXPECT_EQ(mode, GaitMode::kResting);  // nothing moves
      EXPECT_FALSE(s.supervisor().faulted());
      break;
    case SessionAction::kBeginRamp:
    case SessionAction::kRampUp:
      EXPECT_EQ(mode, GaitMode::kStarting);
      EXPECT_EQ(s.loop().command().mode, PlcMode::kTorque);
      break;
    case SessionAction::kTrain:
      EXPECT_EQ(mode, GaitMode::kWalking);
      (void)s.step();
      EXPECT_FALSE(s.controller().learning_frozen());
      break;
    case SessionAction::kRampDown:
      EXPECT_EQ(mode, GaitMode::kStopping);
      break;
    case SessionAction::kFinish:
      EXPECT_EQ(mode, GaitMode::kResting);
      EXPECT_TRUE(s.supervisor().holding());
      (void)s.step();
      EXPECT_EQ(s.loop().command().mode, PlcMode::kIdle);
      EXPECT_TRUE(s.finished());
      break;
    case SessionAction::kEnterFault:
      EXPECT_TRUE(s.supervisor().faulted());
      EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kPlcFault);
      EXPECT_TRUE(s.controller().learning_frozen());
      EXPECT_TRUE(s.supervisor().holding());
      break;
    case SessionAction::kEmergencyStop:
    case SessionAction::kTripAgain:
      EXPECT_TRUE(s.supervisor().faulted());
      EXPECT_TRUE(s.controller().learning_frozen());
      EXPECT_TRUE(s.step().loop.safe_output);
      break;
    case SessionAction::kReset:
      EXPECT_FALSE(s.supervisor().faulted());
      EXPECT_EQ(mode, GaitMode::kResting);
      (void)s.step();
      EXPECT_EQ(s.loop().command().mode, PlcMode::kFaultReset);
      break;
  }
}

}  // namespace

TEST(SessionStateMachine, EveryRowOfTheTableHappensAsWritten) {
  const Scenario sc = test::session_scenario();
  for (const SessionTransition& row : kSessionTransitions) {
    SCOPED_TRACE(std::string(to_string(row.from)) + " + " + std::string(to_string(row.event)) +
                 " -> " + std::string(to_string(row.to)));
    Plc plc(simulated_plc_config(sc), sc.disturbance_model());
    test::with_rlc_session(sc, plc, quick_session(kRampS), [&](auto& s) {
      reach(s, row.from);
      ASSERT_EQ(s.stage(), row.from);
      cause(s, plc, row.event);
      EXPECT_EQ(s.stage(), row.to);
      EXPECT_EQ(s.state(), public_state(row.to));
      expect_action(s, row.action);
    });
  }
}

TEST(SessionStateMachine, EveryCommandTheTableDoesNotListIsRefusedAndChangesNothing) {
  const Scenario sc = test::session_scenario();
  int refused = 0;
  for (const St stage : {St::kIdle, St::kAwaitingPlc, St::kRampingUp, St::kTraining,
                         St::kRampingDown, St::kDone, St::kFault})
    for (const Ev e : {Ev::kStart, Ev::kSoftStop, Ev::kResetFault, Ev::kEmergencyStop}) {
      if (find_transition(stage, e)) continue;
      SCOPED_TRACE(std::string(to_string(stage)) + " + " + std::string(to_string(e)));
      Plc plc(simulated_plc_config(sc), sc.disturbance_model());
      test::with_rlc_session(sc, plc, quick_session(kRampS), [&](auto& s) {
        reach(s, stage);
        const auto mode = s.transition().mode();
        EXPECT_EQ(s.handle(command(*operator_command(e))), CommandStatus::kWrongState);
        EXPECT_EQ(s.stage(), stage);
        EXPECT_EQ(s.transition().mode(), mode);
      });
      ++refused;
    }
  // Start in 5 stages (all but idle and ramping down), soft stop in 4 (idle,
  // ramping down, done, fault), fault reset in the 6 but fault: 15 pairs.
  EXPECT_EQ(refused, 15);
}

// Guidance changes at most dt / ramp_s per period (no step in the learned
// feed-forward): from 1 to 0 takes ramp_s, period by period.
TEST(SessionStateMachine, GuidanceFollowsItsTargetAtOneOverRampSecondsPerSecond) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  test::with_rlc_session(sc, plc, quick_session(kRampS), [&](auto& s) {
    reach(s, St::kTraining);
    const double dt = sc.simulation.dt_s, step = dt / kRampS;
    const long periods = std::lround(kRampS / dt);
    ASSERT_EQ(s.handle(command(K::kSetGuidance, 0.0)), CommandStatus::kOk);
    double g = s.transition().walking_guidance();
    ASSERT_EQ(g, 1.0);
    for (long k = 1; k <= periods; ++k) {
      (void)s.step();
      const double now = s.transition().walking_guidance();
      ASSERT_NEAR(g - now, step, 1e-9) << "period " << k;
      g = now;
    }
    EXPECT_NEAR(g, 0.0, 1e-9);
    (void)s.step();
    EXPECT_EQ(s.transition().walking_guidance(), g);  // on the target: it stays
  });
}

// Speed changes at most max_speed_change_per_s × dt per period.
TEST(SessionStateMachine, SpeedFollowsItsTargetAtTheRateLimit) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  test::with_rlc_session(sc, plc, quick_session(kRampS), [&](auto& s) {
    reach(s, St::kTraining);
    const double dt = sc.simulation.dt_s;
    const double rate = s.loop().config().max_speed_change_per_s;
    ASSERT_EQ(s.handle(command(K::kSetSpeed, 1.2)), CommandStatus::kOk);
    double v = s.loop().clock().speed_factor();
    const long periods = std::lround((1.2 - v) / (rate * dt));
    for (long k = 1; k <= 2000; ++k) {
      (void)s.step();
      const double now = s.loop().clock().speed_factor();
      ASSERT_LE(now - v, rate * dt * (1 + 1e-9)) << "period " << k;
      ASSERT_GE(now, v) << "period " << k;
      v = now;
    }
    EXPECT_LT(v, 1.2);  // 2000 periods are far fewer than the ramp needs
    EXPECT_GT(periods, 2000);
  });
}
