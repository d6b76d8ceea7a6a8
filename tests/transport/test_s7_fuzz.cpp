// Seeded fuzz loop over the S7 reply parsers: >= 1 000 000 random and mutated
// frames (bit flips, byte stores, truncation, extension, length-field lies,
// re-fragmentation, splices) built from replies captured from a Snap7 server.
// Every frame sits in an exactly sized heap block, so ASan (RLC_SANITIZE=ON)
// catches any read past its end. Each parser must return a status; whatever
// it accepts must satisfy the wire-format invariants checked here.
#include "rlc/transport/s7/s7_protocol.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using rlc::TransportStatus;
using Bytes = std::vector<std::uint8_t>;
namespace s7 = rlc::s7;

Bytes hex(const std::string& h) {
  Bytes b;
  for (std::size_t i = 0; i + 1 < h.size(); i += 2)
    b.push_back(static_cast<std::uint8_t>(std::stoul(h.substr(i, 2), nullptr, 16)));
  return b;
}

/// A reply frame as sent by a Snap7 server (node-snap7 1.0.9) to rlc's client,
/// with the PDU reference and read size of the job it answered.
struct Seed {
  const char* what;
  Bytes frame;
  std::uint16_t ref;
  std::size_t read_size;  // bytes requested (read replies)
};

std::vector<Seed> captured_seeds() {
  return {
      {"connection confirm", hex("0300001611d00001000100c0010ac1020100c2020101"), 0, 0},
      {"setup reply (PDU 480)", hex("0300001b02f080320300000001000800000000f0000001000101e0"), 1,
       0},
      {"write ok", hex("0300001602f0803203000000020002000100000501ff"), 2, 0},
      {"read 6 bytes", hex("0300001f02f0803203000000030002000a00000401ff0400303f8000001234"), 3, 6},
      {"read: no such DB", hex("0300001902f08032030000000400020004000004010a000004"), 4, 6},
      {"read: out of range", hex("0300001902f080320300000005000200040000040105000004"), 5, 6},
      {"write: no such DB", hex("0300001602f08032030000000600020001000005010a"), 6, 0},
      {"write: out of range", hex("0300001602f080320300000007000200010000050105"), 7, 0},
      {"read 100 bytes",
       hex("0300007d02f0803203000000080002006800000401ff0403203f8000001234" +
           std::string(2 * 94, '0')),
       8, 100},
      {"read 5 bytes (odd)", hex("0300001e02f0803203000000090002000900000401ff0400288000001234"), 9,
       5},
  };
}

/// Splits the S7 PDU of a single-DT frame into `parts` DT frames.
Bytes refragment(const Bytes& frame, int parts) {
  if (frame.size() <= 7) return frame;
  const Bytes pdu(frame.begin() + 7, frame.end());
  Bytes out;
  const std::size_t step =
      (pdu.size() + static_cast<std::size_t>(parts) - 1) / static_cast<std::size_t>(parts);
  for (std::size_t off = 0; off < pdu.size(); off += step) {
    const std::size_t n = std::min(step, pdu.size() - off);
    const std::size_t len = 7 + n;
    Bytes f = {0x03,
               0x00,
               static_cast<std::uint8_t>(len >> 8),
               static_cast<std::uint8_t>(len),
               0x02,
               0xF0,
               static_cast<std::uint8_t>(off + n == pdu.size() ? 0x80 : 0x00)};
    f.insert(f.end(), pdu.begin() + static_cast<std::ptrdiff_t>(off),
             pdu.begin() + static_cast<std::ptrdiff_t>(off + n));
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n); }
  std::uint8_t byte() { return static_cast<std::uint8_t>(rng_()); }
  std::uint8_t interesting() {
    static constexpr std::uint8_t v[] = {0x00, 0x01, 0x02, 0x03, 0x04, 0x07, 0x09, 0x0A,
                                         0x32, 0x7F, 0x80, 0xD0, 0xF0, 0xFE, 0xFF};
    return v[below(sizeof v)];
  }
  Bytes random_frame() {
    Bytes b(below(600));
    for (auto& x : b) x = byte();
    if (!b.empty() && below(2)) b[0] = 0x03;  // get past the first check sometimes
    if (b.size() > 1 && below(2)) b[1] = 0x00;
    return b;
  }
  /// Lies in one length field (TPKT, COTP LI, S7 param/data length, item length).
  void lie(Bytes& f) {
    static constexpr std::size_t at[] = {2, 4, 13, 15, 21};  // offsets of the length fields
    const std::size_t pos = at[below(sizeof at / sizeof at[0])];
    if (pos + 1 >= f.size()) return;
    std::uint16_t v = static_cast<std::uint16_t>(f[pos] << 8 | f[pos + 1]);
    switch (below(5)) {
      case 0:
        v = static_cast<std::uint16_t>(v + 1);
        break;
      case 1:
        v = static_cast<std::uint16_t>(v - 1);
        break;
      case 2:
        v = 0;
        break;
      case 3:
        v = 0xFFFF;
        break;
      default:
        v = static_cast<std::uint16_t>(rng_());
        break;
    }
    if (pos == 4) {  // LI is one byte
      f[pos] = static_cast<std::uint8_t>(v);
      return;
    }
    f[pos] = static_cast<std::uint8_t>(v >> 8);
    f[pos + 1] = static_cast<std::uint8_t>(v);
  }
  void mutate(Bytes& f, const std::vector<Seed>& seeds) {
    const std::size_t rounds = 1 + below(4);
    for (std::size_t r = 0; r < rounds; ++r) {
      switch (below(8)) {
        case 0:  // bit flips
          for (std::size_t k = 1 + below(8); k > 0 && !f.empty(); --k)
            f[below(f.size())] ^= static_cast<std::uint8_t>(1u << below(8));
          break;
        case 1:
          if (!f.empty()) f[below(f.size())] = interesting();
          break;
        case 2:
          if (!f.empty()) f[below(f.size())] = byte();
          break;
        case 3:  // truncate
          f.resize(below(f.size() + 1));
          break;
        case 4:  // extend
          for (std::size_t k = 1 + below(16); k > 0; --k) f.push_back(byte());
          break;
        case 5:
          lie(f);
          break;
        case 6: {  // splice with another seed
          const Bytes& o = seeds[below(seeds.size())].frame;
          const std::size_t cut = below(f.size() + 1);
          f.resize(cut);
          f.insert(f.end(), o.begin() + static_cast<std::ptrdiff_t>(below(o.size())), o.end());
          break;
        }
        default:  // re-fragment, then keep mutating
          f = refragment(f, 2 + static_cast<int>(below(4)));
          break;
      }
    }
  }

 private:
  std::mt19937_64 rng_;
};

