// Scenario files in TOML (toml++): parse_scenario / load_scenario read and
// validate one, to_toml writes one. The only header of the library that
// includes <toml++/toml.h>; link tomlplusplus::tomlplusplus (Debian:
// libtomlplusplus-dev) where it is used.
//
// Reading is strict and all-or-nothing: the file is parsed into a fresh
// Scenario, every key is checked (unknown key anywhere, wrong type, missing
// required value, bad choice, nan), then Scenario::validate() runs every
// library check; the first failure throws ScenarioError naming the file,
// line:column, the key path and the reason, and nothing is returned. Keys that
// a file leaves out take the built-in default's value (Scenario::builtin_default).
//
// Required: `format_version = 1`, [patient] with height_m and mass_kg; in a
// section that is present, its selector (trajectory.preset, controller.type,
// controller.pd.gains, disturbance.type, ropes.geometry, transport.kind); the
// values a selected variant cannot do without (custom coefficients, smooth
// coefficients, six explicit ropes, the PLC host). Tables and keys of a variant
// that is not selected are refused rather than silently ignored. A float key
// accepts an integer (70 for 70.0); an integer key refuses a float. `inf` is
// accepted only where the library allows an unbounded value (k_max_nm, l_max,
// tau_max_nm, max_tracking_error_rad); `nan` never.
//
// Writing (to_toml) gives the resolved scenario with every value explicit and
// each double in its shortest form that reads back bit-exactly
// (std::to_chars), so parse_scenario(to_toml(s)) reproduces s exactly.
#pragma once

#include "rlc/scenario/scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

static_assert(TOML_EXCEPTIONS, "rlc/scenario/toml.hpp needs toml++ built with exceptions");

namespace rlc {

/// A scenario file was refused. what() reads
/// "<source>:<line>:<column>: <key.path>[ = <value>]: <reason>" (line and
/// column omitted when unknown, e.g. an unreadable file).
class ScenarioError : public ConfigError {
 public:
  ScenarioError(std::string source, int line, int column, std::string key_path, std::string reason,
                std::string value = {})
      : ConfigError(format(source, line, column, key_path, reason, value)),
        source_(std::move(source)),
        line_(line),
        column_(column),
        key_path_(std::move(key_path)),
        reason_(std::move(reason)),
        value_(std::move(value)) {}

  const std::string& source() const noexcept { return source_; }
  int line() const noexcept { return line_; }      ///< 1-based; 0 when unknown
  int column() const noexcept { return column_; }  ///< 1-based; 0 when unknown
  const std::string& key_path() const noexcept { return key_path_; }
  const std::string& reason() const noexcept { return reason_; }
  const std::string& value() const noexcept { return value_; }  ///< offending value, if any

 private:
  static std::string format(const std::string& source, int line, int column,
                            const std::string& key_path, const std::string& reason,
                            const std::string& value) {
    std::string m = source;
    if (line > 0)
      m.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
    m.append(": ");
    if (!key_path.empty()) {
      m.append(key_path);
      if (!value.empty()) m.append(" = ").append(value);
      m.append(": ");
    }
    return m.append(reason);
  }

  std::string source_;
  int line_, column_;
  std::string key_path_, reason_, value_;
};

namespace detail::scenario_toml {

struct Position {
  int line{0}, column{0};
};

inline Position position_of(const toml::source_region& r) {
  return {static_cast<int>(r.begin.line), static_cast<int>(r.begin.column)};
}

inline std::string join(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : std::string(parent).append(".").append(key);
}

inline std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// Source name, and where each key path was found (for errors raised after
/// reading, by Scenario::validate()).
class Context {
 public:
  explicit Context(std::string source) : source_(std::move(source)) {}

  const std::string& source() const noexcept { return source_; }
  void record(const std::string& path, Position p) { where_.emplace(path, p); }

  /// Position of `path`, else of its nearest recorded ancestor
  /// ("a.b[2].c" → "a.b[2]" → "a.b" → "a"), else unknown.
  Position locate(std::string path) const {
    while (!path.empty()) {
      const auto it = where_.find(path);
      if (it != where_.end()) return it->second;
      const std::size_t cut = path.find_last_of(".[(");
      if (cut == std::string::npos) break;
      path.resize(cut);
    }
    return {};
  }

  [[noreturn]] void fail(const std::string& path, Position p, const std::string& reason,
                         const std::string& value = {}) const {
    throw ScenarioError(source_, p.line, p.column, path, reason, value);
  }

 private:
  std::string source_;
  std::map<std::string, Position> where_;
};

/// Double from a number node: floats as they are (nan refused), integers when
/// exactly representable.
inline double to_double(const Context& ctx, const std::string& path, const toml::node& n) {
  if (const auto* f = n.as_floating_point()) {
    const double v = f->get();
    if (std::isnan(v)) ctx.fail(path, position_of(n.source()), "nan is not a valid value here");
    return v;
  }
  if (const auto* i = n.as_integer()) {
    const std::int64_t v = i->get();
    constexpr std::int64_t kExact = std::int64_t{1} << 53;
    if (v > kExact || v < -kExact)
      ctx.fail(path, position_of(n.source()), "integer too large to be exact as a number");
    return static_cast<double>(v);
  }
  ctx.fail(path, position_of(n.source()), "expected a number, got " + type_name(n));
}

/// One TOML table with the keys it may hold. Unknown keys are refused when
/// the reader is made, so a typo is reported before a value it hides.
class Table {
 public:
  Table(Context& ctx, const toml::table& t, std::string path,
        std::initializer_list<std::string_view> allowed)
      : ctx_(&ctx), t_(&t), path_(std::move(path)), allowed_(allowed) {
    if (!path_.empty()) ctx_->record(path_, position_of(t.source()));
    for (const auto& [key, node] : t) {
      (void)node;
      const std::string_view k = key.str();
      if (std::find(allowed_.begin(), allowed_.end(), k) != allowed_.end()) continue;
      std::string reason = "unknown key";
      std::string_view best;
      std::size_t best_d = 3;
      for (const auto a : allowed_) {
        const std::size_t d = edit_distance(k, a);
        if (d < best_d) best_d = d, best = a;
      }
      if (!best.empty()) reason.append(" (did you mean '").append(best).append("'?)");
      reason.append("; allowed in ").append(path_.empty() ? "the top level" : "[" + path_ + "]");
      reason.append(": ");
      for (std::size_t i = 0; i < allowed_.size(); ++i)
        reason.append(i ? ", " : "").append(allowed_[i]);
      ctx_->fail(join(path_, k), position_of(key.source()), reason);
    }
  }

