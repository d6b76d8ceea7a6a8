// The therapy session's states and the operator's commands (therapy_session.hpp).
//
//   idle ──start──▶ soft_start ──(ramp done)──▶ training ──soft_stop──▶ soft_stop ──(at rest)──▶
//   done
//     ▲                 │ soft_stop ▲                                      │ start
//     │                 └───────────┼──────────────────────────────────────┘
//     │                             └─ (soft_stop reverses a soft start; start reverses a soft
//     stop) └──reset_fault── fault ◀── any latched supervisor fault, the PLC's e-stop/fault bits,
//                                 emergency_stop, or too many missed deadlines (from any state)
//
// idle, done, fault, and soft_start until the PLC has echoed a command the
// session wrote: every rope at T_min (the preload), the controller does not run.
#pragma once

#include <cstdint>
#include <string_view>

namespace rlc {

enum class SessionState : std::uint8_t {
  kIdle = 0,   ///< preload, waiting for start
  kSoftStart,  ///< blending from the measured posture onto the gait, guidance ramping up
  kTraining,   ///< on the gait, learning
  kSoftStop,   ///< blending back to the resting posture, guidance ramping down
  kDone,       ///< at rest after a soft stop, preload; the profile is ready to save
  kFault,      ///< a latched fault: preload, learning frozen, until reset_fault
};

[[nodiscard]] constexpr std::string_view to_string(SessionState s) noexcept {
  switch (s) {
    case SessionState::kIdle:
      return "idle";
    case SessionState::kSoftStart:
      return "soft_start";
    case SessionState::kTraining:
      return "training";
    case SessionState::kSoftStop:
      return "soft_stop";
    case SessionState::kDone:
      return "done";
    case SessionState::kFault:
      return "fault";
  }
  return "unknown";
}

enum class OperatorCommandKind : std::uint8_t {
  kStart = 0,       ///< idle → soft_start (or reverse a soft stop)
  kSoftStop,        ///< soft_start / training → soft_stop
  kSetSpeed,        ///< value: gait speed factor, reached through the rate limit
  kSetGuidance,     ///< value: guidance on the gait ∈ [0, 1], ramped
  kFreezeLearning,  ///< k̂ and L̂ keep their values until kResumeLearning
  kResumeLearning,
  kResetFault,     ///< fault → idle (the operator has checked the patient and the robot)
  kEmergencyStop,  ///< latch kExternalStop now: preload in this period
};

[[nodiscard]] constexpr std::string_view to_string(OperatorCommandKind k) noexcept {
  switch (k) {
    case OperatorCommandKind::kStart:
      return "start";
    case OperatorCommandKind::kSoftStop:
      return "soft_stop";
    case OperatorCommandKind::kSetSpeed:
      return "set_speed";
    case OperatorCommandKind::kSetGuidance:
      return "set_guidance";
    case OperatorCommandKind::kFreezeLearning:
      return "freeze_learning";
    case OperatorCommandKind::kResumeLearning:
      return "resume_learning";
    case OperatorCommandKind::kResetFault:
      return "reset_fault";
    case OperatorCommandKind::kEmergencyStop:
      return "emergency_stop";
  }
  return "unknown";
}

/// One operator command; `id` lets the operator find its answer in the status.
struct OperatorCommand {
  OperatorCommandKind kind{OperatorCommandKind::kStart};
  double value{0};
  std::uint32_t id{0};
};

/// The real-time thread's answer to a command.
enum class CommandStatus : std::uint8_t {
  kOk = 0,
  kWrongState,    ///< not allowed in the current state (nothing changed)
  kInvalidValue,  ///< value out of range or not finite (nothing changed)
  kMailboxFull,   ///< post() only: the command was not queued
  kNotLearning,   ///< freeze/resume for a controller that learns nothing
};

[[nodiscard]] constexpr std::string_view to_string(CommandStatus s) noexcept {
  switch (s) {
    case CommandStatus::kOk:
      return "ok";
    case CommandStatus::kWrongState:
      return "wrong_state";
    case CommandStatus::kInvalidValue:
      return "invalid_value";
    case CommandStatus::kMailboxFull:
      return "mailbox_full";
    case CommandStatus::kNotLearning:
      return "not_learning";
  }
  return "unknown";
}

}  // namespace rlc
