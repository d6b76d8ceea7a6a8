// C++ twin of the S7-1200 PLC program of the rlc robot (spec: "The PLC side of
// the rlc contract", layout version 3; the SCL program in plc/ implements the
// same spec). One PlcProgram::scan() is one OB1 cycle on RAW data-block bytes:
// read command -> checks -> interlocks/referencing -> watchdog -> mode machine
// -> outputs -> feedback. Per-scan calls are noexcept and allocate nothing.
//
// The PLC computes in REAL: clamping and scaling run in float as the SCL does.
// Offsets are local (same numbers as the layout-3 codec) so this header does
// not depend on the codec version.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/transport/s7/big_endian.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace rlc::virtual_plc {

/// The SCL program's array bounds, named as there.
inline constexpr int kLegs = kMaxLegs, kRopes = kRopesPerLeg, kJoints = kJointsPerLeg;
inline constexpr std::int16_t kLayoutVersion = 3;
inline constexpr std::size_t kCommandDbSize = 68, kFeedbackDbSize = 152;
inline constexpr std::int16_t kAnalogFullScale = 27648;  ///< S7 analog output: +10 V

/// DB100 "RLC_Command" byte offsets (spec, command table).
namespace command_offset {
inline constexpr std::size_t kLayoutVersion = 0, kMode = 2, kSequence = 4, kLegEnableMask = 8,
                             kWatchdogMs = 10, kFaultBits = 12, kLeg0 = 16, kLegStride = 24,
                             kApplyAtCycle = 64;
}
/// DB101 "RLC_Feedback" byte offsets (spec, feedback table); leg record offsets relative.
namespace feedback_offset {
inline constexpr std::size_t kLayoutVersion = 0, kMode = 2, kSequenceEcho = 4, kCycleCounter = 8,
                             kStatusWord = 12, kLegValidMask = 14, kFaultBits = 16, kLeg0 = 20,
                             kLegStride = 64, kJointAngle = 0, kJointVelocity = 8, kRopeLength = 16,
                             kRopeForce = 40, kCycleCounterEnd = 148;
}

/// Command modes (command `mode`; feedback `mode` uses 0..2).
namespace command_mode {
inline constexpr std::int16_t kIdle = 0, kTorque = 1, kHold = 2, kFaultReset = 3;
}

/// Status word bits (spec "Status word bits").
namespace status_bit {
inline constexpr std::uint16_t kReady = 1u << 0, kDrivesEnabled = 1u << 1, kTorqueActive = 1u << 2,
                               kEmergencyStop = 1u << 3, kFault = 1u << 4,
                               kWatchdogExpired = 1u << 5, kSetpointClamped = 1u << 6,
                               kReferenced = 1u << 7, kHoldActive = 1u << 8, kTreadmillOk = 1u << 9;
}

/// PLC fault bits (spec "PLC fault bits"); drive of rope i of leg k: bit 8k + i.
namespace fault_bit {
inline constexpr std::uint32_t kEmergencyStop = 1u << 16, kWatchdog = 1u << 17,
                               kOverForce = 1u << 18, kRopeLengthLimit = 1u << 19,
                               kBadCommand = 1u << 20, kTreadmill = 1u << 21,
                               kRopeOverspeed = 1u << 22, kTorqueRefused = 1u << 23;
constexpr std::uint32_t drive(int leg, int rope) noexcept {
  return 1u << (8 * leg + rope);
}
}  // namespace fault_bit

/// DB102 "RLC_Params" (commissioning values, retained). Times in ms as in the DB.
struct PlcParameters {
  double watchdog_max_ms{100};           ///< upper bound of the command's watchdog_ms
  double pretension_n{10};               ///< T_pre
  double max_tension_n{400};             ///< setpoint clamp
  double tension_to_torque_nm_per_n{0};  ///< commissioning value (no default: 0 is refused)
  double torque_scale_nominal_nm{0};     ///< drive torque at +10 V (commissioning; 0 refused)
  double max_rope_speed_m_s{0.5};
  double overspeed_time_ms{20};  ///< spec "Speed limit": longer than 20 ms
  double force_limit_n{450};
  double homing_time_ms{2000};  ///< spec gives no default
  double enable_time_ms{500};   ///< spec gives no default
  /// A torque command whose apply_at_cycle lies further ahead is rejected (bit 20).
  double max_apply_lead_cycles{50};
  /// Per [leg][rope]. The spec gives no defaults: 0 .. 3.5 m (the frame's diagonal is 3.0 m).
  std::array<std::array<double, kRopes>, kLegs> rope_length_min_m{};
  std::array<std::array<double, kRopes>, kLegs> rope_length_max_m{
      {{3.5, 3.5, 3.5, 3.5, 3.5, 3.5}, {3.5, 3.5, 3.5, 3.5, 3.5, 3.5}}};

