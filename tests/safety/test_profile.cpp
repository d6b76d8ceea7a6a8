// Learned-profile files: CRC-32 against its published check value, bit-exact
// round trip, the documented byte layout decoded by hand, and every corrupt
// or mismatched file refused with its own message and the controller's state
// left bit-identical.
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/learning/learned_profile.hpp>
#include <rlc/safety/safety.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using Code = rlc::ProfileError::Code;

template <typename S>
using Traj = rlc::JointTrajectory<S, 2, 8>;
template <typename S>
using Ctrl = rlc::RepetitiveLearningController<S, 2, Traj<S>>;

template <typename S>
Traj<S> gait(double omega = 2.094) {
  const S k = S(3.141592653589793 / 180.0);
  return Traj<S>(
      {rlc::presets::paper_hip_deg<S>().scaled(k), rlc::presets::paper_knee_deg<S>().scaled(k)},
      S(omega));
}

template <typename S>
rlc::RlcGains<S, 2> gains(int n = 100) {
  auto g = rlc::presets::tuned_default<S>();
  g.basis_size = n;
  return g;
}

// Random learned state inside the bounds (k̂ ∈ ±k_max, L̂ ∈ [0, L̄]): every bit
// of the mantissas is exercised.
template <typename S>
void fill(Ctrl<S>& c, unsigned seed) {
  std::mt19937_64 rng(seed);
  auto& l = c.disturbance_learner();
  Eigen::Matrix<S, 2, Eigen::Dynamic> k(2, l.size());
  for (int j = 0; j < l.size(); ++j)
    for (int i = 0; i < 2; ++i) {
      std::uniform_real_distribution<double> u(-double(l.bound_nm()[i]), double(l.bound_nm()[i]));
      k(i, j) = S(u(rng));
    }
  ASSERT_EQ(l.import_coefficients(k), rlc::LearnerStatus::kOk);
  Eigen::Matrix<S, 4, 1> lh;
  for (int m = 0; m < 4; ++m) {
    std::uniform_real_distribution<double> u(0.0, double(c.gains().l_max[m]));
    lh[m] = S(u(rng));
  }
  ASSERT_EQ(c.impedance_law().set_estimate(lh), rlc::LearnerStatus::kOk);
}

// Bit pattern of the learned state (k̂ then L̂).
template <typename S>
std::vector<unsigned char> bits(const Ctrl<S>& c) {
  const auto& k = c.disturbance_learner().coefficients();
  const auto& l = c.impedance_law().estimate();
  std::vector<unsigned char> b(sizeof(S) * std::size_t(k.size() + 4));
  std::memcpy(b.data(), k.data(), sizeof(S) * std::size_t(k.size()));
  std::memcpy(b.data() + sizeof(S) * std::size_t(k.size()), l.data(), sizeof(S) * 4);
  return b;
}

std::string temp_path(const std::string& name) {
  static int counter = 0;
  return ::testing::TempDir() + "rlc_profile_" + std::to_string(::getpid()) + "_" + name + "_" +
         std::to_string(counter++) + ".bin";
}

void write_all(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

// Loading `bytes` into `target` must fail with `code` and a message
// containing `needle`, leaving the learned state bit-identical.
template <typename S>
void expect_refused(Ctrl<S>& target, const std::vector<std::uint8_t>& bytes, Code code,
                    const std::string& needle, const char* what) {
  const auto before = bits(target);
  const std::string path = temp_path(what);
  write_all(path, bytes);
  try {
    rlc::load_profile_into(target, path);
    ADD_FAILURE() << what << ": accepted";
  } catch (const rlc::ProfileError& e) {
    EXPECT_EQ(int(e.code()), int(code)) << what << ": " << e.what();
    const std::string m = e.what();
    EXPECT_NE(m.find(needle), std::string::npos) << what << ": '" << m << "'";
    EXPECT_NE(m.find(path), std::string::npos) << what << ": message names the file: " << m;
  }
  EXPECT_EQ(bits(target), before) << what << ": state changed on refusal";
  std::remove(path.c_str());
}

template <typename T>
class ProfileTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ProfileTyped, Scalars);

