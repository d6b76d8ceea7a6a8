// Scenario: one validated configuration of a run — patient, gait, controller,
// disturbance, ropes, transport and simulation — aggregating the library's own
// parameter structs, so that a clinic keeps one file per patient and a
// researcher one file per experiment. This header has no dependency beyond the
// library (Eigen); the file format lives in rlc/scenario/toml.hpp.
//
// File format: TOML, read with toml++ (Debian's header-only
// libtomlplusplus-dev). Why TOML and not YAML: comments, typed values
// (integer, float, bool, string; inf and nan are spelled out) and no
// indentation semantics, so a clinician can edit a file by hand without a
// misplaced space changing its meaning; toml++ reports the line and column of
// every node, so an error names file:line:column and the key path.
//
// Units are SI and named in the keys (`mass_kg`, `dt_s`); degrees appear only
// in the trajectory's Fourier coefficients (`a0_deg`), as in the paper's
// eqs. (1)–(2). Joint order [hip, knee]. The scenario is double precision
// (what the examples run); the builders return the library's structs.
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/control/gains.hpp"
#include "rlc/control/presets.hpp"
#include "rlc/core/math.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/control_loop.hpp"
#include "rlc/loop/state_predictor.hpp"
#include "rlc/model/disturbance.hpp"
#include "rlc/model/leg_parameters.hpp"
#include "rlc/model/measurement_noise.hpp"
#include "rlc/safety/safety_supervisor.hpp"
#include "rlc/safety/supervisor_config.hpp"
#include "rlc/scenario/controllers.hpp"
#include "rlc/session/session_config.hpp"
#include "rlc/sim/closed_loop.hpp"
#include "rlc/trajectory/joint_trajectory.hpp"
#include "rlc/trajectory/presets.hpp"
#include "rlc/transport/s7/s7_config.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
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

namespace detail {

/// One rename of a library field prefix into a scenario key path.
struct FieldRename {
  std::string_view from, to;
};

/// Runs `f`; a ConfigError "rlc: <field> = …" from it is re-thrown with the
/// first matching prefix of <field> renamed (and the same prefix renamed where
/// the reason mentions it), so library checks report scenario key paths.
template <typename F>
void relay_config_error(std::initializer_list<FieldRename> renames, F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    constexpr std::string_view head = "rlc: ";
    std::string msg = e.what();
    if (msg.rfind(head, 0) != 0) throw;
    for (const auto& r : renames) {
      if (msg.compare(head.size(), r.from.size(), r.from) != 0) continue;
      msg.replace(head.size(), r.from.size(), r.to);
      break;
    }
    // The reason may name other fields ("must be greater than tension_limits.min_n[0]").
    const std::size_t field_end = msg.find(" = ", head.size());
    if (field_end != std::string::npos)
      for (const auto& r : renames) {
        if (r.from.empty()) continue;
        for (std::size_t at = msg.find(r.from, field_end); at != std::string::npos;
             at = msg.find(r.from, at + r.to.size()))
          msg.replace(at, r.from.size(), r.to);
      }
    throw ConfigError(msg);
  }
}

}  // namespace detail

/// The whole configuration of a run. Builders return the library's parameter
/// structs; validate() runs every library check plus the scenario's own and
/// names the offending field by its scenario key path ("patient.mass_kg").
/// [bilateral]: both legs on one gait clock (only with [patient.left] and
/// [patient.right]).
struct BilateralScenario {
  double right_phase_offset{0.5};  ///< right leg's phase − left leg's, cycles, [0, 1)
};

struct Scenario {
  std::string description{};
  PatientScenario patient{};
  BilateralScenario bilateral{};
  TrajectoryScenario trajectory{};
  ControllerScenario controller{};
  DisturbanceScenario disturbance{};
  RopesScenario ropes{};
  SafetyScenario safety{};
  LoopScenario loop{};
  SessionScenario session{};
  TransportScenario transport{};
  SimulationScenario simulation{};

  /// What the examples run without a file (docs/design.md §5): patient 1.75 m /
  /// 70 kg, paper gait, presets::tuned_default() with the matched PD, the
  /// periodic step (+5 / −2.5 N·m over the first 60 %), default ropes and
  /// tension bounds [10, 400] N, stub transport, dt = 1 ms, 20 cycles, "out".
  static Scenario builtin_default() {
    Scenario s;
    s.description = "Built-in default (docs/design.md section 5): tuned RLC vs matched PD";
    // T_ref = 50 N per rope: 40 N above the 10 N preload, so the PLC's force
    // loop can undershoot without slackening a rope, and ~300 N of total
    // co-contraction instead of the midpoint's ~1.2 kN on the patient's leg.
    s.ropes.tension.reference_n = RopeVector<double>::Constant(kPatientReferenceTensionN);
    return s;
  }