  /// Throws ConfigError naming "plc.<field>".
  void validate() const {
    require_in_range("plc.watchdog_max_ms", watchdog_max_ms, 1.0, 1000.0);
    require_positive("plc.pretension_n", pretension_n);
    require_positive("plc.max_tension_n", max_tension_n);
    if (!(max_tension_n > pretension_n))
      rlc::detail::throw_config_error("plc.max_tension_n", max_tension_n, "must be > pretension_n");
    require_positive("plc.tension_to_torque_nm_per_n", tension_to_torque_nm_per_n);
    require_positive("plc.torque_scale_nominal_nm", torque_scale_nominal_nm);
    require_positive("plc.max_rope_speed_m_s", max_rope_speed_m_s);
    require_non_negative("plc.overspeed_time_ms", overspeed_time_ms);
    require_positive("plc.force_limit_n", force_limit_n);
    require_non_negative("plc.homing_time_ms", homing_time_ms);
    require_non_negative("plc.enable_time_ms", enable_time_ms);
    require_in_range("plc.max_apply_lead_cycles", max_apply_lead_cycles, 0.0, 10000.0);
    const auto at = [](const char* field, int k, int i) {
      return rlc::detail::indexed(rlc::detail::indexed(field, k), i);
    };
    for (int k = 0; k < kLegs; ++k)
      for (int i = 0; i < kRopes; ++i) {
        const double lo = rope_length_min_m[k][i], hi = rope_length_max_m[k][i];
        require_non_negative(at("plc.rope_length_min_m", k, i), lo);
        require_finite(at("plc.rope_length_max_m", k, i), hi);
        if (!(hi > lo))
          rlc::detail::throw_config_error(at("plc.rope_length_max_m", k, i), hi,
                                          "must be > rope_length_min_m");
      }
  }
};

struct PlcLegInputs {
  std::array<double, kJoints> joint_angle_rad{}, joint_velocity_rad_s{};
  std::array<double, kRopes> rope_length_m{}, rope_force_n{};
  std::array<bool, kRopes> drive_fault{};
  bool encoders_valid{false};  ///< false: leg not checked (no leg), feedback record zeros
};

/// Process image read at the start of a scan.
struct PlcInputs {
  bool drives_powered{true};  ///< status bit 0; off resets enable and homing
  bool estop_closed{false};   ///< safety input (two channels evaluated by the F-part)
  bool treadmill_ok{false};   ///< the treadmill's safety relay
  std::array<PlcLegInputs, kLegs> leg{};
};

enum class DriveMode : std::uint8_t { kSto, kTorque, kHold };

[[nodiscard]] constexpr std::string_view to_string(DriveMode s) noexcept {
  switch (s) {
    case DriveMode::kSto:
      return "sto";
    case DriveMode::kTorque:
      return "torque";
    case DriveMode::kHold:
      return "hold";
  }
  return "unknown";
}

struct PlcDriveOutput {
  DriveMode mode{DriveMode::kSto};
  float tension_setpoint_n{0};      ///< after clamp; 0 in hold and STO
  std::int16_t analog_setpoint{0};  ///< 0..27648; 0 unless in torque mode
  double hold_length_m{0};          ///< position held (rope length on entering hold)
};

struct PlcOutputs {
  std::array<std::array<PlcDriveOutput, kRopes>, kLegs> drive{};  ///< [leg][rope]
  bool treadmill_enable{false};  ///< false while any PLC fault is latched
};

/// A command block as the PLC reads it.
struct PlcCommand {
  std::int16_t layout_version{kLayoutVersion};
  std::int16_t mode{command_mode::kIdle};
  std::int32_t sequence{0};
  std::uint16_t leg_enable_mask{0};
  std::uint16_t watchdog_ms{100};
  std::uint32_t fault_bits{0};  ///< controller faults (PC)
  std::array<std::array<float, kRopes>, kLegs> tension_n{};
  std::int32_t apply_at_cycle{0};  ///< cycle from which a torque command's tensions act
};

