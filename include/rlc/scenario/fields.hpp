// The scenario's field tables: for each [table] of a scenario file, its keys in
// file order, each with its member, unit, bounds and doc. The TOML reader and
// writer, Scenario::validate() and the key reference (docs/scenario-keys.md)
// all walk these tables, so a key and its bounds are spelled once.
//
// A table is a function template over its struct, const or not, that calls
// `field(spec, member)` once per key. A key that a choice gates or that takes
// two shapes (a tension: one number or six) is listed with `kByCode`: the reader
// and writer handle it beside the table, the table still documents it. A key
// that moved is listed with `kMoved`: the reader refuses it with its doc.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/scenario/schema.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace rlc {

/// An interval each value (each element of an array) must lie in. Bounds at
/// ±inf are open ends; `inf_unbounded` accepts +inf as "no limit".
struct FieldBound {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo{-kInf}, hi{kInf};
  bool lo_open{false}, hi_open{false};
  bool inf_unbounded{false};
  std::string_view why{};  ///< the reason, appended to the message

  bool admits(double v) const noexcept {
    if (inf_unbounded && v == kInf) return true;
    if (!std::isfinite(v)) return false;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }

  /// "must lie in [lo, hi]", "must be > lo", … then ": why".
  std::string requirement() const {
    std::string s;
    if (lo > -kInf && hi < kInf)
      s = std::string("must lie in ") + (lo_open ? "(" : "[") + text(lo) + ", " + text(hi) +
          (hi_open ? ")" : "]");
    else if (lo > -kInf)
      s = std::string("must be ") + (lo_open ? "> " : ">= ") + text(lo);
    else if (hi < kInf)
      s = std::string("must be ") + (hi_open ? "< " : "<= ") + text(hi);
    else
      s = "must be a finite number";
    if (!why.empty()) s.append(": ").append(why);
    return s;
  }

 private:
  static std::string text(double v) {
    if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
    std::ostringstream os;
    os << v;
    return os.str();
  }
};

namespace field_bounds {
inline FieldBound finite() {
  return {};
}
inline FieldBound positive() {
  return {.lo = 0, .lo_open = true};
}
inline FieldBound non_negative() {
  return {.lo = 0};
}
inline FieldBound at_least(double lo, std::string_view why = {}) {
  return {.lo = lo, .why = why};
}
inline FieldBound at_most(double hi, std::string_view why = {}) {
  return {.hi = hi, .why = why};
}
inline FieldBound within(double lo, double hi, std::string_view why = {}) {
  return {.lo = lo, .hi = hi, .why = why};
}
/// A disturbance torque on a joint: a heavy patient's stance load is < 200 N m.
inline FieldBound joint_load() {
  return {.lo = -500, .hi = 500, .why = "N m, above any joint load"};
}
/// [0, hi], or +inf for no limit.
inline FieldBound up_to_or_unbounded(double hi, std::string_view why) {
  return {.lo = 0, .hi = hi, .inf_unbounded = true, .why = why};
}
}  // namespace field_bounds

/// One key of a table.
struct FieldSpec {
  std::string_view key;     ///< in its table
  std::string_view unit{};  ///< of each value (SI; "" for none)
  std::string_view note{};  ///< the comment to_toml writes beside the value
  std::string_view doc{};   ///< the key reference's text (empty: the note)
  /// What the value must be to mean anything; checked with the library's own
  /// checks, and an integer key's range when read.
  std::optional<FieldBound> domain{};
  /// What a patient, drive or PLC can have (a typo, a unit slip otherwise);
  /// checked after every library check.
  std::optional<FieldBound> plausible{};
  bool required{false};      ///< a file with the table must give the key
  std::string_view shape{};  ///< arrays: what the reader expects (empty: from the type)
};

/// A table's heading and the comment to_toml writes beside it.
struct TableSpec {
  std::string_view path;
  std::string_view note{};
};

/// A key read and written beside the table.
struct ByCode {};
inline constexpr ByCode kByCode{};
/// A key that moved: refused with its doc as the reason.
struct Moved {};
inline constexpr Moved kMoved{};

template <typename E>
struct ChoiceName {
  std::string_view name;
  E value;
};

/// An enum member and its names in the file.
template <typename Ref, std::size_t N>
struct Choice {
  Ref& value;  ///< E or const E
  const std::array<ChoiceName<std::remove_const_t<Ref>>, N>& names;

