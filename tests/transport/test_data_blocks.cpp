// Command/feedback data blocks: wire encoding, documented offsets, validation.
#include "rlc/transport/s7/s7.hpp"

#include "alloc_counter.hpp"

#include "doc_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using rlc::CodecStatus;

// Independent big-endian readers (not the library's).
std::uint32_t read_be32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = v * 256u + p[i];
  return v;
}
std::uint16_t read_be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] * 256u + p[1]);
}
float read_real(const std::uint8_t* p) {
  const std::uint32_t u = read_be32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

template <typename Scalar>
rlc::BasicCommandBlock<Scalar> random_command(std::mt19937& rng) {
  std::uniform_real_distribution<double> t(0.0, 400.0);
  rlc::BasicCommandBlock<Scalar> c;
  c.mode = static_cast<rlc::PlcMode>(rng() % 4);
  c.sequence = static_cast<std::int32_t>(rng());
  c.leg_enable_mask = static_cast<std::uint16_t>(rng() % 4);
  c.fault_bits = static_cast<std::uint32_t>(rng());
  for (auto& leg : c.tension_n)
    for (int i = 0; i < rlc::kRopesPerLeg; ++i) leg[i] = static_cast<Scalar>(t(rng));
  c.apply_at_cycle = static_cast<std::int32_t>(rng());
  return c;
}

template <typename Scalar>
rlc::BasicFeedbackBlock<Scalar> random_feedback(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  rlc::BasicFeedbackBlock<Scalar> f;
  f.mode = static_cast<rlc::PlcMode>(rng() % 4);
  f.sequence_echo = static_cast<std::int32_t>(rng());
  f.cycle_counter = static_cast<std::int32_t>(rng());
  f.status_word = static_cast<std::uint16_t>(rng());
  f.leg_valid_mask = static_cast<std::uint16_t>(rng() % 4);
  f.fault_bits = static_cast<std::uint32_t>(rng());
  for (auto& leg : f.leg) {
    for (int j = 0; j < 2; ++j) {
      leg.joint_angle_rad[j] = static_cast<Scalar>(u(rng));
      leg.joint_velocity_rad_s[j] = static_cast<Scalar>(4 * u(rng));
    }
    for (int i = 0; i < 6; ++i) {
      leg.rope_length_m[i] = static_cast<Scalar>(1.0 + 0.3 * u(rng));
      leg.rope_force_n[i] = static_cast<Scalar>(200 + 60 * u(rng));
    }
  }
  return f;
}

template <typename Scalar>
Scalar as_real(Scalar v) {
  return static_cast<Scalar>(static_cast<float>(v));
}

template <typename T>
class BlockCodec : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(BlockCodec, Scalars);

TYPED_TEST(BlockCodec, CommandRoundTripsToRealPrecision) {
  using S = TypeParam;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const auto c = random_command<S>(rng);
    rlc::CommandBuffer buf;
    ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk);
    rlc::BasicCommandBlock<S> d;
    ASSERT_EQ(rlc::decode(buf, d), CodecStatus::kOk);
    EXPECT_EQ(d.mode, c.mode);
    EXPECT_EQ(d.sequence, c.sequence);
    EXPECT_EQ(d.leg_enable_mask, c.leg_enable_mask);
    EXPECT_EQ(d.fault_bits, c.fault_bits);
    EXPECT_EQ(d.apply_at_cycle, c.apply_at_cycle);
    for (int k = 0; k < rlc::kMaxLegs; ++k)
      for (int i = 0; i < rlc::kRopesPerLeg; ++i)
        EXPECT_EQ(d.tension_n[k][i], as_real(c.tension_n[k][i]));
  }
}