enum class CommandCheck : std::uint8_t {
  kOk,  ///< taken over (reason 0 of RLC_CheckCommand)
  kBadLayoutVersion,
  kBadMode,
  kBadLegMask,
  kBadWatchdogTime,
  kBadTension,
  kBadApplyCycle  ///< a torque command more than max_apply_lead_cycles ahead
};

[[nodiscard]] constexpr std::string_view to_string(CommandCheck s) noexcept {
  switch (s) {
    case CommandCheck::kOk:
      return "ok";
    case CommandCheck::kBadLayoutVersion:
      return "bad_layout_version";
    case CommandCheck::kBadMode:
      return "bad_mode";
    case CommandCheck::kBadLegMask:
      return "bad_leg_mask";
    case CommandCheck::kBadWatchdogTime:
      return "bad_watchdog_time";
    case CommandCheck::kBadTension:
      return "bad_tension";
    case CommandCheck::kBadApplyCycle:
      return "bad_apply_cycle";
  }
  return "unknown";
}

/// FC "RLC_CheckCommand": decodes `db`; `out` is written only when accepted.
/// `this_cycle`: the cycle counter this scan reports.
inline CommandCheck check_command(std::span<const std::uint8_t, kCommandDbSize> db,
                                  std::int32_t this_cycle, double max_apply_lead_cycles,
                                  PlcCommand& out) noexcept {
  namespace O = command_offset;
  PlcCommand c;
  c.layout_version = be::get_i16(&db[O::kLayoutVersion]);
  c.mode = be::get_i16(&db[O::kMode]);
  c.sequence = be::get_i32(&db[O::kSequence]);
  c.leg_enable_mask = be::get_u16(&db[O::kLegEnableMask]);
  c.watchdog_ms = be::get_u16(&db[O::kWatchdogMs]);
  c.fault_bits = be::get_u32(&db[O::kFaultBits]);
  if (c.layout_version != kLayoutVersion) return CommandCheck::kBadLayoutVersion;
  if (c.mode < command_mode::kIdle || c.mode > command_mode::kFaultReset)
    return CommandCheck::kBadMode;
  if ((c.leg_enable_mask & ~0x3u) != 0) return CommandCheck::kBadLegMask;
  if (c.watchdog_ms == 0 || c.watchdog_ms > 1000) return CommandCheck::kBadWatchdogTime;
  for (int k = 0; k < kLegs; ++k)
    for (int i = 0; i < kRopes; ++i) {
      const float t = be::get_f32(&db[O::kLeg0 + k * O::kLegStride + 4 * i]);
      c.tension_n[k][i] = t;
      if ((c.leg_enable_mask & (1u << k)) && !(std::isfinite(t) && t >= 0.0f))
        return CommandCheck::kBadTension;  // only enabled legs: a disabled leg's REALs are ignored
    }
  c.apply_at_cycle = be::get_i32(&db[O::kApplyAtCycle]);
  // Far ahead, the previous tensions would act on with a live heartbeat.
  if (c.mode == command_mode::kTorque &&
      double(cycles_after(c.apply_at_cycle, this_cycle)) > max_apply_lead_cycles)
    return CommandCheck::kBadApplyCycle;
  out = c;
  return CommandCheck::kOk;
}

namespace timing {
/// "for longer than limit_ms" on the scan clock (1 us resolution, so an elapsed
/// time equal to the limit within the clock's rounding is not longer).
constexpr bool longer_than(double elapsed_s, double limit_ms) noexcept {
  return elapsed_s * 1e3 > limit_ms + 1e-3;
}
/// TON: elapsed >= limit_ms (same resolution).
constexpr bool reached(double elapsed_s, double limit_ms) noexcept {
  return elapsed_s * 1e3 >= limit_ms - 1e-3;
}
}  // namespace timing

