// SimulatedPlc: an in-process stand-in for the S7 PLC of the robot, satisfying
// PlcTransport. The control loop talks to it through exactly the bytes of the
// real data blocks (docs/s7-data-blocks.md):
//
//   write_command: encode the caller's block to the 64 DB bytes, decode them as
//     the PLC would, take over the sequence and (in torque mode) the tension
//     setpoints of leg 0, clamped to [preload_n, max_tension_n] (the PLC never
//     lets a rope go below its pretension, nor a drive above its limit;
//     status bit kSetpointClamped when it had to).
//   read_feedback: one PLC period elapses — the 2-DOF leg (eq. 3) is
//     integrated by RK4 (substeps × period/substeps, 1 ms by default) with the
//     rope torque τ = A′(θ) T of the applied tensions minus the periodic
//     disturbance D(φ); then the feedback block (θ, θ̇ with optional noise, rope
//     lengths from the kinematics, rope forces = applied tensions, echoed
//     sequence, cycle counter, status) is encoded to the 152 DB bytes and
//     decoded into the caller's struct.
//
// Modelling choices (documented for the PLC and for the tests):
// - The true gait phase is known to the stub: its own GaitPhaseClock starts at
//   config.start_phase and advances at speed·ω/2π, like the controller's. A
//   simulation that changes the gait speed changes it on both (set_speed_factor).
// - A′ is evaluated at the true posture at the start of each RK4 step and held
//   over the step, as the direct simulation holds τ (zero-order hold of the
//   joint torque). With structure_per_stage = true it is re-evaluated at every
//   RK4 stage instead (tensions held, posture-dependent torque: the internal
//   preload stiffness ∂(A′T)/∂θ then acts within the step too). The default
//   keeps the loop directly comparable with simulate() (agreement tested in
//   tests/loop; figures in BENCHMARKS.md).
// - Time starts with the first command: reads before any command report the
//   initial state and do not integrate (the PLC waited with the leg at rest).
// - Modes: torque = setpoints of leg 0 (if its enable bit is set, else
//   preload); idle, fault reset, hold and any non-zero command fault_bits =
//   every rope at preload. The stub has no position-controlled drives, so hold
//   is NOT modelled as holding rope lengths.
// - Only leg 0 is simulated; leg 1's REALs are 0 and its valid bit is clear.
//
// Fault injection (set from a test between calls, never in the real-time
// path): freeze the feedback, drop replies (kTimeout), a one-off spike on a
// joint angle, NaN on the wire, a disturbance scale factor, dropped commands.
// write_command / read_feedback are noexcept and allocation-free.
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/model/disturbance.hpp"
#include "rlc/model/leg_model.hpp"
#include "rlc/model/measurement_noise.hpp"
#include "rlc/sim/leg_plant.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/s7/big_endian.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace rlc {

/// Default six-rope geometry for a leg given by its parameters: thigh and shank
/// lengths from `leg`, hip height 0.530 H with H = L_thigh / 0.245 (Winter:
/// greater trochanter at 0.530 of body height, thigh 0.245).
template <typename Scalar>
RopeGeometry<Scalar, kRopesPerLeg> winter_rope_geometry(const LegParameters<Scalar>& leg) {
  const Scalar height_m = leg.thigh.length_m / Scalar(LegParameters<Scalar>::Winter::kThighLength);
  return RopeGeometry<Scalar, kRopesPerLeg>::default_for(leg.thigh.length_m, leg.shank.length_m,
                                                         Scalar(0.530) * height_m);
}

template <typename Scalar>
struct SimulatedPlcConfig {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  LegParameters<Scalar> leg{LegParameters<Scalar>::default_scenario()};
  RopeGeometry<Scalar, kRopesPerLeg> geometry{winter_rope_geometry(leg)};
  Scalar period_s{Scalar(0.001)};     ///< plant time per read_feedback (one PLC period)
  int substeps{1};                    ///< RK4 steps per period
  bool structure_per_stage{false};    ///< A′ at every RK4 stage (else held over a step)
  Scalar omega_rad_s{Scalar(2.094)};  ///< nominal gait ω of the disturbance's phase
  Scalar speed_factor{1};
  Scalar start_phase{0};
  Scalar preload_n{Scalar(10)};       ///< idle pretension and lower clamp (N)
  Scalar max_tension_n{Scalar(400)};  ///< drive-unit limit, upper clamp (N)
  Vector2 initial_position_rad{Vector2::Zero()};
  Vector2 initial_velocity_rad_s{Vector2::Zero()};
  typename MeasurementNoise<Scalar>::Parameters noise{};  ///< σ = 0: exact (float32) values