  /// "a | b | c".
  std::string list() const {
    std::string s;
    for (const auto& n : names) s.append(s.empty() ? "" : " | ").append(n.name);
    return s;
  }
  /// The name of the value; empty when it has none.
  std::string_view name() const {
    for (const auto& n : names)
      if (n.value == value) return n.name;
    return {};
  }
};
template <typename Ref, std::size_t N>
Choice<Ref, N> choice(Ref& value,
                      const std::array<ChoiceName<std::remove_const_t<Ref>>, N>& names) {
  return {value, names};
}

/// A vector that a file gives as one number (every element) or one per element.
template <typename Ref>
struct OneOrEach {
  Ref& value;
};
template <typename Ref>
OneOrEach<Ref> one_or_each(Ref& value) {
  return {value};
}

inline constexpr std::array<ChoiceName<TrajectorySource>, 2> kTrajectorySourceNames{
    {{"paper", TrajectorySource::kPaper}, {"custom", TrajectorySource::kCoefficients}}};
inline constexpr std::array<ChoiceName<PdGainSource>, 2> kPdGainSourceNames{
    {{"matched", PdGainSource::kMatched}, {"explicit", PdGainSource::kExplicit}}};
inline constexpr std::array<ChoiceName<DisturbanceType>, 3> kDisturbanceTypeNames{
    {{"none", DisturbanceType::kNone},
     {"step", DisturbanceType::kStep},
     {"smooth", DisturbanceType::kSmooth}}};
inline constexpr std::array<ChoiceName<RopeGeometrySource>, 2> kRopeGeometrySourceNames{
    {{"default", RopeGeometrySource::kDefault}, {"explicit", RopeGeometrySource::kExplicit}}};
inline constexpr std::array<ChoiceName<TransportKind>, 2> kTransportKindNames{
    {{"stub", TransportKind::kStub}, {"plc", TransportKind::kPlc}}};
inline constexpr std::array<ChoiceName<RobustTerm>, 2> kRobustTermNames{
    {{"sgn", RobustTerm::kSign}, {"boundary_layer", RobustTerm::kBoundaryLayer}}};
inline constexpr std::array<ChoiceName<LegSegment>, 2> kLegSegmentNames{
    {{"thigh", LegSegment::kThigh}, {"shank", LegSegment::kShank}}};
inline constexpr std::array<ChoiceName<s7::ConnectionType>, 3> kConnectionTypeNames{
    {{"pg", s7::ConnectionType::kPG},
     {"op", s7::ConnectionType::kOP},
     {"basic", s7::ConnectionType::kBasic}}};

/// `T` is `S` or `const S`.
template <typename T, typename S>
concept FieldsOf = std::same_as<std::remove_const_t<T>, S>;