/// FB "RLC_Watchdog": armed only while the commanded mode is 1 or 2; expired when
/// the sequence has not changed for longer than min(watchdog_ms, watchdog_max_ms).
/// Expiry is latched (fault bit 17, status bit 5) until reset() (fault reset).
class CommandWatchdog {
 public:
  bool update(double now_s, const PlcCommand& cmd, double watchdog_max_ms) noexcept {
    if (cmd.mode != command_mode::kTorque && cmd.mode != command_mode::kHold) {
      armed_ = false;  // idle and fault reset: disarmed
      return expired_;
    }
    if (!armed_ || cmd.sequence != last_sequence_) last_change_s_ = now_s;  // (re)start
    armed_ = true;
    last_sequence_ = cmd.sequence;
    if (timing::longer_than(now_s - last_change_s_,
                            std::min<double>(cmd.watchdog_ms, watchdog_max_ms)))
      expired_ = true;
    return expired_;
  }
  /// Fault reset: clears the expiry; the timer restarts only when a torque/hold command arms it.
  void reset() noexcept { expired_ = armed_ = false; }
  bool expired() const noexcept { return expired_; }
  bool armed() const noexcept { return armed_; }

 private:
  bool armed_{false}, expired_{false};
  std::int32_t last_sequence_{0};
  double last_change_s_{0};
};

/// SCL "RLC_Referencing": drives enabled enable_time_ms after power-on (status bit 1),
/// referenced homing_time_ms after that (bit 7). An open e-stop chain (STO) disables
/// the drives (the enable timer restarts when it closes); homing is kept until power-off.
class ReferencingSequence {
 public:
  void update(double now_s, bool powered, bool estop_closed, const PlcParameters& p) noexcept {
    if (!powered) {
      *this = ReferencingSequence{};
      return;
    }
    if (!estop_closed) {
      enabling_ = enabled_ = homing_ = false;
      return;
    }
    if (!enabling_) enable_start_s_ = now_s;
    enabling_ = true;
    if (timing::reached(now_s - enable_start_s_, p.enable_time_ms)) enabled_ = true;
    if (!enabled_ || referenced_) return;
    if (!homing_) homing_start_s_ = now_s;
    homing_ = true;
    if (timing::reached(now_s - homing_start_s_, p.homing_time_ms)) referenced_ = true;
  }
  bool drives_enabled() const noexcept { return enabled_; }
  bool referenced() const noexcept { return referenced_; }

 private:
  bool enabling_{false}, enabled_{false}, homing_{false}, referenced_{false};
  double enable_start_s_{0}, homing_start_s_{0};
};

/// FB "RLC_Interlocks": the latching causes read from the process image this scan:
/// e-stop (16), drive faults (0..5, 8..13), force above force_limit_n (18), rope
/// length outside its limits (19), treadmill not ok while TORQUE or HOLD (21).
/// Force and length are checked on legs with valid encoders; NaN there is a fault.
struct Interlocks {
  static std::uint32_t causes(const PlcInputs& in, bool torque_or_hold,
                              const PlcParameters& p) noexcept {
    std::uint32_t bits = in.estop_closed ? 0u : fault_bit::kEmergencyStop;
    if (!in.treadmill_ok && torque_or_hold) bits |= fault_bit::kTreadmill;
    for (int k = 0; k < kLegs; ++k) {
      const auto& leg = in.leg[k];
      for (int i = 0; i < kRopes; ++i) {
        if (leg.drive_fault[i]) bits |= fault_bit::drive(k, i);
        if (!leg.encoders_valid) continue;
        if (!(leg.rope_force_n[i] <= p.force_limit_n)) bits |= fault_bit::kOverForce;
        const double len = leg.rope_length_m[i];
        if (!(len >= p.rope_length_min_m[k][i] && len <= p.rope_length_max_m[k][i]))
          bits |= fault_bit::kRopeLengthLimit;
      }
    }
    return bits;
  }
};

