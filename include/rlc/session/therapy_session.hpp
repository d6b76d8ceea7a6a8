// TherapySession: the composition root of everything that runs on the robot —
// for one leg or both, each leg's controller on a soft-start reference, its
// bounded tension solver and safety supervisor, one ControlLoop, operator
// mailbox, status snapshot, learned profiles and session log — and the owner
// of their lifecycle: one transition table (state_machine.hpp) that every
// change of stage goes through (fire()).
//
// Always supervised: each leg's supervisor is a LoopSafetySupervisor built
// from the SupervisorConfig passed in (a scenario's [safety] table,
// scenario/session.hpp); there is no constructor without one, and the
// session reaches the supervisors only through SessionSupervisors.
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
// and transitions → per-cycle RMS per leg → log record → status snapshot.
//
// Soft start blends each leg from its MEASURED posture (the last feedback
// when the ramp begins) onto the gait with the quintic smoothstep of
// soft_start.hpp; both legs ramp on one GaitTransition, so they reach the
// gait (and rest) in the same period. The guidance (learned feed-forward and
// robust term) is ramped with it and learning is frozen until the legs are
// on the gait. The ramp begins only when the PLC has echoed a command the
// session wrote (LoopSafetySupervisor::echo_seen): against a frozen PLC
// nothing but the preload ever goes out and the stale-feedback watchdog
// latches the fault.
//
// Learned profiles (RLC): one per leg (leg_profile_path: the side before the
// extension with two legs, its side in the patient id), loaded by the
// constructor when the file exists and SessionConfig::fresh_start is false —
// refused whole (ProfileError naming the mismatch) when it does not match the
// controller's gait, basis size or joint count, or the patient id. At done,
// at a fault and after every training cycle the real-time thread hands k̂ and
// L̂ over (ProfileHandoff, buffers allocated at construction); the operator
// thread saves them with save_profile_if_ready() (temporary file + rename: a
// crash never leaves a half-written profile).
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
#include "rlc/session/profile_handoff.hpp"
#include "rlc/session/seqlock.hpp"
#include "rlc/session/session_config.hpp"
#include "rlc/session/session_leg.hpp"
#include "rlc/session/session_log.hpp"
#include "rlc/session/session_state.hpp"
#include "rlc/session/session_status.hpp"
#include "rlc/session/session_supervisors.hpp"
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
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace rlc {

/// One period as the session ran it: the loop's report (a LoopReport with
/// one leg, a LegsReport with two), the state after the period, and whether
/// the deadline accounting called it late.
template <typename Report>
struct SessionStep {
  Report loop;
  SessionState state{SessionState::kIdle};
  bool late{false};
};

/// `Gait`: the gait trajectory (JointTrajectory). `Controller`: a
/// JointController on SoftStartTrajectory<Scalar, 2, Gait>. `Solver`: a tension
/// solver (bounded). `Transport`: PlcTransport (S7Transport, SimulatedPlc).
/// `Legs`: 1, or 2 for both legs of the blocks (leg 0 left, leg 1 right):
/// one stage, one soft start and stop for both (each leg from its own measured
/// posture), one mailbox and one status; per leg a controller, solver, rope
/// geometry, supervisor, cycle RMS and learned profile. A fault on one leg is
/// a fault of the session: every leg gets the safe output in that period
/// (ControlLoop) and the session enters fault.
template <typename Gait, typename Controller, typename Solver, typename Transport, int Legs = 1>
class TherapySession {
 public:
  using Scalar = typename Controller::Vector::Scalar;
  using Vector = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Trajectory = SoftStartTrajectory<Scalar, kJointsPerLeg, Gait>;
  using Supervisor = LoopSafetySupervisor<Scalar>;
  using SupervisorSettings = SupervisorConfig<Scalar, kJointsPerLeg, kRopesPerLeg>;
  using Loop = ControlLoop<Controller, Solver, Transport, Supervisor, Legs>;
  using Geometry = RopeGeometry<Scalar, kRopesPerLeg>;
  using LegReport = LoopReport<Scalar>;
  using Step = SessionStep<typename Loop::Report>;
  using Supervisors = SessionSupervisors<Loop>;

  static constexpr int kLegs = Legs;
  static constexpr bool kLearns = requires(Controller & c) { c.disturbance_learner(); };

  /// Builds everything; `make(trajectory, side)` (or `make(trajectory)`)
  /// returns leg `side`'s controller on the session's reference for that leg.
  /// Leg i has solvers[i], geometry[i] and supervisor_configs[i]. Throws
  /// ConfigError (naming the field, and the leg with two), ProfileError (a
  /// profile that does not match) or SessionLogError (log not writable).
  template <typename MakeController>
  TherapySession(const Gait& gait, MakeController&& make, const std::array<Solver, Legs>& solvers,
                 Transport& transport, const std::array<Geometry, Legs>& geometry,
                 const ControlLoopConfig<Scalar>& loop_config,
                 const std::array<SupervisorSettings, Legs>& supervisor_configs,
                 const SessionConfig& config)
      : config_(validated(config)),
        transition_(Scalar(config.ramp_s), Scalar(config.guidance)),
        rest_(gait_postures(gait, loop_config)),
        controllers_(make_controllers(gait, make)),
        solvers_(solvers),
        handoff_(learned_size()),
        loop_(references(controllers_), references(std::as_const(solvers_)), transport, geometry,
              loop_config, checked_supervisors(supervisor_configs, loop_config)),
        mailbox_(config.mailbox_capacity, "session.mailbox_capacity"),
        guidance_target_(Scalar(config.guidance)),
        dt_ns_(std::llround(double(loop_config.dt_s) * 1e9)),
        deadlines_(double(loop_config.dt_s), config_.max_late_s, config_.late_fraction) {
    supervisors_.hold(true);
    loop_.set_mode(PlcMode::kIdle);
    if constexpr (kLearns) {
      for (int i = 0; i < Legs; ++i) {
        const std::string path = profile_path(i);
        if (!path.empty() && !config_.fresh_start && std::filesystem::exists(path)) {
          load_profile_into(controllers_[std::size_t(i)], path, profile_id(i));
          legs_[std::size_t(i)].profile_loaded = true;
        }
      }
    } else if (!config_.profile_path.empty()) {
      detail::throw_config_error("session.profile_path", config_.profile_path,
                                 "this controller learns nothing: no profile to load or save");
    }
    if (!config_.log_path.empty())
      log_ = std::make_unique<SessionLog>(config_.log_path, config_.log_capacity, Legs);
    sync_controllers();
    publish(typename Loop::Report{}, -1);
  }

  /// One leg (leg 0 of the blocks): `make(trajectory)` returns its controller.
  template <typename MakeController>
  TherapySession(const Gait& gait, MakeController&& make, const Solver& solver,
                 Transport& transport, const Geometry& geometry,
                 const ControlLoopConfig<Scalar>& loop_config,
                 const SupervisorSettings& supervisor_config,
                 const SessionConfig& config) requires(Legs == 1)
      : TherapySession(gait, std::forward<MakeController>(make), std::array<Solver, 1>{solver},
                       transport, std::array<Geometry, 1>{geometry}, loop_config,
                       std::array<SupervisorSettings, 1>{supervisor_config}, config) {}

  TherapySession(const TherapySession&) = delete;
  TherapySession& operator=(const TherapySession&) = delete;

  // --- real-time thread ------------------------------------------------------

  /// One period. `info` (from FixedRateRunner) sets the transport deadlines
  /// (SessionConfig::io_periods after the period's deadline) and the deadline
  /// accounting; without it the loop's io_timeout from now applies.
  [[nodiscard]] Step step(const PeriodInfo* info = nullptr) noexcept {
    Step out;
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
  /// fault (atomically: temporary file + rename), one file per leg
  /// (leg_profile_path). True when profiles were saved; false when none is
  /// waiting. Throws ProfileError on I/O failure.
  bool save_profile_if_ready(double learned_time_s = 0) {
    if constexpr (!kLearns) {
      return false;
    } else {
      if (config_.profile_path.empty()) return false;
      auto states = handoff_.take();
      if (!states) return false;
      for (int i = 0; i < Legs; ++i) {
        LearnedLegState& s = (*states)[std::size_t(i)];
        LearnedProfile p;
        p.patient_id = profile_id(i);
        p.dof = kJointsPerLeg;
        p.basis_size = static_cast<int>(s.k_hat.size()) / kJointsPerLeg;
        p.omega_rad_s = double(controller(i).trajectory().omega_rad_s());
        p.learned_time_s = learned_time_s;
        p.k_hat = std::move(s.k_hat);
        p.l_hat = s.l_hat;
        save_profile(profile_path(i), p);
      }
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
  const Controller& controller(int leg = 0) const noexcept {
    return controllers_[std::size_t(leg)];
  }
  const Loop& loop() const noexcept { return loop_; }
  const Supervisor& supervisor(int leg = 0) const noexcept { return supervisors_.leg(leg); }
  const GaitTransition<Scalar>& transition() const noexcept { return transition_; }
  /// Leg `leg`'s resting posture: measured at rest and when a ramp begins.
  const Vector& rest_position_rad(int leg = 0) const noexcept { return rest_[std::size_t(leg)]; }
  const SessionConfig& config() const noexcept { return config_; }
  /// Every leg's learned profile was loaded at construction.
  bool profile_loaded() const noexcept {
    bool all = true;
    for (const auto& l : legs_) all = all && l.profile_loaded;
    return all;
  }
  /// The learned profile file of leg `leg` and the patient id it is saved under.
  std::string profile_path(int leg) const {
    return leg_profile_path(config_.profile_path, Legs, leg);
  }
  std::string profile_id(int leg) const {
    return Legs == 1 ? config_.patient_id
                     : leg_profile_id(config_.patient_id, static_cast<LegSide>(leg));
  }
  const SessionLog* log() const noexcept { return log_.get(); }

 private:
  static const SessionConfig& validated(const SessionConfig& c) {
    c.validate();
    return c;
  }
  /// k̂ coefficients per leg (0: a controller that learns nothing).
  std::size_t learned_size() const {
    if constexpr (kLearns)
      return static_cast<std::size_t>(controllers_[0].disturbance_learner().coefficients().size());
    else
      return 0;
  }
  static const LegReport& leg_report(const typename Loop::Report& r, int i) noexcept {
    if constexpr (Legs == 1) {
      (void)i;
      return r;
    } else {
      return r.leg[std::size_t(i)];
    }
  }
  /// The gait's posture at each leg's start phase: the rest posture until the
  /// first feedback replaces it.
  static std::array<Vector, Legs> gait_postures(const Gait& gait,
                                                const ControlLoopConfig<Scalar>& lc) {
    std::array<Vector, Legs> p;
    for (int i = 0; i < Legs; ++i) {
      Scalar phase = lc.start_phase;
      if (i == kRightLeg) phase += lc.right_phase_offset;
      if (phase >= Scalar(1)) phase -= Scalar(1);
      p[std::size_t(i)] = gait.at_phase(phase, lc.speed_factor).position;
    }
    return p;
  }
  template <typename Make>
  std::array<Controller, Legs> make_controllers(const Gait& gait, Make& make) {
    return per_leg<Legs>([&](int i) {
      Trajectory t(gait, rest_[std::size_t(i)], transition_);
      if constexpr (std::is_invocable_v<Make&, const Trajectory&, LegSide>)
        return make(std::as_const(t), static_cast<LegSide>(i));
      else
        return make(std::as_const(t));
    });
  }
  template <typename Array>  // std::array<T, Legs>, const or not
  static auto references(Array& a) {
    return per_leg<Legs>([&](int i) { return std::ref(a[std::size_t(i)]); });
  }
  std::array<Supervisor, Legs> checked_supervisors(const std::array<SupervisorSettings, Legs>& sc,
                                                   const ControlLoopConfig<Scalar>& lc) const {
    return per_leg<Legs>([&](int i) {
      const auto k = std::size_t(i);
      return Supervisors::make(i, controllers_[k].trajectory(), sc[k], lc, solvers_[k]);
    });
  }

  bool account_deadline(const PeriodInfo& p) noexcept {
    const auto v = deadlines_.account(p);
    if (v.trip) supervisors_.trip(FaultReason::kDeadlineMiss, v.late_in_a_row);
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
        return;  // the stage says it all (prepare_period, sync_controllers)
      case SessionAction::kBeginRamp:
        for (int i = 0; i < Legs; ++i) {  // each leg from where it is
          const Vector measured = loop_.feedback().leg[std::size_t(i)].joint_angle_rad;
          if (measured.allFinite()) rest_[std::size_t(i)] = measured;
        }
        (void)transition_.start();
        return;
      case SessionAction::kRampDown:
        (void)transition_.stop();
        return;
      case SessionAction::kRampUp:
        (void)transition_.start();
        return;
      case SessionAction::kFinish:
        supervisors_.hold(true);
        handoff_.request();
        return;
      case SessionAction::kEmergencyStop:
        supervisors_.trip_every_leg();
        enter_fault(time_s);
        return;
      case SessionAction::kEnterFault:
        enter_fault(time_s);
        return;
      case SessionAction::kTripAgain:
        supervisors_.trip_every_leg();
        return;
      case SessionAction::kReset:
        // The PLC's latched faults too: mode fault reset until it has taken it over.
        supervisors_.reset(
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
    if (resetting_plc_ && !supervisors_.plc_reset_pending()) resetting_plc_ = false;
    // Soft start: torque is asked for once the PLC has echoed this session's
    // commands and is ready; the ramp begins when it executes torque.
    const bool may_torque = state() == SessionState::kSoftStart && supervisors_.echo_seen() &&
                            plc_ready_ && !resetting_plc_;
    if (stage_ == SessionStage::kAwaitingPlc && may_torque && fb.mode == PlcMode::kTorque &&
        (fb.status_word & plc_status::kTorqueActive) != 0)
      (void)fire(SessionEvent::kTorqueActive);
    const bool moving = stage_ == SessionStage::kRampingUp || stage_ == SessionStage::kTraining ||
                        stage_ == SessionStage::kRampingDown;
    // At rest the reference is the measured posture: nothing is tracked, so a
    // leg that settles under the preload is no tracking error.
    for (int i = 0; i < Legs; ++i) {
      const auto& measured = fb.leg[std::size_t(i)].joint_angle_rad;
      if (!moving && legs_[std::size_t(i)].fresh_feedback && measured.allFinite())
        rest_[std::size_t(i)] = measured;
    }
    supervisors_.hold(!moving);
    loop_.set_mode(resetting_plc_         ? PlcMode::kFaultReset
                   : moving || may_torque ? PlcMode::kTorque
                                          : PlcMode::kIdle);
    // Guidance changes at most 1/ramp_s per second (no step in the feed-forward).
    const Scalar step = Scalar(double(loop_.config().dt_s) / config_.ramp_s);
    const Scalar g = transition_.walking_guidance();
    const Scalar next = g + std::clamp(guidance_target_ - g, -step, step);
    (void)transition_.set_walking_guidance(next);
    sync_controllers();
  }

  void sync_controllers() noexcept {
    const bool learn =
        stage_ == SessionStage::kTraining && learning_allowed_ && !supervisors_.faulted();
    for (auto& c : controllers_) transition_.sync(c, learn);
  }

  /// dt > 0 is checked at construction, so a refused ramp step is a broken
  /// invariant: stop rather than hold the blend.
  void advance_ramp() noexcept {
    if (transition_.advance(loop_.config().dt_s) != ClockStatus::kOk)
      supervisors_.trip(FaultReason::kExternalStop, 0);
  }

  static bool plc_ready(const BasicFeedbackBlock<Scalar>& fb) noexcept {
    constexpr std::uint16_t kNeed = plc_status::kReferenced | plc_status::kDrivesEnabled;
    return (fb.status_word & kNeed) == kNeed && !plc_reports_fault(fb.status_word, fb.fault_bits);
  }

  void finish_period(const typename Loop::Report& report) noexcept {
    const LegReport& first = leg_report(report, 0);
    // Mode idle went out (or the link is gone: then nothing more can be told
    // and the PLC's own watchdog takes over).
    idle_written_ = loop_.command().mode == PlcMode::kIdle;
    for (int i = 0; i < Legs; ++i) legs_[std::size_t(i)].note_feedback(leg_report(report, i));
    held_periods_ += first.held_last;  // one command for every leg: held for all or none
    if (supervisors_.faulted()) {
      (void)fire(SessionEvent::kFault, double(first.time_s));  // nothing in stage fault
    } else if (stage_ == SessionStage::kRampingUp) {
      advance_ramp();
      if (transition_.mode() == GaitMode::kWalking) (void)fire(SessionEvent::kOnGait);
    } else if (stage_ == SessionStage::kRampingDown) {
      advance_ramp();
      if (transition_.mode() == GaitMode::kResting) (void)fire(SessionEvent::kAtRest);
    }
    safe_periods_ += report.safe_output;
    for (int i = 0; i < Legs; ++i) {
      // Every completed training cycle: a crash loses at most one cycle of learning.
      if (legs_[std::size_t(i)].add(leg_report(report, i), state()) &&
          stage_ == SessionStage::kTraining)
        handoff_.request();
    }
    if constexpr (kLearns)
      handoff_.offer(controllers_);
    else
      handoff_.discard();
    const int fault_leg = supervisors_.fault_leg();
    if (log_) log_->push(record(report, fault_leg));
    publish(report, fault_leg);
  }

  void enter_fault(double time_s) noexcept {
    fault_time_s_ = time_s;
    for (auto& c : controllers_) c.set_learning_frozen(true);
    supervisors_.hold(true);
    handoff_.request();
    if (log_) log_->request_flush();
  }

  /// `fault_leg`: SessionSupervisors::fault_leg() of this period.
  SessionLogRecord record(const typename Loop::Report& report, int fault_leg) const noexcept {
    const LegReport& first = leg_report(report, 0);
    SessionLogRecord rec;
    rec.period = first.period;
    rec.time_s = double(first.time_s);
    rec.phase = double(first.phase);
    rec.state = static_cast<std::uint8_t>(state());
    for (int leg = 0; leg < Legs; ++leg)
      rec.leg[std::size_t(leg)] = SessionLogLeg::of(leg_report(report, leg));
    rec.read_status = static_cast<std::uint8_t>(first.read_status);
    rec.write_status = static_cast<std::uint8_t>(first.write_status);
    rec.fault_reason = static_cast<std::uint8_t>(
        fault_leg < 0 ? FaultReason::kNone : supervisor(fault_leg).fault().reason);
    return rec;
  }

  void publish(const typename Loop::Report& report, int fault_leg) noexcept {
    SessionStatus s;
    s.state = state();
    s.legs = Legs;
    s.period = loop_.periods();
    s.cycle = loop_.clock().cycle();
    s.phase = double(loop_.clock().phase());
    s.time_s = double(loop_.clock().elapsed_s());
    s.speed_factor = double(loop_.clock().speed_factor());
    s.target_speed = double(loop_.target_speed());
    s.guidance = double(transition_.guidance());
    if constexpr (requires { controllers_[0].learning_frozen(); })
      s.learning_frozen = controllers_[0].learning_frozen();
    s.awaiting_echo = !supervisors_.echo_seen();
    s.min_tension_n = std::numeric_limits<double>::infinity();
    s.max_tension_n = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < Legs; ++i) {
      const SessionLegStatus& l = s.leg[std::size_t(i)] = legs_[std::size_t(i)].status(
          leg_report(report, i), supervisor(i).fault().reason, loop_.periods() > 0);
      s.min_tension_n = std::min(s.min_tension_n, l.min_tension_n);
      s.max_tension_n = std::max(s.max_tension_n, l.max_tension_n);
    }
    s.fault_leg = fault_leg;
    if (s.fault_leg >= 0) {
      const auto& f = supervisor(s.fault_leg).fault();
      s.fault_reason = f.reason;
      s.fault_index = f.index;
      s.fault_detail = f.detail;
      s.fault_value = double(f.value);
      s.fault_limit = double(f.limit);
      s.fault_period = f.period;
    }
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
    s.last_loop_status = report.status;
    s.profiles_ready = handoff_.handed_over();
    s.torn_blocks = supervisors_.torn_blocks();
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
  GaitTransition<Scalar> transition_;  ///< one soft start / soft stop for every leg
  std::array<Vector, Legs> rest_;
  std::array<Controller, Legs> controllers_;
  std::array<Solver, Legs> solvers_;
  ProfileHandoff<Legs> handoff_;
  Loop loop_;
  Supervisors supervisors_{loop_};
  SpscRing<OperatorCommand> mailbox_;
  Seqlock<SessionStatus> snapshot_;
  std::unique_ptr<SessionLog> log_;
  std::array<SessionLeg, Legs> legs_{};

  SessionStage stage_{SessionStage::kIdle};
  bool idle_written_{false};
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
};

/// Both legs of the blocks: the same session.
template <typename Gait, typename Controller, typename Solver, typename Transport>
using BilateralTherapySession = TherapySession<Gait, Controller, Solver, Transport, 2>;

}  // namespace rlc
