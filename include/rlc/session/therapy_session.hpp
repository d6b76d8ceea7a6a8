// TherapySession: the composition root of everything that runs on the robot —
// controller on a soft-start reference, bounded tension solver, ControlLoop,
// LoopSafetySupervisor, operator mailbox, status snapshot, learned profile and
// session log — and the owner of their lifecycle: one transition table
// (state_machine.hpp) that every change of stage goes through (fire()).
//
// Always supervised: the loop's supervisor is a LoopSafetySupervisor built from
// the SupervisorConfig passed in (a scenario's [safety] table,
// scenario/session.hpp); there is no constructor without one.
//
// Threads:
//  - the real-time thread calls step() once per period (or run(), which paces
//    step() with FixedRateRunner). step() is noexcept and never locks,
//    allocates or does I/O (tests/session counts allocations);
//  - ONE operator thread calls post() (lock-free mailbox, drained at the start
//    of each period), status() (seqlock snapshot, published at the end of
//    each period) and save_profile_if_ready();
//  - the log's writer thread (session_log.hpp) writes the per-period records.
//
// Per period (step): deadline accounting (a period starting more than
// late_fraction × dt after its deadline, or deadlines skipped after an
// overrun, is late; late periods in a row for longer than max_late_s latch
// kDeadlineMiss) → operator commands → state logic (hold, soft-start ramp,
// guidance, learning) → ControlLoop::step → fault detection → ramp advance
// and transitions → per-cycle RMS → log record → status snapshot.
//
// Soft start blends from the MEASURED posture (the last feedback when the
// ramp begins) onto the gait with the quintic smoothstep of soft_start.hpp;
// the guidance (learned feed-forward and robust term) is ramped with it and
// learning is frozen until the leg is on the gait. The ramp begins only when
// the PLC has echoed a command the session wrote (LoopSafetySupervisor::
// echo_seen): against a frozen PLC nothing but the preload ever goes out and
// the stale-feedback watchdog latches the fault.
//
// Learned profile (RLC): loaded by the constructor when the file exists and
// SessionConfig::fresh_start is false — refused whole (ProfileError naming
// the mismatch) when it does not match the controller's gait, basis size or
// joint count, or the patient id. On entering done or fault the real-time
// thread copies k̂ and L̂ into a buffer allocated at construction; the
// operator thread saves it with save_profile_if_ready() (temporary file +
// rename: a crash never leaves a half-written profile).
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/core/math.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/learning/learned_profile.hpp"
#include "rlc/loop/control_loop.hpp"
#include "rlc/reference/soft_start.hpp"
#include "rlc/runtime/fixed_rate_runner.hpp"
#include "rlc/safety/loop_supervisor.hpp"
#include "rlc/session/cycle_metrics.hpp"
#include "rlc/session/deadline_monitor.hpp"
#include "rlc/session/seqlock.hpp"
#include "rlc/session/session_config.hpp"
#include "rlc/session/session_log.hpp"
#include "rlc/session/session_state.hpp"
#include "rlc/session/spsc_ring.hpp"
#include "rlc/session/state_machine.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace rlc {