TEST(Crc32, PublishedCheckValueAndIncrementalUse) {
  const char* s = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s);
  EXPECT_EQ(rlc::crc32(p, 9), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(rlc::crc32(p, 0), 0u);
  EXPECT_EQ(rlc::crc32_update(rlc::crc32(p, 4), p + 4, 5), 0xCBF43926u);
  constexpr std::uint8_t abc[3] = {'a', 'b', 'c'};
  static_assert(rlc::crc32(abc, 3) == 0x352441C2u);  // usable at compile time; zlib's crc32("abc")
  // Every single-bit error in a 64-byte block changes the CRC.
  std::vector<std::uint8_t> b(64);
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::uint8_t(i * 37 + 11);
  const auto ref = rlc::crc32(b.data(), b.size());
  for (std::size_t i = 0; i < b.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      b[i] ^= std::uint8_t(1u << bit);
      EXPECT_NE(rlc::crc32(b.data(), b.size()), ref);
      b[i] ^= std::uint8_t(1u << bit);
    }
}

TYPED_TEST(ProfileTyped, RoundTripIsBitExactAndTheControllersAgree) {
  using S = TypeParam;
  Ctrl<S> a(gait<S>(), gains<S>());
  fill(a, 7);
  const std::string path = temp_path("roundtrip");
  rlc::save_profile(path, rlc::capture_profile(a, "patient-0042", 1234.5));
  EXPECT_FALSE(std::ifstream(path + ".tmp").good()) << "temporary file left behind";

  Ctrl<S> b(gait<S>(), gains<S>());
  fill(b, 99);  // a different state, entirely overwritten by the load
  ASSERT_NE(bits(a), bits(b));
  const auto p = rlc::load_profile_into(b, path, "patient-0042");
  EXPECT_EQ(bits(a), bits(b));
  EXPECT_EQ(p.patient_id, "patient-0042");
  EXPECT_EQ(p.learned_time_s, 1234.5);
  EXPECT_EQ(p.dof, 2);
  EXPECT_EQ(p.basis_size, 100);

  // Same learned state ⇒ the same torque, to the bit, on the same input.
  rlc::ControlInput<S, 2> in;
  in.phase = S(0.37);
  in.time_s = S(12);
  in.dt_s = S(0.001);
  in.position_rad =
      gait<S>().at_phase(in.phase).position + Eigen::Matrix<S, 2, 1>(S(0.01), S(-0.02));
  in.velocity_rad_s = gait<S>().at_phase(in.phase).velocity;
  const auto oa = a.update(in), ob = b.update(in);
  EXPECT_EQ(std::memcmp(oa.torque_nm.data(), ob.torque_nm.data(), sizeof(S) * 2), 0);
  std::remove(path.c_str());
}

TEST(Profile, FileLayoutIsTheDocumentedOne) {
  Ctrl<double> c(gait<double>(), gains<double>(20));
  fill(c, 3);
  const auto bytes = rlc::encode_profile(rlc::capture_profile(c, "ab", 2.0));
  // Little-endian readers written here, offsets from the header comment.
  const auto u32 = [&](std::size_t o) {
    return std::uint32_t(bytes[o]) | std::uint32_t(bytes[o + 1]) << 8 |
           std::uint32_t(bytes[o + 2]) << 16 | std::uint32_t(bytes[o + 3]) << 24;
  };
  const auto f64 = [&](std::size_t o) {
    std::uint64_t u = 0;
    for (int k = 7; k >= 0; --k) u = (u << 8) | bytes[o + std::size_t(k)];
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  };
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(bytes.data()), 7), "RLCPROF");
  EXPECT_EQ(bytes[7], 0);
  EXPECT_EQ(u32(8), 1u);  // version
  const std::size_t expected = 44 + 2 + 8 * 2 * 20 + 32 + 4;
  EXPECT_EQ(bytes.size(), expected);
  EXPECT_EQ(u32(12), expected);
  EXPECT_EQ(u32(16), 2u);
  EXPECT_EQ(u32(20), 20u);
  EXPECT_EQ(f64(24), 2.094);
  EXPECT_EQ(f64(32), 2.0);
  EXPECT_EQ(u32(40), 2u);
  EXPECT_EQ(bytes[44], 'a');
  EXPECT_EQ(bytes[45], 'b');
  const auto& k = c.disturbance_learner().coefficients();
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 2; ++i) EXPECT_EQ(f64(46 + 8 * std::size_t(j * 2 + i)), k(i, j));
  for (int m = 0; m < 4; ++m)
    EXPECT_EQ(f64(46 + 320 + 8 * std::size_t(m)), c.impedance_law().estimate()[m]);
  EXPECT_EQ(u32(bytes.size() - 4), rlc::crc32(bytes.data(), bytes.size() - 4));
}

