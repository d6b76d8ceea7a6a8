// Learned-profile files: what a patient's RLC learned (k̂ of eq. 18, L̂ of
// eq. 12), saved at the end of a session and loaded at the next one.
//
// Format version 1, little-endian, fixed layout:
//
//   offset      size       field
//   0           8          magic "RLCPROF\0"
//   8           4          u32 format version (1)
//   12          4          u32 total file size in bytes (detects truncation)
//   16          4          u32 DOF
//   20          4          u32 basis size N
//   24          8          f64 gait ω (rad/s) the phase was indexed with (T = 2π/ω)
//   32          8          f64 learning time behind the profile (s), informational
//   40          4          u32 patient id length P (≤ 256)
//   44          P          patient id, UTF-8, no terminator
//   44+P        8·DOF·N    k̂ as f64, column-major: value[j·DOF + i] = k̂_j^i (N·m)
//   44+P+8DN    32         L̂ as 4 × f64
//   size−4      4          u32 CRC-32 (crc32.hpp) of every preceding byte
//
// Values are stored as f64 whatever the controller's Scalar: a float or a
// double controller round-trips bit-exactly.
//
// Loading is configuration, not the real-time path: it allocates and throws
// ProfileError (code + message naming the file and the mismatch). The checks,
// in order: header present, magic, version, size (truncation), checksum,
// internal consistency and finiteness; then against the controller: DOF, N, ω
// (relative 1e-9), patient id (if one is expected), bounds (|k̂| ≤ k_max,
// 0 ≤ L̂ ≤ L̄). A refused profile leaves the controller exactly as it was
// (never half-loaded). save_profile writes a temporary file and renames it,
// so a crash never leaves a half-written profile under the final name.
#pragma once

#include "rlc/core/crc32.hpp"
#include "rlc/core/math.hpp"
#include "rlc/learning/status.hpp"

#include <Eigen/Core>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rlc {

inline constexpr std::uint32_t kProfileFormatVersion = 1;
inline constexpr std::array<std::uint8_t, 8> kProfileMagic{'R', 'L', 'C', 'P', 'R', 'O', 'F', 0};
inline constexpr std::size_t kProfileMaxPatientId = 256;
inline constexpr std::size_t kProfileHeaderSize = 44;  ///< bytes before the patient id

/// A patient's learned state, independent of the controller type.
struct LearnedProfile {
  std::string patient_id{};
  int dof{0};
  int basis_size{0};            ///< N
  double omega_rad_s{0};        ///< gait ω the phase was indexed with
  double learned_time_s{0};     ///< informational
  std::vector<double> k_hat{};  ///< DOF·N, value[j·dof + i] = k̂_j^i (N·m)
  std::array<double, 4> l_hat{};
  double period_s() const { return 2.0 * kPi<double> / omega_rad_s; }
};

class ProfileError : public std::runtime_error {
 public:
  enum class Code : std::uint8_t {
    kIo,                  ///< file cannot be opened, read or written
    kBadMagic,            ///< not a learned-profile file
    kUnsupportedVersion,  ///< format version this build does not read
    kTruncated,           ///< shorter than its header says
    kSizeMismatch,        ///< longer than its header says / inconsistent sizes
    kChecksum,            ///< CRC-32 mismatch: corrupt
    kMalformed,           ///< impossible field (DOF 0, non-finite value, id too long)
    kDofMismatch,         ///< DOF differs from the controller's
    kBasisSizeMismatch,   ///< N differs from the controller's
    kPeriodMismatch,      ///< gait ω / period differs from the controller's trajectory
    kPatientMismatch,     ///< patient id differs from the one expected
    kOutOfBounds,         ///< k̂ beyond ±k_max or L̂ outside [0, L̄] of the controller
  };
  ProfileError(Code code, const std::string& what) : std::runtime_error(what), code_(code) {}
  Code code() const noexcept { return code_; }

 private:
  Code code_;
};

[[nodiscard]] constexpr std::string_view to_string(ProfileError::Code s) noexcept {
  switch (s) {
    case ProfileError::Code::kIo:
      return "io";
    case ProfileError::Code::kBadMagic:
      return "bad_magic";
    case ProfileError::Code::kUnsupportedVersion:
      return "unsupported_version";
    case ProfileError::Code::kTruncated:
      return "truncated";
    case ProfileError::Code::kSizeMismatch:
      return "size_mismatch";
    case ProfileError::Code::kChecksum:
      return "checksum";
    case ProfileError::Code::kMalformed:
      return "malformed";
    case ProfileError::Code::kDofMismatch:
      return "dof_mismatch";
    case ProfileError::Code::kBasisSizeMismatch:
      return "basis_size_mismatch";
    case ProfileError::Code::kPeriodMismatch:
      return "period_mismatch";
    case ProfileError::Code::kPatientMismatch:
      return "patient_mismatch";
    case ProfileError::Code::kOutOfBounds:
      return "out_of_bounds";
  }
  return "unknown";
}

