// SimulatedPlc: an in-process stand-in for the S7 PLC of the robot, for one
// leg or both (Legs), satisfying PlcTransport. The control loop talks to it
// through exactly the bytes of the real data blocks (docs/s7-data-blocks.md):
//
//   write_command: encode the caller's block to the 64 DB bytes, decode them as
//     the PLC would, take over the sequence and (in torque mode) the tension
//     setpoints of each enabled leg, clamped to [preload_n, max_tension_n] (the PLC never
//     lets a rope go below its pretension, nor a drive above its limit;
//     status bit kSetpointClamped when it had to).
//   read_feedback: one PLC period elapses — each 2-DOF leg (eq. 3) is
//     integrated by RK4 (substeps × period/substeps, 1 ms by default) with the
//     rope torque τ = A′(θ) T of the applied tensions minus the periodic
//     disturbance D(φ); then the feedback block (θ, θ̇ with optional noise, rope
//     lengths from the kinematics, rope forces = applied tensions, echoed
//     sequence, cycle counter, status) is encoded to the 152 DB bytes and
//     decoded into the caller's struct.
//
// Modelling choices (documented for the PLC and for the tests):
// - The true gait phase is known to the stub: each leg's own GaitPhaseClock
//   starts at its config.start_phase and advances at speed·ω/2π, like the
//   controller's. A simulation that changes the gait speed changes it on both
//   (set_speed_factor: every leg; one treadmill).
// - A′ is evaluated at the true posture at the start of each RK4 step and held
//   over the step, as the direct simulation holds τ (zero-order hold of the
//   joint torque). With structure_per_stage = true it is re-evaluated at every
//   RK4 stage instead (tensions held, posture-dependent torque: the internal
//   preload stiffness ∂(A′T)/∂θ then acts within the step too). The default
//   keeps the loop directly comparable with simulate() (agreement tested in
//   tests/loop; figures in BENCHMARKS.md).
// - Time starts with the first command: reads before any command report the
//   initial state and do not integrate (the PLC waited with the leg at rest).
// - Modes: torque = each leg's setpoints if its enable bit is set (else that
//   leg at preload); idle, fault reset, hold and any non-zero command
//   fault_bits = every rope at preload. The stub has no position-controlled
//   drives, so hold is NOT modelled as holding rope lengths.
// - One program for every leg: one mode, sequence, cycle counter, fault word
//   and e-stop chain; status bit kTorqueActive when every leg is in torque,
//   kSetpointClamped when any was clamped. With one leg, leg 1's REALs are 0
//   and its valid bit is clear.
//
// Fault injection (set from a test between calls, never in the real-time
// path): freeze the feedback, drop replies (kTimeout), dropped commands, NaN on
// the wire; per leg (leg(k)) a one-off spike on a joint angle, a disturbance
// scale factor, a slack rope.
// write_command / read_feedback are noexcept and allocation-free.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/model/disturbance.hpp"
#include "rlc/sim/leg_plant.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/s7/big_endian.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/transport/status.hpp"
#include "rlc/virtual_plc/simulated_leg.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

namespace rlc {

/// The stand-in PLC for `Legs` legs (1 or 2): one program (mode, sequence,
/// cycle counter, status, faults, watchdog; one e-stop chain) behind one
/// command block and one feedback block, each leg a SimulatedLeg. Leg k of the
/// blocks is leg(k): 0 the left leg, 1 the right (loop/control_loop.hpp).
template <typename Scalar = double, typename Disturbance = PeriodicStepDisturbance<Scalar>,
          int Legs = 1>
class SimulatedPlc {
  static_assert(Legs >= 1 && Legs <= kMaxLegs, "the blocks carry one or two legs");

 public:
  using Config = SimulatedPlcConfig<Scalar>;
  using Leg = SimulatedLeg<Scalar, Disturbance>;
  using Vector2 = typename Leg::Vector2;
  using Ropes = typename Leg::Ropes;
  using State = typename Leg::State;
  static constexpr int kLegs = Legs;