  const std::string& path() const noexcept { return path_; }
  Position position() const { return position_of(t_->source()); }
  std::string key_path(std::string_view key) const { return join(path_, key); }
  Context& context() const noexcept { return *ctx_; }

  /// The node under `key` (nullptr when absent); records its position.
  const toml::node* get(std::string_view key) const {
    if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end())
      throw std::logic_error("rlc scenario reader: key '" + std::string(key) +
                             "' missing from the allowed list of [" + path_ + "]");
    const toml::node* n = t_->get(key);
    if (n) ctx_->record(key_path(key), position_of(n->source()));
    return n;
  }
  bool has(std::string_view key) const { return get(key) != nullptr; }

  [[noreturn]] void missing(std::string_view key, const std::string& what) const {
    ctx_->fail(key_path(key), position(), "missing required value (" + what + ")");
  }
  [[noreturn]] void fail(std::string_view key, const toml::node& n,
                         const std::string& reason) const {
    ctx_->fail(key_path(key), position_of(n.source()), reason);
  }
  /// Refuses `key` when present (a key of a variant that is not selected).
  void forbid(std::string_view key, const std::string& reason) const {
    if (const auto* n = get(key)) fail(key, *n, reason);
  }

  bool number(std::string_view key, double& out) const {
    const auto* n = get(key);
    if (!n) return false;
    out = to_double(*ctx_, key_path(key), *n);
    return true;
  }
  void number_required(std::string_view key, double& out, const std::string& what) const {
    if (!number(key, out)) missing(key, what);
  }
  bool number(std::string_view key, std::optional<double>& out) const {
    double v = 0;
    if (!number(key, v)) return false;
    out = v;
    return true;
  }

  template <typename Int>
  bool integer(std::string_view key, Int& out, std::int64_t lo, std::int64_t hi) const {
    const auto* n = get(key);
    if (!n) return false;
    const auto* i = n->as_integer();
    if (!i) fail(key, *n, "expected an integer, got " + type_name(*n));
    const std::int64_t v = i->get();
    if (v < lo || v > hi)
      fail(key, *n,
           "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               std::to_string(v));
    out = static_cast<Int>(v);
    return true;
  }
  template <typename Int>
  bool integer(std::string_view key, Int& out) const {
    static_assert(std::cmp_less_equal(std::numeric_limits<Int>::max(),
                                      std::numeric_limits<std::int64_t>::max()));
    return integer(key, out, std::int64_t{std::numeric_limits<Int>::min()},
                   std::int64_t{std::numeric_limits<Int>::max()});
  }

  bool boolean(std::string_view key, bool& out) const {
    const auto* n = get(key);
    if (!n) return false;
    const auto* b = n->as_boolean();
    if (!b) fail(key, *n, "expected true or false, got " + type_name(*n));
    out = b->get();
    return true;
  }

  bool text(std::string_view key, std::string& out) const {
    const auto* n = get(key);
    if (!n) return false;
    const auto* s = n->as_string();
    if (!s) fail(key, *n, "expected a string, got " + type_name(*n));
    out = s->get();
    return true;
  }

  template <typename E>
  bool choice(std::string_view key, E& out,
              std::initializer_list<std::pair<std::string_view, E>> options) const {
    const auto* n = get(key);
    if (!n) return false;
    std::string list;
    for (const auto& o : options) list.append(list.empty() ? "" : " | ").append(o.first);
    const auto* s = n->as_string();
    if (!s) fail(key, *n, "expected a string (" + list + "), got " + type_name(*n));
    for (const auto& o : options)
      if (s->get() == o.first) {
        out = o.second;
        return true;
      }
    fail(key, *n, "unknown value \"" + s->get() + "\" (expected " + list + ")");
  }
  template <typename E>
  void choice_required(std::string_view key, E& out,
                       std::initializer_list<std::pair<std::string_view, E>> options) const {
    if (choice(key, out, options)) return;
    std::string list;
    for (const auto& o : options) list.append(list.empty() ? "" : " | ").append(o.first);
    missing(key, list);
  }

  /// An array of numbers; size in [min_size, max_size].
  bool numbers(std::string_view key, std::vector<double>& out, std::size_t min_size,
               std::size_t max_size, const std::string& shape) const {
    const auto* n = get(key);
    if (!n) return false;
    out = numbers_of(key_path(key), *n, min_size, max_size, shape);
    return true;
  }

  std::vector<double> numbers_of(const std::string& path, const toml::node& n, std::size_t min_size,
                                 std::size_t max_size, const std::string& shape) const {
    const auto* a = n.as_array();
    if (!a)
      ctx_->fail(path, position_of(n.source()), "expected " + shape + ", got " + type_name(n));
    if (a->size() < min_size || a->size() > max_size)
      ctx_->fail(path, position_of(n.source()),
                 "expected " + shape + ", got " + std::to_string(a->size()) + " element" +
                     (a->size() == 1 ? "" : "s"));
    std::vector<double> v;
    v.reserve(a->size());
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string p = detail::indexed(path, static_cast<long long>(i));
      ctx_->record(p, position_of((*a)[i].source()));
      v.push_back(to_double(*ctx_, p, (*a)[i]));
    }
    return v;
  }

  /// Exactly N numbers into an Eigen vector.
  template <int N>
  bool vector(std::string_view key, Eigen::Matrix<double, N, 1>& out,
              const std::string& shape) const {
    std::vector<double> v;
    if (!numbers(key, v, N, N, shape)) return false;
    for (int i = 0; i < N; ++i) out[i] = v[static_cast<std::size_t>(i)];
    return true;
  }
  template <int N>
  void vector_required(std::string_view key, Eigen::Matrix<double, N, 1>& out,
                       const std::string& shape) const {
    if (!vector(key, out, shape)) missing(key, shape);
  }

  /// A sub-table (nullopt when absent); refuses a non-table value.
  std::optional<Table> table(std::string_view key,
                             std::initializer_list<std::string_view> allowed) const {
    const auto* n = get(key);
    if (!n) return std::nullopt;
    const auto* t = n->as_table();
    if (!t) fail(key, *n, "expected a table, got " + type_name(*n));
    return Table(*ctx_, *t, key_path(key), allowed);
  }

