// Big-endian (network / S7) byte access. Callers guarantee the bounds.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

namespace rlc::be {

constexpr std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>((unsigned{p[0]} << 8) | unsigned{p[1]});
}
constexpr std::uint32_t get_u24(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | std::uint32_t{p[2]};
}
constexpr std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}
constexpr std::int16_t get_i16(const std::uint8_t* p) noexcept {
  return static_cast<std::int16_t>(get_u16(p));
}
constexpr std::int32_t get_i32(const std::uint8_t* p) noexcept {
  return static_cast<std::int32_t>(get_u32(p));
}
/// S7 REAL: IEEE-754 binary32, big-endian.
constexpr float get_f32(const std::uint8_t* p) noexcept {
  return std::bit_cast<float>(get_u32(p));
}

constexpr void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
constexpr void put_u24(std::uint8_t* p, std::uint32_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 16);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  p[2] = static_cast<std::uint8_t>(v);
}
constexpr void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}
constexpr void put_i16(std::uint8_t* p, std::int16_t v) noexcept {
  put_u16(p, static_cast<std::uint16_t>(v));
}
constexpr void put_i32(std::uint8_t* p, std::int32_t v) noexcept {
  put_u32(p, static_cast<std::uint32_t>(v));
}
constexpr void put_f32(std::uint8_t* p, float v) noexcept {
  put_u32(p, std::bit_cast<std::uint32_t>(v));
}

}  // namespace rlc::be