namespace detail {

[[noreturn]] inline void profile_error(ProfileError::Code code, std::string_view source,
                                       const std::string& what) {
  throw ProfileError(code, "rlc: learned profile '" + std::string(source) + "': " + what);
}

inline void put_u32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}
inline void put_f64(std::vector<std::uint8_t>& b, double v) {
  const auto u = std::bit_cast<std::uint64_t>(v);
  for (int k = 0; k < 8; ++k) b.push_back(static_cast<std::uint8_t>(u >> (8 * k)));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= std::uint32_t(p[k]) << (8 * k);
  return v;
}
inline double get_f64(const std::uint8_t* p) {
  std::uint64_t u = 0;
  for (int k = 0; k < 8; ++k) u |= std::uint64_t(p[k]) << (8 * k);
  return std::bit_cast<double>(u);
}
inline std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", static_cast<unsigned>(v));
  return buf;
}
inline std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace detail

/// Expected file size of a profile (bytes).
inline std::size_t profile_file_size(std::size_t patient_id_size, std::size_t dof,
                                     std::size_t basis_size) {
  return kProfileHeaderSize + patient_id_size + 8 * dof * basis_size + 32 + 4;
}

/// The file bytes of `p`. Throws ProfileError(kMalformed) for an inconsistent profile.
inline std::vector<std::uint8_t> encode_profile(const LearnedProfile& p) {
  using C = ProfileError::Code;
  const std::string_view src = "<encode>";
  if (p.dof < 1) detail::profile_error(C::kMalformed, src, "DOF " + std::to_string(p.dof) + " < 1");
  if (p.basis_size < 1)
    detail::profile_error(C::kMalformed, src,
                          "basis size " + std::to_string(p.basis_size) + " < 1");
  if (p.k_hat.size() != static_cast<std::size_t>(p.dof) * static_cast<std::size_t>(p.basis_size))
    detail::profile_error(C::kMalformed, src,
                          std::to_string(p.k_hat.size()) + " coefficients for DOF×N = " +
                              std::to_string(p.dof) + "×" + std::to_string(p.basis_size));
  if (p.patient_id.size() > kProfileMaxPatientId)
    detail::profile_error(C::kMalformed, src, "patient id longer than 256 bytes");
  const std::size_t size = profile_file_size(p.patient_id.size(), static_cast<std::size_t>(p.dof),
                                             static_cast<std::size_t>(p.basis_size));
  std::vector<std::uint8_t> b;
  b.reserve(size);
  b.insert(b.end(), kProfileMagic.begin(), kProfileMagic.end());
  detail::put_u32(b, kProfileFormatVersion);
  detail::put_u32(b, static_cast<std::uint32_t>(size));
  detail::put_u32(b, static_cast<std::uint32_t>(p.dof));
  detail::put_u32(b, static_cast<std::uint32_t>(p.basis_size));
  detail::put_f64(b, p.omega_rad_s);
  detail::put_f64(b, p.learned_time_s);
  detail::put_u32(b, static_cast<std::uint32_t>(p.patient_id.size()));
  b.insert(b.end(), p.patient_id.begin(), p.patient_id.end());
  for (double v : p.k_hat) detail::put_f64(b, v);
  for (double v : p.l_hat) detail::put_f64(b, v);
  detail::put_u32(b, crc32(b.data(), b.size()));
  return b;
}