/// Exactly sized heap copy (ASan red zones right after the last byte).
struct Exact {
  explicit Exact(const Bytes& b)
      : size(b.size()), data(new std::uint8_t[b.empty() ? 1 : b.size()]) {
    if (!b.empty()) std::memcpy(data.get(), b.data(), b.size());
  }
  std::span<const std::uint8_t> span() const { return {data.get(), size}; }
  std::size_t size;
  std::unique_ptr<std::uint8_t[]> data;
};

std::uint16_t be16(std::span<const std::uint8_t> p, std::size_t at) {
  return static_cast<std::uint16_t>(p[at] << 8 | p[at + 1]);
}

struct Tally {
  std::map<std::string, std::map<TransportStatus, std::uint64_t>> by_parser;
  void add(const char* parser, TransportStatus s) { ++by_parser[parser][s]; }
};

bool is_valid_status(TransportStatus s) {
  return static_cast<int>(s) <= static_cast<int>(TransportStatus::kIncomplete);
}

/// Runs every parser over one input and checks what they accept.
void run_parsers(const Bytes& input, std::uint16_t ref, std::size_t read_size, Tally& tally) {
  const Exact in(input);
  const auto bytes = in.span();

  std::size_t tpdu = 0;
  const auto cc = s7::parse_connection_confirm(bytes, tpdu);
  ASSERT_TRUE(is_valid_status(cc));
  tally.add("connection_confirm", cc);
  if (cc == TransportStatus::kOk) {
    ASSERT_GE(bytes.size(), 11u);
    ASSERT_EQ(bytes[5] & 0xF0, 0xD0);
    ASSERT_EQ(be16(bytes, 2), bytes.size());
    ASSERT_TRUE(tpdu == 65535 || (tpdu >= 128 && tpdu <= 8192));
  }

  std::array<std::uint8_t, 480> storage{};
  s7::PduReassembler r(storage);
  std::size_t used = 0;
  const auto cf = s7::consume_frames(bytes, r, used);
  ASSERT_TRUE(is_valid_status(cf));
  tally.add("consume_frames", cf);
  ASSERT_LE(used, bytes.size());
  ASSERT_LE(r.pdu().size(), storage.size());

  // The S7 parsers see the reassembled PDU, and also the raw input as a PDU.
  Bytes pdu_bytes = cf == TransportStatus::kOk ? Bytes(r.pdu().begin(), r.pdu().end()) : input;
  const Exact pdu_in(pdu_bytes);
  const auto pdu = pdu_in.span();

  std::uint16_t peek = 0;
  tally.add("peek_pdu_ref", s7::peek_pdu_ref(pdu, peek));

  s7::ReplyError err;
  std::uint16_t pdu_len = 0;
  const auto su = s7::parse_setup_reply(pdu, ref, pdu_len, err);
  ASSERT_TRUE(is_valid_status(su));
  tally.add("setup_reply", su);
  if (su == TransportStatus::kOk) {
    ASSERT_EQ(pdu.size(), 20u);
    ASSERT_EQ(pdu_len, be16(pdu, 18));
    ASSERT_GT(pdu_len, 0);
  }

  const Exact dest_block(Bytes(read_size, 0xCD));
  const std::span<std::uint8_t> dest(dest_block.data.get(), read_size);
  const auto rd = s7::parse_read_reply(pdu, ref, dest, err);
  ASSERT_TRUE(is_valid_status(rd));
  tally.add("read_reply", rd);
  if (rd == TransportStatus::kOk) {
    ASSERT_GE(pdu.size(), 18u + read_size);
    ASSERT_EQ(pdu[0], 0x32);
    ASSERT_EQ(pdu[1], 0x03);
    ASSERT_EQ(be16(pdu, 4), ref);
    ASSERT_EQ(pdu[14], 0xFF);
    ASSERT_EQ(12u + be16(pdu, 6) + be16(pdu, 8), pdu.size());
    if (read_size > 0) {
      ASSERT_EQ(std::memcmp(dest.data(), pdu.data() + 18, read_size), 0);
    }
  } else if (rd != TransportStatus::kProtocolError && rd != TransportStatus::kPeerError) {
    ASSERT_NE(err.item_return_code, 0xFF);  // an item status comes from an item code
    ASSERT_EQ(rd, s7::map_item_return_code(err.item_return_code));
  }

  const auto wr = s7::parse_write_reply(pdu, ref, err);
  ASSERT_TRUE(is_valid_status(wr));
  tally.add("write_reply", wr);
  if (wr == TransportStatus::kOk) {
    ASSERT_EQ(pdu.size(), 15u);
    ASSERT_EQ(pdu[14], 0xFF);
  }
}