/// FB "RLC_DriveSpeedLimit", per drive: in TORQUE, |d rope_length/dt| above
/// max_rope_speed_m_s for longer than overspeed_time_ms -> bit 22, the drive holds.
/// The time counts from the start of the first scan interval measured too fast,
/// so one scan interval is the minimum.
class DriveSpeedLimit {
 public:
  std::uint32_t update(double now_s, const PlcInputs& in, bool torque_active,
                       const PlcParameters& p) noexcept {
    std::uint32_t bits = 0;
    for (int k = 0; k < kLegs; ++k)
      for (int i = 0; i < kRopes; ++i) {
        Drive& d = drive_[k][i];
        const double len = in.leg[k].rope_length_m[i], dt = now_s - last_s_;
        const bool measured = has_last_ && torque_active && in.leg[k].encoders_valid && dt > 0;
        if (measured && !(std::abs(len - d.last_length_m) / dt <= p.max_rope_speed_m_s)) {
          if (!d.over) d.over_since_s = last_s_;
          d.over = true;
          if (timing::longer_than(now_s - d.over_since_s, p.overspeed_time_ms)) d.holding = true;
        } else {
          d.over = false;
        }
        if (d.holding && torque_active) bits |= fault_bit::kRopeOverspeed;
        d.last_length_m = len;
      }
    last_s_ = now_s;
    has_last_ = true;
    return bits;
  }
  bool holding(int leg, int rope) const noexcept { return drive_[leg][rope].holding; }
  void reset() noexcept {
    for (auto& leg : drive_)
      for (auto& d : leg) d.over = d.holding = false;
  }

 private:
  struct Drive {
    double last_length_m{0}, over_since_s{0};
    bool over{false}, holding{false};
  };
  std::array<std::array<Drive, kRopes>, kLegs> drive_{};
  double last_s_{0};
  bool has_last_{false};
};

/// FC "RLC_TensionToTorque": T_m = tension * tension_to_torque_nm_per_n; analog =
/// ROUND(T_m / torque_scale_nominal_nm * 27648) clamped to 0..27648, in REAL, and
/// ROUND as on the S7-1200 (halfway -> even). V90-PTI parameters set at
/// commissioning: p29060 (torque control via analog input), p29041 (torque limit),
/// p29070/p29071 (analog input 2 scaling), p1082 (max speed), p29302.
inline std::int16_t tension_to_torque_setpoint(float tension_n, const PlcParameters& p) noexcept {
  const float torque_nm = tension_n * static_cast<float>(p.tension_to_torque_nm_per_n);
  const float x = torque_nm / static_cast<float>(p.torque_scale_nominal_nm) * 27648.0f;
  if (!(x > 0.0f)) return 0;  // also NaN
  if (x >= 27648.0f) return kAnalogFullScale;
  float r = std::floor(x);
  const float frac = x - r;
  if (frac > 0.5f || (frac == 0.5f && std::fmod(r, 2.0f) != 0.0f)) r += 1.0f;
  return static_cast<std::int16_t>(r);
}

enum class PlcState : std::uint8_t { kIdle, kTorque, kHold, kFault };

[[nodiscard]] constexpr std::string_view to_string(PlcState s) noexcept {
  switch (s) {
    case PlcState::kIdle:
      return "idle";
    case PlcState::kTorque:
      return "torque";
    case PlcState::kHold:
      return "hold";
    case PlcState::kFault:
      return "fault";
  }
  return "unknown";
}

/// What the mode machine reads each scan (spec "Mode state machine").
struct ModeInputs {
  std::int16_t command_mode{command_mode::kIdle};  ///< of the taken-over command
  std::uint32_t command_fault_bits{0};
  std::uint32_t latched_faults{0};
  bool cause_present{false};  ///< a latched fault's cause still present (row 3)
  bool referenced{false}, drives_enabled{false}, estop_closed{false}, treadmill_ok{false};
  bool watchdog_expired{false};
};

struct ModeTransition {
  PlcState to{PlcState::kIdle};
  int row{12};                 ///< spec table row that matched
  bool sto{false};             ///< row 1: drives torque-free
  bool clear_faults{false};    ///< row 3
  bool torque_refused{false};  ///< fault bit 23 this scan (not latched)
};