namespace scenario_fields {

using namespace field_bounds;

inline constexpr std::string_view kTrackingLimitMoved =
    "moved to safety.max_tracking_error_rad (one home for the tracking-error limit; the "
    "controllers' guard is its largest value)";

inline constexpr TableSpec kTop{""};
inline constexpr TableSpec kPatient{"patient",
                                    "segments from Winter's table (docs/anthropometry.md)"};
inline constexpr TableSpec kSegment{"patient.thigh / patient.shank", "overrides of Winter's table"};
inline constexpr TableSpec kSide{"patient.left / patient.right",
                                 "this leg of a bilateral patient; keys left out: [patient]'s"};
inline constexpr TableSpec kEndOfRange{"patient.end_of_range",
                                       "exponential end-of-range moments (Riener & Edrich 1999)"};
inline constexpr TableSpec kTrajectory{"trajectory", "desired gait, paper eqs. (1)-(2)"};
inline constexpr TableSpec kHarmonics{"trajectory.hip / trajectory.knee",
                                      "theta = a0 + sum a_n cos(n w t) + b_n sin(n w t), degrees"};
inline constexpr TableSpec kController{"controller"};
inline constexpr TableSpec kRlc{"controller.rlc", "eq. (19); every field explicit"};
inline constexpr TableSpec kPd{"controller.pd", "tau = -Kp e_f - Kd de_f"};
inline constexpr TableSpec kDisturbance{"disturbance", "periodic D(phase) of eq. (3), N m"};
inline constexpr TableSpec kStep{"disturbance.step",
                                 "amplitude while phase is in [start, start + duty)"};
inline constexpr TableSpec kSmooth{"disturbance.smooth",
                                   "offset + sum cos_n cos(2 pi n phase) + sin_n sin(...)"};
inline constexpr TableSpec kNoise{"disturbance.noise",
                                  "Gaussian sensor noise; off while every sigma is 0"};
inline constexpr TableSpec kRopes{"ropes", "six ropes per leg (paper Sec. 2)"};
inline constexpr TableSpec kRope{"ropes.rope", "one of six explicit ropes ([[ropes.rope]])"};
inline constexpr TableSpec kSafety{
    "safety", "SafetySupervisor limits; its period is simulation.dt_s, its tensions ropes.*"};
inline constexpr TableSpec kLoop{"loop", "ControlLoop (plc_loop); its period is simulation.dt_s"};
inline constexpr TableSpec kSession{"session",
                                    "TherapySession (plc_loop; its flags override these)"};
inline constexpr TableSpec kTransport{"transport"};
inline constexpr TableSpec kS7{
    "transport.s7", "S7 connection and data blocks (the stub stands in for the same PLC)"};
inline constexpr TableSpec kSimulation{"simulation"};
inline constexpr TableSpec kBilateral{"bilateral",
                                      "both legs on one gait clock; leg 0 left, leg 1 right"};

/// The top level: the file's version and description.
template <typename F>
void top_fields(F&& field) {
  field({.key = "format_version", .doc = "the file layout's version: 1", .required = true},
        kByCode);
  field({.key = "description", .doc = "free text, shown by the tools"}, kByCode);
}

/// [patient]; the sub-tables thigh, shank, left, right and end_of_range have their own.
template <FieldsOf<PatientScenario> P, typename F>
void patient_fields(P& p, F&& field) {
  field({.key = "height_m", .unit = "m", .note = "body height, 1.0-2.5 m", .required = true},
        p.height_m);
  field({.key = "mass_kg", .unit = "kg", .note = "body mass, 20-200 kg", .required = true},
        p.mass_kg);
  field({.key = "gravity_m_s2",
         .unit = "m/s^2",
         .doc = "gravitational acceleration",
         .plausible = within(1, 30, "m/s^2 (Earth: 9.81)")},
        p.gravity_m_s2);
  field({.key = "stiffness_nm_rad",
         .unit = "N m/rad",
         .note = "passive stiffness E (eq. 3)",
         .plausible = within(0, 500, "N m/rad of a human joint")},
        p.stiffness_nm_rad);
  field({.key = "neutral_angle_rad", .unit = "rad", .note = "rest angle of the stiffness"},
        p.neutral_angle_rad);
  field({.key = "damping_nms_rad",
         .unit = "N m s/rad",
         .note = "viscous damping V (eq. 3)",
         .plausible = within(0, 50, "N m s/rad of a human joint")},
        p.damping_nms_rad);
}

/// [patient.thigh] and [patient.shank]: overrides of one Winter segment.
template <FieldsOf<SegmentOverride> S, typename F>
void segment_fields(S& s, F&& field) {
  field({.key = "mass_kg", .unit = "kg", .doc = "segment mass", .domain = finite()}, s.mass_kg);
  field({.key = "length_m", .unit = "m", .doc = "segment length", .domain = finite()}, s.length_m);
  field({.key = "com_m", .unit = "m", .note = "from the proximal joint", .domain = finite()},
        s.com_m);
  field({.key = "inertia_com_kgm2", .unit = "kg m^2", .note = "about the COM", .domain = finite()},
        s.inertia_com_kgm2);
}

/// [patient.left] and [patient.right]: one leg of a bilateral patient.
template <FieldsOf<LegSideScenario> S, typename F>
void side_fields(S& s, F&& field) {
  field({.key = "height_m", .unit = "m", .doc = "this side's body height"}, s.height_m);
  field({.key = "mass_kg", .unit = "kg", .doc = "this side's body mass"}, s.mass_kg);
  field({.key = "stiffness_nm_rad", .unit = "N m/rad", .doc = "this leg's passive stiffness"},
        s.stiffness_nm_rad);
  field({.key = "damping_nms_rad", .unit = "N m s/rad", .doc = "this leg's viscous damping"},
        s.damping_nms_rad);
  field({.key = "disturbance_scale", .note = "x D(phase) on this leg", .domain = within(0, 10)},
        s.disturbance_scale);
}

/// [patient.end_of_range]: the end-of-range moments of model/leg_parameters.hpp.
template <FieldsOf<EndOfRangeParameters<double>> E, typename F>
void end_of_range_fields(E& e, F&& field) {
  field({.key = "enabled", .doc = "apply the end-of-range moments"}, e.enabled);
  field({.key = "lower_angle_rad", .unit = "rad", .doc = "where the lower moment starts"},
        e.lower_angle_rad);
  field({.key = "upper_angle_rad", .unit = "rad", .doc = "where the upper moment starts"},
        e.upper_angle_rad);
  field({.key = "lower_gain_nm", .unit = "N m", .doc = "lower moment's gain"}, e.lower_gain_nm);
  field({.key = "upper_gain_nm", .unit = "N m", .doc = "upper moment's gain"}, e.upper_gain_nm);
  field({.key = "lower_rate_per_rad", .unit = "1/rad", .doc = "lower moment's growth rate"},
        e.lower_rate_per_rad);
  field({.key = "upper_rate_per_rad", .unit = "1/rad", .doc = "upper moment's growth rate"},
        e.upper_rate_per_rad);
}

/// [trajectory]; [trajectory.hip] and [trajectory.knee] (a0_deg, a_deg, b_deg)
/// only with preset = "custom", read by code.
template <FieldsOf<TrajectoryScenario> T, typename F>
void trajectory_fields(T& t, F&& field) {
  field({.key = "preset",
         .note = "paper | custom",
         .doc = "the paper's gait, or [trajectory.hip] and [trajectory.knee] in degrees",
         .required = true},
        kByCode);
  field({.key = "omega_rad_s",
         .unit = "rad/s",
         .note = "fundamental frequency",
         .domain = positive()},
        t.omega_rad_s);
  field({.key = "speed_factor",
         .note = "x nominal, (0, loop.max_speed_factor]",
         .domain = FieldBound{.lo = 0, .hi = 10, .lo_open = true, .why = "x nominal gait speed"}},
        t.speed_factor);
}

/// [controller].
template <typename F>
void controller_fields(F&& field) {
  field({.key = "type",
         .note = "rlc | pd | computed_torque (scenario/controllers.hpp)",
         .doc = "the controller of a one-controller run (a name in scenario/controllers.hpp)",
         .required = true},
        kByCode);
}

/// [controller.rlc]: the RLC gains of eq. (19).
template <FieldsOf<RlcGains<double, 2>> G, typename F>
void rlc_fields(G& g, F&& field) {
  field(
      {.key = "preset", .doc = "tuned_default | paper_table2: the gains the keys below start from"},
      kByCode);
  field({.key = "lambda",
         .unit = "1/s",
         .note = "Lambda, 1/s",
         .plausible = within(0, 1000, "1/s, far above the gait's bandwidth")},
        g.lambda);
  field({.key = "kp",
         .unit = "N m/rad",
         .note = "K_p, N m/rad",
         .plausible = within(0, 1e4, "N m/rad, the stiffest drive")},
        g.kp);
  field({.key = "ks",
         .unit = "N m s/rad",
         .note = "K_s, N m s/rad",
         .plausible = within(0, 1e4, "N m s/rad, the stiffest drive")},
        g.ks);
  field({.key = "basis_size",
         .note = "N hat functions (eqs. 13-17)",
         .domain = at_most(kScenarioMaxBasisSize)},
        g.basis_size);
  field({.key = "theta",
         .note = "Theta_j (eq. 18)",
         .plausible = within(0, 1e4, "learning gain of eq. (18)")},
        g.theta);
  field({.key = "theta_per_function",
         .note = "empty: theta for every j",
         .shape = "an array of basis_size numbers (or empty: theta for every function)"},
        g.theta_per_function);
  field({.key = "k_max_nm",
         .unit = "N m",
         .note = "|k_j| bound, N m (inf: none)",
         .plausible = up_to_or_unbounded(1000, "N m, above any joint torque")},
        g.k_max_nm);
  field({.key = "smoothing_per_cycle", .note = "Q-filter on k, 0-1 (0: paper)"},
        g.smoothing_per_cycle);
  field({.key = "psi", .note = "psi (eq. 12)"}, g.psi);
  field({.key = "l_max", .note = "L bound (inf: none)"}, g.l_max);
  field({.key = "l_initial", .note = "L(0)"}, g.l_initial);
  field({.key = "dead_zone_rad_s", .unit = "rad/s", .note = "on |e_s| in eq. 12 (0: paper)"},
        g.dead_zone_rad_s);
  field({.key = "robust", .note = "sgn | boundary_layer"}, choice(g.robust, kRobustTermNames));
  field({.key = "boundary_layer_rad_s",
         .unit = "rad/s",
         .note = "epsilon of sat(e_s/epsilon)",
         .domain = positive()},
        g.boundary_layer_rad_s);
  field({.key = "guidance", .note = "in [0, 1]"}, g.guidance);
  field({.key = "tau_max_nm",
         .unit = "N m",
         .note = "torque limit, N m (inf: none)",
         .plausible = up_to_or_unbounded(1000, "N m, above any joint torque")},
        g.tau_max_nm);
  field({.key = "max_tracking_error_rad", .doc = kTrackingLimitMoved}, kMoved);
  field({.key = "max_dt_s",
         .unit = "s",
         .note = "longest accepted control period",
         .doc = "longest accepted control period, from simulation.dt_s to 0.1 s"},
        g.max_dt_s);
  field({.key = "freeze_learning_on_saturation", .doc = "anti-windup: no learning while saturated"},
        g.freeze_learning_on_saturation);
  field({.key = "learning_lead_s",
         .unit = "s",
         .note = "D-hat read this far ahead (0: paper)",
         .doc = "D-hat read this far ahead (0: paper; 0.7-1.2 x dt_s above a 5 ms period)"},
        g.learning_lead_s);
}

/// [controller.pd]: `gains` chooses; the other keys only with gains = "explicit".
template <typename F>
void pd_selector_fields(F&& field) {
  field({.key = "gains",
         .note = "matched (same linear feedback as the RLC) | explicit",
         .required = true},
        kByCode);
}
template <FieldsOf<PdGains<double, 2>> G, typename F>
void pd_fields(G& g, F&& field) {
  field({.key = "kp",
         .unit = "N m/rad",
         .note = "N m/rad",
         .plausible = within(0, 1e4, "N m/rad, the stiffest drive"),
         .required = true},
        g.kp);
  field({.key = "kd",
         .unit = "N m s/rad",
         .note = "N m s/rad",
         .plausible = within(0, 1e4, "N m s/rad, the stiffest drive"),
         .required = true},
        g.kd);
  field({.key = "tau_max_nm", .unit = "N m", .doc = "torque limit (inf: none)"}, g.tau_max_nm);
  field({.key = "max_tracking_error_rad", .doc = kTrackingLimitMoved}, kMoved);
  field({.key = "max_dt_s", .unit = "s", .doc = "longest accepted control period"}, g.max_dt_s);
}

/// [disturbance]: `type` chooses [disturbance.step] or [disturbance.smooth].
template <typename F>
void disturbance_fields(F&& field) {
  field({.key = "type", .note = "none | step | smooth", .required = true}, kByCode);
}
template <FieldsOf<PeriodicStepDisturbance<double>::Parameters> S, typename F>
void step_fields(S& s, F&& field) {
  field({.key = "amplitude_nm",
         .unit = "N m",
         .doc = "D while the phase is in the step",
         .plausible = joint_load()},
        s.amplitude_nm);
  field({.key = "duty_fraction", .doc = "the step's share of the cycle, [0, 1]"}, s.duty_fraction);
  field({.key = "start_phase", .doc = "where the step begins, [0, 1)"}, s.start_phase);
}
template <FieldsOf<DisturbanceScenario::Smooth::Parameters> S, typename F>
void smooth_fields(S& s, F&& field) {
  field({.key = "offset_nm",
         .unit = "N m",
         .doc = "constant term per joint",
         .plausible = joint_load(),
         .required = true},
        s.offset_nm);
  field({.key = "cos_nm", .unit = "N m", .note = "[[hip...], [knee...]]", .required = true},
        kByCode);
  field({.key = "sin_nm", .unit = "N m", .note = "[[hip...], [knee...]]", .required = true},
        kByCode);
}
template <FieldsOf<MeasurementNoise<double>::Parameters> N, typename F>
void noise_fields(N& n, F&& field) {
  field({.key = "position_sigma_rad",
         .unit = "rad",
         .doc = "sigma of the angle noise",
         .plausible = within(0, 0.5, "rad, a broken sensor above")},
        n.position_sigma_rad);
  field({.key = "velocity_sigma_rad_s",
         .unit = "rad/s",
         .doc = "sigma of the velocity noise",
         .plausible = within(0, 10, "rad/s, a broken sensor above")},
        n.velocity_sigma_rad_s);
  field({.key = "seed", .doc = "of the noise generator, < 2^63"}, n.seed);
}

/// [ropes]: `geometry` chooses the default layout (hip_height_m and the frame)
/// or six [[ropes.rope]]; the tensions take one number or six.
template <typename F>
void ropes_selector_fields(F&& field) {
  field({.key = "geometry", .note = "default (scaled to the patient) | explicit", .required = true},
        kByCode);
  field({.key = "hip_height_m",
         .unit = "m",
         .note = "above the floor",
         .doc = "default layout: the hip above the floor (left out: 0.530 x patient height)"},
        kByCode);
}
template <FieldsOf<FrameDimensions<double>> D, typename F>
void frame_fields(D& d, F&& field) {
  const FieldBound room = within(0, 10, "m, a frame fits in a room");
  field({.key = "frame_length_m",
         .unit = "m",
         .doc = "default layout: front-rear",
         .plausible = room},
        d.length_m);
  field({.key = "frame_width_m",
         .unit = "m",
         .doc = "default layout: lateral",
         .domain = positive(),
         .plausible = room},
        d.width_m);
  field({.key = "frame_height_m", .unit = "m", .doc = "default layout: height", .plausible = room},
        d.height_m);
}
template <FieldsOf<RopesScenario> R, typename F>
void ropes_fields(R& r, F&& field) {
  field({.key = "min_rope_length_m", .unit = "m", .doc = "shortest rope the geometry accepts"},
        r.min_rope_length_m);
  field({.key = "tension_min_n", .unit = "N", .note = "N, one number or 6"},
        one_or_each(r.tension.min_n));
  field({.key = "tension_max_n",
         .unit = "N",
         .note = "N, one number or 6",
         .plausible = within(0, 1e4, "N, above any rope drive")},
        one_or_each(r.tension.max_n));
  field({.key = "tension_ref_n",
         .unit = "N",
         .note = "N, reference tension T_ref (paper: (min + max)/2)"},
        kByCode);
  field({.key = "rope", .doc = "six [[ropes.rope]] tables, only with geometry = \"explicit\""},
        kByCode);
}
/// One [[ropes.rope]].
template <FieldsOf<RopeAttachment<double>> A, typename F>
void rope_fields(A& a, F&& field) {
  field({.key = "anchor_m",
         .unit = "m",
         .note = "[x, y], hip frame",
         .required = true,
         .shape = "2 numbers [x, y] in m, hip frame"},
        a.anchor_m);
  field({.key = "segment", .doc = "thigh | shank", .required = true},
        choice(a.segment, kLegSegmentNames));
  field({.key = "along_m",
         .unit = "m",
         .doc = "m from the proximal joint along the segment",
         .required = true},
        a.along_m);
  field({.key = "across_m",
         .unit = "m",
         .doc = "m across the segment, positive forward",
         .required = true},
        a.across_m);
}

/// [safety]: the SafetySupervisor's limits.
template <FieldsOf<SafetyScenario> S, typename F>
void safety_fields(S& s, F&& field) {
  field({.key = "position_lower_rad", .unit = "rad", .note = "range of motion"},
        s.position_limits.lower_rad);
  field({.key = "position_upper_rad", .unit = "rad", .doc = "range of motion, upper"},
        s.position_limits.upper_rad);
  field({.key = "position_margin_rad", .unit = "rad", .note = "on measured angles"},
        s.position_margin_rad);
  field({.key = "trajectory_tolerance_rad", .unit = "rad", .note = "on the desired gait"},
        s.trajectory_tolerance_rad);
  field({.key = "max_velocity_rad_s",
         .unit = "rad/s",
         .doc = "joint speed limit",
         .plausible = within(0, 50, "rad/s of a human joint")},
        s.max_velocity_rad_s);
  field({.key = "max_position_jump_rad", .unit = "rad", .note = "sensor spike"},
        s.max_position_jump_rad);
  field({.key = "max_tracking_error_rad", .unit = "rad", .doc = "tracking-error limit per joint"},
        s.max_tracking_error_rad);
  field({.key = "max_torque_nm",
         .unit = "N m",
         .doc = "joint torque limit (inf: none)",
         .plausible = up_to_or_unbounded(1000, "N m, above any joint torque")},
        s.max_torque_nm);
  field({.key = "max_stale_s",
         .unit = "s",
         .note = "bridged feedback gaps (s)",
         .domain = within(0, 60)},
        s.max_stale_s);
  field({.key = "max_stale_periods",
         .doc = "moved to safety.max_stale_s (seconds, not periods: the window keeps its time "
                "when simulation.dt_s changes; 2 periods at 1 ms = 0.002)"},
        kMoved);
  field({.key = "hold_last_command_s", .unit = "s", .note = "missed echo: repeat the last command"},
        s.hold_last_command_s);
  field({.key = "rope_force_tolerance_n", .unit = "N", .note = "measured vs commanded rope force"},
        s.rope_force_tolerance_n);
  field({.key = "rope_force_time_s", .unit = "s", .note = "for longer than this: fault"},
        s.rope_force_time_s);
  field({.key = "max_write_failure_s",
         .unit = "s",
         .note = "bridged failed writes (s)",
         .domain = within(0, 60)},
        s.max_write_failure_s);
  field({.key = "max_write_failures",
         .doc = "moved to safety.max_write_failure_s (seconds, not a count: the window keeps "
                "its time when simulation.dt_s changes; 2 failures at 1 ms = 0.002)"},
        kMoved);
  field({.key = "max_infeasible_periods", .doc = "infeasible tension periods in a row tolerated"},
        s.max_infeasible_periods);
  field({.key = "check_plc_status", .doc = "fault on the PLC's status and fault bits"},
        s.check_plc_status);
}

/// [loop]: the ControlLoop's settings.
template <FieldsOf<LoopScenario> L, typename F>
void loop_fields(L& l, F&& field) {
  field({.key = "max_speed_factor",
         .note = "highest gait speed x nominal",
         .plausible = within(0, 10, "x nominal gait speed")},
        l.max_speed_factor);
  field(
      {.key = "max_speed_change_per_s", .unit = "1/s", .note = "set_target_speed rate limit, 1/s"},
      l.max_speed_change_per_s);
  field({.key = "io_timeout_us",
         .unit = "us",
         .note = "transport call deadline",
         .domain = FieldBound{.lo = 0, .hi = 60e6, .lo_open = true, .why = "us, at most 60 s"}},
        l.io_timeout_us);
  field({.key = "max_sequence_lag", .note = "periods of PLC echo lag"}, l.max_sequence_lag);
  field({.key = "command_watchdog_ms",
         .unit = "ms",
         .note = "the PLC's watchdog time, written with every command",
         .domain = within(1, 1000)},
        l.command_watchdog_ms);
  field({.key = "safe_on_infeasible", .note = "infeasible torque -> safe output"},
        l.safe_on_infeasible);
  field({.key = "prediction_horizon_s",
         .unit = "s",
         .note = "state predicted over the link's delay (0: none)",
         .domain = within(0, 0.1)},
        l.prediction_horizon_s);
  field({.key = "plc_cycle_s",
         .unit = "s",
         .note = "unit of the PLC's cycle counter",
         .domain = positive()},
        l.plc_cycle_s);
  field({.key = "timed_commands",
         .note = "commands name their PLC cycle (apply_at_cycle)",
         .doc = "commands name their PLC cycle (apply_at_cycle); needs prediction_horizon_s > 0"},
        l.timed_commands);
}

/// [session]: the TherapySession's settings (SessionConfig checks them).
template <FieldsOf<SessionScenario> S, typename F>
void session_fields(S& s, F&& field) {
  field({.key = "ramp_s", .unit = "s", .note = "soft start / soft stop, s"}, s.ramp_s);
  field({.key = "guidance", .note = "on the gait, 0..1 (changes are ramped)"}, s.guidance);
  field({.key = "max_late_s",
         .unit = "s",
         .note = "late periods in a row tolerated (s; 0 or >= dt_s)"},
        s.max_late_s);
  field({.key = "late_fraction", .note = "late: started this x dt after its deadline"},
        s.late_fraction);
  field({.key = "io_periods", .note = "write within this x dt, read within half"}, s.io_periods);
}

/// [transport]: `kind` chooses the stub or the PLC.
template <typename F>
void transport_fields(F&& field) {
  field({.key = "kind", .note = "stub | plc", .required = true}, kByCode);
}

/// [transport.s7]: the S7 connection and data blocks (host: required for a PLC).
template <FieldsOf<S7TransportConfig> T, typename F>
void s7_fields(T& t, F&& field) {
  auto& c = t.client;
  field({.key = "host", .doc = "IPv4 address or host name of the PLC"}, kByCode);
  field({.key = "port", .doc = "ISO-on-TCP port", .domain = within(1, 65535)}, c.port);
  field({.key = "rack", .domain = within(0, 7)}, c.rack);
  field({.key = "slot", .domain = within(0, 31)}, c.slot);
  field({.key = "connection_type", .note = "pg | op | basic"},
        choice(c.connection_type, kConnectionTypeNames));
  field({.key = "local_tsap", .doc = "calling TSAP"}, c.local_tsap);
  field({.key = "requested_pdu",
         .doc = "PDU length asked for",
         .domain = within(s7::kMinPduLength, 8192)},
        c.requested_pdu);
  field({.key = "connect_timeout_ms", .unit = "ms", .domain = positive()}, c.connect_timeout);
  field({.key = "stale_reply_timeout_ms",
         .unit = "ms",
         .doc = "wait for a timed-out job's reply",
         .domain = positive()},
        c.stale_reply_timeout);
  field({.key = "auto_reconnect", .doc = "reconnect on the next call after the link dropped"},
        c.auto_reconnect);
  field({.key = "reconnect_interval_ms",
         .unit = "ms",
         .doc = "between automatic reconnects",
         .domain = non_negative()},
        c.reconnect_interval);
  const FieldBound numbered = at_least(1, "S7 data blocks are numbered from 1");
  field({.key = "command_db", .doc = "DB of the command block", .domain = numbered}, t.command_db);
  field({.key = "command_offset", .doc = "byte offset in it (even)"}, t.command_offset);
  field({.key = "feedback_db", .doc = "DB of the feedback block", .domain = numbered},
        t.feedback_db);
  field({.key = "feedback_offset", .doc = "byte offset in it (even)"}, t.feedback_offset);
}

/// [simulation].
template <FieldsOf<SimulationScenario> S, typename F>
void simulation_fields(S& s, F&& field) {
  field({.key = "cycles",
         .note = "gait cycles",
         .domain = at_least(1),
         .plausible = within(1, 100000, "about 3.5 days of gait at most")},
        s.cycles);
  field({.key = "dt_s",
         .unit = "s",
         .note = "control period = RK4 step",
         .domain = positive(),
         .plausible = within(1e-5, 0.1, "a control period between 10 us and 0.1 s")},
        s.dt_s);
  field({.key = "output_dir", .doc = "folder of the run's files"}, s.output_dir);
}

/// [bilateral]: only with [patient.left] and [patient.right].
template <FieldsOf<BilateralScenario> B, typename F>
void bilateral_fields(B& b, F&& field) {
  field({.key = "right_phase_offset",
         .unit = "cycles",
         .note = "right phase - left phase, cycles, [0, 1)",
         .domain = FieldBound{.lo = 0, .hi = 1, .hi_open = true}},
        b.right_phase_offset);
}

}  // namespace scenario_fields

