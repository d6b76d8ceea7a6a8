// Command and feedback data blocks exchanged with the PLC, layout version 3:
// the transport-neutral contents (modes, status and fault bits, decoded
// blocks). The S7 byte layout and its big-endian codec live in
// rlc/transport/s7/data_block_codec.hpp.
#pragma once

#include "rlc/core/robot.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace rlc {

/// Version of the block layout; first INT of both blocks. Bump on any change.
inline constexpr std::int16_t kBlockLayoutVersion = 3;

/// Operating mode requested by the controller (command) / executed by the PLC (feedback).
enum class PlcMode : std::int16_t {
  kIdle = 0,        ///< drives without torque (ropes slack at the PLC's pretension)
  kTorque = 1,      ///< drives in torque mode, following the tension setpoints
  kHold = 2,        ///< drives hold their current rope lengths (position mode)
  kFaultReset = 3,  ///< acknowledge PLC faults, then behave as idle
};

[[nodiscard]] constexpr std::string_view to_string(PlcMode s) noexcept {
  switch (s) {
    case PlcMode::kIdle:
      return "idle";
    case PlcMode::kTorque:
      return "torque";
    case PlcMode::kHold:
      return "hold";
    case PlcMode::kFaultReset:
      return "fault_reset";
  }
  return "unknown";
}
inline constexpr std::int16_t kPlcModeCount = 4;

/// Bits of the feedback status word (bit k = value bit k of the WORD, i.e. the
/// TIA slice `status_word.%Xk`; bits 0..7 live in byte offset+1).
namespace plc_status {
inline constexpr std::uint16_t kReady = 1u << 0;            ///< PLC program running, drives powered
inline constexpr std::uint16_t kDrivesEnabled = 1u << 1;    ///< all enabled legs' drives enabled
inline constexpr std::uint16_t kTorqueActive = 1u << 2;     ///< torque mode active
inline constexpr std::uint16_t kEmergencyStop = 1u << 3;    ///< emergency-stop chain open
inline constexpr std::uint16_t kFault = 1u << 4;            ///< any fault bit set
inline constexpr std::uint16_t kWatchdogExpired = 1u << 5;  ///< command sequence stopped changing
inline constexpr std::uint16_t kSetpointClamped = 1u << 6;  ///< PLC limited a tension setpoint
inline constexpr std::uint16_t kReferenced = 1u << 7;       ///< rope lengths referenced (homed)
inline constexpr std::uint16_t kHoldActive = 1u << 8;       ///< drives hold their rope lengths
inline constexpr std::uint16_t kTreadmillOk = 1u << 9;      ///< treadmill interlock closed
}  // namespace plc_status

/// Bits of the command fault word (controller → PLC). Any non-zero value asks
/// the PLC to stop applying new setpoints (hold).
namespace controller_fault {
inline constexpr std::uint32_t kGeneric = 1u << 0;            ///< controller fault, unspecified
inline constexpr std::uint32_t kTensionInfeasible = 1u << 1;  ///< tension solver had no solution
inline constexpr std::uint32_t kTrackingLimit = 1u << 2;      ///< tracking error beyond limit
inline constexpr std::uint32_t kFeedbackStale = 1u << 3;      ///< feedback sequence not echoed
inline constexpr std::uint32_t kJointLimit = 1u << 4;         ///< joint range of motion exceeded
inline constexpr std::uint32_t kRopeForce = 1u << 5;   ///< measured rope force off the command
inline constexpr std::uint32_t kLinkTiming = 1u << 6;  ///< PLC link or control deadline lost
}  // namespace controller_fault

/// Bits of the feedback fault word (PLC → controller).
namespace plc_fault {
inline constexpr std::uint32_t kDriveLeg0Mask = 0x3Fu;  ///< bit i: drive unit of rope i, leg 0
inline constexpr std::uint32_t kDriveLeg1Mask = 0x3Fu
                                                << 8;  ///< bit 8+i: drive unit of rope i, leg 1
inline constexpr std::uint32_t kEmergencyStop = 1u << 16;
inline constexpr std::uint32_t kWatchdog = 1u << 17;     ///< command heartbeat lost
inline constexpr std::uint32_t kOverTension = 1u << 18;  ///< measured force above the limit
inline constexpr std::uint32_t kRopeLengthLimit = 1u << 19;
inline constexpr std::uint32_t kBadCommand = 1u << 20;  ///< PLC rejected the command block
inline constexpr std::uint32_t kTreadmill = 1u << 21;   ///< treadmill interlock opened while driven
inline constexpr std::uint32_t kRopeOverspeed = 1u << 22;  ///< a drive ran away in torque mode
/// Torque asked for while not referenced or drives not enabled: shown while the
/// request stands, not latched (the PLC stays idle).
inline constexpr std::uint32_t kTorqueRefused = 1u << 23;
}  // namespace plc_fault