TYPED_TEST(BlockCodec, FeedbackRoundTripsToRealPrecision) {
  using S = TypeParam;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const auto f = random_feedback<S>(rng);
    rlc::FeedbackBuffer buf;
    ASSERT_EQ(rlc::encode(f, buf), CodecStatus::kOk);
    rlc::BasicFeedbackBlock<S> d;
    ASSERT_EQ(rlc::decode(buf, d), CodecStatus::kOk);
    EXPECT_EQ(d.mode, f.mode);
    EXPECT_EQ(d.sequence_echo, f.sequence_echo);
    EXPECT_EQ(d.cycle_counter, f.cycle_counter);
    EXPECT_EQ(d.status_word, f.status_word);
    EXPECT_EQ(d.leg_valid_mask, f.leg_valid_mask);
    EXPECT_EQ(d.fault_bits, f.fault_bits);
    for (int k = 0; k < rlc::kMaxLegs; ++k) {
      for (int j = 0; j < 2; ++j) {
        EXPECT_EQ(d.leg[k].joint_angle_rad[j], as_real(f.leg[k].joint_angle_rad[j]));
        EXPECT_EQ(d.leg[k].joint_velocity_rad_s[j], as_real(f.leg[k].joint_velocity_rad_s[j]));
      }
      for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(d.leg[k].rope_length_m[i], as_real(f.leg[k].rope_length_m[i]));
        EXPECT_EQ(d.leg[k].rope_force_n[i], as_real(f.leg[k].rope_force_n[i]));
      }
    }
  }
}

TYPED_TEST(BlockCodec, RealOneEncodesAs3F800000) {
  using S = TypeParam;
  rlc::BasicCommandBlock<S> c;
  c.tension_n[0][0] = S(1);
  c.tension_n[0][1] = S(-2);
  c.tension_n[1][5] = S(400);
  rlc::CommandBuffer buf;
  ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk);
  // IEEE-754 binary32 by hand: 1 = 0x3F800000, -2 = 0xC0000000, 400 = 1.5625·2^8 = 0x43C80000.
  const std::uint8_t one[4] = {0x3F, 0x80, 0x00, 0x00};
  const std::uint8_t minus_two[4] = {0xC0, 0x00, 0x00, 0x00};
  const std::uint8_t four_hundred[4] = {0x43, 0xC8, 0x00, 0x00};
  EXPECT_EQ(std::memcmp(&buf[16], one, 4), 0);
  EXPECT_EQ(std::memcmp(&buf[20], minus_two, 4), 0);
  EXPECT_EQ(std::memcmp(&buf[40 + 5 * 4], four_hundred, 4), 0);
}

TEST(BlockCodec, IntegersAreBigEndian) {
  rlc::CommandBlock c;
  c.mode = rlc::PlcMode::kHold;
  c.sequence = 0x01020304;
  c.leg_enable_mask = 0x0003;
  c.fault_bits = 0xA1B2C3D4u;
  c.watchdog_ms = 0x0102;
  rlc::CommandBuffer buf;
  ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk);
  const std::uint8_t head[16] = {0x00, 0x03, 0x00, 0x02, 0x01, 0x02, 0x03, 0x04,
                                 0x00, 0x03, 0x01, 0x02, 0xA1, 0xB2, 0xC3, 0xD4};
  EXPECT_EQ(std::memcmp(buf.data(), head, 16), 0);
  c.sequence = -2;
  ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk);
  const std::uint8_t minus_two[4] = {0xFF, 0xFF, 0xFF, 0xFE};
  EXPECT_EQ(std::memcmp(&buf[4], minus_two, 4), 0);
  c.apply_at_cycle = -2;  // the last DINT, at 64
  ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk);
  EXPECT_EQ(std::memcmp(&buf[64], minus_two, 4), 0);
}

// Every field of the tables sits where the table says: values set through the
// structs are found at the table's offsets by an independent reader.
TEST(BlockLayout, CommandFieldsAtTableOffsets) {
  std::mt19937 rng(3);
  const auto c = random_command<double>(rng);
  rlc::CommandBuffer buf;
  ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk);
  int checked = 0;
  for (const auto& f : rlc::command_layout::kFields) {
    const std::uint8_t* p = &buf[f.offset];
    const std::string name(f.name);
    if (name == "layout_version")
      EXPECT_EQ(read_be16(p), 3);
    else if (name == "mode")
      EXPECT_EQ(read_be16(p), static_cast<int>(c.mode));
    else if (name == "sequence")
      EXPECT_EQ(read_be32(p), static_cast<std::uint32_t>(c.sequence));
    else if (name == "leg_enable_mask")
      EXPECT_EQ(read_be16(p), c.leg_enable_mask);
    else if (name == "watchdog_ms")
      EXPECT_EQ(read_be16(p), c.watchdog_ms);
    else if (name == "fault_bits")
      EXPECT_EQ(read_be32(p), c.fault_bits);
    else if (name == "apply_at_cycle")
      EXPECT_EQ(read_be32(p), static_cast<std::uint32_t>(c.apply_at_cycle));
    else if (name == "leg[0].tension_n" || name == "leg[1].tension_n") {
      const int k = name[4] - '0';
      ASSERT_EQ(f.count, 6u);
      for (int i = 0; i < 6; ++i)
        EXPECT_EQ(read_real(p + 4 * i), static_cast<float>(c.tension_n[k][i])) << name << i;
    } else {
      ADD_FAILURE() << "field not covered by the test: " << name;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 9);
}

