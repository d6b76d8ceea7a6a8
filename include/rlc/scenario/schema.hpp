// The scenario's schema: one struct per [table] of a scenario file, holding
// the library's own parameter structs, with the built-in defaults; and
// ScenarioDisturbance, the D(phi) a scenario selects. Units are SI and named in
// the members (`mass_kg`, `dt_s`); degrees only in the trajectory's Fourier
// coefficients (`a0_deg`), as in the paper's eqs. (1)-(2). Joint order [hip, knee].
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/control/gains.hpp"
#include "rlc/control/presets.hpp"
#include "rlc/core/math.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/control_loop.hpp"
#include "rlc/model/disturbance.hpp"
#include "rlc/model/leg_parameters.hpp"
#include "rlc/model/measurement_noise.hpp"
#include "rlc/safety/supervisor_config.hpp"
#include "rlc/session/session_config.hpp"
#include "rlc/sim/closed_loop.hpp"
#include "rlc/trajectory/joint_trajectory.hpp"
#include "rlc/trajectory/presets.hpp"
#include "rlc/transport/s7/s7_config.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
namespace rlc {

/// Version of the file layout (key `format_version`).
inline constexpr int kScenarioFormatVersion = 1;
/// Harmonics of the trajectory (order of eqs. 1–2) and of the smooth
/// disturbance; files may give fewer, the rest are zero.
inline constexpr int kScenarioHarmonics = 8;
/// Largest basis size a scenario accepts (k̂ is allocated per patient).
inline constexpr int kScenarioMaxBasisSize = 100000;
/// Hip joint height above the floor as a fraction of body height (Winter,
/// docs/anthropometry.md), for the default rope layout.
inline constexpr double kHipHeightFraction = 0.530;

enum class TrajectorySource { kPaper, kCoefficients };  ///< "paper" | "custom"
enum class PdGainSource { kMatched, kExplicit };        ///< "matched" | "explicit"
enum class DisturbanceType { kNone, kStep, kSmooth };   ///< "none" | "step" | "smooth"
enum class RopeGeometrySource { kDefault, kExplicit };  ///< "default" | "explicit"
enum class TransportKind { kStub, kPlc };               ///< "stub" | "plc"

/// Optional per-field overrides of one Winter segment (kg, m, m, kg·m²).
struct SegmentOverride {
  std::optional<double> mass_kg, length_m, com_m, inertia_com_kgm2;

