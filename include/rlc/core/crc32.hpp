// CRC-32 (IEEE 802.3 / zlib / PNG: reflected polynomial 0xEDB88320, initial
// value and final XOR 0xFFFFFFFF). Check value: crc32("123456789") = 0xCBF43926.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace rlc {

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() noexcept {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[n] = c;
  }
  return t;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();
}  // namespace detail

/// Continues a CRC-32: crc32_update(crc32_update(0, a), b) = crc32(a ‖ b).
constexpr std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* data,
                                     std::size_t size) noexcept {
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = detail::kCrc32Table[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t size) noexcept {
  return crc32_update(0u, data, size);
}

}  // namespace rlc