  /// Both legs of a hemiparetic patient (the bilateral example): the built-in
  /// default on the right leg; on the affected left leg 3× the periodic
  /// disturbance and the segments of a 1.70 m / 65 kg side (asymmetric
  /// geometry); the right leg half a cycle behind the left.
  static Scenario builtin_bilateral() {
    Scenario s = builtin_default();
    s.description = "Hemiparetic patient, both legs: affected left leg with 3x the disturbance";
    LegSideScenario left;
    left.height_m = 1.70;
    left.mass_kg = 65.0;
    left.disturbance_scale = 3.0;
    s.patient.left = left;
    s.patient.right = LegSideScenario{};
    // A 2 s soft start: in a first session (nothing learned) the knee
    // overshoots towards its range-of-motion limit in the first swings, and
    // with the right leg half a cycle on, the default 4 s ramp ends in the
    // right leg's swing and crosses the limit by 0.2 mrad; 2 s keeps both
    // legs at least 1.5 deg inside it (the sweep: ARCHITECTURE.md).
    s.session.ramp_s = 2.0;
    return s;
  }

  /// The default scenario with the paper's Table 2 gains exactly.
  static Scenario paper_table2() {
    Scenario s;
    s.description = "Paper Table 2 gains (Wang, Li & Zhang 2023), default scenario otherwise";
    s.controller.rlc = presets::paper_table2<double, 2>();
    return s;
  }

  /// Both legs given ([patient.left] and [patient.right]).
  bool is_bilateral() const noexcept {
    return patient.left.has_value() && patient.right.has_value();
  }

  /// One leg of a bilateral scenario as a one-leg scenario: [patient] with
  /// that side's values, everything else (gait, gains, ropes, limits) shared;
  /// its rope geometry follows its own segment lengths (the laterally
  /// mirrored frame has the same sagittal anchors). Throws ConfigError when
  /// the scenario is not bilateral.
  Scenario leg_scenario(LegSide side) const {
    if (!is_bilateral())
      detail::throw_config_error("patient." + std::string(to_string(side)), "missing",
                                 "not a bilateral scenario ([patient.left] and [patient.right])");
    Scenario s = *this;
    const LegSideScenario& o = side == LegSide::kLeft ? *patient.left : *patient.right;
    if (o.height_m) s.patient.height_m = *o.height_m;
    if (o.mass_kg) s.patient.mass_kg = *o.mass_kg;
    if (o.stiffness_nm_rad) s.patient.stiffness_nm_rad = *o.stiffness_nm_rad;
    if (o.damping_nms_rad) s.patient.damping_nms_rad = *o.damping_nms_rad;
    s.patient.left.reset();
    s.patient.right.reset();
    return s;
  }
  /// × D(φ) on that leg (1 for a one-leg scenario).
  double disturbance_scale(LegSide side) const {
    const auto& o = side == LegSide::kLeft ? patient.left : patient.right;
    return o ? o->disturbance_scale : 1.0;
  }

  /// Winter segments for the patient, overrides and passive terms applied.
  /// Throws ConfigError for a height or mass outside Winter's table range.
  LegParameters<double> leg_parameters() const {
    LegParameters<double> p;
    detail::relay_config_error({{"", "patient."}}, [&] {
      p = LegParameters<double>::from_anthropometry(patient.height_m, patient.mass_kg);
    });
    patient.thigh.apply_to(p.thigh);
    patient.shank.apply_to(p.shank);
    p.gravity_m_s2 = patient.gravity_m_s2;
    p.stiffness_nm_rad = patient.stiffness_nm_rad;
    p.neutral_angle_rad = patient.neutral_angle_rad;
    p.damping_nms_rad = patient.damping_nms_rad;
    p.end_of_range = patient.end_of_range;
    return p;
  }

  /// Fourier series in degrees actually used (the paper's for kPaper).
  FourierSeries<double, kScenarioHarmonics> hip_series_deg() const {
    return trajectory.source == TrajectorySource::kPaper ? presets::paper_hip_deg<double>()
                                                         : trajectory.hip_deg;
  }
  FourierSeries<double, kScenarioHarmonics> knee_series_deg() const {
    return trajectory.source == TrajectorySource::kPaper ? presets::paper_knee_deg<double>()
                                                         : trajectory.knee_deg;
  }