  void apply_to(SegmentParameters<double>& s) const {
    if (mass_kg) s.mass_kg = *mass_kg;
    if (length_m) s.length_m = *length_m;
    if (com_m) s.com_m = *com_m;
    if (inertia_com_kgm2) s.inertia_com_kgm2 = *inertia_com_kgm2;
  }
  bool any() const { return mass_kg || length_m || com_m || inertia_com_kgm2; }
};

/// [patient]: segments from Winter's table for height_m and mass_kg
/// (LegParameters::from_anthropometry), then the overrides, then the passive
/// terms E and V of eq. (3).
/// [patient.left] / [patient.right]: one leg of a bilateral patient. A key
/// left out takes [patient]'s value; `disturbance_scale` multiplies
/// [disturbance]'s D(φ) on this leg (e.g. 3 on a hemiparetic patient's
/// affected leg, 1 on the other).
struct LegSideScenario {
  std::optional<double> height_m, mass_kg;
  std::optional<JointVector<double>> stiffness_nm_rad, damping_nms_rad;
  double disturbance_scale{1};
};

/// [patient]: one leg, or both when [patient.left] and [patient.right] are
/// given (a bilateral scenario, Scenario::leg_scenario()).
struct PatientScenario {
  std::optional<LegSideScenario> left, right;
  double height_m{1.75};
  double mass_kg{70.0};
  SegmentOverride thigh{}, shank{};
  double gravity_m_s2{LegParameters<double>{}.gravity_m_s2};
  JointVector<double> stiffness_nm_rad{LegParameters<double>{}.stiffness_nm_rad};
  JointVector<double> neutral_angle_rad{LegParameters<double>{}.neutral_angle_rad};
  JointVector<double> damping_nms_rad{LegParameters<double>{}.damping_nms_rad};
  EndOfRangeParameters<double> end_of_range{};
};

/// [trajectory]: the paper's gait (eqs. 1–2) or explicit coefficients in
/// degrees; `hip_deg`/`knee_deg` are used only with kCoefficients.
struct TrajectoryScenario {
  TrajectorySource source{TrajectorySource::kPaper};
  FourierSeries<double, kScenarioHarmonics> hip_deg{presets::paper_hip_deg<double>()};
  FourierSeries<double, kScenarioHarmonics> knee_deg{presets::paper_knee_deg<double>()};
  double omega_rad_s{presets::kPaperOmegaRadS<double>};
  /// × nominal, in (0, loop.max_speed_factor] (default 2).
  double speed_factor{SimulationSettings<double>{}.speed_factor};
};

/// [controller]: RLC gains (eq. 19) and the PD baseline. `type` says which one
/// a single-controller run uses (a name in kControllers, scenario/controllers.hpp);
/// paper_reproduction runs RLC and PD.
///
/// The tracking-error limit has one home, safety.max_tracking_error_rad (per
/// joint): Scenario::rlc_gains() and pd_gains() set the controllers' own |e_f|
/// guard to its largest value, so the supervisor's per-joint check acts first
/// and the guard stops a simulation without a supervisor at the same bound.
/// The `max_tracking_error_rad` of `rlc` and `pd` here is not read.
struct ControllerScenario {
  std::string type{"rlc"};
  RlcGains<double, 2> rlc{presets::tuned_default<double>()};
  PdGainSource pd_source{PdGainSource::kMatched};  ///< kMatched: pd_gains_matching(rlc)
  PdGains<double, 2> pd{};                         ///< used with kExplicit
};

/// [disturbance]: D(φ) of eq. (3) and the optional sensor noise. `step` is
/// used with kStep, `smooth` with kSmooth.
struct DisturbanceScenario {
  using Smooth = SmoothPeriodicDisturbance<double, kScenarioHarmonics>;
  DisturbanceType type{DisturbanceType::kStep};
  PeriodicStepDisturbance<double>::Parameters step{};
  Smooth::Parameters smooth{Smooth::from_step(PeriodicStepDisturbance<double>{})};
  MeasurementNoise<double>::Parameters noise{};  ///< off while every σ is 0
};

/// [ropes]: the default six-rope layout scaled to the patient
/// (RopeGeometry::default_for) or six explicit ropes; tension bounds and the
/// reference tension T_ref (tension_ref_n; left out: the midpoint).
/// The default scenario's reference rope tension (N), see builtin_default().
inline constexpr double kPatientReferenceTensionN = 50.0;

struct RopesScenario {
  RopeGeometrySource geometry{RopeGeometrySource::kDefault};
  std::optional<double> hip_height_m{};  ///< default layout; unset: 0.530 × height
  FrameDimensions<double> frame{};       ///< default layout
  double min_rope_length_m{RopeGeometry<double, kRopesPerLeg>{}.min_rope_length_m};
  std::array<RopeAttachment<double>, kRopesPerLeg> ropes{};  ///< used with kExplicit
  TensionLimits<double, kRopesPerLeg> tension{};
};

/// [safety]: limits of the SafetySupervisor (defaults:
/// presets::leg_supervisor()). Its period is simulation.dt_s and its tension
/// bounds are ropes.tension_*, so each value has one place in the file.
struct SafetyScenario {
  JointLimits<double, 2> position_limits{presets::leg_supervisor<double>().position_limits};
  JointVector<double> position_margin_rad{presets::leg_supervisor<double>().position_margin_rad};
  double trajectory_tolerance_rad{presets::leg_supervisor<double>().trajectory_tolerance_rad};
  JointVector<double> max_velocity_rad_s{presets::leg_supervisor<double>().max_velocity_rad_s};
  double max_position_jump_rad{presets::leg_supervisor<double>().max_position_jump_rad};
  JointVector<double> max_tracking_error_rad{
      presets::leg_supervisor<double>().max_tracking_error_rad};
  JointVector<double> max_torque_nm{presets::leg_supervisor<double>().max_torque_nm};
  /// Feedback gaps bridged before the stale / timeout fault (s, [0, 60]): the
  /// supervisor's window is the whole periods within it, floor(max_stale_s /
  /// dt_s) (2 at the default 1 kHz). In seconds so that a change of period
  /// keeps the window's time. This and the two windows below are 0 or at
  /// least one period: the 1 kHz defaults are refused at 10 ms, not read as 0.
  double max_stale_s{0.002};
  /// A missed echo repeats the last supervised command this long (s), within
  /// the stale window; the built-in default is that whole window at 1 kHz.
  double hold_last_command_s{0.002};
  double rope_force_tolerance_n{presets::leg_supervisor<double>().rope_force_tolerance_n};
  double rope_force_time_s{presets::leg_supervisor<double>().rope_force_time_s};
  /// Failed command writes in a row bridged for up to this long (s, [0, 60]):
  /// the supervisor's count is the whole periods within it (2 at 1 kHz);
  /// one more latches the command heartbeat fault.
  double max_write_failure_s{0.002};
  int max_infeasible_periods{presets::leg_supervisor<double>().max_infeasible_periods};
  bool check_plc_status{presets::leg_supervisor<double>().check_plc_status};
};

/// [loop]: ControlLoop settings (plc_loop). Its period is simulation.dt_s,
/// its initial speed trajectory.speed_factor, its tension bounds ropes.*; the
/// gait starts at phase 0 as in the simulation.
struct LoopScenario {
  double max_speed_factor{ControlLoopConfig<double>{}.max_speed_factor};
  /// set_target_speed's rate limit (speed factor per second).
  double max_speed_change_per_s{ControlLoopConfig<double>{}.max_speed_change_per_s};
  std::int64_t io_timeout_us{
      std::chrono::duration_cast<std::chrono::microseconds>(ControlLoopConfig<double>{}.io_timeout)
          .count()};  ///< deadline of a transport call without one (µs)
  int max_sequence_lag{ControlLoopConfig<double>{}.max_sequence_lag};
  /// The PLC's command watchdog time written with every command (ms, 1..1000).
  int command_watchdog_ms{ControlLoopConfig<double>{}.command_watchdog_ms};
  /// From a sample to the command computed from it acting (s, 0..0.1): the
  /// session predicts the leg's state that far ahead (PredictingTransport,
  /// loop/state_predictor.hpp). 0: no prediction (a 1 ms link).
  double prediction_horizon_s{0};
  /// One step of the PLC's cycle counter (s): its program's cycle.
  double plc_cycle_s{0.001};
  /// Every torque command names the PLC cycle it acts from, one period
  /// apart and prediction_horizon_s after the samples (apply_at_cycle, layout
  /// 3): the torque's timing no longer follows the link's spread. Needs
  /// prediction_horizon_s > 0 and a PLC of layout 3. Not yet for the robot:
  /// off in every shipped scenario (ARCHITECTURE.md, "Timed commands").
  bool timed_commands{false};
  bool safe_on_infeasible{ControlLoopConfig<double>{}.safe_on_infeasible};
};

/// [session]: the therapy session's own settings (SessionConfig; plc_loop's
/// --ramp-s, --guidance, --max-late-s and --io-periods override them). The
/// profile and log files are the run's, not the scenario's.
struct SessionScenario {
  double ramp_s{SessionConfig{}.ramp_s};                ///< soft start and soft stop (s)
  double guidance{SessionConfig{}.guidance};            ///< on the gait, [0, 1]
  double max_late_s{SessionConfig{}.max_late_s};        ///< late periods in a row tolerated (s)
  double late_fraction{SessionConfig{}.late_fraction};  ///< of dt after the deadline: late
  double io_periods{SessionConfig{}.io_periods};  ///< write within this × dt, read within half
};

/// [transport]: a stand-in PLC ("stub") or the S7 PLC; `s7` holds the
/// connection and data-block layout for both (a stub stands in for the same PLC).
struct TransportScenario {
  TransportKind kind{TransportKind::kStub};
  S7TransportConfig s7{};
};

/// [simulation]: control period = RK4 step, gait cycles, output folder.
struct SimulationScenario {
  double dt_s{SimulationSettings<double>{}.dt_s};
  int cycles{SimulationSettings<double>{}.cycles};
  std::string output_dir{"out"};
};

/// [bilateral]: both legs on one gait clock (only with [patient.left] and
/// [patient.right]).
struct BilateralScenario {
  double right_phase_offset{0.5};  ///< right leg's phase − left leg's, cycles, [0, 1)
};

/// D(φ) of the scenario: none, the periodic step or the smooth series.
/// Evaluation is noexcept and allocation-free (a switch, no virtual call).
class ScenarioDisturbance {
 public:
  using Vector2 = JointVector<double>;
  using Smooth = DisturbanceScenario::Smooth;

  /// Throws ConfigError (library field names) for bad parameters.
  explicit ScenarioDisturbance(const DisturbanceScenario& d)
      : type_(d.type), step_(d.step), smooth_(d.smooth) {}

  DisturbanceType type() const noexcept { return type_; }
  const PeriodicStepDisturbance<double>& step() const noexcept { return step_; }
  const Smooth& smooth() const noexcept { return smooth_; }

  Vector2 operator()(double phase) const noexcept {
    switch (type_) {
      case DisturbanceType::kStep:
        return step_(phase);
      case DisturbanceType::kSmooth:
        return smooth_(phase);
      case DisturbanceType::kNone:
        break;
    }
    return Vector2::Zero();
  }
  Vector2 evaluate(double phase) const noexcept { return (*this)(phase); }

 private:
  DisturbanceType type_;
  PeriodicStepDisturbance<double> step_;
  Smooth smooth_;
};

}  // namespace rlc
