// SessionStatus: what the operator sees of a TherapySession, published once
// per period through a seqlock (trivially copyable, no allocation). The
// session's own figures at the top, one SessionLegStatus per leg below.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/loop/loop_report.hpp"
#include "rlc/safety/fault.hpp"
#include "rlc/session/session_state.hpp"
#include "rlc/transport/data_blocks.hpp"

#include <array>
#include <cstdint>

namespace rlc {

/// One leg of the session's status.
struct SessionLegStatus {
  std::int64_t cycle{0};  ///< this leg's gait cycle (the right leg's starts half a cycle later)
  double phase{0};        ///< this leg's gait phase
  std::int64_t cycles_completed{0};                        ///< gait cycles with an RMS below
  std::array<double, kJointsPerLeg> last_cycle_rms_rad{};  ///< RMS of θ − θ_d over the last cycle
  SessionState last_cycle_state{SessionState::kIdle};      ///< session state at that cycle's end
  std::array<double, kRopesPerLeg> tension_n{};            ///< written last period (N)
  double min_tension_n{0}, max_tension_n{0};     ///< over this leg's ropes and periods so far (N)
  bool profile_loaded{false};                    ///< its learned profile was loaded at construction
  FaultReason fault_reason{FaultReason::kNone};  ///< this leg's supervisor's latched fault
  LoopStatus last_loop_status{LoopStatus::kOk};
};

/// What the operator sees, published once per period (trivially copyable).
struct SessionStatus {
  SessionState state{SessionState::kIdle};
  int legs{1};              ///< legs driven; leg[legs..] stay default
  std::uint64_t period{0};  ///< periods run
  std::int64_t cycle{0};    ///< gait cycle (of the gait clock, the left leg's)
  double phase{0}, time_s{0}, speed_factor{0}, target_speed{0}, guidance{0};
  bool learning_frozen{true};
  bool awaiting_echo{true};                   ///< no command echoed by the PLC yet: preload only
  double min_tension_n{0}, max_tension_n{0};  ///< over every leg, rope and period so far (N)
  /// The session's latched fault: that of the leg that latched first by its
  /// own cause (fault_leg; −1 none), whose supervisor latched the others.
  FaultReason fault_reason{FaultReason::kNone};
  int fault_leg{-1};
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
  LoopStatus last_loop_status{LoopStatus::kOk};  ///< the period's (first failure in leg order)
  std::uint64_t profiles_ready{0};               ///< learned states handed to the operator thread
  std::uint64_t torn_blocks{0};   ///< feedback blocks refused as torn (read across a PLC update)
  std::uint64_t held_periods{0};  ///< periods that repeated the last command (missed echo)
  bool plc_ready{false};          ///< referenced, drives enabled, no PLC fault (last feedback)
  bool awaiting_plc{false};       ///< soft start waits for the PLC to be ready or to enter torque
  std::uint16_t plc_status_word{0};  ///< of the last good feedback block
  std::uint32_t plc_fault_bits{0};
  PlcMode command_mode{PlcMode::kIdle};  ///< mode written last period
  bool idle_written{false};              ///< the last command written had mode idle (and went out)
  std::array<SessionLegStatus, kMaxLegs> leg{};

  /// The latched fault as a FaultRecord (its message() for logs; allocates).
  FaultRecord<double> fault() const {
    return {fault_reason, fault_index, fault_value, fault_limit, fault_period, fault_detail};
  }
};

}  // namespace rlc