 private:
  Context* ctx_;
  const toml::table* t_;
  std::string path_;
  std::vector<std::string_view> allowed_;
};

inline const std::string kJoints = "2 numbers [hip, knee]";

inline void read_segment(const Table& t, SegmentOverride& s) {
  t.number("mass_kg", s.mass_kg);
  t.number("length_m", s.length_m);
  t.number("com_m", s.com_m);
  t.number("inertia_com_kgm2", s.inertia_com_kgm2);
}

inline void read_patient(const Table& root, Scenario& s) {
  const auto p = root.table(
      "patient", {"height_m", "mass_kg", "gravity_m_s2", "stiffness_nm_rad", "neutral_angle_rad",
                  "damping_nms_rad", "thigh", "shank", "end_of_range"});
  if (!p) root.missing("patient", "a [patient] table with height_m and mass_kg");
  auto& d = s.patient;
  p->number_required("height_m", d.height_m, "body height in m, 1.0-2.5");
  p->number_required("mass_kg", d.mass_kg, "body mass in kg, 20-200");
  p->number("gravity_m_s2", d.gravity_m_s2);
  p->vector("stiffness_nm_rad", d.stiffness_nm_rad, kJoints);
  p->vector("neutral_angle_rad", d.neutral_angle_rad, kJoints);
  p->vector("damping_nms_rad", d.damping_nms_rad, kJoints);
  for (const auto& [name, seg] : {std::pair{"thigh", &d.thigh}, std::pair{"shank", &d.shank}})
    if (const auto t = p->table(name, {"mass_kg", "length_m", "com_m", "inertia_com_kgm2"}))
      read_segment(*t, *seg);
  if (const auto e = p->table("end_of_range",
                              {"enabled", "lower_angle_rad", "upper_angle_rad", "lower_gain_nm",
                               "upper_gain_nm", "lower_rate_per_rad", "upper_rate_per_rad"})) {
    auto& r = d.end_of_range;
    e->boolean("enabled", r.enabled);
    e->vector("lower_angle_rad", r.lower_angle_rad, kJoints);
    e->vector("upper_angle_rad", r.upper_angle_rad, kJoints);
    e->vector("lower_gain_nm", r.lower_gain_nm, kJoints);
    e->vector("upper_gain_nm", r.upper_gain_nm, kJoints);
    e->vector("lower_rate_per_rad", r.lower_rate_per_rad, kJoints);
    e->vector("upper_rate_per_rad", r.upper_rate_per_rad, kJoints);
  }
}

inline void read_trajectory(const Table& root, Scenario& s) {
  const auto t = root.table("trajectory", {"preset", "omega_rad_s", "speed_factor", "hip", "knee"});
  if (!t) return;
  auto& d = s.trajectory;
  t->choice_required(
      "preset", d.source,
      {{"paper", TrajectorySource::kPaper}, {"custom", TrajectorySource::kCoefficients}});
  t->number("omega_rad_s", d.omega_rad_s);
  t->number("speed_factor", d.speed_factor);
  const std::string harmonics =
      "up to " + std::to_string(kScenarioHarmonics) + " numbers (degrees)";
  for (const auto& [name, series] :
       {std::pair{"hip", &d.hip_deg}, std::pair{"knee", &d.knee_deg}}) {
    if (d.source == TrajectorySource::kPaper) {
      t->forbid(name, "only allowed with preset = \"custom\"");
      continue;
    }
    const auto j = t->table(name, {"a0_deg", "a_deg", "b_deg"});
    if (!j) t->missing(name, std::string("[trajectory.") + name + "] with a0_deg, a_deg, b_deg");
    FourierSeries<double, kScenarioHarmonics> f{};
    j->number_required("a0_deg", f.a0, "constant term in degrees");
    std::vector<double> a, b;
    if (!j->numbers("a_deg", a, 0, kScenarioHarmonics, harmonics)) j->missing("a_deg", harmonics);
    if (!j->numbers("b_deg", b, 0, kScenarioHarmonics, harmonics)) j->missing("b_deg", harmonics);
    std::copy(a.begin(), a.end(), f.a.begin());
    std::copy(b.begin(), b.end(), f.b.begin());
    *series = f;
  }
}

inline void read_controller(const Table& root, Scenario& s) {
  const auto c = root.table("controller", {"type", "rlc", "pd"});
  if (!c) return;
  auto& d = s.controller;
  c->choice_required("type", d.type, {{"rlc", ControllerType::kRlc}, {"pd", ControllerType::kPd}});
  if (const auto r = c->table("rlc", {"preset",
                                      "lambda",
                                      "kp",
                                      "ks",
                                      "basis_size",
                                      "theta",
                                      "theta_per_function",
                                      "k_max_nm",
                                      "smoothing_per_cycle",
                                      "psi",
                                      "l_max",
                                      "l_initial",
                                      "dead_zone_rad_s",
                                      "robust",
                                      "boundary_layer_rad_s",
                                      "guidance",
                                      "tau_max_nm",
                                      "max_tracking_error_rad",
                                      "max_dt_s",
                                      "freeze_learning_on_saturation"})) {
    enum class Base { kTuned, kPaper } base = Base::kTuned;
    r->choice("preset", base, {{"tuned_default", Base::kTuned}, {"paper_table2", Base::kPaper}});
    RlcGains<double, 2> g = base == Base::kPaper ? presets::paper_table2<double, 2>()
                                                 : presets::tuned_default<double>();
    r->vector("lambda", g.lambda, kJoints);
    r->vector("kp", g.kp, kJoints);
    r->vector("ks", g.ks, kJoints);
    r->integer("basis_size", g.basis_size);
    r->number("theta", g.theta);
    r->numbers("theta_per_function", g.theta_per_function, 0, kScenarioMaxBasisSize,
               "an array of basis_size numbers (or empty: theta for every function)");
    r->vector("k_max_nm", g.k_max_nm, kJoints);
    r->number("smoothing_per_cycle", g.smoothing_per_cycle);
    r->number("psi", g.psi);
    r->vector("l_max", g.l_max, "4 numbers");
    r->vector("l_initial", g.l_initial, "4 numbers");
    r->number("dead_zone_rad_s", g.dead_zone_rad_s);
    r->choice("robust", g.robust,
              {{"sgn", RobustTerm::kSign}, {"boundary_layer", RobustTerm::kBoundaryLayer}});
    r->number("boundary_layer_rad_s", g.boundary_layer_rad_s);
    r->number("guidance", g.guidance);
    r->vector("tau_max_nm", g.tau_max_nm, kJoints);
    r->number("max_tracking_error_rad", g.max_tracking_error_rad);
    r->number("max_dt_s", g.max_dt_s);
    r->boolean("freeze_learning_on_saturation", g.freeze_learning_on_saturation);
    d.rlc = g;
  }
  if (const auto p = c->table(
          "pd", {"gains", "kp", "kd", "tau_max_nm", "max_tracking_error_rad", "max_dt_s"})) {
    p->choice_required(
        "gains", d.pd_source,
        {{"matched", PdGainSource::kMatched}, {"explicit", PdGainSource::kExplicit}});
    if (d.pd_source == PdGainSource::kMatched) {
      for (const auto key : {"kp", "kd", "tau_max_nm", "max_tracking_error_rad", "max_dt_s"})
        p->forbid(key,
                  "only allowed with gains = \"explicit\" (matched gains follow controller.rlc)");
    } else {
      PdGains<double, 2> g{};
      p->vector_required("kp", g.kp, kJoints);
      p->vector_required("kd", g.kd, kJoints);
      p->vector("tau_max_nm", g.tau_max_nm, kJoints);
      p->number("max_tracking_error_rad", g.max_tracking_error_rad);
      p->number("max_dt_s", g.max_dt_s);
      d.pd = g;
    }
  }
}

inline void read_harmonic_rows(const Table& t, std::string_view key,
                               DisturbanceScenario::Smooth::Coefficients& out) {
  const std::string shape = "[[hip...], [knee...]] with up to " +
                            std::to_string(kScenarioHarmonics) + " numbers per joint";
  const auto* n = t.get(key);
  if (!n) t.missing(key, shape);
  const auto* a = n->as_array();
  if (!a || a->size() != 2)
    t.fail(
        key, *n,
        "expected " + shape + ", got " + (a ? std::to_string(a->size()) + " rows" : type_name(*n)));
  out.setZero();
  for (int i = 0; i < 2; ++i) {
    const auto row = t.numbers_of(detail::indexed(t.key_path(key), i),
                                  (*a)[static_cast<std::size_t>(i)], 0, kScenarioHarmonics, shape);
    for (std::size_t k = 0; k < row.size(); ++k) out(i, static_cast<Eigen::Index>(k)) = row[k];
  }
}

inline void read_disturbance(const Table& root, Scenario& s) {
  const auto t = root.table("disturbance", {"type", "step", "smooth", "noise"});
  if (!t) return;
  auto& d = s.disturbance;
  t->choice_required("type", d.type,
                     {{"none", DisturbanceType::kNone},
                      {"step", DisturbanceType::kStep},
                      {"smooth", DisturbanceType::kSmooth}});
  if (d.type == DisturbanceType::kStep) {
    if (const auto st = t->table("step", {"amplitude_nm", "duty_fraction", "start_phase"})) {
      st->vector("amplitude_nm", d.step.amplitude_nm, kJoints);
      st->number("duty_fraction", d.step.duty_fraction);
      st->number("start_phase", d.step.start_phase);
    }
  } else {
    t->forbid("step", "only allowed with type = \"step\"");
  }
  if (d.type == DisturbanceType::kSmooth) {
    const auto sm = t->table("smooth", {"offset_nm", "cos_nm", "sin_nm"});
    if (!sm) t->missing("smooth", "[disturbance.smooth] with offset_nm, cos_nm, sin_nm");
    sm->vector_required("offset_nm", d.smooth.offset_nm, kJoints);
    read_harmonic_rows(*sm, "cos_nm", d.smooth.cos_nm);
    read_harmonic_rows(*sm, "sin_nm", d.smooth.sin_nm);
  } else {
    t->forbid("smooth", "only allowed with type = \"smooth\"");
  }
  if (const auto nz = t->table("noise", {"position_sigma_rad", "velocity_sigma_rad_s", "seed"})) {
    nz->vector("position_sigma_rad", d.noise.position_sigma_rad, kJoints);
    nz->vector("velocity_sigma_rad_s", d.noise.velocity_sigma_rad_s, kJoints);
    nz->integer("seed", d.noise.seed, 0, std::numeric_limits<std::int64_t>::max());
  }
}

/// A number (same for every rope) or 6 numbers.
inline void read_tension(const Table& t, std::string_view key, Eigen::Matrix<double, 6, 1>& out) {
  const auto* n = t.get(key);
  if (!n) return;
  if (n->is_array()) {
    const auto v = t.numbers_of(t.key_path(key), *n, 6, 6, "a number or 6 numbers (one per rope)");
    for (int i = 0; i < 6; ++i) out[i] = v[static_cast<std::size_t>(i)];
  } else if (n->is_number()) {
    out.setConstant(to_double(t.context(), t.key_path(key), *n));
  } else {
    t.fail(key, *n, "expected a number or 6 numbers (one per rope), got " + type_name(*n));
  }
}

inline void read_ropes(const Table& root, Scenario& s) {
  const auto t = root.table(
      "ropes", {"geometry", "hip_height_m", "frame_length_m", "frame_width_m", "frame_height_m",
                "min_rope_length_m", "tension_min_n", "tension_max_n", "tension_ref_n", "rope"});
  if (!t) return;
  auto& d = s.ropes;
  t->choice_required(
      "geometry", d.geometry,
      {{"default", RopeGeometrySource::kDefault}, {"explicit", RopeGeometrySource::kExplicit}});
  if (d.geometry == RopeGeometrySource::kDefault) {
    t->number("hip_height_m", d.hip_height_m);
    t->number("frame_length_m", d.frame.length_m);
    t->number("frame_width_m", d.frame.width_m);
    t->number("frame_height_m", d.frame.height_m);
    t->forbid("rope", "only allowed with geometry = \"explicit\"");
  } else {
    for (const auto key : {"hip_height_m", "frame_length_m", "frame_width_m", "frame_height_m"})
      t->forbid(key,
                "only allowed with geometry = \"default\" (explicit anchors are in the hip frame)");
    const auto* n = t->get("rope");
    if (!n) t->missing("rope", "six [[ropes.rope]] tables");
    const auto* a = n->as_array();
    if (!a || !a->is_array_of_tables())
      t->fail("rope", *n, "expected [[ropes.rope]] tables, got " + type_name(*n));
    // Every rope's keys first (a typo in one explains a wrong count), then the count.
    std::vector<Table> tables;
    for (std::size_t i = 0; i < a->size(); ++i)
      tables.emplace_back(
          t->context(), *(*a)[i].as_table(),
          detail::indexed(t->key_path("rope"), static_cast<long long>(i)),
          std::initializer_list<std::string_view>{"anchor_m", "segment", "along_m", "across_m"});
    if (a->size() != 6)
      t->fail("rope", *n, "expected exactly 6 ropes, got " + std::to_string(a->size()));
    for (std::size_t i = 0; i < 6; ++i) {
      const Table& r = tables[i];
      auto& rope = d.ropes[i];
      r.vector_required("anchor_m", rope.anchor_m, "2 numbers [x, y] in m, hip frame");
      r.choice_required("segment", rope.segment,
                        {{"thigh", LegSegment::kThigh}, {"shank", LegSegment::kShank}});
      r.number_required("along_m", rope.along_m, "m from the proximal joint along the segment");
      r.number_required("across_m", rope.across_m, "m across the segment, positive forward");
    }
  }
  t->number("min_rope_length_m", d.min_rope_length_m);
  read_tension(*t, "tension_min_n", d.tension.min_n);
  read_tension(*t, "tension_max_n", d.tension.max_n);
  if (t->get("tension_ref_n")) {
    Eigen::Matrix<double, 6, 1> ref = d.tension.mid_n();
    read_tension(*t, "tension_ref_n", ref);
    d.tension.reference_n = ref;
  }
}

inline void read_safety(const Table& root, Scenario& s) {
  const auto t = root.table(
      "safety", {"position_lower_rad", "position_upper_rad", "position_margin_rad",
                 "trajectory_tolerance_rad", "max_velocity_rad_s", "max_position_jump_rad",
                 "max_tracking_error_rad", "max_torque_nm", "max_stale_periods",
                 "max_write_failures", "max_infeasible_periods", "check_plc_status"});
  if (!t) return;
  auto& d = s.safety;
  t->vector("position_lower_rad", d.position_limits.lower_rad, kJoints);
  t->vector("position_upper_rad", d.position_limits.upper_rad, kJoints);
  t->vector("position_margin_rad", d.position_margin_rad, kJoints);
  t->number("trajectory_tolerance_rad", d.trajectory_tolerance_rad);
  t->vector("max_velocity_rad_s", d.max_velocity_rad_s, kJoints);
  t->number("max_position_jump_rad", d.max_position_jump_rad);
  t->vector("max_tracking_error_rad", d.max_tracking_error_rad, kJoints);
  t->vector("max_torque_nm", d.max_torque_nm, kJoints);
  t->integer("max_stale_periods", d.max_stale_periods);
  t->integer("max_write_failures", d.max_write_failures);
  t->integer("max_infeasible_periods", d.max_infeasible_periods);
  t->boolean("check_plc_status", d.check_plc_status);
}

inline void read_loop(const Table& root, Scenario& s) {
  const auto t = root.table("loop", {"max_speed_factor", "max_speed_change_per_s", "io_timeout_us",
                                     "max_sequence_lag", "safe_on_infeasible"});
  if (!t) return;
  t->number("max_speed_factor", s.loop.max_speed_factor);
  t->number("max_speed_change_per_s", s.loop.max_speed_change_per_s);
  t->integer("io_timeout_us", s.loop.io_timeout_us);
  t->integer("max_sequence_lag", s.loop.max_sequence_lag);
  t->boolean("safe_on_infeasible", s.loop.safe_on_infeasible);
}

inline void read_transport(const Table& root, Scenario& s) {
  const auto t = root.table("transport", {"kind", "s7"});
  if (!t) return;
  auto& d = s.transport;
  t->choice_required("kind", d.kind,
                     {{"stub", TransportKind::kStub}, {"plc", TransportKind::kPlc}});
  const auto s7t = t->table("s7", {"host", "port", "rack", "slot", "connection_type", "local_tsap",
                                   "requested_pdu", "connect_timeout_ms", "stale_reply_timeout_ms",
                                   "auto_reconnect", "reconnect_interval_ms", "command_db",
                                   "command_offset", "feedback_db", "feedback_offset"});
  if (!s7t) {
    if (d.kind == TransportKind::kPlc) t->missing("s7", "[transport.s7] with the PLC host");
    return;
  }
  auto& c = d.s7.client;
  if (!s7t->text("host", c.host) && d.kind == TransportKind::kPlc)
    s7t->missing("host", "IPv4 address or host name of the PLC");
  s7t->integer("port", c.port, 1, 65535);
  s7t->integer("rack", c.rack);
  s7t->integer("slot", c.slot);
  s7t->choice("connection_type", c.connection_type,
              {{"pg", s7::ConnectionType::kPG},
               {"op", s7::ConnectionType::kOP},
               {"basic", s7::ConnectionType::kBasic}});
  s7t->integer("local_tsap", c.local_tsap);
  s7t->integer("requested_pdu", c.requested_pdu);
  std::int64_t ms = 0;
  if (s7t->integer("connect_timeout_ms", ms)) c.connect_timeout = std::chrono::milliseconds(ms);
  if (s7t->integer("stale_reply_timeout_ms", ms))
    c.stale_reply_timeout = std::chrono::milliseconds(ms);
  s7t->boolean("auto_reconnect", c.auto_reconnect);
  if (s7t->integer("reconnect_interval_ms", ms))
    c.reconnect_interval = std::chrono::milliseconds(ms);
  s7t->integer("command_db", d.s7.command_db);
  s7t->integer("command_offset", d.s7.command_offset);
  s7t->integer("feedback_db", d.s7.feedback_db);
  s7t->integer("feedback_offset", d.s7.feedback_offset);
}

inline void read_simulation(const Table& root, Scenario& s) {
  const auto t = root.table("simulation", {"cycles", "dt_s", "output_dir"});
  if (!t) return;
  t->integer("cycles", s.simulation.cycles);
  t->number("dt_s", s.simulation.dt_s);
  t->text("output_dir", s.simulation.output_dir);
}

/// Re-throws a ConfigError of Scenario::validate() ("rlc: <path> = <value>:
/// <reason>") as a ScenarioError located at <path> (or its nearest ancestor).
[[noreturn]] inline void relocate(const Context& ctx, const ConfigError& e) {
  const std::string msg = e.what();
  constexpr std::string_view head = "rlc: ";
  const std::size_t eq = msg.find(" = ");
  if (msg.rfind(head, 0) != 0 || eq == std::string::npos) ctx.fail("", {}, msg);
  const std::string path = msg.substr(head.size(), eq - head.size());
  const std::size_t colon = msg.find(": ", eq + 3);
  const std::string value =
      msg.substr(eq + 3, colon == std::string::npos ? std::string::npos : colon - eq - 3);
  const std::string reason = colon == std::string::npos ? "invalid" : msg.substr(colon + 2);
  ctx.fail(path, ctx.locate(path), reason, value);
}

// ---------------------------------------------------------------- writing

/// Shortest decimal that reads back to exactly `v`, always TOML float syntax.
inline std::string toml_float(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

inline std::string toml_string(std::string_view text) {
  std::string s = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        s += "\\\"";
        break;
      case '\\':
        s += "\\\\";
        break;
      case '\n':
        s += "\\n";
        break;
      case '\t':
        s += "\\t";
        break;
      case '\r':
        s += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          s += buf;
        } else {
          s += ch;
        }
    }
  }
  return s + "\"";
}

