// What a safety check decides for one control period: one verdict for the
// supervisor's own checks (SafetySupervisor) and for its answers to the loop
// (SupervisorDecision). Only kOk lets the controller's output through;
// kHoldLast repeats the last supervised command for a bounded time (a missed
// echo, SupervisorConfig::hold_last_command_s); the others write the SAFE
// OUTPUT: every rope at its preload T_min, the heartbeat still counting.
#pragma once

#include <cstdint>
#include <string_view>

namespace rlc {

enum class SafetyVerdict : std::uint8_t {
  kOk = 0,  ///< run the controller and send its command
  /// This period only, nothing latched: no fresh feedback inside the watchdog
  /// window. The controller does not run (nothing is learned from stale data).
  kSafeOutput,
  /// A fault is latched: the safe output every period until reset().
  kLatched,
  /// This period only, nothing latched: no fresh feedback, but within the
  /// hold window; the controller does not run and the loop writes the last
  /// command that passed the supervisor again.
  kHoldLast,
};

[[nodiscard]] constexpr std::string_view to_string(SafetyVerdict v) noexcept {
  switch (v) {
    case SafetyVerdict::kOk:
      return "ok";
    case SafetyVerdict::kSafeOutput:
      return "safe_output";
    case SafetyVerdict::kLatched:
      return "latched";
    case SafetyVerdict::kHoldLast:
      return "hold_last";
  }
  return "unknown";
}

}  // namespace rlc