  /// One leg. Validates (throws ConfigError naming the field).
  explicit SimulatedPlc(const Config& config,
                        const Disturbance& disturbance = Disturbance{}) requires(Legs == 1)
      : legs_{Leg(config, disturbance)} {
    build_feedback_bytes();
  }

  /// Every leg its config and disturbance (ConfigError naming the field; the
  /// legs share the program's period, so every period_s must be leg 0's).
  SimulatedPlc(const std::array<Config, Legs>& configs,
               const std::array<Disturbance, Legs>& disturbances)
      : legs_(make_legs(same_period(configs), disturbances)) {
    build_feedback_bytes();
  }

  // --- PlcTransport -------------------------------------------------------

  /// Encodes `command`, decodes the bytes as the PLC, takes the command over.
  /// kBadBlock when it does not encode (nothing taken over), kTimeout when a
  /// dropped command was injected (nothing taken over).
  [[nodiscard]] TransportStatus write_command(const BasicCommandBlock<Scalar>& command,
                                              Deadline /*deadline*/) noexcept {
    if (drop_commands_ > 0) {
      --drop_commands_;
      return TransportStatus::kTimeout;
    }
    if (encode(command, command_bytes_) != CodecStatus::kOk) return TransportStatus::kBadBlock;
    BasicCommandBlock<Scalar> plc;
    if (decode(command_bytes_, plc) != CodecStatus::kOk) {
      fault_bits_ |= plc_fault::kBadCommand;  // the PLC refuses it: keeps what it had
      return TransportStatus::kOk;
    }
    received_ = plc;
    ++commands_;
    if (plc.sequence != sequence_echo_) quiet_s_ = 0;
    sequence_echo_ = plc.sequence;
    mode_ = plc.mode;
    clamped_ = false;
    if (plc.mode == PlcMode::kFaultReset) fault_bits_ = 0;
    apply_mode();
    return TransportStatus::kOk;
  }

  /// One PLC period (see the file comment), then the feedback block through
  /// its bytes into `feedback`. kTimeout (feedback untouched) while replies are
  /// dropped — the period still elapses; kBadBlock (untouched) for NaN on the
  /// wire.
  [[nodiscard]] TransportStatus read_feedback(BasicFeedbackBlock<Scalar>& feedback,
                                              Deadline /*deadline*/) noexcept {
    if (commands_ > 0)
      for (Leg& leg : legs_) leg.integrate_period();
    ++cycle_counter_;
    advance_program(legs_[0].cfg_.period_s);
    const bool update = echo_every_ <= 1 || (offered_++ % std::uint64_t(echo_every_)) == 0;
    if (!frozen_ && update) build_feedback_bytes();
    if (drop_replies_ > 0) {
      --drop_replies_;
      return TransportStatus::kTimeout;
    }
    FeedbackBuffer wire = feedback_bytes_;
    if (torn_reads_ > 0) {  // the tail of the block from the next PLC cycle
      --torn_reads_;
      be::put_i32(&wire[feedback_layout::kCycleCounterEnd],
                  static_cast<std::int32_t>(cycle_counter_ + 1));
    }
    if (nan_reads_ > 0) {
      --nan_reads_;
      be::put_f32(
          &wire[feedback_layout::kLeg0 + std::size_t(nan_leg_) * feedback_layout::kLegStride +
                feedback_layout::kJointAngle],
          std::numeric_limits<float>::quiet_NaN());
    }
    return transport_status(decode(wire, feedback));
  }

  // --- The legs -------------------------------------------------------------

  /// Leg k (0 ≤ k < Legs): its plant, observation and per-leg fault injection.
  Leg& leg(int k) noexcept { return legs_[std::size_t(k)]; }
  const Leg& leg(int k) const noexcept { return legs_[std::size_t(k)]; }

  // --- Fault injection (tests; not for the real-time path) -----------------