TEST(BlockLayout, FeedbackFieldsAtTableOffsets) {
  std::mt19937 rng(5);
  const auto fb = random_feedback<double>(rng);
  rlc::FeedbackBuffer buf;
  ASSERT_EQ(rlc::encode(fb, buf), CodecStatus::kOk);
  int checked = 0;
  for (const auto& f : rlc::feedback_layout::kFields) {
    const std::uint8_t* p = &buf[f.offset];
    const std::string name(f.name);
    auto reals = [&](const auto& v) {
      ASSERT_EQ(f.count, static_cast<std::size_t>(v.size())) << name;
      for (int i = 0; i < v.size(); ++i)
        EXPECT_EQ(read_real(p + 4 * i), static_cast<float>(v[i])) << name << i;
    };
    if (name == "layout_version")
      EXPECT_EQ(read_be16(p), 3);
    else if (name == "mode")
      EXPECT_EQ(read_be16(p), static_cast<int>(fb.mode));
    else if (name == "sequence_echo")
      EXPECT_EQ(read_be32(p), static_cast<std::uint32_t>(fb.sequence_echo));
    else if (name == "cycle_counter" || name == "cycle_counter_end")
      EXPECT_EQ(read_be32(p), static_cast<std::uint32_t>(fb.cycle_counter));
    else if (name == "status_word")
      EXPECT_EQ(read_be16(p), fb.status_word);
    else if (name == "leg_valid_mask")
      EXPECT_EQ(read_be16(p), fb.leg_valid_mask);
    else if (name == "fault_bits")
      EXPECT_EQ(read_be32(p), fb.fault_bits);
    else if (name.rfind("leg[", 0) == 0) {
      const int k = name[4] - '0';
      const std::string member = name.substr(7);
      if (member == "joint_angle_rad")
        reals(fb.leg[k].joint_angle_rad);
      else if (member == "joint_velocity_rad_s")
        reals(fb.leg[k].joint_velocity_rad_s);
      else if (member == "rope_length_m")
        reals(fb.leg[k].rope_length_m);
      else if (member == "rope_force_n")
        reals(fb.leg[k].rope_force_n);
      else
        ADD_FAILURE() << "field not covered by the test: " << name;
    } else {
      ADD_FAILURE() << "field not covered by the test: " << name;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 16);
}

TEST(BlockLayout, StandardDbAlignmentRules) {
  // Offsets by hand from the standard-DB rules: INT/WORD 2 bytes, DINT/DWORD/REAL 4,
  // everything on even offsets, no gaps.
  EXPECT_EQ(rlc::command_layout::kSize, 2u + 2 + 4 + 2 + 2 + 4 + 2 * 6 * 4 + 4);
  EXPECT_EQ(rlc::feedback_layout::kSize, 2u + 2 + 4 + 4 + 2 + 2 + 4 + 2 * (2 + 2 + 6 + 6) * 4 + 4);
  for (const auto& f : rlc::command_layout::kFields) EXPECT_EQ(f.offset % 2, 0u) << f.name;
  for (const auto& f : rlc::feedback_layout::kFields) EXPECT_EQ(f.offset % 2, 0u) << f.name;
  // The checker itself rejects an odd offset, a gap and a short block.
  constexpr std::array<rlc::BlockField, 2> odd{
      {{"a", 0, rlc::S7Type::kInt, 1, "-"}, {"b", 3, rlc::S7Type::kInt, 1, "-"}}};
  constexpr std::array<rlc::BlockField, 2> gap{
      {{"a", 0, rlc::S7Type::kInt, 1, "-"}, {"b", 4, rlc::S7Type::kInt, 1, "-"}}};
  constexpr std::array<rlc::BlockField, 2> ok{
      {{"a", 0, rlc::S7Type::kInt, 1, "-"}, {"b", 2, rlc::S7Type::kReal, 3, "-"}}};
  static_assert(!rlc::is_standard_db_layout(odd, 5));
  static_assert(!rlc::is_standard_db_layout(gap, 6));
  static_assert(rlc::is_standard_db_layout(ok, 14));
  static_assert(!rlc::is_standard_db_layout(ok, 16));
}

// --- the documentation table is the code's table ---------------------------

using rlc::test::doc_table;

std::string type_text(const rlc::BlockField& f) {
  const std::string t(rlc::s7_type_name(f.type));
  if (f.count == 1) return t;
  return "Array[0.." + std::to_string(f.count - 1) + "] of " + t;
}

template <std::size_t N>
void expect_doc_matches(const std::string& marker, const std::array<rlc::BlockField, N>& fields) {
  const auto rows = doc_table(marker);
  ASSERT_EQ(rows.size(), N) << marker;
  for (std::size_t i = 0; i < N; ++i) {
    EXPECT_EQ(rows[i].offset, fields[i].offset) << rows[i].name;
    EXPECT_EQ(rows[i].name, fields[i].name);
    EXPECT_EQ(rows[i].type, type_text(fields[i])) << rows[i].name;
    EXPECT_EQ(rows[i].unit, fields[i].unit) << rows[i].name;
  }
}

TEST(BlockLayout, DocTablesMatchCode) {
  expect_doc_matches("<!-- rlc:command-block -->", rlc::command_layout::kFields);
  expect_doc_matches("<!-- rlc:feedback-block -->", rlc::feedback_layout::kFields);
}

// --- validation --------------------------------------------------------------

TYPED_TEST(BlockCodec, DecodeRefusesWrongLayoutVersion) {
  using S = TypeParam;
  std::mt19937 rng(13);
  rlc::FeedbackBuffer fbuf;
  ASSERT_EQ(rlc::encode(random_feedback<S>(rng), fbuf), CodecStatus::kOk);
  rlc::CommandBuffer cbuf;
  ASSERT_EQ(rlc::encode(random_command<S>(rng), cbuf), CodecStatus::kOk);
  for (const std::uint16_t bad : {0x0000, 0x0001, 0x0002, 0x0004, 0x0300, 0xFFFF}) {
    fbuf[0] = static_cast<std::uint8_t>(bad >> 8);
    fbuf[1] = static_cast<std::uint8_t>(bad);
    cbuf[0] = fbuf[0];
    cbuf[1] = fbuf[1];
    rlc::BasicFeedbackBlock<S> f;
    f.cycle_counter = 77;
    EXPECT_EQ(rlc::decode(fbuf, f), CodecStatus::kBadLayoutVersion);
    EXPECT_EQ(f.cycle_counter, 77);  // untouched
    rlc::BasicCommandBlock<S> c;
    c.sequence = 78;
    EXPECT_EQ(rlc::decode(cbuf, c), CodecStatus::kBadLayoutVersion);
    EXPECT_EQ(c.sequence, 78);
  }
}

TYPED_TEST(BlockCodec, DecodeRefusesNonFiniteRealAnywhere) {
  using S = TypeParam;
  std::mt19937 rng(17);
  rlc::FeedbackBuffer good;
  ASSERT_EQ(rlc::encode(random_feedback<S>(rng), good), CodecStatus::kOk);
  const std::uint8_t patterns[3][4] = {{0x7F, 0xC0, 0x00, 0x00},   // quiet NaN
                                       {0xFF, 0x80, 0x00, 0x00},   // -Inf
                                       {0x7F, 0x80, 0x00, 0x01}};  // signalling NaN
  int positions = 0;
  for (const auto& field : rlc::feedback_layout::kFields) {
    if (field.type != rlc::S7Type::kReal) continue;
    for (std::size_t i = 0; i < field.count; ++i, ++positions)
      for (const auto& pat : patterns) {
        auto buf = good;
        std::memcpy(&buf[field.offset + 4 * i], pat, 4);
        rlc::BasicFeedbackBlock<S> f;
        f.sequence_echo = 99;
        EXPECT_EQ(rlc::decode(buf, f), CodecStatus::kNonFinite) << field.name << i;
        EXPECT_EQ(f.sequence_echo, 99);
      }
  }
  EXPECT_EQ(positions, 2 * (2 + 2 + 6 + 6));
  rlc::CommandBuffer cbuf;
  ASSERT_EQ(rlc::encode(random_command<S>(rng), cbuf), CodecStatus::kOk);
  std::memcpy(&cbuf[40], patterns[0], 4);
  rlc::BasicCommandBlock<S> c;
  EXPECT_EQ(rlc::decode(cbuf, c), CodecStatus::kNonFinite);
}

TYPED_TEST(BlockCodec, DecodeRefusesBadModeAndLegMask) {
  using S = TypeParam;
  std::mt19937 rng(19);
  rlc::FeedbackBuffer good;
  ASSERT_EQ(rlc::encode(random_feedback<S>(rng), good), CodecStatus::kOk);
  rlc::BasicFeedbackBlock<S> f;
  auto buf = good;
  buf[2] = 0x00;
  buf[3] = 0x04;  // mode 4
  EXPECT_EQ(rlc::decode(buf, f), CodecStatus::kBadMode);
  buf[2] = 0xFF;
  buf[3] = 0xFF;  // mode -1
  EXPECT_EQ(rlc::decode(buf, f), CodecStatus::kBadMode);
  buf = good;
  buf[14] = 0x00;
  buf[15] = 0x04;  // leg 2 does not exist
  EXPECT_EQ(rlc::decode(buf, f), CodecStatus::kBadLegMask);
}

TYPED_TEST(BlockCodec, EncodeRefusesBadValuesAndLeavesBufferUntouched) {
  using S = TypeParam;
  rlc::CommandBuffer buf;
  buf.fill(0xAB);
  const auto before = buf;
  rlc::BasicCommandBlock<S> c;
  c.tension_n[1][3] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(rlc::encode(c, buf), CodecStatus::kNonFinite);
  c.tension_n[1][3] = std::numeric_limits<S>::infinity();
  EXPECT_EQ(rlc::encode(c, buf), CodecStatus::kNonFinite);
  c.tension_n[1][3] = 0;
  c.leg_enable_mask = 0x8;
  EXPECT_EQ(rlc::encode(c, buf), CodecStatus::kBadLegMask);
  c.leg_enable_mask = 1;
  c.mode = static_cast<rlc::PlcMode>(9);
  EXPECT_EQ(rlc::encode(c, buf), CodecStatus::kBadMode);
  EXPECT_EQ(buf, before);
  if constexpr (std::is_same_v<S, double>) {
    rlc::CommandBlock big;
    big.tension_n[0][0] = 1e39;  // beyond float range
    EXPECT_EQ(rlc::encode(big, buf), CodecStatus::kOutOfRange);
    EXPECT_EQ(buf, before);
  }
}

TYPED_TEST(BlockCodec, EncodeDecodeDoNotAllocate) {
  using S = TypeParam;
  std::mt19937 rng(23);
  const auto c = random_command<S>(rng);
  const auto f = random_feedback<S>(rng);
  rlc::CommandBuffer cbuf;
  rlc::FeedbackBuffer fbuf;
  rlc::BasicCommandBlock<S> c2;
  rlc::BasicFeedbackBlock<S> f2;
  int ok = 0;
  rlc::test::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    ok += rlc::encode(c, cbuf) == CodecStatus::kOk;
    ok += rlc::decode(cbuf, c2) == CodecStatus::kOk;
    ok += rlc::encode(f, fbuf) == CodecStatus::kOk;
    ok += rlc::decode(fbuf, f2) == CodecStatus::kOk;
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(ok, 4000);
}

// --- the transport concept ---------------------------------------------------

struct ThrowingTransport {  // not noexcept: must not satisfy the concept
  rlc::TransportStatus write_command(const rlc::CommandBlock&, rlc::Deadline) {
    return rlc::TransportStatus::kOk;
  }
  rlc::TransportStatus read_feedback(rlc::FeedbackBlock&, rlc::Deadline) {
    return rlc::TransportStatus::kOk;
  }
};
struct MinimalTransport {
  rlc::TransportStatus write_command(const rlc::CommandBlock&, rlc::Deadline) noexcept {
    return rlc::TransportStatus::kOk;
  }
  rlc::TransportStatus read_feedback(rlc::FeedbackBlock&, rlc::Deadline) noexcept {
    return rlc::TransportStatus::kOk;
  }
};

TEST(PlcTransportConcept, AcceptsNoexceptImplementationsOnly) {
  static_assert(rlc::PlcTransport<rlc::S7Transport>);
  static_assert(rlc::PlcTransport<MinimalTransport>);
  static_assert(!rlc::PlcTransport<ThrowingTransport>);
  static_assert(!rlc::PlcTransport<int>);
  SUCCEED();
}

}  // namespace