/// The transition table, rows 1-12; first matching row wins. Decided: command
/// mode 3 outside FAULT acts as mode 0 in rows 8 and 11 (the watchdog is
/// disarmed in mode 3, so TORQUE/HOLD must not continue under it). Bit 23 shows
/// a torque request refused for "not referenced or drives not enabled".
constexpr ModeTransition mode_transition(PlcState from, const ModeInputs& in) noexcept {
  using S = PlcState;
  namespace M = command_mode;
  if (!in.estop_closed) return {S::kFault, 1, true, false, false};  // row 1
  if (from != S::kFault && (in.latched_faults != 0 || in.watchdog_expired))
    return {S::kFault, 2, false, false, false};  // row 2
  if (from == S::kFault) {
    if (in.command_mode == M::kFaultReset && !in.cause_present)
      return {S::kIdle, 3, false, true, false};  // row 3
    return {S::kFault, 4, false, false, false};  // row 4
  }
  const bool ready = in.referenced && in.drives_enabled;
  const bool torque_ok = in.command_fault_bits == 0 && ready && in.treadmill_ok;
  const bool stop = in.command_mode == M::kIdle || in.command_mode == M::kFaultReset;
  const bool refused = in.command_mode == M::kTorque && !ready;
  switch (from) {
    case S::kIdle:
      if (in.command_mode == M::kTorque && torque_ok) return {S::kTorque, 5, false, false, false};
      if (in.command_mode == M::kTorque) return {S::kIdle, 6, false, false, refused};  // row 6
      if (in.command_mode == M::kHold) return {S::kHold, 7, false, false, false};      // row 7
      break;
    case S::kTorque:
      if (stop) return {S::kIdle, 8, false, false, false};  // row 8
      if (in.command_mode == M::kHold || in.command_fault_bits != 0)
        return {S::kHold, 9, false, false, false};  // row 9
      break;
    case S::kHold:
      if (in.command_mode == M::kTorque && torque_ok)
        return {S::kTorque, 10, false, false, false};        // row 10
      if (stop) return {S::kIdle, 11, false, false, false};  // row 11
      break;
    case S::kFault:
      break;
  }
  return {from, 12, false, false, from == S::kHold && refused};  // row 12
}

/// FB "RLC_ModeMachine": holds the state, evaluates mode_transition() once per scan.
class ModeMachine {
 public:
  ModeTransition step(const ModeInputs& in) noexcept {
    const ModeTransition t = mode_transition(state_, in);
    state_ = t.to;
    last_row_ = t.row;
    return t;
  }
  PlcState state() const noexcept { return state_; }
  int last_row() const noexcept { return last_row_; }

 private:
  PlcState state_{PlcState::kIdle};
  int last_row_{12};
};

/// Header of the feedback block (the leg records come from the inputs).
struct FeedbackHeader {
  std::int16_t mode_executed{0};
  std::int32_t sequence_echo{0}, cycle_counter{0};
  std::uint16_t status_word{0};
  std::uint32_t fault_bits{0};
};

/// FC "RLC_BuildFeedback": cycle_counter first, cycle_counter_end (same value) last.
/// A leg without valid encoders is written as zeros (every REAL stays finite).
inline void build_feedback(const FeedbackHeader& h, const PlcInputs& in,
                           std::span<std::uint8_t, kFeedbackDbSize> db) noexcept {
  namespace O = feedback_offset;
  be::put_i32(&db[O::kCycleCounter], h.cycle_counter);
  be::put_i16(&db[O::kLayoutVersion], kLayoutVersion);
  be::put_i16(&db[O::kMode], h.mode_executed);
  be::put_i32(&db[O::kSequenceEcho], h.sequence_echo);
  be::put_u16(&db[O::kStatusWord], h.status_word);
  std::uint16_t valid = 0;
  for (int k = 0; k < kLegs; ++k) {
    const auto& leg = in.leg[k];
    if (leg.encoders_valid) valid = static_cast<std::uint16_t>(valid | (1u << k));
    std::uint8_t* rec = &db[O::kLeg0 + k * O::kLegStride];
    const auto put = [&](std::size_t off, double v) {
      be::put_f32(rec + off, leg.encoders_valid ? static_cast<float>(v) : 0.0f);
    };
    for (int j = 0; j < kJoints; ++j) {
      put(O::kJointAngle + 4 * j, leg.joint_angle_rad[j]);
      put(O::kJointVelocity + 4 * j, leg.joint_velocity_rad_s[j]);
    }
    for (int i = 0; i < kRopes; ++i) {
      put(O::kRopeLength + 4 * i, leg.rope_length_m[i]);
      put(O::kRopeForce + 4 * i, leg.rope_force_n[i]);
    }
  }
  be::put_u16(&db[O::kLegValidMask], valid);
  be::put_u32(&db[O::kFaultBits], h.fault_bits);
  be::put_i32(&db[O::kCycleCounterEnd], h.cycle_counter);
}

/// OB1 of the PLC: one scan() per cycle.
class PlcProgram {
 public:
  /// Throws ConfigError naming "plc.<field>".
  explicit PlcProgram(const PlcParameters& p) : p_(p) { p_.validate(); }