  /// The desired gait in rad, [hip, knee]; converted exactly as
  /// presets::paper_gait() does, so the paper preset gives the same numbers.
  JointTrajectory<double, 2, kScenarioHarmonics> joint_trajectory() const {
    const double k = deg_to_rad(1.0);
    return JointTrajectory<double, 2, kScenarioHarmonics>(
        {hip_series_deg().scaled(k), knee_series_deg().scaled(k)}, trajectory.omega_rad_s);
  }

  /// The controllers' |e_f| guard (rad): the largest safety.max_tracking_error_rad.
  double tracking_error_guard_rad() const { return safety.max_tracking_error_rad.maxCoeff(); }

  /// controller.rlc with the guard from safety.max_tracking_error_rad.
  RlcGains<double, 2> rlc_gains() const {
    RlcGains<double, 2> g = controller.rlc;
    g.max_tracking_error_rad = tracking_error_guard_rad();
    return g;
  }

  /// The PD baseline: pd_gains_matching(rlc_gains()) or the explicit gains
  /// with the guard from safety.max_tracking_error_rad.
  PdGains<double, 2> pd_gains() const {
    if (controller.pd_source == PdGainSource::kMatched) return pd_gains_matching(rlc_gains());
    PdGains<double, 2> g = controller.pd;
    g.max_tracking_error_rad = tracking_error_guard_rad();
    return g;
  }

  ScenarioDisturbance disturbance_model() const {
    std::optional<ScenarioDisturbance> d;
    detail::relay_config_error({{"step_disturbance.", "disturbance.step."},
                                {"smooth_disturbance.", "disturbance.smooth."}},
                               [&] { d.emplace(disturbance); });
    return *d;
  }

  /// A fresh noise generator (seeded); check enabled() before using it.
  MeasurementNoise<double> measurement_noise() const {
    std::optional<MeasurementNoise<double>> n;
    detail::relay_config_error({{"measurement_noise.", "disturbance.noise."}},
                               [&] { n.emplace(disturbance.noise); });
    return *n;
  }

  double hip_height_m() const {
    return ropes.hip_height_m.value_or(kHipHeightFraction * patient.height_m);
  }

  /// Rope geometry for the patient's thigh and shank lengths.
  RopeGeometry<double, kRopesPerLeg> rope_geometry() const {
    const auto leg = leg_parameters();
    RopeGeometry<double, kRopesPerLeg> g;
    detail::relay_config_error({{"rope_geometry.ropes", "ropes.rope"},
                                {"rope_geometry.frame.", "ropes.frame_"},
                                {"rope_geometry.thigh_length_m", "patient.thigh.length_m"},
                                {"rope_geometry.shank_length_m", "patient.shank.length_m"},
                                {"rope_geometry.", "ropes."}},
                               [&] {
                                 if (ropes.geometry == RopeGeometrySource::kDefault) {
                                   g = RopeGeometry<double, kRopesPerLeg>::default_for(
                                       leg.thigh.length_m, leg.shank.length_m, hip_height_m(),
                                       ropes.frame);
                                 } else {
                                   g.ropes = ropes.ropes;
                                   g.thigh_length_m = leg.thigh.length_m;
                                   g.shank_length_m = leg.shank.length_m;
                                 }
                                 g.min_rope_length_m = ropes.min_rope_length_m;
                                 g.validate();
                               });
    return g;
  }

  TensionLimits<double, kRopesPerLeg> tension_limits() const { return ropes.tension; }

  SimulationSettings<double> simulation_settings() const {
    SimulationSettings<double> s;
    s.dt_s = simulation.dt_s;
    s.cycles = simulation.cycles;
    s.speed_factor = trajectory.speed_factor;
    return s;
  }

  S7TransportConfig s7_transport_config() const { return transport.s7; }

  /// The session's state predictor: the patient's leg, the ropes, the preload
  /// and [loop] prediction_horizon_s, plc_cycle_s, timed_commands.
  StatePredictorConfig<double> predictor_config() const {
    StatePredictorConfig<double> c;
    c.leg = leg_parameters();
    c.geometry = rope_geometry();
    c.preload_n = tension_limits().min_n.minCoeff();
    c.plc_cycle_s = loop.plc_cycle_s;
    c.horizon_s = loop.prediction_horizon_s;
    c.period_s = simulation.dt_s;
    c.timed_commands = loop.timed_commands;
    return c;
  }