/// What the operator sees, published once per period (trivially copyable).
struct SessionStatus {
  SessionState state{SessionState::kIdle};
  std::uint64_t period{0};  ///< periods run
  std::int64_t cycle{0};    ///< gait cycle
  double phase{0}, time_s{0}, speed_factor{0}, target_speed{0}, guidance{0};
  bool learning_frozen{true};
  bool awaiting_echo{true};  ///< no command echoed by the PLC yet: preload only
  bool profile_loaded{false};
  std::int64_t cycles_completed{0};                        ///< gait cycles with an RMS below
  std::array<double, kJointsPerLeg> last_cycle_rms_rad{};  ///< RMS of θ − θ_d over the last cycle
  SessionState last_cycle_state{SessionState::kIdle};      ///< state at the end of that cycle
  std::array<double, kRopesPerLeg> tension_n{};            ///< written last period (N)
  double min_tension_n{0}, max_tension_n{0};  ///< over every rope and period so far (N)
  FaultReason fault_reason{FaultReason::kNone};
  int fault_index{-1}, fault_detail{0};
  double fault_value{0}, fault_limit{0};
  std::int64_t fault_period{-1};
  double fault_time_s{0};  ///< gait clock time of the period that latched
  std::uint64_t late_periods{0}, skipped_deadlines{0};
  int consecutive_late{0};
  double max_latency_ns{0};
  std::uint32_t last_command_id{0};
  OperatorCommandKind last_command{OperatorCommandKind::kStart};
  CommandStatus last_command_status{CommandStatus::kOk};
  std::uint64_t commands_handled{0};
  std::uint64_t safe_output_periods{0};
  std::uint64_t log_dropped{0};
  LoopStatus last_loop_status{LoopStatus::kOk};
  std::uint64_t profiles_ready{0};  ///< learned states handed to the operator thread
  std::uint64_t torn_blocks{0};     ///< feedback blocks refused as torn (read across a PLC update)
  std::uint64_t held_periods{0};    ///< periods that repeated the last command (missed echo)
  bool plc_ready{false};            ///< referenced, drives enabled, no PLC fault (last feedback)
  bool awaiting_plc{false};         ///< soft start waits for the PLC to be ready or to enter torque
  std::uint16_t plc_status_word{0};  ///< of the last good feedback block
  std::uint32_t plc_fault_bits{0};
  PlcMode command_mode{PlcMode::kIdle};  ///< mode written last period
  bool idle_written{false};              ///< the last command written had mode idle (and went out)

  /// The latched fault as a FaultRecord (its message() for logs; allocates).
  FaultRecord<double> fault() const {
    return {fault_reason, fault_index, fault_value, fault_limit, fault_period, fault_detail};
  }
};

/// One period as the session ran it.
template <typename Scalar>
struct SessionStep {
  LoopReport<Scalar> loop;
  SessionState state{SessionState::kIdle};  ///< after the period
  bool late{false};                         ///< deadline accounting called it late
};

/// `Gait`: the gait trajectory (JointTrajectory). `Controller`: a
/// JointController on SoftStartTrajectory<Scalar, 2, Gait>. `Solver`: a tension
/// solver (bounded). `Transport`: PlcTransport (S7Transport, SimulatedPlc).
template <typename Gait, typename Controller, typename Solver, typename Transport>
class TherapySession {
 public:
  using Scalar = typename Controller::Vector::Scalar;
  using Vector = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Trajectory = SoftStartTrajectory<Scalar, kJointsPerLeg, Gait>;
  using Supervisor = LoopSafetySupervisor<Scalar>;
  using Loop = ControlLoop<Controller, Solver, Transport, Supervisor>;
  using Geometry = RopeGeometry<Scalar, kRopesPerLeg>;

  static constexpr bool kLearns = requires(Controller & c) { c.disturbance_learner(); };

