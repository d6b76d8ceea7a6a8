// The therapy session's state machine as one table: stage × event → stage,
// action. TherapySession fires the events (operator commands, what the loop
// observed) and performs the actions; nothing else changes its stage.
//
// A stage is finer than the public SessionState: the soft start first waits
// for the PLC (no blend yet, nothing moves), then ramps onto the gait.
// public_state() maps the stages onto SessionState, which the log, the status
// snapshot and the console show.
#pragma once

#include "rlc/session/session_state.hpp"

#include <array>
#include <cstdint>
#include <string_view>

namespace rlc {

enum class SessionStage : std::uint8_t {
  kIdle = 0,
  kAwaitingPlc,  ///< soft start asked for: waiting for the echo, the PLC ready and torque
  kRampingUp,    ///< soft start: blending from the measured posture onto the gait
  kTraining,
  kRampingDown,  ///< soft stop: blending back to rest
  kDone,
  kFault,
};

[[nodiscard]] constexpr std::string_view to_string(SessionStage s) noexcept {
  switch (s) {
    case SessionStage::kIdle:
      return "idle";
    case SessionStage::kAwaitingPlc:
      return "awaiting_plc";
    case SessionStage::kRampingUp:
      return "ramping_up";
    case SessionStage::kTraining:
      return "training";
    case SessionStage::kRampingDown:
      return "ramping_down";
    case SessionStage::kDone:
      return "done";
    case SessionStage::kFault:
      return "fault";
  }
  return "unknown";
}

/// The public state of a stage (both soft-start stages are kSoftStart).
[[nodiscard]] constexpr SessionState public_state(SessionStage s) noexcept {
  switch (s) {
    case SessionStage::kIdle:
      return SessionState::kIdle;
    case SessionStage::kAwaitingPlc:
    case SessionStage::kRampingUp:
      return SessionState::kSoftStart;
    case SessionStage::kTraining:
      return SessionState::kTraining;
    case SessionStage::kRampingDown:
      return SessionState::kSoftStop;
    case SessionStage::kDone:
      return SessionState::kDone;
    case SessionStage::kFault:
      return SessionState::kFault;
  }
  return SessionState::kFault;
}

/// What happens to a session: an operator command, or what the loop observed.
enum class SessionEvent : std::uint8_t {
  kStart = 0,      ///< operator: start (or turn a soft stop back)
  kSoftStop,       ///< operator: soft stop
  kResetFault,     ///< operator: fault reset
  kEmergencyStop,  ///< operator: emergency stop
  kTorqueActive,   ///< the PLC executes torque for this session's commands
  kOnGait,         ///< the soft start's blend reached the gait
  kAtRest,         ///< the soft stop's blend reached rest
  kFault,          ///< a supervisor latched a fault
};

[[nodiscard]] constexpr std::string_view to_string(SessionEvent e) noexcept {
  switch (e) {
    case SessionEvent::kStart:
      return "start";
    case SessionEvent::kSoftStop:
      return "soft_stop";
    case SessionEvent::kResetFault:
      return "reset_fault";
    case SessionEvent::kEmergencyStop:
      return "emergency_stop";
    case SessionEvent::kTorqueActive:
      return "torque_active";
    case SessionEvent::kOnGait:
      return "on_gait";
    case SessionEvent::kAtRest:
      return "at_rest";
    case SessionEvent::kFault:
      return "fault";
  }
  return "unknown";
}

/// What the session does when a transition fires.
enum class SessionAction : std::uint8_t {
  kAwaitPlc = 0,  ///< write torque once the PLC echoes and is ready (nothing moves yet)
  kCancel,        ///< back to idle: nothing has moved
  kBeginRamp,     ///< rest := the measured posture, the blend starts towards the gait
  kTrain,         ///< on the gait: learning may run
  kRampDown,      ///< the blend turns towards rest
  kRampUp,        ///< the blend turns back towards the gait, from where it is
  kFinish,        ///< at rest: hold, the profile handed over
  kEnterFault,    ///< a supervisor latched: hold, freeze learning, profile handed over, log flushed
  kEmergencyStop,  ///< the supervisor trips (latches), then as kEnterFault
  kTripAgain,      ///< e-stop while faulted: the supervisor trips again, the stage stays
  kReset,          ///< supervisor and PLC faults reset, the blend at rest
};

[[nodiscard]] constexpr std::string_view to_string(SessionAction a) noexcept {
  switch (a) {
    case SessionAction::kAwaitPlc:
      return "await_plc";
    case SessionAction::kCancel:
      return "cancel";
    case SessionAction::kBeginRamp:
      return "begin_ramp";
    case SessionAction::kTrain:
      return "train";
    case SessionAction::kRampDown:
      return "ramp_down";
    case SessionAction::kRampUp:
      return "ramp_up";
    case SessionAction::kFinish:
      return "finish";
    case SessionAction::kEnterFault:
      return "enter_fault";
    case SessionAction::kEmergencyStop:
      return "emergency_stop";
    case SessionAction::kTripAgain:
      return "trip_again";
    case SessionAction::kReset:
      return "reset";
  }
  return "unknown";
}

struct SessionTransition {
  SessionStage from;
  SessionEvent event;
  SessionStage to;
  SessionAction action;
};

namespace session_table {
using S = SessionStage;
using E = SessionEvent;
using A = SessionAction;

/// Every transition. A pair not listed changes nothing: an operator command
/// is answered kWrongState, an observation is ignored. ARCHITECTURE.md shows
/// this table.
inline constexpr std::array<SessionTransition, 22> kRows{{
    {S::kIdle, E::kStart, S::kAwaitingPlc, A::kAwaitPlc},
    {S::kAwaitingPlc, E::kSoftStop, S::kIdle, A::kCancel},
    {S::kAwaitingPlc, E::kTorqueActive, S::kRampingUp, A::kBeginRamp},
    {S::kRampingUp, E::kOnGait, S::kTraining, A::kTrain},
    {S::kRampingUp, E::kSoftStop, S::kRampingDown, A::kRampDown},
    {S::kTraining, E::kSoftStop, S::kRampingDown, A::kRampDown},
    {S::kRampingDown, E::kStart, S::kRampingUp, A::kRampUp},
    {S::kRampingDown, E::kAtRest, S::kDone, A::kFinish},
    // A latched fault, from any stage but fault.
    {S::kIdle, E::kFault, S::kFault, A::kEnterFault},
    {S::kAwaitingPlc, E::kFault, S::kFault, A::kEnterFault},
    {S::kRampingUp, E::kFault, S::kFault, A::kEnterFault},
    {S::kTraining, E::kFault, S::kFault, A::kEnterFault},
    {S::kRampingDown, E::kFault, S::kFault, A::kEnterFault},
    {S::kDone, E::kFault, S::kFault, A::kEnterFault},
    // The operator's emergency stop, from every stage.
    {S::kIdle, E::kEmergencyStop, S::kFault, A::kEmergencyStop},
    {S::kAwaitingPlc, E::kEmergencyStop, S::kFault, A::kEmergencyStop},
    {S::kRampingUp, E::kEmergencyStop, S::kFault, A::kEmergencyStop},
    {S::kTraining, E::kEmergencyStop, S::kFault, A::kEmergencyStop},
    {S::kRampingDown, E::kEmergencyStop, S::kFault, A::kEmergencyStop},
    {S::kDone, E::kEmergencyStop, S::kFault, A::kEmergencyStop},
    {S::kFault, E::kEmergencyStop, S::kFault, A::kTripAgain},
    {S::kFault, E::kResetFault, S::kIdle, A::kReset},
    // Anything else changes nothing: an operator command in the wrong stage
    // (kWrongState), what the loop sees in a stage that does not wait for it.
}};
}  // namespace session_table

inline constexpr const auto& kSessionTransitions = session_table::kRows;

/// The transition for `event` in `from`; nullptr when the pair is not listed.
[[nodiscard]] constexpr const SessionTransition* find_transition(SessionStage from,
                                                                 SessionEvent event) noexcept {
  for (const auto& t : kSessionTransitions)
    if (t.from == from && t.event == event) return &t;
  return nullptr;
}

}  // namespace rlc