template <typename Derived>
std::string toml_array(const Eigen::DenseBase<Derived>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s.append(i ? ", " : "").append(toml_float(v(i)));
  return s + "]";
}

inline std::string toml_array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s.append(i ? ", " : "").append(toml_float(v[i]));
  return s + "]";
}

template <std::size_t N>
std::string toml_array(const std::array<double, N>& v) {
  return toml_array(std::vector<double>(v.begin(), v.end()));
}

template <typename Derived>
std::string toml_rows(const Eigen::DenseBase<Derived>& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s.append(i ? ", " : "").append(toml_array(m.row(i)));
  return s + "]";
}

/// Builds the text: "key = value  # comment" lines under "[table]" headers.
class Writer {
 public:
  void comment(std::string_view text) { out_.append("# ").append(text).append("\n"); }
  void table(std::string_view name, std::string_view note = {}) {
    out_.append("\n[").append(name).append("]");
    if (!note.empty()) out_.append("  # ").append(note);
    out_.append("\n");
  }
  void array_table(std::string_view name, std::string_view note = {}) {
    out_.append("\n[[").append(name).append("]]");
    if (!note.empty()) out_.append("  # ").append(note);
    out_.append("\n");
  }
  void key(std::string_view name, const std::string& value, std::string_view note = {}) {
    std::string line = std::string(name) + " = " + value;
    if (!note.empty()) {
      if (line.size() < 40) line.resize(40, ' ');
      line.append("  # ").append(note);
    }
    out_.append(line).append("\n");
  }
  std::string str() && { return std::move(out_); }