  /// Builds everything; `make(trajectory)` returns the controller on the
  /// session's reference. Throws ConfigError (naming the field), ProfileError
  /// (a profile that does not match) or SessionLogError (log not writable).
  template <typename MakeController>
  TherapySession(const Gait& gait, MakeController&& make, const Solver& solver,
                 Transport& transport, const Geometry& geometry,
                 const ControlLoopConfig<Scalar>& loop_config,
                 const SupervisorConfig<Scalar, kJointsPerLeg, kRopesPerLeg>& supervisor_config,
                 const SessionConfig& config)
      : config_(validated(config)),
        transition_(Scalar(config.ramp_s), Scalar(config.guidance)),
        rest_(gait.at_phase(loop_config.start_phase, loop_config.speed_factor).position),
        controller_(make(Trajectory(gait, rest_, transition_))),
        solver_(solver),
        loop_(controller_, solver_, transport, geometry, loop_config,
              checked_supervisor(controller_.trajectory(), supervisor_config, loop_config, solver)),
        mailbox_(config.mailbox_capacity, "session.mailbox_capacity"),
        guidance_target_(Scalar(config.guidance)),
        dt_ns_(std::llround(double(loop_config.dt_s) * 1e9)),
        deadlines_(double(loop_config.dt_s), config_.max_late_s, config_.late_fraction) {
    loop_.supervisor().set_hold(true);
    loop_.set_mode(PlcMode::kIdle);
    if constexpr (kLearns) {
      const auto& k = controller_.disturbance_learner().coefficients();
      profile_k_.assign(static_cast<std::size_t>(k.size()), 0.0);
      if (!config_.profile_path.empty() && !config_.fresh_start &&
          std::filesystem::exists(config_.profile_path)) {
        load_profile_into(controller_, config_.profile_path, config_.patient_id);
        profile_loaded_ = true;
      }
    } else if (!config_.profile_path.empty()) {
      detail::throw_config_error("session.profile_path", config_.profile_path,
                                 "this controller learns nothing: no profile to load or save");
    }
    if (!config_.log_path.empty())
      log_ = std::make_unique<SessionLog>(config_.log_path, config_.log_capacity);
    sync_controller();
    publish(LoopReport<Scalar>{});
  }
  TherapySession(const TherapySession&) = delete;
  TherapySession& operator=(const TherapySession&) = delete;

  // --- real-time thread ------------------------------------------------------

  /// One period. `info` (from FixedRateRunner) sets the transport deadlines
  /// (SessionConfig::io_periods after the period's deadline) and the deadline
  /// accounting; without it the loop's io_timeout from now applies.
  [[nodiscard]] SessionStep<Scalar> step(const PeriodInfo* info = nullptr) noexcept {
    SessionStep<Scalar> out;
    if (info) out.late = account_deadline(*info);
    OperatorCommand cmd;
    while (mailbox_.try_pop(cmd)) (void)handle(cmd);  // the answer goes to the snapshot
    prepare_period();
    if (info) {
      const Deadline d{std::chrono::nanoseconds(info->deadline_ns)};
      const auto write_ns = std::llround(config_.io_periods * double(dt_ns_));
      out.loop = loop_.step(d + std::chrono::nanoseconds(write_ns / 2),
                            d + std::chrono::nanoseconds(write_ns));
    } else {
      out.loop = loop_.step();
    }
    finish_period(out.loop);
    out.state = state();
    return out;
  }

  /// Applies one operator command now (the real-time thread's own use, and
  /// tests; other threads post()).
  [[nodiscard]] CommandStatus handle(const OperatorCommand& c) noexcept {
    const CommandStatus s = apply(c);
    last_command_ = c;
    last_command_status_ = s;
    ++commands_handled_;
    return s;
  }

  /// Paces step() with FixedRateRunner (period = the loop's dt) on the calling
  /// thread until done, a fault (SessionConfig::stop_on_fault), `*stop`, or
  /// `max_periods` (≤ 0: no limit). Throws ConfigError for a runner period
  /// other than dt. The runner's realtime_status() says what SCHED_FIFO and
  /// mlockall requests were granted.
  struct RunResult {
    TimingStats timing;
    RealtimeStatus realtime;
  };
  RunResult run(RunnerConfig runner, std::int64_t max_periods = 0,
                const std::atomic<bool>* stop = nullptr) {
    if (runner.period.count() != dt_ns_)
      detail::throw_config_error(
          "runner.period_ns", runner.period.count(),
          "must equal the control period dt (" + std::to_string(dt_ns_) + " ns)");
    FixedRateRunner r(runner);
    const TimingStats t = r.run(
        [this](const PeriodInfo& p) noexcept {
          (void)step(&p);
          return !finished();
        },
        max_periods, stop);
    return {t, r.realtime_status()};
  }

  /// Done, or faulted with stop_on_fault — once a command with mode idle has
  /// been written in that state (the documented end: the PLC's watchdog is
  /// disarmed, so a clean session never leaves it to trip).
  bool finished() const noexcept {
    const bool ended =
        stage_ == SessionStage::kDone || (stage_ == SessionStage::kFault && config_.stop_on_fault);
    return ended && idle_written_;
  }
  /// Idle, and the last command written had mode idle: nothing moves (a run
  /// that was stopped before the PLC answered may end here).
  bool at_rest() const noexcept { return stage_ == SessionStage::kIdle && idle_written_; }