/// Parses and checks file bytes (everything that does not need the
/// controller). `source` names the file in messages. Throws ProfileError.
inline LearnedProfile decode_profile(const std::uint8_t* data, std::size_t size,
                                     std::string_view source = "<memory>") {
  using C = ProfileError::Code;
  if (size < 16)
    detail::profile_error(
        C::kTruncated, source,
        "truncated: " + std::to_string(size) + " bytes, shorter than the 16-byte file header");
  for (std::size_t k = 0; k < kProfileMagic.size(); ++k)
    if (data[k] != kProfileMagic[k])
      detail::profile_error(C::kBadMagic, source, "not an rlc learned-profile file (bad magic)");
  const std::uint32_t version = detail::get_u32(data + 8);
  if (version != kProfileFormatVersion)
    detail::profile_error(C::kUnsupportedVersion, source,
                          "unsupported format version " + std::to_string(version) +
                              " (this build reads version " +
                              std::to_string(kProfileFormatVersion) + ")");
  const std::uint32_t declared = detail::get_u32(data + 12);
  if (size < declared || size < kProfileHeaderSize + 36)
    detail::profile_error(C::kTruncated, source,
                          "truncated: header says " + std::to_string(declared) +
                              " bytes, file has " + std::to_string(size));
  if (size > declared)
    detail::profile_error(C::kSizeMismatch, source,
                          "size mismatch: header says " + std::to_string(declared) +
                              " bytes, file has " + std::to_string(size));
  const std::uint32_t stored_crc = detail::get_u32(data + size - 4);
  const std::uint32_t crc = crc32(data, size - 4);
  if (stored_crc != crc)
    detail::profile_error(C::kChecksum, source,
                          "checksum mismatch (stored " + detail::hex32(stored_crc) + ", computed " +
                              detail::hex32(crc) + "): file is corrupt");
  LearnedProfile p;
  const std::uint32_t dof = detail::get_u32(data + 16);
  const std::uint32_t n = detail::get_u32(data + 20);
  p.omega_rad_s = detail::get_f64(data + 24);
  p.learned_time_s = detail::get_f64(data + 32);
  const std::uint32_t id_size = detail::get_u32(data + 40);
  if (dof < 1 || dof > 64 || n < 1 || n > (1u << 20) || id_size > kProfileMaxPatientId)
    detail::profile_error(C::kMalformed, source,
                          "impossible header (DOF " + std::to_string(dof) + ", N " +
                              std::to_string(n) + ", id length " + std::to_string(id_size) + ")");
  if (profile_file_size(id_size, dof, n) != size)
    detail::profile_error(C::kSizeMismatch, source,
                          "size mismatch: DOF " + std::to_string(dof) + ", N " + std::to_string(n) +
                              " need " + std::to_string(profile_file_size(id_size, dof, n)) +
                              " bytes, file has " + std::to_string(size));
  if (!(std::isfinite(p.omega_rad_s) && p.omega_rad_s > 0))
    detail::profile_error(C::kMalformed, source, "gait omega " + detail::num(p.omega_rad_s));
  p.dof = static_cast<int>(dof);
  p.basis_size = static_cast<int>(n);
  const std::uint8_t* q = data + kProfileHeaderSize;
  p.patient_id.assign(reinterpret_cast<const char*>(q), id_size);
  q += id_size;
  p.k_hat.resize(std::size_t(dof) * n);
  for (auto& v : p.k_hat) {
    v = detail::get_f64(q);
    q += 8;
    if (!std::isfinite(v)) detail::profile_error(C::kMalformed, source, "non-finite coefficient");
  }
  for (auto& v : p.l_hat) {
    v = detail::get_f64(q);
    q += 8;
    if (!(std::isfinite(v) && v >= 0))
      detail::profile_error(C::kMalformed, source, "L_hat component " + detail::num(v));
  }
  return p;
}

inline LearnedProfile decode_profile(const std::vector<std::uint8_t>& bytes,
                                     std::string_view source = "<memory>") {
  return decode_profile(bytes.data(), bytes.size(), source);
}

/// Writes `path` (via `path`.tmp and a rename). Throws ProfileError(kIo).
inline void save_profile(const std::string& path, const LearnedProfile& p) {
  const auto bytes = encode_profile(p);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) detail::profile_error(ProfileError::Code::kIo, path, "cannot open " + tmp);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    f.flush();
    if (!f) detail::profile_error(ProfileError::Code::kIo, path, "write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    detail::profile_error(ProfileError::Code::kIo, path, "rename of " + tmp + " failed");
  }
}

/// Reads and checks `path` (decode_profile). Throws ProfileError.
inline LearnedProfile load_profile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) detail::profile_error(ProfileError::Code::kIo, path, "cannot open for reading");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                        std::istreambuf_iterator<char>());
  if (f.bad()) detail::profile_error(ProfileError::Code::kIo, path, "read failed");
  return decode_profile(bytes, path);
}

/// The learned state of an RLC (RepetitiveLearningController or anything with
/// disturbance_learner(), impedance_law(), trajectory()).
template <typename Controller>
LearnedProfile capture_profile(const Controller& controller, std::string patient_id,
                               double learned_time_s = 0) {
  const auto& learner = controller.disturbance_learner();
  const auto& k = learner.coefficients();
  LearnedProfile p;
  p.patient_id = std::move(patient_id);
  p.dof = static_cast<int>(k.rows());
  p.basis_size = static_cast<int>(k.cols());
  p.omega_rad_s = static_cast<double>(controller.trajectory().omega_rad_s());
  p.learned_time_s = learned_time_s;
  p.k_hat.resize(static_cast<std::size_t>(k.size()));
  for (Eigen::Index j = 0; j < k.cols(); ++j)
    for (Eigen::Index i = 0; i < k.rows(); ++i)
      p.k_hat[static_cast<std::size_t>(j * k.rows() + i)] = static_cast<double>(k(i, j));
  const auto& l = controller.impedance_law().estimate();
  for (int c = 0; c < 4; ++c) p.l_hat[static_cast<std::size_t>(c)] = static_cast<double>(l[c]);
  return p;
}