// A read across a PLC update: the head of the block from one cycle, the tail
// from the next. Any split point between the two counters is detected, and the
// caller's block is left untouched.
TEST(BlockCodec, TornFeedbackIsDetectedAtEverySplit) {
  std::mt19937 rng(11);
  auto older = random_feedback<double>(rng);
  auto newer = random_feedback<double>(rng);
  older.cycle_counter = 41;
  newer.cycle_counter = 42;
  rlc::FeedbackBuffer a, b;
  ASSERT_EQ(rlc::encode(older, a), CodecStatus::kOk);
  ASSERT_EQ(rlc::encode(newer, b), CodecStatus::kOk);
  const auto sentinel = random_feedback<double>(rng);
  int torn = 0;
  for (std::size_t split = rlc::feedback_layout::kCycleCounter + 4;
       split <= rlc::feedback_layout::kCycleCounterEnd; split += 2) {
    rlc::FeedbackBuffer mixed = a;
    std::copy(b.begin() + static_cast<std::ptrdiff_t>(split), b.end(),
              mixed.begin() + static_cast<std::ptrdiff_t>(split));
    auto out = sentinel;
    EXPECT_EQ(rlc::decode(mixed, out), CodecStatus::kTornBlock) << "split at " << split;
    EXPECT_EQ(out.cycle_counter, sentinel.cycle_counter);
    EXPECT_EQ(rlc::transport_status(CodecStatus::kTornBlock), rlc::TransportStatus::kTornBlock);
    ++torn;
  }
  EXPECT_EQ(torn, (148 - 12) / 2 + 1);
  rlc::BasicFeedbackBlock<double> whole;
  EXPECT_EQ(rlc::decode(b, whole), CodecStatus::kOk);
  EXPECT_EQ(whole.cycle_counter, 42);
}