  /// Feedback bytes stop changing (sequence echo, cycle counter, data); the
  /// plants keep moving.
  void freeze_feedback(bool on) noexcept { frozen_ = on; }
  /// The next `n` read_feedback calls return kTimeout (plants still advance).
  void drop_replies(int n) noexcept { drop_replies_ = n > 0 ? n : 0; }
  /// The next `n` write_command calls return kTimeout (command not taken over).
  void drop_commands(int n) noexcept { drop_commands_ = n > 0 ? n : 0; }
  /// Opens (true) or closes the emergency-stop chain: the feedback's
  /// status_word carries kEmergencyStop and fault_bits plc_fault::kEmergencyStop.
  void set_emergency_stop(bool open) noexcept { estop_ = open; }
  /// The next `n` feedback reads return a block torn across two PLC cycles
  /// (cycle_counter_end one ahead of cycle_counter).
  void tear_reads(int n) noexcept { torn_reads_ = n > 0 ? n : 0; }
  /// The PLC updates its feedback block only every n-th period (n ≥ 1; 2: it
  /// echoes every other period, as a PLC whose cycle is slower than the loop).
  void echo_every(int n) noexcept { echo_every_ = n > 1 ? n : 1; }
  /// Rope `rope` of leg `leg` goes slack (true: it transmits no force and its
  /// load cell reads 0).
  void set_rope_slack(int rope, bool slack, int leg = 0) noexcept {
    if (rope >= 0 && rope < kRopesPerLeg && leg >= 0 && leg < Legs)
      legs_[std::size_t(leg)].slack_[std::size_t(rope)] = slack;
    apply_mode();
  }
  /// Leg `leg` rests (true): it stops where it is and read_feedback does not
  /// integrate it — a patient's leg in the robot while none of its drives is in
  /// torque (VirtualCpu sets it: the stand-in has no position-controlled drives).
  void set_leg_at_rest(bool on, int leg) noexcept {
    if (leg >= 0 && leg < Legs) legs_[std::size_t(leg)].set_at_rest(on);
  }
  /// Status bits 7 (referenced) and 1 (drives enabled): torque only with both.
  void set_referenced(bool on) noexcept {
    referenced_ = on;
    apply_mode();
  }
  void set_drives_enabled(bool on) noexcept {
    drives_enabled_ = on;
    apply_mode();
  }
  /// Time passes without a command (the PC is gone): the PLC's watchdog runs
  /// and the feedback block shows its state (the plants are not integrated).
  void idle_for(Scalar seconds) noexcept {
    advance_program(seconds);
    if (!frozen_) build_feedback_bytes();
  }
  /// The command watchdog has latched (plc_fault::kWatchdog); cleared by a fault reset.
  bool watchdog_expired() const noexcept { return watchdog_expired_; }
  /// The PLC's command watchdog: latches plc_fault::kWatchdog (status bit 5)
  /// when torque or hold is commanded and the sequence has not changed for
  /// longer than the command's watchdog_ms. Off by default (the stub of the
  /// loop tests); a fault reset clears it.
  void enable_watchdog(bool on) noexcept { watchdog_on_ = on; }
  /// The next `n` feedback blocks carry a NaN REAL as leg `leg`'s hip angle.
  void inject_nan(int n = 1, int leg = 0) noexcept {
    nan_reads_ = n > 0 ? n : 0;
    nan_leg_ = leg >= 0 && leg < Legs ? leg : 0;
  }
  /// Gait speed of every plant's true phase (the controllers' clocks must follow).
  ClockStatus set_speed_factor(Scalar s) noexcept {
    ClockStatus status = ClockStatus::kOk;
    for (Leg& leg : legs_) {
      const ClockStatus st = leg.plant_.clock().set_speed(s);
      if (status == ClockStatus::kOk) status = st;
    }
    return status;
  }