namespace detail {

template <typename T>
struct is_std_optional : std::false_type {};
template <typename T>
struct is_std_optional<std::optional<T>> : std::true_type {};
template <typename T>
struct is_chrono_duration : std::false_type {};
template <typename R, typename P>
struct is_chrono_duration<std::chrono::duration<R, P>> : std::true_type {};

/// Throws ConfigError "<path> = <v>: <requirement>" unless every value of `v` admits `b`.
template <typename T>
void check_bound(const std::string& path, const FieldBound& b, const T& v) {
  using V = std::remove_cvref_t<T>;
  if constexpr (std::is_arithmetic_v<V> && !std::is_same_v<V, bool>) {
    const double x = static_cast<double>(v);
    if (b.admits(x)) return;
    const bool unbounded = b.inf_unbounded && x == FieldBound::kInf;
    detail::throw_config_error(
        path, v, std::isfinite(x) || unbounded ? b.requirement() : "must be a finite number");
  } else if constexpr (is_std_optional<V>::value) {
    if (v) check_bound(path, b, *v);
  } else if constexpr (is_chrono_duration<V>::value) {
    check_bound(path, b, v.count());
  } else if constexpr (std::is_base_of_v<Eigen::EigenBase<V>, V>) {
    for (Eigen::Index i = 0; i < v.size(); ++i) check_bound(indexed(path, i), b, v[i]);
  } else if constexpr (requires { v.value; }) {  // OneOrEach
    check_bound(path, b, v.value);
  }
}

}  // namespace detail

/// Which bound of the fields check_fields applies.
enum class FieldCheck : std::uint8_t { kDomain, kPlausible };

/// Checks every field that `walk` lists against its domain or plausible
/// bound; throws ConfigError naming "<table>.<key>[i]".
template <typename Walk>
void check_fields(std::string_view table, FieldCheck which, Walk&& walk) {
  walk([&](const FieldSpec& f, const auto& member) {
    const auto& bound = which == FieldCheck::kDomain ? f.domain : f.plausible;
    if (bound) detail::check_bound(std::string(table) + "." + std::string(f.key), *bound, member);
  });
}

/// The keys of a table, in order (the reader's allowed list), then `extra`
/// (its sub-tables).
template <typename Walk>
std::vector<std::string_view> field_keys(Walk&& walk,
                                         std::initializer_list<std::string_view> extra = {}) {
  std::vector<std::string_view> keys;
  walk([&](const FieldSpec& f, auto&&) { keys.push_back(f.key); });
  keys.insert(keys.end(), extra.begin(), extra.end());
  return keys;
}

}  // namespace rlc