  // --- operator thread ---------------------------------------------------------

  /// Queues a command for the next period; kMailboxFull when it cannot.
  /// The answer appears in status().last_command_status with its id.
  [[nodiscard]] CommandStatus post(const OperatorCommand& c) noexcept {
    return mailbox_.try_push(c) ? CommandStatus::kOk : CommandStatus::kMailboxFull;
  }
  /// The snapshot of the last period (lock-free, consistent).
  SessionStatus status() const noexcept { return snapshot_.read(); }

  /// Saves the learned state the real-time thread handed over at done or at a
  /// fault (atomically: temporary file + rename). True when a profile was
  /// saved; false when none is waiting. Throws ProfileError on I/O failure.
  bool save_profile_if_ready(double learned_time_s = 0) {
    if constexpr (!kLearns) {
      return false;
    } else {
      int ready = kProfileReady;
      if (config_.profile_path.empty() || !profile_ready_.compare_exchange_strong(
                                              ready, kProfileReading, std::memory_order_acq_rel))
        return false;
      LearnedProfile p;
      p.patient_id = config_.patient_id;
      p.dof = kJointsPerLeg;
      p.basis_size = static_cast<int>(profile_k_.size()) / kJointsPerLeg;
      p.omega_rad_s = double(controller_.trajectory().omega_rad_s());
      p.learned_time_s = learned_time_s;
      p.k_hat = profile_k_;
      p.l_hat = profile_l_;
      profile_ready_.store(kProfileFree, std::memory_order_release);  // the copy is ours now
      save_profile(config_.profile_path, p);
      return true;
    }
  }

  /// After the real-time thread stopped: saves a waiting profile and closes the
  /// log (complete and renamed). Tries both; throws std::runtime_error naming
  /// every failure.
  void close(double learned_time_s = 0) {
    std::string errors;
    try {
      (void)save_profile_if_ready(learned_time_s);
    } catch (const std::exception& e) {
      errors += e.what();
    }
    if (log_) {
      try {
        log_->close();
      } catch (const std::exception& e) {
        errors += (errors.empty() ? "" : "; ") + std::string(e.what());
      }
    }
    if (!errors.empty()) throw std::runtime_error(errors);
  }

  // --- inspection (same thread as step(), or after it stopped) ---------------

  SessionState state() const noexcept { return public_state(stage_); }
  /// The state machine's stage (state_machine.hpp): finer than state().
  SessionStage stage() const noexcept { return stage_; }
  Controller& controller() noexcept { return controller_; }
  const Controller& controller() const noexcept { return controller_; }
  const Loop& loop() const noexcept { return loop_; }
  const Supervisor& supervisor() const noexcept { return loop_.supervisor(); }
  const GaitTransition<Scalar>& transition() const noexcept { return transition_; }
  const Vector& rest_position_rad() const noexcept { return rest_; }
  const SessionConfig& config() const noexcept { return config_; }
  bool profile_loaded() const noexcept { return profile_loaded_; }
  const SessionLog* log() const noexcept { return log_.get(); }