  void scan(double now_s, std::span<const std::uint8_t, kCommandDbSize> command_db,
            const PlcInputs& in, PlcOutputs& out,
            std::span<std::uint8_t, kFeedbackDbSize> feedback_db) noexcept {
    const PlcState start = machine_.state();
    // 1. command and checks: a rejected block is not taken over (bit 20).
    std::uint32_t causes = 0;
    const auto this_cycle = static_cast<std::int32_t>(cycle_counter_ + 1u);
    last_check_ = check_command(command_db, this_cycle, p_.max_apply_lead_cycles, command_);
    if (last_check_ != CommandCheck::kOk) causes |= fault_bit::kBadCommand;
    take_tensions(this_cycle);
    // 2. interlocks, referencing, speed limit (state at the start of the scan).
    referencing_.update(now_s, in.drives_powered, in.estop_closed, p_);
    causes |= Interlocks::causes(in, start == PlcState::kTorque || start == PlcState::kHold, p_);
    causes |= speed_limit_.update(now_s, in, start == PlcState::kTorque, p_);
    // 3. watchdog; its expiry is no "present cause" for the reset (disarmed in mode 3).
    const bool expired = watchdog_.update(now_s, command_, p_.watchdog_max_ms);
    latched_ |= causes | (expired ? fault_bit::kWatchdog : 0u);
    const bool cause_present =
        causes != 0 || (!in.treadmill_ok && (latched_ & fault_bit::kTreadmill) != 0);
    // 4. mode machine, same scan as the causes.
    const ModeTransition t = machine_.step(
        {command_.mode, command_.fault_bits, latched_, cause_present, referencing_.referenced(),
         referencing_.drives_enabled(), in.estop_closed, in.treadmill_ok, watchdog_.expired()});
    if (t.clear_faults) {
      latched_ = 0;
      watchdog_.reset();
      speed_limit_.reset();
    }
    // 5. outputs.
    const bool clamped = write_outputs(t, in, out);
    // 6. status word and feedback.
    const std::uint32_t faults = latched_ | (t.torque_refused ? fault_bit::kTorqueRefused : 0u);
    bool hold = false;
    for (const auto& leg : out.drive)
      for (const auto& d : leg) hold = hold || d.mode == DriveMode::kHold;
    namespace B = status_bit;
    status_ = static_cast<std::uint16_t>(
        (in.drives_powered ? B::kReady : 0) |
        (referencing_.drives_enabled() ? B::kDrivesEnabled : 0) |
        (t.to == PlcState::kTorque ? B::kTorqueActive : 0) |
        (in.estop_closed ? 0 : B::kEmergencyStop) | (faults != 0 ? B::kFault : 0) |
        (watchdog_.expired() ? B::kWatchdogExpired : 0) | (clamped ? B::kSetpointClamped : 0) |
        (referencing_.referenced() ? B::kReferenced : 0) | (hold ? B::kHoldActive : 0) |
        (in.treadmill_ok ? B::kTreadmillOk : 0));
    fault_bits_ = faults;
    ++cycle_counter_;
    const std::int16_t executed = t.to == PlcState::kTorque          ? 1
                                  : t.to == PlcState::kIdle || t.sto ? 0
                                                                     : 2;
    build_feedback(
        {executed, command_.sequence, static_cast<std::int32_t>(cycle_counter_), status_, faults},
        in, feedback_db);
  }

  PlcState mode() const noexcept { return machine_.state(); }
  int last_row() const noexcept { return machine_.last_row(); }  ///< spec table row, last scan
  std::uint32_t latched_faults() const noexcept { return latched_; }
  std::uint32_t fault_bits() const noexcept { return fault_bits_; }  ///< feedback word (+ bit 23)
  std::uint16_t status_word() const noexcept { return status_; }
  bool watchdog_expired() const noexcept { return watchdog_.expired(); }
  bool referenced() const noexcept { return referencing_.referenced(); }
  bool drives_enabled() const noexcept { return referencing_.drives_enabled(); }
  CommandCheck last_check() const noexcept { return last_check_; }
  const PlcCommand& command() const noexcept { return command_; }  ///< last taken over
  /// Tensions in force (N, [leg][rope], before the clamp): a timed command's from its cycle on.
  const std::array<std::array<float, kRopes>, kLegs>& acting_tensions() const noexcept {
    return acting_tension_n_;
  }
  const PlcParameters& parameters() const noexcept { return p_; }
  /// Torque commands taken after their apply_at_cycle (an untimed PC's: all).
  std::uint64_t late_setpoints() const noexcept { return late_setpoints_; }