/// Installs `p` into `controller`, all or nothing (file comment). `source`
/// names the file in messages; a non-empty `expected_patient` must match.
/// Throws ProfileError; the controller is unchanged when it does.
template <typename Controller>
void apply_profile(Controller& controller, const LearnedProfile& p,
                   std::string_view expected_patient = {}, std::string_view source = "<memory>") {
  using C = ProfileError::Code;
  using Scalar = typename Controller::Vector::Scalar;
  constexpr int kDof = Controller::Vector::RowsAtCompileTime;
  auto& learner = controller.disturbance_learner();
  auto& law = controller.impedance_law();
  if (p.dof != kDof)
    detail::profile_error(C::kDofMismatch, source,
                          "DOF mismatch: file has " + std::to_string(p.dof) + ", controller has " +
                              std::to_string(kDof));
  if (p.basis_size != learner.size())
    detail::profile_error(C::kBasisSizeMismatch, source,
                          "basis size mismatch: file has N = " + std::to_string(p.basis_size) +
                              ", controller has N = " + std::to_string(learner.size()));
  const double omega = static_cast<double>(controller.trajectory().omega_rad_s());
  if (!(std::abs(p.omega_rad_s - omega) <= 1e-9 * omega))
    detail::profile_error(C::kPeriodMismatch, source,
                          "gait period mismatch: file has omega = " + detail::num(p.omega_rad_s) +
                              " rad/s (T = " + detail::num(p.period_s()) +
                              " s), controller has omega = " + detail::num(omega) +
                              " rad/s (T = " + detail::num(2 * kPi<double> / omega) + " s)");
  if (!expected_patient.empty() && p.patient_id != expected_patient)
    detail::profile_error(C::kPatientMismatch, source,
                          "patient mismatch: file is for '" + p.patient_id + "', expected '" +
                              std::string(expected_patient) + "'");
  if (p.k_hat.size() != static_cast<std::size_t>(kDof) * static_cast<std::size_t>(p.basis_size))
    detail::profile_error(C::kMalformed, source, "coefficient count does not match DOF×N");

  Eigen::Matrix<Scalar, kDof, Eigen::Dynamic> k(kDof, p.basis_size);
  const auto& k_max = learner.bound_nm();
  for (int j = 0; j < p.basis_size; ++j)
    for (int i = 0; i < kDof; ++i) {
      const double v = p.k_hat[static_cast<std::size_t>(j * kDof + i)];
      const Scalar s = static_cast<Scalar>(v);
      if (!(std::isfinite(s) && std::abs(s) <= k_max[i]))
        detail::profile_error(C::kOutOfBounds, source,
                              "k_hat(" + std::to_string(i) + "," + std::to_string(j) + ") = " +
                                  detail::num(v) + " beyond the controller's bound k_max[" +
                                  std::to_string(i) + "] = " + detail::num(double(k_max[i])));
      k(i, j) = s;
    }
  Eigen::Matrix<Scalar, 4, 1> l;
  const auto& l_max = law.config().l_max;
  for (int c = 0; c < 4; ++c) {
    const double v = p.l_hat[static_cast<std::size_t>(c)];
    l[c] = static_cast<Scalar>(v);
    if (!(std::isfinite(l[c]) && l[c] >= Scalar(0) && l[c] <= l_max[c]))
      detail::profile_error(C::kOutOfBounds, source,
                            "L_hat[" + std::to_string(c) + "] = " + detail::num(v) +
                                " outside [0, L_max = " + detail::num(double(l_max[c])) + "]");
  }
  // Everything is checked: both imports succeed. Keep the old k̂ anyway so
  // that an unexpected refusal of L̂ cannot leave a half-loaded state.
  const auto old_k = learner.coefficients().eval();
  if (learner.import_coefficients(k) != LearnerStatus::kOk)
    detail::profile_error(C::kOutOfBounds, source, "coefficients refused by the learner");
  if (law.set_estimate(l) != LearnerStatus::kOk) {
    (void)learner.import_coefficients(old_k);
    detail::profile_error(C::kOutOfBounds, source, "L_hat refused by the impedance law");
  }
}

/// load_profile + apply_profile.
template <typename Controller>
LearnedProfile load_profile_into(Controller& controller, const std::string& path,
                                 std::string_view expected_patient = {}) {
  LearnedProfile p = load_profile(path);
  apply_profile(controller, p, expected_patient, path);
  return p;
}

}  // namespace rlc