 private:
  static const SessionConfig& validated(const SessionConfig& c) {
    c.validate();
    return c;
  }
  // The supervisor must judge the loop's period and the bounds the loop writes
  // within (its preload is the safe output): one value each, checked here.
  static Supervisor checked_supervisor(
      const Trajectory& reference, const SupervisorConfig<Scalar, kJointsPerLeg, kRopesPerLeg>& sc,
      const ControlLoopConfig<Scalar>& lc, const Solver& solver) {
    if (!(std::abs(sc.period_s - lc.dt_s) <= Scalar(1e-9) * lc.dt_s))
      detail::throw_config_error(
          "supervisor.period_s", sc.period_s,
          "must equal the loop's dt_s (" + std::to_string(double(lc.dt_s)) + ")");
    TensionLimits<Scalar, kRopesPerLeg> loop_limits = lc.tension_limits;
    if constexpr (requires { solver.limits(); }) loop_limits = solver.limits();
    for (int i = 0; i < kRopesPerLeg; ++i) {
      if (sc.tension.min_n[i] != loop_limits.min_n[i])
        detail::throw_config_error(detail::indexed("supervisor.tension.min_n", i),
                                   sc.tension.min_n[i],
                                   "must equal the tension solver's T_min (" +
                                       std::to_string(double(loop_limits.min_n[i])) + " N)");
      if (sc.tension.max_n[i] != loop_limits.max_n[i])
        detail::throw_config_error(detail::indexed("supervisor.tension.max_n", i),
                                   sc.tension.max_n[i],
                                   "must equal the tension solver's T_max (" +
                                       std::to_string(double(loop_limits.max_n[i])) + " N)");
    }
    return Supervisor(reference, sc, /*signal_plc=*/true);  // a fault tells the PLC why
  }

  bool account_deadline(const PeriodInfo& p) noexcept {
    const auto v = deadlines_.account(p);
    if (v.trip && !loop_.supervisor().faulted())
      (void)loop_.supervisor().trip(FaultReason::kDeadlineMiss, v.late_in_a_row);
    return v.late;
  }

  CommandStatus apply(const OperatorCommand& c) noexcept {
    using K = OperatorCommandKind;
    const bool running = stage_ != SessionStage::kDone && stage_ != SessionStage::kFault;
    const auto answer = [](bool fired) {
      return fired ? CommandStatus::kOk : CommandStatus::kWrongState;
    };
    switch (c.kind) {
      case K::kStart:
        return answer(fire(SessionEvent::kStart));
      case K::kSoftStop:
        return answer(fire(SessionEvent::kSoftStop));
      case K::kSetSpeed:
        if (!running) return CommandStatus::kWrongState;
        return loop_.set_target_speed(Scalar(c.value)) == ClockStatus::kOk
                   ? CommandStatus::kOk
                   : CommandStatus::kInvalidValue;
      case K::kSetGuidance:
        if (!running) return CommandStatus::kWrongState;
        if (!(c.value >= 0.0 && c.value <= 1.0)) return CommandStatus::kInvalidValue;
        guidance_target_ = Scalar(c.value);
        return CommandStatus::kOk;
      case K::kFreezeLearning:
      case K::kResumeLearning:
        if (!kLearns) return CommandStatus::kNotLearning;
        if (!running) return CommandStatus::kWrongState;
        learning_allowed_ = c.kind == K::kResumeLearning;
        return CommandStatus::kOk;
      case K::kResetFault:
        return answer(fire(SessionEvent::kResetFault));
      case K::kEmergencyStop:
        (void)fire(SessionEvent::kEmergencyStop);  // from every stage
        return CommandStatus::kOk;
    }
    return CommandStatus::kInvalidValue;
  }

  /// Fires `e` (state_machine.hpp): the stage moves and the session performs
  /// the transition's action. False, nothing changed, when `e` has no
  /// transition in this stage.
  bool fire(SessionEvent e) noexcept { return fire(e, double(loop_.clock().elapsed_s())); }
  bool fire(SessionEvent e, double time_s) noexcept {
    const SessionTransition* t = find_transition(stage_, e);
    if (!t) return false;
    stage_ = t->to;
    perform(t->action, time_s);
    return true;
  }