 private:
  /// FB "RLC_TimedSetpoints": a new torque command's tensions wait for its
  /// apply_at_cycle; any other new command's act at once (its mode, faults and
  /// mask already do, in the mode machine).
  void take_tensions(std::int32_t this_cycle) noexcept {
    if (!taken_any_ || command_.sequence != taken_sequence_) {
      taken_any_ = true;
      taken_sequence_ = command_.sequence;
      pending_ = command_.mode == command_mode::kTorque &&
                 cycles_after(command_.apply_at_cycle, this_cycle) > 0;
      if (pending_) {
        pending_tension_n_ = command_.tension_n;
        pending_cycle_ = command_.apply_at_cycle;
      } else {
        acting_tension_n_ = command_.tension_n;
        if (command_.mode == command_mode::kTorque &&
            cycles_after(this_cycle, command_.apply_at_cycle) > 0)
          ++late_setpoints_;
      }
    }
    if (pending_ && cycles_after(this_cycle, pending_cycle_) >= 0) {
      acting_tension_n_ = pending_tension_n_;
      pending_ = false;
    }
  }

  /// IDLE: torque T_pre on every rope; TORQUE: clamp(command, T_pre, max) on enabled
  /// legs, T_pre on the others; HOLD/FAULT: position mode at the length on entry;
  /// row 1: STO. Returns true when a setpoint was clamped (status bit 6).
  bool write_outputs(const ModeTransition& t, const PlcInputs& in, PlcOutputs& out) noexcept {
    const float t_pre = static_cast<float>(p_.pretension_n);
    const float t_max = static_cast<float>(p_.max_tension_n);
    bool clamped = false;
    for (int k = 0; k < kLegs; ++k)
      for (int i = 0; i < kRopes; ++i) {
        PlcDriveOutput& d = out.drive[k][i];
        const DriveMode before = mode_[k][i];
        DriveMode m = DriveMode::kHold;
        float sp = 0.0f;
        if (t.sto) {
          m = DriveMode::kSto;
        } else if (t.to == PlcState::kIdle) {
          m = DriveMode::kTorque;
          sp = t_pre;
        } else if (t.to == PlcState::kTorque && !speed_limit_.holding(k, i)) {
          m = DriveMode::kTorque;
          sp = t_pre;
          if (command_.leg_enable_mask & (1u << k)) {
            const float c = acting_tension_n_[k][i];
            sp = std::clamp(c, t_pre, t_max);
            clamped = clamped || sp != c;
          }
        }
        if (m == DriveMode::kHold && before != DriveMode::kHold)
          hold_length_m_[k][i] = in.leg[k].rope_length_m[i];
        mode_[k][i] = m;
        d.mode = m;
        d.tension_setpoint_n = sp;
        d.analog_setpoint = m == DriveMode::kTorque ? tension_to_torque_setpoint(sp, p_) : 0;
        d.hold_length_m = m == DriveMode::kHold ? hold_length_m_[k][i] : 0.0;
      }
    out.treadmill_enable = latched_ == 0;
    return clamped;
  }

  PlcParameters p_;
  PlcCommand command_{};
  std::array<std::array<float, kRopes>, kLegs> acting_tension_n_{}, pending_tension_n_{};
  std::int32_t taken_sequence_{0}, pending_cycle_{0};
  bool taken_any_{false}, pending_{false};
  std::uint64_t late_setpoints_{0};
  CommandCheck last_check_{CommandCheck::kOk};
  CommandWatchdog watchdog_;
  ReferencingSequence referencing_;
  DriveSpeedLimit speed_limit_;
  ModeMachine machine_;
  std::uint32_t latched_{0}, fault_bits_{0}, cycle_counter_{0};
  std::uint16_t status_{0};
  std::array<std::array<DriveMode, kRopes>, kLegs> mode_{};
  std::array<std::array<double, kRopes>, kLegs> hold_length_m_{};
};

}  // namespace rlc::virtual_plc