 private:
  std::string out_;
};

}  // namespace detail::scenario_toml

/// Parses and validates scenario text; `source_name` names it in errors.
/// Throws ScenarioError (and returns nothing) on the first problem.
inline Scenario parse_scenario(std::string_view text, std::string_view source_name = "<string>") {
  using namespace detail::scenario_toml;
  Context ctx{std::string(source_name)};
  toml::table doc;
  try {
    doc = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    ctx.fail("", position_of(e.source()), "TOML syntax error: " + std::string(e.description()));
  }
  Scenario s = Scenario::builtin_default();
  s.description.clear();
  const Table root(ctx, doc, "",
                   {"format_version", "description", "patient", "trajectory", "controller",
                    "disturbance", "ropes", "safety", "loop", "transport", "simulation"});
  int version = 0;
  if (!root.integer("format_version", version, 0, std::numeric_limits<int>::max()))
    root.missing("format_version", "format_version = " + std::to_string(kScenarioFormatVersion));
  if (version != kScenarioFormatVersion)
    root.fail("format_version", *root.get("format_version"),
              "unsupported version " + std::to_string(version) + " (this library reads " +
                  std::to_string(kScenarioFormatVersion) + ")");
  root.text("description", s.description);
  read_patient(root, s);
  read_trajectory(root, s);
  read_controller(root, s);
  read_disturbance(root, s);
  read_ropes(root, s);
  read_safety(root, s);
  read_loop(root, s);
  read_transport(root, s);
  read_simulation(root, s);
  try {
    s.validate();
  } catch (const ConfigError& e) {
    relocate(ctx, e);
  }
  return s;
}