  void perform(SessionAction a, double time_s) noexcept {
    switch (a) {
      case SessionAction::kAwaitPlc:
      case SessionAction::kCancel:
      case SessionAction::kTrain:
        return;  // the stage says it all (prepare_period, sync_controller)
      case SessionAction::kBeginRamp: {
        const Vector measured = loop_.feedback().leg[0].joint_angle_rad;
        if (measured.allFinite()) rest_ = measured;
        (void)transition_.start();
        return;
      }
      case SessionAction::kRampDown:
        (void)transition_.stop();
        return;
      case SessionAction::kRampUp:
        (void)transition_.start();
        return;
      case SessionAction::kFinish:
        loop_.supervisor().set_hold(true);
        profile_pending_ = true;
        return;
      case SessionAction::kEmergencyStop:
        (void)loop_.supervisor().trip();
        enter_fault(time_s);
        return;
      case SessionAction::kEnterFault:
        enter_fault(time_s);
        return;
      case SessionAction::kTripAgain:
        (void)loop_.supervisor().trip();
        return;
      case SessionAction::kReset:
        loop_.supervisor().reset();
        // The PLC's latched faults too: mode fault reset until it has taken it over.
        loop_.supervisor().expect_plc_reset(
            static_cast<std::int32_t>(static_cast<std::uint32_t>(loop_.command().sequence) + 1u));
        resetting_plc_ = true;
        transition_.set_resting();
        return;
    }
  }

  // Before the loop runs: hold, the start of a ramp, guidance and learning.
  void prepare_period() noexcept {
    const auto& fb = loop_.feedback();
    plc_ready_ = plc_ready(fb);
    if (resetting_plc_ && !loop_.supervisor().plc_reset_pending()) resetting_plc_ = false;
    // Soft start: torque is asked for once the PLC has echoed this session's
    // commands and is ready; the ramp begins when it executes torque.
    const bool may_torque = state() == SessionState::kSoftStart && loop_.supervisor().echo_seen() &&
                            plc_ready_ && !resetting_plc_;
    if (stage_ == SessionStage::kAwaitingPlc && may_torque && fb.mode == PlcMode::kTorque &&
        (fb.status_word & plc_status::kTorqueActive) != 0)
      (void)fire(SessionEvent::kTorqueActive);
    const bool moving = stage_ == SessionStage::kRampingUp || stage_ == SessionStage::kTraining ||
                        stage_ == SessionStage::kRampingDown;
    // At rest the reference is the measured posture: nothing is tracked, so a
    // leg that settles under the preload is no tracking error.
    if (!moving && fresh_feedback_ && fb.leg[0].joint_angle_rad.allFinite())
      rest_ = fb.leg[0].joint_angle_rad;
    loop_.supervisor().set_hold(!moving);
    loop_.set_mode(resetting_plc_         ? PlcMode::kFaultReset
                   : moving || may_torque ? PlcMode::kTorque
                                          : PlcMode::kIdle);
    // Guidance changes at most 1/ramp_s per second (no step in the feed-forward).
    const Scalar step = Scalar(double(loop_.config().dt_s) / config_.ramp_s);
    const Scalar g = transition_.walking_guidance();
    const Scalar next = g + std::clamp(guidance_target_ - g, -step, step);
    (void)transition_.set_walking_guidance(next);
    sync_controller();
  }

  void sync_controller() noexcept {
    transition_.sync(controller_, stage_ == SessionStage::kTraining && learning_allowed_ &&
                                      !loop_.supervisor().faulted());
  }

  /// dt > 0 is checked at construction, so a refused ramp step is a broken
  /// invariant: stop rather than hold the blend.
  void advance_ramp() noexcept {
    if (transition_.advance(loop_.config().dt_s) != ClockStatus::kOk)
      (void)loop_.supervisor().trip(FaultReason::kExternalStop, 0);
  }

  static bool plc_ready(const BasicFeedbackBlock<Scalar>& fb) noexcept {
    constexpr std::uint16_t kNeed = plc_status::kReferenced | plc_status::kDrivesEnabled;
    return (fb.status_word & kNeed) == kNeed && !plc_reports_fault(fb.status_word, fb.fault_bits);
  }