// watchdog_ms: 1 and 1000 are the documented bounds; 0 and 1001 are refused
// both ways (the PC never writes them, a PLC-side decoder rejects them).
TEST(BlockCodec, CommandWatchdogTimeBounds) {
  rlc::CommandBlock c;
  rlc::CommandBuffer buf;
  for (const int ms : {1, 1000}) {
    c.watchdog_ms = static_cast<std::uint16_t>(ms);
    ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk) << ms;
    rlc::CommandBlock back;
    ASSERT_EQ(rlc::decode(buf, back), CodecStatus::kOk) << ms;
    EXPECT_EQ(back.watchdog_ms, ms);
  }
  for (const int ms : {0, 1001, 65535}) {
    c.watchdog_ms = static_cast<std::uint16_t>(ms);
    EXPECT_EQ(rlc::encode(c, buf), CodecStatus::kOutOfRange) << ms;
    c.watchdog_ms = 100;
    ASSERT_EQ(rlc::encode(c, buf), CodecStatus::kOk);
    buf[10] = static_cast<std::uint8_t>(ms >> 8);
    buf[11] = static_cast<std::uint8_t>(ms & 0xFF);
    rlc::CommandBlock back;
    EXPECT_EQ(rlc::decode(buf, back), CodecStatus::kOutOfRange) << ms;
  }
}