/// The PLC reports a fault: e-stop, fault or watchdog status bits, or any
/// fault bit but 23 (torque refused: not a fault, the PLC stays idle).
constexpr bool plc_reports_fault(std::uint16_t status_word, std::uint32_t fault_bits) noexcept {
  constexpr std::uint16_t kBad =
      plc_status::kEmergencyStop | plc_status::kFault | plc_status::kWatchdogExpired;
  return (status_word & kBad) != 0 || (fault_bits & ~plc_fault::kTorqueRefused) != 0;
}

/// What a PLC's fault word and status word say, in words, for messages (allocates):
/// "PLC fault bits 0x20000: command watchdog (bit 17); status: watchdog expired".
inline std::string plc_fault_names(std::uint32_t fault_bits, std::uint16_t status_word) {
  static constexpr const char* kFault[32] = {
      "drive leg 0 rope 0",
      "drive leg 0 rope 1",
      "drive leg 0 rope 2",
      "drive leg 0 rope 3",
      "drive leg 0 rope 4",
      "drive leg 0 rope 5",
      nullptr,
      nullptr,
      "drive leg 1 rope 0",
      "drive leg 1 rope 1",
      "drive leg 1 rope 2",
      "drive leg 1 rope 3",
      "drive leg 1 rope 4",
      "drive leg 1 rope 5",
      nullptr,
      nullptr,
      "emergency stop",
      "command watchdog",
      "rope force above limit",
      "rope length limit",
      "command block rejected",
      "treadmill interlock",
      "rope speed limit (drive runaway)",
      "torque refused (not referenced or drives not enabled)"};
  std::string out;
  for (int b = 0; b < 32; ++b) {
    if ((fault_bits & (1u << b)) == 0) continue;
    out += out.empty() ? "" : ", ";
    out +=
        (kFault[b] ? kFault[b] : "undocumented") + std::string(" (bit ") + std::to_string(b) + ")";
  }
  if (fault_bits == 0 && status_word == 0xFFFFu) return "leg data flagged invalid by the PLC";
  if ((status_word & plc_status::kEmergencyStop) != 0 &&
      (fault_bits & plc_fault::kEmergencyStop) == 0)
    out += std::string(out.empty() ? "" : ", ") + "emergency-stop chain open (status bit 3)";
  if ((status_word & plc_status::kWatchdogExpired) != 0 && (fault_bits & plc_fault::kWatchdog) == 0)
    out += std::string(out.empty() ? "" : ", ") + "watchdog expired (status bit 5)";
  if (out.empty()) out = "PLC fault status (status bit 4)";
  return "PLC faults: " + out;
}

// ---------------------------------------------------------------------------
// Decoded blocks.

/// Command block contents (layout_version and reserved are implicit).
template <typename Scalar>
struct BasicCommandBlock {
  using Tensions = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  PlcMode mode{PlcMode::kIdle};
  std::int32_t sequence{0};          ///< heartbeat: +1 every control period (wraps)
  std::uint16_t leg_enable_mask{0};  ///< bit k: leg k is driven
  std::uint32_t fault_bits{0};       ///< controller_fault bits
  /// How long the PLC may trust this command (its command watchdog time), ms, 1..1000.
  std::uint16_t watchdog_ms{100};
  std::array<Tensions, kMaxLegs> tension_n{Tensions::Zero(), Tensions::Zero()};  ///< [leg](rope), N
  /// PLC cycle (feedback `cycle_counter`) from which a torque command's
  /// tensions act; one at or before the PLC's counter acts at once (the loop
  /// writes the last counter it read). Any other mode acts at once.
  std::int32_t apply_at_cycle{0};
};

/// Per-leg part of the feedback block. Joint order [hip, knee].
template <typename Scalar>
struct BasicLegFeedback {
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  Joints joint_angle_rad{Joints::Zero()};
  Joints joint_velocity_rad_s{Joints::Zero()};
  Ropes rope_length_m{Ropes::Zero()};
  Ropes rope_force_n{Ropes::Zero()};
};

/// Feedback block contents (layout_version implicit).
template <typename Scalar>
struct BasicFeedbackBlock {
  PlcMode mode{PlcMode::kIdle};     ///< mode the PLC executes
  std::int32_t sequence_echo{0};    ///< last command sequence the PLC received
  std::int32_t cycle_counter{0};    ///< PLC cycle counter (wraps)
  std::uint16_t status_word{0};     ///< plc_status bits
  std::uint16_t leg_valid_mask{0};  ///< bit k: leg k data valid
  std::uint32_t fault_bits{0};      ///< plc_fault bits
  std::array<BasicLegFeedback<Scalar>, kMaxLegs> leg{};
};

using CommandBlock = BasicCommandBlock<double>;
using FeedbackBlock = BasicFeedbackBlock<double>;

}  // namespace rlc