  void finish_period(const LoopReport<Scalar>& r) noexcept {
    // Mode idle went out (or the link is gone: then nothing more can be told
    // and the PLC's own watchdog takes over).
    idle_written_ = loop_.command().mode == PlcMode::kIdle;
    fresh_feedback_ = r.read_status == TransportStatus::kOk && r.position_rad.allFinite();
    held_periods_ += r.held_last;
    if (loop_.supervisor().faulted()) {
      (void)fire(SessionEvent::kFault, double(r.time_s));  // nothing in stage fault
    } else if (stage_ == SessionStage::kRampingUp) {
      advance_ramp();
      if (transition_.mode() == GaitMode::kWalking) (void)fire(SessionEvent::kOnGait);
    } else if (stage_ == SessionStage::kRampingDown) {
      advance_ramp();
      if (transition_.mode() == GaitMode::kResting) (void)fire(SessionEvent::kAtRest);
    }
    safe_periods_ += r.safe_output;
    if (metrics_.add(r)) {
      last_cycle_state_ = state();
      // Every completed training cycle: a crash loses at most one cycle of learning.
      if (stage_ == SessionStage::kTraining) profile_pending_ = true;
    }
    hand_over_profile();
    if (log_) log_->push(record(r));
    publish(r);
  }

  void enter_fault(double time_s) noexcept {
    fault_time_s_ = time_s;
    controller_.set_learning_frozen(true);
    loop_.supervisor().set_hold(true);
    profile_pending_ = true;
    if (log_) log_->request_flush();
  }

  // Copies k̂, L̂ into the preallocated buffer unless the operator thread is
  // copying it out right now; a newer state replaces one it has not taken yet.
  void hand_over_profile() noexcept {
    if constexpr (kLearns) {
      if (!profile_pending_) return;
      int ready = kProfileReady;
      (void)profile_ready_.compare_exchange_strong(ready, kProfileFree, std::memory_order_acq_rel);
      if (profile_ready_.load(std::memory_order_acquire) != kProfileFree) return;
      const auto& k = controller_.disturbance_learner().coefficients();
      for (Eigen::Index j = 0; j < k.cols(); ++j)
        for (Eigen::Index i = 0; i < k.rows(); ++i)
          profile_k_[static_cast<std::size_t>(j * k.rows() + i)] = double(k(i, j));
      const auto& l = controller_.impedance_law().estimate();
      for (int c = 0; c < 4; ++c) profile_l_[std::size_t(c)] = double(l[c]);
      profile_pending_ = false;
      ++profiles_ready_;
      profile_ready_.store(kProfileReady, std::memory_order_release);
    } else {
      profile_pending_ = false;
    }
  }

  SessionLogRecord record(const LoopReport<Scalar>& r) const noexcept {
    SessionLogRecord rec;
    rec.period = r.period;
    rec.time_s = double(r.time_s);
    rec.phase = double(r.phase);
    for (std::size_t j = 0; j < std::size_t(kJointsPerLeg); ++j) {
      const auto i = Eigen::Index(j);
      rec.position_rad[j] = double(r.position_rad[i]);
      rec.velocity_rad_s[j] = double(r.velocity_rad_s[i]);
      rec.desired_position_rad[j] = double(r.desired_position_rad[i]);
      rec.e_f_rad[j] = double(r.e_f_rad[i]);
      rec.torque_nm[j] = double(r.torque_nm[i]);
    }
    for (std::size_t i = 0; i < std::size_t(kRopesPerLeg); ++i)
      rec.tension_n[i] = double(r.tension_n[Eigen::Index(i)]);
    rec.state = static_cast<std::uint8_t>(state());
    rec.safe_output = r.safe_output;
    rec.loop_status = static_cast<std::uint8_t>(r.status);
    rec.control_status = static_cast<std::uint8_t>(r.control_status);
    rec.tension_status = static_cast<std::uint8_t>(r.tension_status);
    rec.read_status = static_cast<std::uint8_t>(r.read_status);
    rec.write_status = static_cast<std::uint8_t>(r.write_status);
    rec.fault_reason = static_cast<std::uint8_t>(loop_.supervisor().fault().reason);
    return rec;
  }