  /// Throws ConfigError naming the field.
  void validate() const {
    leg.validate();
    geometry.validate();
    require_positive("simulated_plc.period_s", period_s);
    if (substeps < 1)
      detail::throw_config_error("simulated_plc.substeps", substeps, "must be >= 1");
    require_positive("simulated_plc.omega_rad_s", omega_rad_s);
    require_in_range("simulated_plc.speed_factor", speed_factor, Scalar(0), Scalar(10));
    require_in_range("simulated_plc.start_phase", start_phase, Scalar(0), Scalar(1));
    require_non_negative("simulated_plc.preload_n", preload_n);
    require_finite("simulated_plc.max_tension_n", max_tension_n);
    if (!(max_tension_n > preload_n))
      detail::throw_config_error("simulated_plc.max_tension_n", max_tension_n,
                                 "must be greater than simulated_plc.preload_n");
    require_each("simulated_plc.initial_position_rad", initial_position_rad,
                 [](const std::string& f, Scalar v) { require_finite(f, v); });
    require_each("simulated_plc.initial_velocity_rad_s", initial_velocity_rad_s,
                 [](const std::string& f, Scalar v) { require_finite(f, v); });
  }
};

template <typename Scalar = double, typename Disturbance = PeriodicStepDisturbance<Scalar>>
class SimulatedPlc {
 public:
  using Config = SimulatedPlcConfig<Scalar>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  using State = typename LegModel<Scalar>::State;