  /// ControlLoop configuration: the [loop] settings, dt, speed and tension bounds.
  ControlLoopConfig<double> control_loop_config() const {
    ControlLoopConfig<double> c;
    c.dt_s = simulation.dt_s;
    c.speed_factor = trajectory.speed_factor;
    c.max_speed_factor = loop.max_speed_factor;
    c.max_speed_change_per_s = loop.max_speed_change_per_s;
    c.io_timeout = std::chrono::microseconds(loop.io_timeout_us);
    c.max_sequence_lag = loop.max_sequence_lag;
    c.command_watchdog_ms =
        static_cast<std::uint16_t>(std::clamp(loop.command_watchdog_ms, 0, 65535));
    c.safe_on_infeasible = loop.safe_on_infeasible;
    c.tension_limits = ropes.tension;
    return c;
  }

  /// The [session] settings as a SessionConfig (its run files left empty).
  SessionConfig session_config() const {
    SessionConfig c;
    c.ramp_s = session.ramp_s;
    c.guidance = session.guidance;
    c.max_late_s = session.max_late_s;
    c.late_fraction = session.late_fraction;
    c.io_periods = session.io_periods;
    return c;
  }

  /// safety.max_stale_s in whole periods of simulation.dt_s.
  int stale_window_periods() const { return whole_periods(safety.max_stale_s, simulation.dt_s); }

  /// SafetySupervisor configuration: the [safety] limits, period simulation.dt_s,
  /// tension bounds of [ropes].
  SupervisorConfig<double, kJointsPerLeg, kRopesPerLeg> supervisor_config() const {
    SupervisorConfig<double, kJointsPerLeg, kRopesPerLeg> c;
    c.period_s = simulation.dt_s;
    c.position_limits = safety.position_limits;
    c.position_margin_rad = safety.position_margin_rad;
    c.trajectory_tolerance_rad = safety.trajectory_tolerance_rad;
    c.max_velocity_rad_s = safety.max_velocity_rad_s;
    c.max_position_jump_rad = safety.max_position_jump_rad;
    c.max_tracking_error_rad = safety.max_tracking_error_rad;
    c.max_torque_nm = safety.max_torque_nm;
    c.tension = ropes.tension;
    c.max_stale_periods = stale_window_periods();
    c.max_write_failures = whole_periods(safety.max_write_failure_s, simulation.dt_s);
    c.hold_last_command_s = safety.hold_last_command_s;
    c.rope_force_tolerance_n = safety.rope_force_tolerance_n;
    c.rope_force_time_s = safety.rope_force_time_s;
    c.max_infeasible_periods = safety.max_infeasible_periods;
    c.check_plc_status = safety.check_plc_status;
    return c;
  }

  /// Every check of every part; throws ConfigError naming the scenario key
  /// path (e.g. "controller.rlc.kp[1]", "ropes.tension_max_n[0]").
  void validate() const {
    validate_patient();
    validate_trajectory();
    validate_controller();
    validate_disturbance();
    validate_ropes();
    validate_simulation();
    validate_windows();
    validate_safety();
    validate_loop();
    session_config().validate();
    validate_transport();
    validate_plausibility();
  }

 private:
  void validate_patient() const {
    const auto fin = [](const char* f, const std::optional<double>& v) {
      if (v) require_finite(f, *v);
    };
    fin("patient.thigh.mass_kg", patient.thigh.mass_kg);
    fin("patient.thigh.length_m", patient.thigh.length_m);
    fin("patient.thigh.com_m", patient.thigh.com_m);
    fin("patient.thigh.inertia_com_kgm2", patient.thigh.inertia_com_kgm2);
    fin("patient.shank.mass_kg", patient.shank.mass_kg);
    fin("patient.shank.length_m", patient.shank.length_m);
    fin("patient.shank.com_m", patient.shank.com_m);
    fin("patient.shank.inertia_com_kgm2", patient.shank.inertia_com_kgm2);
    const auto leg = leg_parameters();
    detail::relay_config_error({{"", "patient."}}, [&] { leg.validate(); });
    validate_sides();
  }

