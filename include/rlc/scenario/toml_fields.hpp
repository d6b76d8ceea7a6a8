// Scenario files (use rlc/scenario/toml.hpp): one field of a table in TOML,
// both ways — read_fields reads every key a field table lists (the walker's
// Table checks it), write_fields writes them, each double in its shortest
// bit-exact form.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/scenario/fields.hpp"
#include "rlc/scenario/toml_walker.hpp"

#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace rlc {

namespace detail::scenario_toml {

// ---------------------------------------------------------------- reading

inline const std::string kJoints = "2 numbers [hip, knee]";

/// What the reader expects of an array field.
template <typename V>
std::string shape_of(const FieldSpec& f) {
  if (!f.shape.empty()) return std::string(f.shape);
  if constexpr (requires { V::RowsAtCompileTime; }) {
    if (V::RowsAtCompileTime == kJointsPerLeg) return kJoints;
    return std::to_string(V::RowsAtCompileTime) + " numbers";
  }
  return "numbers";
}

template <typename T>
struct is_choice : std::false_type {};
template <typename Ref, std::size_t N>
struct is_choice<Choice<Ref, N>> : std::true_type {};
template <typename T>
struct is_one_or_each : std::false_type {};
template <typename Ref>
struct is_one_or_each<OneOrEach<Ref>> : std::true_type {};

/// One present key into `member`.
template <typename M>
void read_value(const Table& t, const FieldSpec& f, M&& member) {
  using V = std::remove_cvref_t<M>;
  auto& m = member;
  if constexpr (std::is_same_v<V, double>) {
    t.number(f.key, m);
  } else if constexpr (std::is_same_v<V, bool>) {
    t.boolean(f.key, m);
  } else if constexpr (std::is_same_v<V, std::string>) {
    t.text(f.key, m);
  } else if constexpr (std::is_integral_v<V>) {
    // The domain's range when it has both ends, else the type's.
    std::int64_t lo = std::numeric_limits<V>::min();
    std::int64_t hi =
        std::cmp_less(std::numeric_limits<std::int64_t>::max(), std::numeric_limits<V>::max())
            ? std::numeric_limits<std::int64_t>::max()
            : static_cast<std::int64_t>(std::numeric_limits<V>::max());
    if (f.domain && std::isfinite(f.domain->lo) && std::isfinite(f.domain->hi)) {
      lo = static_cast<std::int64_t>(std::ceil(f.domain->lo));
      hi = static_cast<std::int64_t>(std::floor(f.domain->hi));
    }
    t.integer(f.key, m, lo, hi);
  } else if constexpr (rlc::detail::is_chrono_duration<V>::value) {
    std::int64_t n = 0;
    t.integer(f.key, n);
    m = V(n);
  } else if constexpr (requires { V::RowsAtCompileTime; }) {
    t.vector(f.key, m, shape_of<V>(f));
  } else if constexpr (std::is_same_v<V, std::vector<double>>) {
    t.numbers(f.key, m, 0, kScenarioMaxBasisSize, shape_of<V>(f));
  } else if constexpr (rlc::detail::is_std_optional<V>::value) {
    typename V::value_type v{};
    read_value(t, f, v);
    m = v;
  } else if constexpr (is_choice<V>::value) {
    t.choice(f.key, m.value, m.names);
  } else if constexpr (is_one_or_each<V>::value) {
    auto& out = m.value;
    constexpr int n = std::remove_reference_t<decltype(out)>::RowsAtCompileTime;
    const std::string shape = "a number or " + std::to_string(n) + " numbers (one per rope)";
    const auto* node = t.get(f.key);
    if (node->is_array()) {
      const auto v = t.numbers_of(t.key_path(f.key), *node, n, n, shape);
      for (int i = 0; i < n; ++i) out[i] = v[static_cast<std::size_t>(i)];
    } else if (node->is_number()) {
      out.setConstant(to_double(t.context(), t.key_path(f.key), *node));
    } else {
      t.fail(f.key, *node, "expected " + shape + ", got " + type_name(*node));
    }
  } else {
    static_assert(sizeof(V) == 0, "no reader for this field type");
  }
}

/// What a missing required key should hold.
template <typename V>
std::string missing_what(const FieldSpec& f, const V& m) {
  if constexpr (is_choice<V>::value) return m.list();
  if constexpr (requires { V::RowsAtCompileTime; }) return shape_of<V>(f);
  return std::string(f.doc.empty() ? f.note : f.doc);
}

/// Reads every key of a table that `walk` lists into its member; keys
/// listed kByCode are the caller's.
template <typename Walk>
void read_fields(const Table& t, Walk&& walk) {
  walk([&](const FieldSpec& f, auto&& member) {
    using V = std::remove_cvref_t<decltype(member)>;
    if constexpr (std::is_same_v<V, ByCode>) {
      return;
    } else if constexpr (std::is_same_v<V, Moved>) {
      t.forbid(f.key, std::string(f.doc));
    } else {
      if (t.has(f.key))
        read_value(t, f, member);
      else if (f.required)
        t.missing(f.key, missing_what(f, member));
    }
  });
}

/// Refuses every key that `walk` lists (a variant that is not selected); a
/// moved key for its move.
template <typename Walk>
void forbid_fields(const Table& t, Walk&& walk, const std::string& reason) {
  walk([&](const FieldSpec& f, auto&& member) {
    const bool moved = std::is_same_v<std::remove_cvref_t<decltype(member)>, Moved>;
    t.forbid(f.key, moved ? std::string(f.doc) : reason);
  });
}

/// The sub-table `key` of `parent` with the keys `walk` lists and `extra`.
template <typename Walk>
std::optional<Table> table_of(const Table& parent, std::string_view key, Walk&& walk,
                              std::initializer_list<std::string_view> extra = {}) {
  return parent.table(key, field_keys(walk, extra));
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
  void table(const TableSpec& t) { table(t.path, t.note); }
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

/// A field's value in TOML syntax.
template <typename V>
std::string toml_value(const V& m) {
  if constexpr (std::is_same_v<V, double>) {
    return toml_float(m);
  } else if constexpr (std::is_same_v<V, bool>) {
    return m ? "true" : "false";
  } else if constexpr (std::is_same_v<V, std::string>) {
    return toml_string(m);
  } else if constexpr (std::is_integral_v<V>) {
    return std::to_string(m);
  } else if constexpr (rlc::detail::is_chrono_duration<V>::value) {
    return std::to_string(m.count());
  } else if constexpr (requires { V::RowsAtCompileTime; } ||
                       std::is_same_v<V, std::vector<double>>) {
    return toml_array(m);
  } else if constexpr (requires { m.names; }) {  // Choice
    return toml_string(m.name());
  } else {  // OneOrEach: one number when every element is the same
    const auto& v = m.value;
    for (Eigen::Index i = 1; i < v.size(); ++i)
      if (!(v[i] == v[0]) || std::signbit(v[i]) != std::signbit(v[0])) return toml_array(v);
    return toml_float(v[0]);
  }
}

/// Writes every key that `walk` lists with its value and note; an unset
/// optional is left out, keys listed kByCode are the caller's.
template <typename Walk>
void write_fields(Writer& w, Walk&& walk) {
  walk([&](const FieldSpec& f, const auto& member) {
    using V = std::remove_cvref_t<decltype(member)>;
    if constexpr (std::is_same_v<V, ByCode> || std::is_same_v<V, Moved>) {
      return;
    } else if constexpr (rlc::detail::is_std_optional<V>::value) {
      if (member) w.key(f.key, toml_value(*member), f.note);
    } else {
      w.key(f.key, toml_value(member), f.note);
    }
  });
}

}  // namespace detail::scenario_toml

}  // namespace rlc