/// Reads, parses and validates a scenario file.
inline Scenario load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string(), 0, 0, "", "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path.string(), 0, 0, "", "cannot read the scenario file");
  return parse_scenario(text.str(), path.string());
}

/// The scenario as TOML text, every value explicit (the resolved scenario),
/// doubles bit-exact. Throws ConfigError (scenario key path) if `s` is invalid.
inline std::string to_toml(const Scenario& s) {
  using namespace detail::scenario_toml;
  s.validate();
  Writer w;
  w.comment("rlc scenario (TOML). Units are SI and named in the keys; joint order [hip, knee].");
  w.comment("Keys left out take the built-in default; see include/rlc/scenario/toml.hpp.");
  w.key("format_version", std::to_string(kScenarioFormatVersion));
  w.key("description", toml_string(s.description));

  const auto& p = s.patient;
  w.table("patient", "segments from Winter's table (reference/anthropometry.md)");
  w.key("height_m", toml_float(p.height_m), "body height, 1.0-2.5 m");
  w.key("mass_kg", toml_float(p.mass_kg), "body mass, 20-200 kg");
  w.key("gravity_m_s2", toml_float(p.gravity_m_s2));
  w.key("stiffness_nm_rad", toml_array(p.stiffness_nm_rad), "passive stiffness E (eq. 3)");
  w.key("neutral_angle_rad", toml_array(p.neutral_angle_rad), "rest angle of the stiffness");
  w.key("damping_nms_rad", toml_array(p.damping_nms_rad), "viscous damping V (eq. 3)");
  for (const auto& [name, seg] :
       {std::pair{"patient.thigh", &p.thigh}, std::pair{"patient.shank", &p.shank}}) {
    if (!seg->any()) continue;
    w.table(name, "overrides of Winter's table");
    if (seg->mass_kg) w.key("mass_kg", toml_float(*seg->mass_kg));
    if (seg->length_m) w.key("length_m", toml_float(*seg->length_m));
    if (seg->com_m) w.key("com_m", toml_float(*seg->com_m), "from the proximal joint");
    if (seg->inertia_com_kgm2)
      w.key("inertia_com_kgm2", toml_float(*seg->inertia_com_kgm2), "about the COM");
  }
  const auto& e = p.end_of_range;
  w.table("patient.end_of_range", "exponential end-of-range moments (Riener & Edrich 1999)");
  w.key("enabled", e.enabled ? "true" : "false");
  w.key("lower_angle_rad", toml_array(e.lower_angle_rad));
  w.key("upper_angle_rad", toml_array(e.upper_angle_rad));
  w.key("lower_gain_nm", toml_array(e.lower_gain_nm));
  w.key("upper_gain_nm", toml_array(e.upper_gain_nm));
  w.key("lower_rate_per_rad", toml_array(e.lower_rate_per_rad));
  w.key("upper_rate_per_rad", toml_array(e.upper_rate_per_rad));

  const auto& t = s.trajectory;
  w.table("trajectory", "desired gait, paper eqs. (1)-(2)");
  w.key("preset", t.source == TrajectorySource::kPaper ? "\"paper\"" : "\"custom\"",
        "paper | custom");
  w.key("omega_rad_s", toml_float(t.omega_rad_s), "fundamental frequency");
  w.key("speed_factor", toml_float(t.speed_factor), "x nominal speed, (0, 10]");
  if (t.source == TrajectorySource::kCoefficients) {
    for (const auto& [name, f] :
         {std::pair{"trajectory.hip", &t.hip_deg}, std::pair{"trajectory.knee", &t.knee_deg}}) {
      w.table(name, "theta = a0 + sum a_n cos(n w t) + b_n sin(n w t), degrees");
      w.key("a0_deg", toml_float(f->a0));
      w.key("a_deg", toml_array(f->a));
      w.key("b_deg", toml_array(f->b));
    }
  }

  const auto& c = s.controller;
  const auto& g = c.rlc;
  w.table("controller");
  w.key("type", c.type == ControllerType::kRlc ? "\"rlc\"" : "\"pd\"",
        "rlc | pd: the controller of a single-controller run");
  w.table("controller.rlc", "eq. (19); every field explicit");
  w.key("lambda", toml_array(g.lambda), "Lambda, 1/s");
  w.key("kp", toml_array(g.kp), "K_p, N m/rad");
  w.key("ks", toml_array(g.ks), "K_s, N m s/rad");
  w.key("basis_size", std::to_string(g.basis_size), "N hat functions (eqs. 13-17)");
  w.key("theta", toml_float(g.theta), "Theta_j (eq. 18)");
  w.key("theta_per_function", toml_array(g.theta_per_function), "empty: theta for every j");
  w.key("k_max_nm", toml_array(g.k_max_nm), "|k_j| bound, N m (inf: none)");
  w.key("smoothing_per_cycle", toml_float(g.smoothing_per_cycle), "Q-filter on k, 0-1 (0: paper)");
  w.key("psi", toml_float(g.psi), "psi (eq. 12)");
  w.key("l_max", toml_array(g.l_max), "L bound (inf: none)");
  w.key("l_initial", toml_array(g.l_initial), "L(0)");
  w.key("dead_zone_rad_s", toml_float(g.dead_zone_rad_s), "on |e_s| in eq. 12 (0: paper)");
  w.key("robust", g.robust == RobustTerm::kSign ? "\"sgn\"" : "\"boundary_layer\"",
        "sgn | boundary_layer");
  w.key("boundary_layer_rad_s", toml_float(g.boundary_layer_rad_s), "epsilon of sat(e_s/epsilon)");
  w.key("guidance", toml_float(g.guidance), "in [0, 1]");
  w.key("tau_max_nm", toml_array(g.tau_max_nm), "torque limit, N m (inf: none)");
  w.key("max_tracking_error_rad", toml_float(g.max_tracking_error_rad), "fault above this |e_f|");
  w.key("max_dt_s", toml_float(g.max_dt_s), "longest accepted control period");
  w.key("freeze_learning_on_saturation", g.freeze_learning_on_saturation ? "true" : "false");
  w.table("controller.pd", "tau = -Kp e_f - Kd de_f");
  if (c.pd_source == PdGainSource::kMatched) {
    w.key("gains", "\"matched\"", "matched (same linear feedback as the RLC) | explicit");
  } else {
    w.key("gains", "\"explicit\"", "matched (same linear feedback as the RLC) | explicit");
    w.key("kp", toml_array(c.pd.kp), "N m/rad");
    w.key("kd", toml_array(c.pd.kd), "N m s/rad");
    w.key("tau_max_nm", toml_array(c.pd.tau_max_nm));
    w.key("max_tracking_error_rad", toml_float(c.pd.max_tracking_error_rad));
    w.key("max_dt_s", toml_float(c.pd.max_dt_s));
  }

  const auto& d = s.disturbance;
  w.table("disturbance", "periodic D(phase) of eq. (3), N m");
  w.key("type",
        d.type == DisturbanceType::kNone   ? "\"none\""
        : d.type == DisturbanceType::kStep ? "\"step\""
                                           : "\"smooth\"",
        "none | step | smooth");
  if (d.type == DisturbanceType::kStep) {
    w.table("disturbance.step", "amplitude while phase is in [start, start + duty)");
    w.key("amplitude_nm", toml_array(d.step.amplitude_nm));
    w.key("duty_fraction", toml_float(d.step.duty_fraction));
    w.key("start_phase", toml_float(d.step.start_phase));
  } else if (d.type == DisturbanceType::kSmooth) {
    w.table("disturbance.smooth", "offset + sum cos_n cos(2 pi n phase) + sin_n sin(...)");
    w.key("offset_nm", toml_array(d.smooth.offset_nm));
    w.key("cos_nm", toml_rows(d.smooth.cos_nm), "[[hip...], [knee...]]");
    w.key("sin_nm", toml_rows(d.smooth.sin_nm), "[[hip...], [knee...]]");
  }
  w.table("disturbance.noise", "Gaussian sensor noise; off while every sigma is 0");
  w.key("position_sigma_rad", toml_array(d.noise.position_sigma_rad));
  w.key("velocity_sigma_rad_s", toml_array(d.noise.velocity_sigma_rad_s));
  w.key("seed", std::to_string(d.noise.seed));

  const auto& r = s.ropes;
  w.table("ropes", "six ropes per leg (paper Sec. 2)");
  w.key("geometry", r.geometry == RopeGeometrySource::kDefault ? "\"default\"" : "\"explicit\"",
        "default (scaled to the patient) | explicit");
  if (r.geometry == RopeGeometrySource::kDefault) {
    if (r.hip_height_m)
      w.key("hip_height_m", toml_float(*r.hip_height_m), "above the floor");
    else
      w.comment("hip_height_m: left out = 0.530 x patient height");
    w.key("frame_length_m", toml_float(r.frame.length_m));
    w.key("frame_width_m", toml_float(r.frame.width_m));
    w.key("frame_height_m", toml_float(r.frame.height_m));
  }
  w.key("min_rope_length_m", toml_float(r.min_rope_length_m));
  const auto bound = [](const Eigen::Matrix<double, 6, 1>& v) {  // one number when all equal
    for (int i = 1; i < 6; ++i)
      if (!(v[i] == v[0]) || std::signbit(v[i]) != std::signbit(v[0])) return toml_array(v);
    return toml_float(v[0]);
  };
  w.key("tension_min_n", bound(r.tension.min_n), "N, one number or 6");
  w.key("tension_max_n", bound(r.tension.max_n), "N, one number or 6");
  if (r.tension.reference_n)
    w.key("tension_ref_n", bound(*r.tension.reference_n),
          "N, reference tension T_ref; left out = (min + max)/2");
  if (r.geometry == RopeGeometrySource::kExplicit) {
    for (const auto& rope : r.ropes) {
      w.array_table("ropes.rope");
      w.key("anchor_m", toml_array(rope.anchor_m), "[x, y], hip frame");
      w.key("segment", rope.segment == LegSegment::kThigh ? "\"thigh\"" : "\"shank\"");
      w.key("along_m", toml_float(rope.along_m));
      w.key("across_m", toml_float(rope.across_m));
    }
  }

  const auto& sf = s.safety;
  w.table("safety", "SafetySupervisor limits; its period is simulation.dt_s, its tensions ropes.*");
  w.key("position_lower_rad", toml_array(sf.position_limits.lower_rad), "range of motion");
  w.key("position_upper_rad", toml_array(sf.position_limits.upper_rad));
  w.key("position_margin_rad", toml_array(sf.position_margin_rad), "on measured angles");
  w.key("trajectory_tolerance_rad", toml_float(sf.trajectory_tolerance_rad), "on the desired gait");
  w.key("max_velocity_rad_s", toml_array(sf.max_velocity_rad_s));
  w.key("max_position_jump_rad", toml_float(sf.max_position_jump_rad), "sensor spike");
  w.key("max_tracking_error_rad", toml_array(sf.max_tracking_error_rad));
  w.key("max_torque_nm", toml_array(sf.max_torque_nm));
  w.key("max_stale_periods", std::to_string(sf.max_stale_periods), "bridged feedback gaps");
  w.key("max_write_failures", std::to_string(sf.max_write_failures));
  w.key("max_infeasible_periods", std::to_string(sf.max_infeasible_periods));
  w.key("check_plc_status", sf.check_plc_status ? "true" : "false");

  w.table("loop", "ControlLoop (plc_loop); its period is simulation.dt_s");
  w.key("max_speed_factor", toml_float(s.loop.max_speed_factor), "highest gait speed x nominal");
  w.key("max_speed_change_per_s", toml_float(s.loop.max_speed_change_per_s),
        "set_target_speed rate limit, 1/s");
  w.key("io_timeout_us", std::to_string(s.loop.io_timeout_us), "transport call deadline");
  w.key("max_sequence_lag", std::to_string(s.loop.max_sequence_lag), "periods of PLC echo lag");
  w.key("safe_on_infeasible", s.loop.safe_on_infeasible ? "true" : "false",
        "infeasible torque -> safe output");

  const auto& tr = s.transport;
  const auto& cl = tr.s7.client;
  w.table("transport");
  w.key("kind", tr.kind == TransportKind::kStub ? "\"stub\"" : "\"plc\"", "stub | plc");
  w.table("transport.s7", "S7 connection and data blocks (the stub stands in for the same PLC)");
  w.key("host", toml_string(cl.host));
  w.key("port", std::to_string(cl.port));
  w.key("rack", std::to_string(cl.rack));
  w.key("slot", std::to_string(cl.slot));
  w.key("connection_type",
        cl.connection_type == s7::ConnectionType::kPG   ? "\"pg\""
        : cl.connection_type == s7::ConnectionType::kOP ? "\"op\""
                                                        : "\"basic\"",
        "pg | op | basic");
  w.key("local_tsap", std::to_string(cl.local_tsap));
  w.key("requested_pdu", std::to_string(cl.requested_pdu));
  w.key("connect_timeout_ms", std::to_string(cl.connect_timeout.count()));
  w.key("stale_reply_timeout_ms", std::to_string(cl.stale_reply_timeout.count()));
  w.key("auto_reconnect", cl.auto_reconnect ? "true" : "false");
  w.key("reconnect_interval_ms", std::to_string(cl.reconnect_interval.count()));
  w.key("command_db", std::to_string(tr.s7.command_db));
  w.key("command_offset", std::to_string(tr.s7.command_offset));
  w.key("feedback_db", std::to_string(tr.s7.feedback_db));
  w.key("feedback_offset", std::to_string(tr.s7.feedback_offset));

  w.table("simulation");
  w.key("cycles", std::to_string(s.simulation.cycles), "gait cycles");
  w.key("dt_s", toml_float(s.simulation.dt_s), "control period = RK4 step");
  w.key("output_dir", toml_string(s.simulation.output_dir));
  return std::move(w).str();
}

}  // namespace rlc
