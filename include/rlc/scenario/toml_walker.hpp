// Scenario files (use rlc/scenario/toml.hpp): the walk over a
// parsed TOML document — ScenarioError (file:line:col, key path, reason), the
// key-path positions, and Table, which refuses unknown keys (with "did you
// mean") and reads typed values.
#pragma once

#include "rlc/scenario/fields.hpp"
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
      : Table(ctx, t, std::move(path), std::vector<std::string_view>(allowed)) {}
  Table(Context& ctx, const toml::table& t, std::string path, std::vector<std::string_view> allowed)
      : ctx_(&ctx), t_(&t), path_(std::move(path)), allowed_(std::move(allowed)) {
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

  /// One of `options`' names.
  template <typename E, std::size_t N>
  bool choice(std::string_view key, E& out, const std::array<ChoiceName<E>, N>& options) const {
    const auto* n = get(key);
    if (!n) return false;
    const std::string list = Choice<E, N>{out, options}.list();
    const auto* s = n->as_string();
    if (!s) fail(key, *n, "expected a string (" + list + "), got " + type_name(*n));
    for (const auto& o : options)
      if (s->get() == o.name) {
        out = o.value;
        return true;
      }
    fail(key, *n, "unknown value \"" + s->get() + "\" (expected " + list + ")");
  }
  template <typename E, std::size_t N>
  void choice_required(std::string_view key, E& out,
                       const std::array<ChoiceName<E>, N>& options) const {
    if (!choice(key, out, options)) missing(key, Choice<E, N>{out, options}.list());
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
    return table(key, std::vector<std::string_view>(allowed));
  }
  std::optional<Table> table(std::string_view key, std::vector<std::string_view> allowed) const {
    const auto* n = get(key);
    if (!n) return std::nullopt;
    const auto* t = n->as_table();
    if (!t) fail(key, *n, "expected a table, got " + type_name(*n));
    return Table(*ctx_, *t, key_path(key), std::move(allowed));
  }

 private:
  Context* ctx_;
  const toml::table* t_;
  std::string path_;
  std::vector<std::string_view> allowed_;
};

}  // namespace detail::scenario_toml

}  // namespace rlc