TEST(S7Fuzz, CapturedSeedsParse) {
  // Sanity: the unmutated captured replies are accepted by the right parser.
  const auto seeds = captured_seeds();
  std::size_t tpdu = 0;
  EXPECT_EQ(s7::parse_connection_confirm(seeds[0].frame, tpdu), TransportStatus::kOk);
  EXPECT_EQ(tpdu, 1024u);
  for (std::size_t i = 1; i < seeds.size(); ++i) {
    std::array<std::uint8_t, 480> storage{};
    s7::PduReassembler r(storage);
    std::size_t used = 0;
    ASSERT_EQ(s7::consume_frames(seeds[i].frame, r, used), TransportStatus::kOk) << seeds[i].what;
    s7::ReplyError err;
    Bytes dest(seeds[i].read_size);
    std::uint16_t pdu = 0;
    TransportStatus s;
    if (i == 1)
      s = s7::parse_setup_reply(r.pdu(), seeds[i].ref, pdu, err);
    else if (seeds[i].read_size > 0)
      s = s7::parse_read_reply(r.pdu(), seeds[i].ref, dest, err);
    else
      s = s7::parse_write_reply(r.pdu(), seeds[i].ref, err);
    const std::string what = seeds[i].what;
    const TransportStatus expect =
        what.find("no such") != std::string::npos        ? TransportStatus::kNoSuchObject
        : what.find("out of range") != std::string::npos ? TransportStatus::kAddressError
                                                         : TransportStatus::kOk;
    EXPECT_EQ(s, expect) << what;
  }
}

TEST(S7Fuzz, MillionMutatedAndRandomFrames) {
  const auto seeds = captured_seeds();
  constexpr std::uint64_t kFrames = 1'000'000;
  Mutator m(0x5EED5EEDull);
  Tally tally;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < kFrames; ++i) {
    Bytes f;
    std::uint16_t ref = 0;
    std::size_t read_size = 0;
    if (i % 8 == 0) {
      f = m.random_frame();
      ref = static_cast<std::uint16_t>(m.below(16));
      read_size = m.below(480);
    } else {
      const Seed& s = seeds[m.below(seeds.size())];
      f = s.frame;
      ref = s.ref;
      read_size = m.below(4) == 0 ? m.below(480) : s.read_size;
      if (i % 16 == 1)
        f = refragment(f, 2 + static_cast<int>(m.below(5)));  // valid, fragmented
      else
        m.mutate(f, seeds);
    }
    run_parsers(f, ref, read_size, tally);
    if (::testing::Test::HasFatalFailure()) {
      std::string h;
      for (auto b : f) h += "0123456789abcdef"[b >> 4], h += "0123456789abcdef"[b & 15];
      FAIL() << "frame " << i << ": " << h;
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::uint64_t total = 0;
  for (const auto& [parser, counts] : tally.by_parser) {
    std::string line;
    std::uint64_t n = 0;
    for (const auto& [status, c] : counts) {
      line += std::string(rlc::to_string(status)) + "=" + std::to_string(c) + " ";
      n += c;
    }
    EXPECT_EQ(n, kFrames) << parser;
    total += n;
    std::printf("%-20s %s\n", parser.c_str(), line.c_str());
  }
  std::printf("%llu frames in %.2f s\n", static_cast<unsigned long long>(kFrames), s);
  EXPECT_EQ(total, 6 * kFrames);  // six parsers per frame
  // The mix reaches deep: every parser both accepts and refuses some frames.
  for (const char* p : {"consume_frames", "setup_reply", "read_reply", "write_reply"}) {
    EXPECT_GT(tally.by_parser[p][TransportStatus::kOk], 1000u) << p;
    EXPECT_GT(tally.by_parser[p][TransportStatus::kProtocolError], 1000u) << p;
  }
  EXPECT_GT(tally.by_parser["read_reply"][TransportStatus::kNoSuchObject], 1000u);
  EXPECT_GT(tally.by_parser["consume_frames"][TransportStatus::kIncomplete], 1000u);
}

}  // namespace