  /// Back to the initial state, no command received, counters zero.
  void reset() noexcept {
    for (Leg& leg : legs_) leg.reset();
    received_ = BasicCommandBlock<Scalar>{};
    command_bytes_ = CommandBuffer{};
    mode_ = PlcMode::kIdle;
    sequence_echo_ = 0;
    cycle_counter_ = 0;
    fault_bits_ = 0;
    commands_ = 0;
    clamped_ = false;
    frozen_ = false;
    estop_ = false;
    drop_replies_ = drop_commands_ = nan_reads_ = torn_reads_ = 0;
    nan_leg_ = 0;
    echo_every_ = 1;
    offered_ = 0;
    referenced_ = drives_enabled_ = true;
    torque_.fill(false);
    watchdog_on_ = false;
    watchdog_expired_ = false;
    quiet_s_ = 0;
    build_feedback_bytes();
  }

  // --- One leg: the leg's own API on the PLC (Legs == 1) ---------------------

  const Config& config() const noexcept requires(Legs == 1) { return legs_[0].config(); }
  const State& state() const noexcept requires(Legs == 1) { return legs_[0].state(); }
  Vector2 position_rad() const noexcept requires(Legs == 1) { return legs_[0].position_rad(); }
  Vector2 velocity_rad_s() const noexcept requires(Legs == 1) { return legs_[0].velocity_rad_s(); }
  const GaitPhaseClock<Scalar>& clock() const noexcept requires(Legs == 1) {
    return legs_[0].clock();
  }
  const RigidLegPlant<Scalar, Disturbance>& plant() const noexcept requires(Legs == 1) {
    return legs_[0].plant();
  }
  const Ropes& applied_tensions_n() const noexcept requires(Legs == 1) {
    return legs_[0].applied_tensions_n();
  }
  Vector2 rope_torque_nm() const noexcept requires(Legs == 1) { return legs_[0].rope_torque_nm(); }
  void inject_spike(int joint, Scalar delta_rad) noexcept requires(Legs == 1) {
    legs_[0].inject_spike(joint, delta_rad);
  }
  void set_disturbance_scale(Scalar scale) noexcept requires(Legs == 1) {
    legs_[0].set_disturbance_scale(scale);
  }

  // --- Observation (tests, examples) --------------------------------------

  /// Last command as the PLC decoded it from the bytes.
  const BasicCommandBlock<Scalar>& received_command() const noexcept { return received_; }
  const CommandBuffer& command_bytes() const noexcept { return command_bytes_; }
  /// Feedback bytes of the latest PLC period (before NaN injection).
  const FeedbackBuffer& feedback_bytes() const noexcept { return feedback_bytes_; }
  std::uint64_t commands_received() const noexcept { return commands_; }
  bool setpoint_clamped() const noexcept { return clamped_; }

 private:
  static const std::array<Config, Legs>& same_period(const std::array<Config, Legs>& c) {
    c[0].validate();  // leg 0's own errors first, by their own field
    for (std::size_t k = 1; k < c.size(); ++k)
      if (!(c[k].period_s == c[0].period_s))
        detail::throw_config_error("simulated_plc.leg[" + std::to_string(k) + "].period_s",
                                   c[k].period_s,
                                   "must equal leg[0].period_s (one PLC program, one period)");
    return c;
  }

  static std::array<Leg, Legs> make_legs(const std::array<Config, Legs>& c,
                                         const std::array<Disturbance, Legs>& d) {
    return per_leg<Legs>([&](int i) { return Leg(c[std::size_t(i)], d[std::size_t(i)]); });
  }

  // Torque on a leg only with referenced, enabled drives, its enable bit and
  // no latched fault (the PLC program's mode machine); otherwise every rope
  // of it at the preload.
  void apply_mode() noexcept {
    const BasicCommandBlock<Scalar>& plc = received_;
    const bool torque = mode_ == PlcMode::kTorque && plc.fault_bits == 0 && fault_bits_ == 0 &&
                        referenced_ && drives_enabled_;
    for (std::size_t k = 0; k < std::size_t(Legs); ++k) {
      torque_[k] = torque && ((plc.leg_enable_mask >> k) & 1u) != 0;
      clamped_ = legs_[k].apply(torque_[k], plc.tension_n[k]) || clamped_;
    }
  }