  void validate_sides() const {
    if (patient.left.has_value() != patient.right.has_value()) {
      const char* missing = patient.left ? "patient.right" : "patient.left";
      detail::throw_config_error(missing, "missing",
                                 "a bilateral scenario needs both [patient.left] and "
                                 "[patient.right]");
    }
    if (!is_bilateral()) return;
    if (!(bilateral.right_phase_offset >= 0.0 && bilateral.right_phase_offset < 1.0))
      detail::throw_config_error("bilateral.right_phase_offset", bilateral.right_phase_offset,
                                 "must lie in [0, 1)");
    for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
      const std::string name = "patient." + std::string(to_string(side)) + ".";
      const double k = disturbance_scale(side);
      if (!(k >= 0.0 && k <= 10.0))
        detail::throw_config_error(name + "disturbance_scale", k, "must lie in [0, 10]");
      detail::relay_config_error({{"patient.", name}},
                                 [&] { leg_scenario(side).validate_leg_only(); });
    }
  }

  /// A side's patient values (validate_patient and the plausibility bounds of [patient]).
  void validate_leg_only() const {
    validate_patient();
    validate_plausibility();
  }

  void validate_trajectory() const {
    if (trajectory.source == TrajectorySource::kCoefficients) {
      for (const auto& [name, s] : {std::pair{"trajectory.hip", &trajectory.hip_deg},
                                    std::pair{"trajectory.knee", &trajectory.knee_deg}}) {
        const std::string p(name);
        require_finite(p + ".a0_deg", s->a0);
        for (int n = 0; n < kScenarioHarmonics; ++n) {
          require_finite(detail::indexed(p + ".a_deg", n), s->a[static_cast<std::size_t>(n)]);
          require_finite(detail::indexed(p + ".b_deg", n), s->b[static_cast<std::size_t>(n)]);
        }
      }
    }
    require_positive("trajectory.omega_rad_s", trajectory.omega_rad_s);
    require_positive("trajectory.speed_factor", trajectory.speed_factor);
    if (!(trajectory.speed_factor <= 10.0))
      detail::throw_config_error("trajectory.speed_factor", trajectory.speed_factor,
                                 "must be <= 10 (× nominal gait speed)");
    detail::relay_config_error({{"trajectory.joint0.coefficients", "trajectory.hip"},
                                {"trajectory.joint1.coefficients", "trajectory.knee"}},
                               [&] { (void)joint_trajectory(); });
  }

  void validate_controller() const {
    if (!is_registered_controller(controller.type))
      detail::throw_config_error(
          "controller.type", controller.type,
          "unknown controller (expected " + registered_controller_names() + ")");
    const auto& g = controller.rlc;
    detail::relay_config_error({{"rlc.", "controller.rlc."}}, [&] { g.validate(); });
    if (g.basis_size > kScenarioMaxBasisSize)
      detail::throw_config_error("controller.rlc.basis_size", g.basis_size,
                                 "must be <= " + std::to_string(kScenarioMaxBasisSize));
    // Used only with the boundary-layer robust term, but kept sane so that
    // switching `robust` is a one-word edit.
    require_positive("controller.rlc.boundary_layer_rad_s", g.boundary_layer_rad_s);
    if (controller.pd_source == PdGainSource::kExplicit)
      detail::relay_config_error({{"pd.", "controller.pd."}}, [&] { controller.pd.validate(); });
    else
      detail::relay_config_error({{"pd.", "controller.rlc."}},
                                 [&] { pd_gains_matching(g).validate(); });
  }

  void validate_disturbance() const {
    (void)disturbance_model();
    (void)measurement_noise();
    if (disturbance.noise.seed >
        static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      detail::throw_config_error("disturbance.noise.seed", disturbance.noise.seed,
                                 "must be < 2^63 (a TOML integer)");
  }

  void validate_ropes() const {
    if (ropes.hip_height_m) require_positive("ropes.hip_height_m", *ropes.hip_height_m);
    require_positive("ropes.frame_width_m", ropes.frame.width_m);
    for (int i = 0; i < kRopesPerLeg; ++i)
      if (ropes.ropes[static_cast<std::size_t>(i)].segment != LegSegment::kThigh &&
          ropes.ropes[static_cast<std::size_t>(i)].segment != LegSegment::kShank)
        detail::throw_config_error(
            detail::indexed("ropes.rope", i) + ".segment",
            static_cast<int>(ropes.ropes[static_cast<std::size_t>(i)].segment),
            "must be thigh or shank");
    (void)rope_geometry();
    detail::relay_config_error({{"tension_limits.min_n", "ropes.tension_min_n"},
                                {"tension_limits.max_n", "ropes.tension_max_n"},
                                {"tension_limits.reference_n", "ropes.tension_ref_n"}},
                               [&] { ropes.tension.validate(); });
  }

  /// The limits, and the desired gait inside the range of motion (the
  /// supervisor refuses it otherwise).
  void validate_safety() const {
    require_in_range("safety.max_stale_s", safety.max_stale_s, 0.0, 60.0);
    require_in_range("safety.max_write_failure_s", safety.max_write_failure_s, 0.0, 60.0);
    detail::relay_config_error(
        {{"supervisor.position_limits.lower_rad", "safety.position_lower_rad"},
         {"supervisor.position_limits.upper_rad", "safety.position_upper_rad"},
         {"supervisor.period_s", "simulation.dt_s"},
         {"tension_limits.min_n", "ropes.tension_min_n"},
         {"tension_limits.max_n", "ropes.tension_max_n"},
         {"tension_limits.reference_n", "ropes.tension_ref_n"},
         {"supervisor.trajectory.joint", "trajectory.joint"},
         {"supervisor.", "safety."}},
        [&] {
          const SafetySupervisor<double, kJointsPerLeg, kRopesPerLeg> supervisor(
              supervisor_config());
          supervisor.check_trajectory(joint_trajectory());
        });
  }

  void validate_loop() const {
    if (loop.io_timeout_us <= 0)
      detail::throw_config_error("loop.io_timeout_us", loop.io_timeout_us, "must be > 0");
    if (loop.io_timeout_us > 60'000'000)
      detail::throw_config_error("loop.io_timeout_us", loop.io_timeout_us, "must be <= 60 s");
    if (loop.command_watchdog_ms < 1 || loop.command_watchdog_ms > 1000)
      detail::throw_config_error("loop.command_watchdog_ms", loop.command_watchdog_ms,
                                 "must lie in [1, 1000]");
    require_in_range("loop.prediction_horizon_s", loop.prediction_horizon_s, 0.0, 0.1);
    require_positive("loop.plc_cycle_s", loop.plc_cycle_s);
    if (loop.timed_commands && !(loop.prediction_horizon_s > 0))
      detail::throw_config_error(
          "loop.timed_commands", "true",
          "needs loop.prediction_horizon_s > 0 (the sample-to-command delay)");
    detail::relay_config_error({{"loop.dt_s", "simulation.dt_s"},
                                {"loop.speed_factor", "trajectory.speed_factor"},
                                {"tension_limits.min_n", "ropes.tension_min_n"},
                                {"tension_limits.max_n", "ropes.tension_max_n"},
                                {"tension_limits.reference_n", "ropes.tension_ref_n"}},
                               [&] { control_loop_config().validate(); });
  }

  void validate_transport() const {
    const auto& c = transport.s7.client;
    if (c.host.empty())
      detail::throw_config_error("transport.s7.host", "\"\"",
                                 "must name the PLC (IPv4 or host name)");
    if (c.port == 0) detail::throw_config_error("transport.s7.port", c.port, "must be 1..65535");
    require_in_range("transport.s7.rack", c.rack, 0, 7);
    require_in_range("transport.s7.slot", c.slot, 0, 31);
    require_in_range("transport.s7.connection_type", static_cast<int>(c.connection_type), 1, 3);
    require_in_range("transport.s7.requested_pdu", int{c.requested_pdu}, int{s7::kMinPduLength},
                     8192);
    require_positive("transport.s7.connect_timeout_ms", c.connect_timeout.count());
    require_positive("transport.s7.stale_reply_timeout_ms", c.stale_reply_timeout.count());
    require_non_negative("transport.s7.reconnect_interval_ms", c.reconnect_interval.count());
    const auto& t = transport.s7;
    if (t.command_db < 1)
      detail::throw_config_error("transport.s7.command_db", t.command_db,
                                 "must be >= 1 (S7 data blocks are numbered from 1)");
    if (t.feedback_db < 1)
      detail::throw_config_error("transport.s7.feedback_db", t.feedback_db,
                                 "must be >= 1 (S7 data blocks are numbered from 1)");
    if (t.command_offset % 2 != 0)
      detail::throw_config_error("transport.s7.command_offset", t.command_offset, "must be even");
    if (t.feedback_offset % 2 != 0)
      detail::throw_config_error("transport.s7.feedback_offset", t.feedback_offset, "must be even");
  }

  /// The [safety] windows and the session's late window are set in seconds
  /// and counted in periods: under one period is refused (at 10 ms the 1 kHz
  /// defaults would bridge nothing).
  void validate_windows() const {
    for (const auto& [key, window_s] : {std::pair{"safety.max_stale_s", safety.max_stale_s},
                                        {"safety.hold_last_command_s", safety.hold_last_command_s},
                                        {"safety.max_write_failure_s", safety.max_write_failure_s},
                                        {"session.max_late_s", session.max_late_s}})
      require_zero_or_a_period(key, window_s, "simulation.dt_s", simulation.dt_s);
  }

  void validate_simulation() const {
    require_positive("simulation.dt_s", simulation.dt_s);
    if (simulation.cycles < 1)
      detail::throw_config_error("simulation.cycles", simulation.cycles, "must be >= 1");
    if (simulation.output_dir.empty())
      detail::throw_config_error("simulation.output_dir", "\"\"", "must name a folder");
    // A period longer than the controllers accept would make every step a fault.
    if (simulation.dt_s > controller.rlc.max_dt_s)
      detail::throw_config_error(
          "simulation.dt_s", simulation.dt_s,
          "exceeds controller.rlc.max_dt_s = " + std::to_string(controller.rlc.max_dt_s) +
              " (every control period would be a fault; the built-in gains were measured "
              "stable up to 10 ms, ARCHITECTURE.md)");
    if (simulation.dt_s > pd_gains().max_dt_s)
      detail::throw_config_error("simulation.dt_s", simulation.dt_s,
                                 "exceeds the PD max_dt_s (every control period would be a fault)");
    validate_learning_lead();
  }

  /// Above 5 ms the torque of a period acts over the whole period after its
  /// sample: without reading D-hat about a period ahead, eq. (18) learns out
  /// of phase and k-hat drifts (measured: ARCHITECTURE.md, "Learning at a
  /// long period").
  void validate_learning_lead() const {
    const double dt = simulation.dt_s, lead = controller.rlc.learning_lead_s;
    if (dt <= kLeadFreePeriodS || controller.rlc.theta == 0) return;
    const double lo = kLeadWindow[0] * dt, hi = kLeadWindow[1] * dt;
    if (lead >= lo - 1e-12 && lead <= hi + 1e-12) return;
    detail::throw_config_error("controller.rlc.learning_lead_s", lead,
                               "must lie in [0.7, 1.2] x simulation.dt_s = [" + std::to_string(lo) +
                                   ", " + std::to_string(hi) +
                                   "] s at a period above 5 ms (else the learned profile drifts)");
  }
  static constexpr double kLeadFreePeriodS = 0.005;
  static constexpr double kLeadWindow[2] = {0.7, 1.2};

  /// Physical plausibility: values the library accepts as numbers but no
  /// patient, drive or PLC can have (a typo, a unit slip). Each bound's
  /// reason is beside it; the message names the scenario key.
  void validate_plausibility() const {
    const auto bound = [](const std::string& key, double v, double lo, double hi,
                          const std::string& why) {
      if (!(v >= lo && v <= hi)) {
        std::ostringstream range;
        range << "must be in [" << lo << ", " << hi << "]: " << why;
        detail::throw_config_error(key, v, range.str());
      }
    };
    const auto each = [&](const std::string& key, const auto& v, double lo, double hi,
                          const std::string& why) {
      for (Eigen::Index i = 0; i < v.size(); ++i)
        bound(detail::indexed(key, static_cast<int>(i)), v[i], lo, hi, why);
    };
    // Unbounded (inf) is allowed where the library allows it; otherwise the cap.
    const auto each_or_inf = [&](const std::string& key, const auto& v, double hi,
                                 const std::string& why) {
      for (Eigen::Index i = 0; i < v.size(); ++i)
        if (!std::isinf(v[i])) bound(detail::indexed(key, static_cast<int>(i)), v[i], 0, hi, why);
    };
    const double dt = simulation.dt_s;

    // The RK4 step is the control period: a PLC cycle is >= 10 µs, and above
    // 0.1 s a 1–5 s gait cycle has too few samples to be tracked.
    bound("simulation.dt_s", dt, 1e-5, 0.1, "a control period between 10 µs and 0.1 s");
    bound("simulation.cycles", simulation.cycles, 1, 100000, "about 3.5 days of gait at most");
    // Gait period 2π/(ω·speed): at least 100 control periods (else the gait
    // is sampled too coarsely to track), at most 120 s (no gait is slower).
    const double min_period_s = 100 * dt, max_period_s = 120.0;
    bound("trajectory.omega_rad_s", trajectory.omega_rad_s, 2 * std::numbers::pi / max_period_s,
          2 * std::numbers::pi / min_period_s,
          "the gait period 2 pi/omega must be 100 control periods to 120 s");
    const double speed_lo = 2 * std::numbers::pi / (max_period_s * trajectory.omega_rad_s);
    const double speed_hi = 2 * std::numbers::pi / (min_period_s * trajectory.omega_rad_s);
    bound("trajectory.speed_factor", trajectory.speed_factor, speed_lo, speed_hi,
          "the gait period 2 pi/(omega speed) must be 100 control periods to 120 s");

    // Earth's 9.81, the Moon's 1.62; 30 is no place a patient trains.
    bound("patient.gravity_m_s2", patient.gravity_m_s2, 1, 30, "m/s^2 (Earth: 9.81)");
    // Passive joint terms of eq. (3): human values are 1–50 N m/rad and
    // 0.1–5 N m s/rad; 10x margin for spastic joints.
    each("patient.stiffness_nm_rad", patient.stiffness_nm_rad, 0, 500, "N m/rad of a human joint");
    each("patient.damping_nms_rad", patient.damping_nms_rad, 0, 50, "N m s/rad of a human joint");

    // Gains: above these the feedback is far past the 1 kHz loop's bandwidth
    // on a leg of 0.1–2 kg m^2 (a unit slip, not a tuning).
    const auto& g = controller.rlc;
    each("controller.rlc.lambda", g.lambda, 0, 1000, "1/s, far above the gait's bandwidth");
    each("controller.rlc.kp", g.kp, 0, 1e4, "N m/rad, the stiffest drive");
    each("controller.rlc.ks", g.ks, 0, 1e4, "N m s/rad, the stiffest drive");
    bound("controller.rlc.theta", g.theta, 0, 1e4, "learning gain of eq. (18)");
    each_or_inf("controller.rlc.k_max_nm", g.k_max_nm, 1000, "N m, above any joint torque");
    each_or_inf("controller.rlc.tau_max_nm", g.tau_max_nm, 1000, "N m, above any joint torque");
    // A controller must refuse periods far longer than the loop's; 0.1 s
    // is the slowest loop that can follow a gait.
    bound("controller.rlc.max_dt_s", g.max_dt_s, dt, 0.1,
          "the longest accepted period: from simulation.dt_s to 0.1 s");
    if (controller.pd_source == PdGainSource::kExplicit) {
      each("controller.pd.kp", controller.pd.kp, 0, 1e4, "N m/rad, the stiffest drive");
      each("controller.pd.kd", controller.pd.kd, 0, 1e4, "N m s/rad, the stiffest drive");
      bound("controller.pd.max_dt_s", controller.pd.max_dt_s, dt, 0.1,
            "the longest accepted period: from simulation.dt_s to 0.1 s");
    }

    // Disturbance torques: a stance load of a heavy patient is < 200 N m.
    each("disturbance.step.amplitude_nm", disturbance.step.amplitude_nm, -500, 500,
         "N m, above any joint load");
    each("disturbance.smooth.offset_nm", disturbance.smooth.offset_nm, -500, 500,
         "N m, above any joint load");
    for (Eigen::Index j = 0; j < disturbance.smooth.cos_nm.rows(); ++j) {
      each(detail::indexed("disturbance.smooth.cos_nm", static_cast<int>(j)),
           disturbance.smooth.cos_nm.row(j), -500, 500, "N m, above any joint load");
      each(detail::indexed("disturbance.smooth.sin_nm", static_cast<int>(j)),
           disturbance.smooth.sin_nm.row(j), -500, 500, "N m, above any joint load");
    }
    // Encoder noise: 0.5 rad (29 deg) or 10 rad/s is a broken sensor, not noise.
    each("disturbance.noise.position_sigma_rad", disturbance.noise.position_sigma_rad, 0, 0.5,
         "rad, a broken sensor above");
    each("disturbance.noise.velocity_sigma_rad_s", disturbance.noise.velocity_sigma_rad_s, 0, 10,
         "rad/s, a broken sensor above");

    // Rope drives pull at most a few kN; the frame fits in a room.
    each("ropes.tension_max_n", ropes.tension.max_n, 0, 1e4, "N, above any rope drive");
    bound("ropes.frame_length_m", ropes.frame.length_m, 0, 10, "m, a frame fits in a room");
    bound("ropes.frame_width_m", ropes.frame.width_m, 0, 10, "m, a frame fits in a room");
    bound("ropes.frame_height_m", ropes.frame.height_m, 0, 10, "m, a frame fits in a room");

    // Supervisor limits: a leg never turns faster than ~20 rad/s.
    each("safety.max_velocity_rad_s", safety.max_velocity_rad_s, 0, 50, "rad/s of a human joint");
    each_or_inf("safety.max_torque_nm", safety.max_torque_nm, 1000, "N m, above any joint torque");
    bound("loop.max_speed_factor", loop.max_speed_factor, 0, 10, "x nominal gait speed");

    // One data block for both directions would let the feedback read back
    // the command (or the PLC overwrite it).
    if (transport.s7.command_db == transport.s7.feedback_db)
      detail::throw_config_error("transport.s7.feedback_db", transport.s7.feedback_db,
                                 "must differ from transport.s7.command_db (one DB per direction)");
  }
};

}  // namespace rlc