  void publish(const LoopReport<Scalar>& r) noexcept {
    SessionStatus s;
    s.state = state();
    s.period = loop_.periods();
    s.cycle = loop_.clock().cycle();
    s.phase = double(loop_.clock().phase());
    s.time_s = double(loop_.clock().elapsed_s());
    s.speed_factor = double(loop_.clock().speed_factor());
    s.target_speed = double(loop_.target_speed());
    s.guidance = double(transition_.guidance());
    if constexpr (requires { controller_.learning_frozen(); })
      s.learning_frozen = controller_.learning_frozen();
    s.awaiting_echo = !loop_.supervisor().echo_seen();
    s.profile_loaded = profile_loaded_;
    s.cycles_completed = metrics_.cycles_completed();
    s.last_cycle_rms_rad = metrics_.last_rms_rad();
    s.last_cycle_state = last_cycle_state_;
    for (std::size_t i = 0; i < std::size_t(kRopesPerLeg); ++i)
      s.tension_n[i] = double(r.tension_n[Eigen::Index(i)]);
    if (loop_.periods() > 0) {
      s.min_tension_n = metrics_.min_tension_n();
      s.max_tension_n = metrics_.max_tension_n();
    }
    const auto& f = loop_.supervisor().fault();
    s.fault_reason = f.reason;
    s.fault_index = f.index;
    s.fault_detail = f.detail;
    s.fault_value = double(f.value);
    s.fault_limit = double(f.limit);
    s.fault_period = f.period;
    s.fault_time_s = fault_time_s_;
    s.late_periods = deadlines_.late_periods();
    s.skipped_deadlines = deadlines_.skipped_deadlines();
    s.consecutive_late = deadlines_.consecutive_late();
    s.max_latency_ns = deadlines_.max_latency_ns();
    s.last_command_id = last_command_.id;
    s.last_command = last_command_.kind;
    s.last_command_status = last_command_status_;
    s.commands_handled = commands_handled_;
    s.safe_output_periods = safe_periods_;
    s.log_dropped = log_ ? log_->dropped() : 0;
    s.last_loop_status = r.status;
    s.profiles_ready = profiles_ready_;
    s.torn_blocks = loop_.supervisor().core().torn_blocks();
    s.held_periods = held_periods_;
    s.plc_ready = plc_ready_;
    s.awaiting_plc = stage_ == SessionStage::kAwaitingPlc;
    s.plc_status_word = loop_.feedback().status_word;
    s.plc_fault_bits = loop_.feedback().fault_bits;
    s.command_mode = loop_.command().mode;
    s.idle_written = idle_written_;
    snapshot_.publish(s);
  }

  SessionConfig config_;
  GaitTransition<Scalar> transition_;
  Vector rest_;
  Controller controller_;
  Solver solver_;
  Loop loop_;
  SpscRing<OperatorCommand> mailbox_;
  Seqlock<SessionStatus> snapshot_;
  std::unique_ptr<SessionLog> log_;

  SessionStage stage_{SessionStage::kIdle};
  bool idle_written_{false};
  bool fresh_feedback_{false};  ///< last period's block was read and passed the loop's checks
  bool resetting_plc_{false};
  bool plc_ready_{false};
  std::uint64_t held_periods_{0};
  bool learning_allowed_{true};
  Scalar guidance_target_;
  std::int64_t dt_ns_;
  DeadlineMonitor deadlines_;
  double fault_time_s_{0};

  OperatorCommand last_command_{};
  CommandStatus last_command_status_{CommandStatus::kOk};
  std::uint64_t commands_handled_{0};
  std::uint64_t safe_periods_{0};
  SessionCycleMetrics metrics_;
  SessionState last_cycle_state_{SessionState::kIdle};

  bool profile_loaded_{false};
  bool profile_pending_{false};
  std::uint64_t profiles_ready_{0};
  std::vector<double> profile_k_{};
  std::array<double, 4> profile_l_{};
  // The profile buffer: free (the real-time thread may write it), ready (a
  // state is waiting; the real-time thread may take it back for a newer one),
  // reading (the operator thread copies it out).
  static constexpr int kProfileFree = 0, kProfileReady = 1, kProfileReading = 2;
  std::atomic<int> profile_ready_{kProfileFree};
};

}  // namespace rlc
