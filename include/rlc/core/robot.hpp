// The robot's shape, in one place: how many legs the PLC blocks carry, the
// joints and ropes of one leg, and which leg is which. Nothing else spells
// these counts as literals.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

namespace rlc {

inline constexpr int kMaxLegs = 2;       ///< legs per data block (leg 0 left, leg 1 right)
inline constexpr int kJointsPerLeg = 2;  ///< [hip, knee]
inline constexpr int kRopesPerLeg = 6;   ///< ropes (drive units) per leg

/// One value per joint of a leg, [hip, knee].
template <typename Scalar>
using JointVector = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;

/// One value per rope of a leg, in the rope order of cable/rope_geometry.hpp.
template <typename Scalar>
using RopeVector = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;

/// Which leg: its index in the PLC blocks (a one-leg loop drives leg 0) and
/// its name in scenarios, reports and learned profiles.
enum class LegSide : std::uint8_t {
  kLeft = 0,   ///< leg 0 of the blocks
  kRight = 1,  ///< leg 1 of the blocks
};

[[nodiscard]] constexpr std::string_view to_string(LegSide s) noexcept {
  switch (s) {
    case LegSide::kLeft:
      return "left";
    case LegSide::kRight:
      return "right";
  }
  return "unknown";
}

/// Index of the leg in the data blocks (0 or 1).
[[nodiscard]] constexpr int leg_index(LegSide s) noexcept {
  return static_cast<int>(s);
}

inline constexpr int kLeftLeg = leg_index(LegSide::kLeft);    ///< leg 0 of the blocks
inline constexpr int kRightLeg = leg_index(LegSide::kRight);  ///< leg 1

/// The other leg.
[[nodiscard]] constexpr LegSide other(LegSide s) noexcept {
  return s == LegSide::kLeft ? LegSide::kRight : LegSide::kLeft;
}

/// The patient id a leg's learned profile is saved under, "<patient>/left" or
/// "<patient>/right": the side is named in the file, and loading a profile
/// into the other leg is refused as a patient mismatch (learned_profile.hpp).
[[nodiscard]] inline std::string leg_profile_id(std::string_view patient_id, LegSide s) {
  return std::string(patient_id).append("/").append(to_string(s));
}

/// The prefix that names a leg's field in a ConfigError: "" when `legs` is 1
/// (a one-leg robot has no sides), else "bilateral.left." / "bilateral.right.".
[[nodiscard]] inline std::string leg_field_prefix(int legs, int leg) {
  if (legs <= 1) return {};
  return "bilateral." + std::string(to_string(static_cast<LegSide>(leg))) + ".";
}

/// The file a leg's learned profile lives in: `path` itself with one leg, else
/// the side before the extension ("p/anna.profile" → "p/anna.left.profile"),
/// so each leg of a bilateral session keeps its own learned state.
[[nodiscard]] inline std::string leg_profile_path(const std::string& path, int legs, int leg) {
  if (legs <= 1 || path.empty()) return path;
  const std::filesystem::path p(path);
  std::filesystem::path out = p.parent_path();
  out /= p.stem().string() + "." + std::string(to_string(static_cast<LegSide>(leg))) +
         p.extension().string();
  return out.string();
}

/// {f(0), …, f(Legs − 1)}: per-leg objects that cannot be default-constructed
/// (controllers, supervisors, references), built in leg order.
template <int Legs, typename F>
auto per_leg(F&& f) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<decltype(f(0)), std::size_t(Legs)>{f(int(I))...};
  }
  (std::make_index_sequence<std::size_t(Legs)>{});
}

}  // namespace rlc