  /// Validates (throws ConfigError naming the field).
  explicit SimulatedPlc(const Config& config, const Disturbance& disturbance = Disturbance{})
      : cfg_(validated(config)),
        plant_(
            LegModel<Scalar>(cfg_.leg), disturbance,
            GaitPhaseClock<Scalar>(cfg_.omega_rad_s, cfg_.speed_factor,
                                   cfg_.speed_factor > Scalar(2) ? cfg_.speed_factor : Scalar(2))),
        noise_(cfg_.noise) {
    reset();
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
    if (commands_ > 0 && !at_rest_) integrate_period();
    ++cycle_counter_;
    advance_program(cfg_.period_s);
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
      be::put_f32(&wire[feedback_layout::kLeg0 + feedback_layout::kJointAngle],
                  std::numeric_limits<float>::quiet_NaN());
    }
    return transport_status(decode(wire, feedback));
  }

  // --- Fault injection (tests; not for the real-time path) -----------------

  /// Feedback bytes stop changing (sequence echo, cycle counter, data); the
  /// plant keeps moving.
  void freeze_feedback(bool on) noexcept { frozen_ = on; }
  /// The next `n` read_feedback calls return kTimeout (plant still advances).
  void drop_replies(int n) noexcept { drop_replies_ = n > 0 ? n : 0; }
  /// The next `n` write_command calls return kTimeout (command not taken over).
  void drop_commands(int n) noexcept { drop_commands_ = n > 0 ? n : 0; }
  /// Adds `delta_rad` to the measured angle of `joint` (0 hip, 1 knee) in the
  /// next feedback block only.
  void inject_spike(int joint, Scalar delta_rad) noexcept {
    if (joint >= 0 && joint < 2) spike_[joint] += delta_rad;
  }
  /// Opens (true) or closes the emergency-stop chain: the feedback's
  /// status_word carries kEmergencyStop and fault_bits plc_fault::kEmergencyStop.
  void set_emergency_stop(bool open) noexcept { estop_ = open; }
  /// The next `n` feedback reads return a block torn across two PLC cycles
  /// (cycle_counter_end one ahead of cycle_counter).
  void tear_reads(int n) noexcept { torn_reads_ = n > 0 ? n : 0; }
  /// The PLC updates its feedback block only every n-th period (n ≥ 1; 2: it
  /// echoes every other period, as a PLC whose cycle is slower than the loop).
  void echo_every(int n) noexcept { echo_every_ = n > 1 ? n : 1; }
  /// Rope `rope` goes slack (true: it transmits no force and its load cell reads 0).
  void set_rope_slack(int rope, bool slack) noexcept {
    if (rope >= 0 && rope < kRopesPerLeg) slack_[rope] = slack;
    apply_mode();
  }
  /// The leg rests (true): it stops where it is and read_feedback does not
  /// integrate it — a patient's leg in the robot while no drive is in torque
  /// (VirtualCpu sets it: the stand-in has no position-controlled drives).
  void set_leg_at_rest(bool on) noexcept {
    if (on && !at_rest_) plant_.set_state(plant_.position_rad(), Vector2::Zero());
    at_rest_ = on;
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
  /// and the feedback block shows its state (the plant is not integrated).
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
  /// The next `n` feedback blocks carry a NaN REAL as leg 0's hip angle.
  void inject_nan(int n = 1) noexcept { nan_reads_ = n > 0 ? n : 0; }
  /// D(φ) of the plant is multiplied by `scale` from now on (1 = nominal).
  void set_disturbance_scale(Scalar scale) noexcept { plant_.set_disturbance_scale(scale); }
  /// Gait speed of the plant's true phase (the controller's clock must follow).
  ClockStatus set_speed_factor(Scalar s) noexcept { return plant_.clock().set_speed(s); }

  /// Back to the initial state, no command received, counters zero.
  void reset() noexcept {
    plant_.set_state(cfg_.initial_position_rad, cfg_.initial_velocity_rad_s);
    plant_.clock().reset(cfg_.start_phase);
    applied_.setConstant(cfg_.preload_n);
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
    echo_every_ = 1;
    offered_ = 0;
    slack_.fill(false);
    referenced_ = drives_enabled_ = true;
    watchdog_on_ = false;
    watchdog_expired_ = false;
    quiet_s_ = 0;
    spike_.setZero();
    plant_.set_disturbance_scale(Scalar(1));
    noise_.reseed(cfg_.noise.seed);
    build_feedback_bytes();
  }

  // --- Observation (tests, examples) --------------------------------------

  const Config& config() const noexcept { return cfg_; }
  /// True plant state [θ, θ̇] (rad, rad/s).
  const State& state() const noexcept { return plant_.state(); }
  Vector2 position_rad() const noexcept { return plant_.position_rad(); }
  Vector2 velocity_rad_s() const noexcept { return plant_.velocity_rad_s(); }
  /// The plant's true gait phase clock.
  const GaitPhaseClock<Scalar>& clock() const noexcept { return plant_.clock(); }
  /// The simulated leg (model, disturbance, RK4, true phase).
  const RigidLegPlant<Scalar, Disturbance>& plant() const noexcept { return plant_; }
  /// Rope tensions the drives apply now (N).
  const Ropes& applied_tensions_n() const noexcept { return applied_; }
  /// Last command as the PLC decoded it from the bytes.
  const BasicCommandBlock<Scalar>& received_command() const noexcept { return received_; }
  const CommandBuffer& command_bytes() const noexcept { return command_bytes_; }
  /// Feedback bytes of the latest PLC period (before NaN injection).
  const FeedbackBuffer& feedback_bytes() const noexcept { return feedback_bytes_; }
  std::uint64_t commands_received() const noexcept { return commands_; }
  bool setpoint_clamped() const noexcept { return clamped_; }
  /// Joint torque the ropes produce at the true posture, A′(θ)T (N·m).
  Vector2 rope_torque_nm() const noexcept {
    return structure_matrix(cfg_.geometry, plant_.position_rad()) * applied_;
  }

 private:
  static const Config& validated(const Config& c) {
    c.validate();
    return c;
  }

  // Torque only with referenced, enabled drives and no latched fault (the
  // PLC program's mode machine); otherwise every rope at the preload.
  void apply_mode() noexcept {
    const BasicCommandBlock<Scalar>& plc = received_;
    torque_ = mode_ == PlcMode::kTorque && plc.fault_bits == 0 && fault_bits_ == 0 && referenced_ &&
              drives_enabled_ && (plc.leg_enable_mask & 1u) != 0;
    if (torque_) {
      for (int i = 0; i < kRopesPerLeg; ++i) {
        const Scalar t = plc.tension_n[0][i];
        const Scalar c =
            t < cfg_.preload_n ? cfg_.preload_n : (t > cfg_.max_tension_n ? cfg_.max_tension_n : t);
        clamped_ = clamped_ || c != t;
        applied_[i] = c;
      }
    } else {
      applied_.setConstant(cfg_.preload_n);
    }
    for (int i = 0; i < kRopesPerLeg; ++i)
      if (slack_[std::size_t(i)]) applied_[i] = 0;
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

  void integrate_period() noexcept {
    const Scalar h = cfg_.period_s / Scalar(cfg_.substeps);
    for (int k = 0; k < cfg_.substeps; ++k) {
      const Vector2 tau_held =
          structure_matrix(cfg_.geometry, Vector2(plant_.state().template head<2>())) * applied_;
      const ClockStatus advanced = plant_.step(
          [&](const State& xs) noexcept {
            return cfg_.structure_per_stage
                       ? Vector2(structure_matrix(cfg_.geometry, Vector2(xs.template head<2>())) *
                                 applied_)
                       : tau_held;
          },
          h);
      if (advanced != ClockStatus::kOk) break;  // h > 0: only past 2^53 cycles
    }
  }

  void build_feedback_bytes() noexcept {
    BasicFeedbackBlock<Scalar> fb;
    fb.mode = mode_;
    fb.sequence_echo = sequence_echo_;
    fb.cycle_counter = static_cast<std::int32_t>(cycle_counter_);
    std::uint16_t status = plc_status::kReady;
    if (drives_enabled_) status |= plc_status::kDrivesEnabled;
    if (referenced_) status |= plc_status::kReferenced;
    if (torque_) status |= plc_status::kTorqueActive;
    if (watchdog_expired_) status |= plc_status::kWatchdogExpired;
    if (clamped_) status |= plc_status::kSetpointClamped;
    if (fault_bits_ != 0) status |= plc_status::kFault;
    if (estop_) status |= plc_status::kEmergencyStop;
    fb.status_word = status;
    fb.leg_valid_mask = 1u;
    fb.fault_bits = fault_bits_ | (estop_ ? plc_fault::kEmergencyStop : 0u);
    if (mode_ == PlcMode::kTorque && !(referenced_ && drives_enabled_))
      fb.fault_bits |= plc_fault::kTorqueRefused;
    const Vector2 q = plant_.position_rad(), dq = plant_.velocity_rad_s();
    auto& leg = fb.leg[0];
    if (noise_.enabled()) {
      noise_.apply(q, dq, leg.joint_angle_rad, leg.joint_velocity_rad_s);
    } else {
      leg.joint_angle_rad = q;
      leg.joint_velocity_rad_s = dq;
    }
    leg.joint_angle_rad += spike_;
    spike_.setZero();
    leg.rope_length_m = rope_lengths(cfg_.geometry, q);
    leg.rope_force_n = applied_;
    // A diverged plant (non-finite state) cannot be encoded: the bytes keep
    // the last good block; the frozen echo then shows up as stale feedback.
    (void)encode(fb, feedback_bytes_);
  }

  Config cfg_;
  RigidLegPlant<Scalar, Disturbance> plant_;
  MeasurementNoise<Scalar> noise_;
  Ropes applied_{Ropes::Zero()};
  BasicCommandBlock<Scalar> received_{};
  CommandBuffer command_bytes_{};
  FeedbackBuffer feedback_bytes_{};
  PlcMode mode_{PlcMode::kIdle};
  std::int32_t sequence_echo_{0};
  std::uint32_t cycle_counter_{0};
  std::uint32_t fault_bits_{0};
  std::uint64_t commands_{0};
  bool clamped_{false};
  bool frozen_{false}, at_rest_{false};
  bool estop_{false};
  int drop_replies_{0};
  int drop_commands_{0};
  int nan_reads_{0};
  int torn_reads_{0};
  int echo_every_{1};
  std::uint64_t offered_{0};
  std::array<bool, kRopesPerLeg> slack_{};
  bool referenced_{true};
  bool drives_enabled_{true};
  bool torque_{false};
  bool watchdog_on_{false};
  bool watchdog_expired_{false};
  Scalar quiet_s_{0};  ///< time since the commanded sequence last changed (s)
  Vector2 spike_{Vector2::Zero()};
};

static_assert(LegPlant<RigidLegPlant<double, PeriodicStepDisturbance<double>>>);
static_assert(PlcTransport<SimulatedPlc<double>, double>);
static_assert(PlcTransport<SimulatedPlc<float>, float>);

}  // namespace rlc