class ProfileRefusal : public ::testing::Test {
 protected:
  void SetUp() override {
    fill(source_, 11);
    fill(target_, 12);
    good_ = rlc::encode_profile(rlc::capture_profile(source_, "p1"));
  }
  Ctrl<double> source_{gait<double>(), gains<double>()};
  Ctrl<double> target_{gait<double>(), gains<double>()};
  std::vector<std::uint8_t> good_;
};

TEST_F(ProfileRefusal, GoodFileIsAcceptedByTheSameFixture) {
  // The control experiment of the refusals below.
  const std::string path = temp_path("good");
  write_all(path, good_);
  EXPECT_NO_THROW(rlc::load_profile_into(target_, path, "p1"));
  EXPECT_EQ(bits(target_), bits(source_));
  std::remove(path.c_str());
}

TEST_F(ProfileRefusal, BadChecksum) {
  // One flipped bit anywhere after the size field: coefficients, L̂, id, ω,
  // DOF, N, the CRC itself.
  for (std::size_t at : {std::size_t(16), std::size_t(20), std::size_t(25), std::size_t(44),
                         std::size_t(100), good_.size() - 20, good_.size() - 1}) {
    auto b = good_;
    b[at] ^= 0x10;
    expect_refused(target_, b, Code::kChecksum, "checksum mismatch", "flip");
  }
}

TEST_F(ProfileRefusal, Truncated) {
  for (std::size_t len = 0; len < good_.size(); len += (len < 64 ? 1 : 97)) {
    auto b = good_;
    b.resize(len);
    expect_refused(target_, b, Code::kTruncated, "truncated", "truncated");
  }
  auto b = good_;
  b.pop_back();
  expect_refused(target_, b, Code::kTruncated, "truncated", "truncated_by_one");
}

TEST_F(ProfileRefusal, TrailingBytes) {
  auto b = good_;
  b.push_back(0);
  expect_refused(target_, b, Code::kSizeMismatch, "size mismatch", "trailing");
}

TEST_F(ProfileRefusal, BadMagic) {
  auto b = good_;
  b[0] = 'X';
  expect_refused(target_, b, Code::kBadMagic, "not an rlc learned-profile file", "magic");
}

TEST_F(ProfileRefusal, WrongVersion) {
  auto b = good_;
  b[8] = 2;  // version 2, little-endian
  expect_refused(target_, b, Code::kUnsupportedVersion, "unsupported format version 2", "version");
}

TEST_F(ProfileRefusal, WrongBasisSize) {
  Ctrl<double> n50(gait<double>(), gains<double>(50));
  fill(n50, 5);
  const auto b = rlc::encode_profile(rlc::capture_profile(n50, "p1"));
  expect_refused(target_, b, Code::kBasisSizeMismatch, "file has N = 50, controller has N = 100",
                 "basis");
}