  void advance_program(Scalar seconds) noexcept {
    const bool armed = mode_ == PlcMode::kTorque || mode_ == PlcMode::kHold;
    quiet_s_ = armed ? quiet_s_ + seconds : 0;
    if (watchdog_on_ && armed && commands_ > 0 &&
        quiet_s_ * Scalar(1000) > Scalar(received_.watchdog_ms) + Scalar(1e-6)) {
      watchdog_expired_ = true;
      fault_bits_ |= plc_fault::kWatchdog;
      apply_mode();
    }
    if (mode_ == PlcMode::kFaultReset) watchdog_expired_ = false;
  }

  void build_feedback_bytes() noexcept {
    BasicFeedbackBlock<Scalar> fb;
    fb.mode = mode_;
    fb.sequence_echo = sequence_echo_;
    fb.cycle_counter = static_cast<std::int32_t>(cycle_counter_);
    bool all_torque = true;
    for (const bool t : torque_) all_torque = all_torque && t;
    std::uint16_t status = plc_status::kReady;
    if (drives_enabled_) status |= plc_status::kDrivesEnabled;
    if (referenced_) status |= plc_status::kReferenced;
    if (all_torque) status |= plc_status::kTorqueActive;
    if (watchdog_expired_) status |= plc_status::kWatchdogExpired;
    if (clamped_) status |= plc_status::kSetpointClamped;
    if (fault_bits_ != 0) status |= plc_status::kFault;
    if (estop_) status |= plc_status::kEmergencyStop;
    fb.status_word = status;
    fb.leg_valid_mask = static_cast<std::uint16_t>((1u << Legs) - 1u);
    fb.fault_bits = fault_bits_ | (estop_ ? plc_fault::kEmergencyStop : 0u);
    if (mode_ == PlcMode::kTorque && !(referenced_ && drives_enabled_))
      fb.fault_bits |= plc_fault::kTorqueRefused;
    for (std::size_t k = 0; k < std::size_t(Legs); ++k) legs_[k].fill(fb.leg[k]);
    // A diverged plant (non-finite state) cannot be encoded: the bytes keep
    // the last good block; the frozen echo then shows up as stale feedback.
    (void)encode(fb, feedback_bytes_);
  }

  std::array<Leg, Legs> legs_;
  BasicCommandBlock<Scalar> received_{};
  CommandBuffer command_bytes_{};
  FeedbackBuffer feedback_bytes_{};
  PlcMode mode_{PlcMode::kIdle};
  std::int32_t sequence_echo_{0};
  std::uint32_t cycle_counter_{0};
  std::uint32_t fault_bits_{0};
  std::uint64_t commands_{0};
  bool clamped_{false};
  bool frozen_{false};
  bool estop_{false};
  int drop_replies_{0};
  int drop_commands_{0};
  int nan_reads_{0}, nan_leg_{0};
  int torn_reads_{0};
  int echo_every_{1};
  std::uint64_t offered_{0};
  bool referenced_{true};
  bool drives_enabled_{true};
  std::array<bool, Legs> torque_{};
  bool watchdog_on_{false};
  bool watchdog_expired_{false};
  Scalar quiet_s_{0};  ///< time since the commanded sequence last changed (s)
};

/// The stand-in PLC for both legs.
template <typename Scalar = double, typename Disturbance = PeriodicStepDisturbance<Scalar>>
using BilateralSimulatedPlc = SimulatedPlc<Scalar, Disturbance, 2>;

static_assert(LegPlant<RigidLegPlant<double, PeriodicStepDisturbance<double>>>);
static_assert(PlcTransport<SimulatedPlc<double>, double>);
static_assert(PlcTransport<SimulatedPlc<float>, float>);
static_assert(PlcTransport<BilateralSimulatedPlc<double>, double>);

}  // namespace rlc
