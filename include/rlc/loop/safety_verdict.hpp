// What a safety check decides for one control period: one verdict for the
// supervisor's own checks (SafetySupervisor) and for its answers to the loop
// (SupervisorDecision). Only kProceed lets the controller's output through;
// both others write the SAFE OUTPUT: every rope at its preload T_min, still in
// torque mode, the heartbeat still counting (never "repeat the last command":
// a stale command keeps pulling with a torque meant for an older posture).
#pragma once

#include <cstdint>
#include <string_view>

namespace rlc {

enum class SafetyVerdict : std::uint8_t {
  kProceed = 0,  ///< run the controller and send its command
  /// This period only, nothing latched: no fresh feedback inside the watchdog
  /// window. The controller does not run (nothing is learned from stale data).
  kSafeOutput,
  /// A fault is latched: the safe output every period until reset().
  kLatched,
};

[[nodiscard]] constexpr std::string_view to_string(SafetyVerdict v) noexcept {
  switch (v) {
    case SafetyVerdict::kProceed:
      return "proceed";
    case SafetyVerdict::kSafeOutput:
      return "safe_output";
    case SafetyVerdict::kLatched:
      return "latched";
  }
  return "unknown";
}

}  // namespace rlc