TEST_F(ProfileRefusal, WrongDof) {
  using T1 = rlc::JointTrajectory<double, 1, 8>;
  const T1 knee({rlc::presets::paper_knee_deg<double>().scaled(3.141592653589793 / 180)}, 2.094);
  auto g = rlc::RlcGains<double, 1>{};
  g.basis_size = 100;
  rlc::RepetitiveLearningController<double, 1, T1> one(knee, g);
  const auto b = rlc::encode_profile(rlc::capture_profile(one, "p1"));
  expect_refused(target_, b, Code::kDofMismatch, "DOF mismatch: file has 1, controller has 2",
                 "dof");
}

TEST_F(ProfileRefusal, WrongPeriod) {
  Ctrl<double> fast(gait<double>(2.5), gains<double>());
  fill(fast, 5);
  const auto b = rlc::encode_profile(rlc::capture_profile(fast, "p1"));
  // T = 2π/2.5 = 2.5132741228718345 s.
  expect_refused(target_, b, Code::kPeriodMismatch, "T = 2.51327412287", "period");
}

TEST_F(ProfileRefusal, WrongPatient) {
  const auto before = bits(target_);
  const auto p = rlc::decode_profile(good_);
  try {
    rlc::apply_profile(target_, p, "p2");
    ADD_FAILURE();
  } catch (const rlc::ProfileError& e) {
    EXPECT_EQ(e.code(), Code::kPatientMismatch);
    EXPECT_NE(std::string(e.what()).find("'p1', expected 'p2'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bits(target_), before);
}

TEST_F(ProfileRefusal, CoefficientsBeyondThisControllersBound) {
  auto g = gains<double>();
  g.k_max_nm << 5, 3;  // source's k̂ are up to 50 / 30 N·m
  Ctrl<double> tight(gait<double>(), g);
  expect_refused(tight, good_, Code::kOutOfBounds, "beyond the controller's bound", "kmax");
}

TEST_F(ProfileRefusal, ImpedanceBoundBeyondLBarIsNotHalfLoaded) {
  // k̂ fits, L̂ does not: nothing at all may be installed.
  auto g = gains<double>();
  g.l_max << 1e-3, 1e-3, 1e-3, 1e-3;
  Ctrl<double> tight(gait<double>(), g);
  expect_refused(tight, good_, Code::kOutOfBounds, "L_hat[", "lmax");
}

TEST(Profile, MissingFileAndNonFiniteContent) {
  Ctrl<double> c(gait<double>(), gains<double>());
  try {
    rlc::load_profile_into(c, ::testing::TempDir() + "does/not/exist.bin");
    ADD_FAILURE();
  } catch (const rlc::ProfileError& e) {
    EXPECT_EQ(e.code(), Code::kIo);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
  // A NaN coefficient with a valid checksum (a buggy writer): malformed.
  auto p = rlc::capture_profile(c, "x");
  p.k_hat[3] = std::numeric_limits<double>::quiet_NaN();
  const auto b = rlc::encode_profile(p);
  try {
    rlc::decode_profile(b);
    ADD_FAILURE();
  } catch (const rlc::ProfileError& e) {
    EXPECT_EQ(e.code(), Code::kMalformed);
  }
  // Inconsistent profiles are refused on the way out too.
  p.k_hat.pop_back();
  EXPECT_THROW(rlc::encode_profile(p), rlc::ProfileError);
}

TEST(Profile, FloatProfileLoadsIntoADoubleControllerExactly) {
  Ctrl<float> f(gait<float>(), gains<float>());
  fill(f, 21);
  Ctrl<double> d(gait<double>(2.094f), gains<double>());  // ω as the float trajectory has it
  rlc::apply_profile(d, rlc::decode_profile(rlc::encode_profile(rlc::capture_profile(f, "x"))));
  const auto& kf = f.disturbance_learner().coefficients();
  const auto& kd = d.disturbance_learner().coefficients();
  for (int j = 0; j < kf.cols(); ++j)
    for (int i = 0; i < 2; ++i) EXPECT_EQ(double(kf(i, j)), kd(i, j));
}

}  // namespace
