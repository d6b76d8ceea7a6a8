// S7 frame builders and reply parsers against frames written by hand from
// the wire format (docs/s7-protocol.md).
#include "rlc/transport/s7/s7_protocol.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

namespace {

using rlc::TransportStatus;
using Bytes = std::vector<std::uint8_t>;
namespace s7 = rlc::s7;

Bytes built(std::size_t n, const std::array<std::uint8_t, 1024>& buf) {
  return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
}

TEST(S7Frames, TsapFromRackAndSlot) {
  EXPECT_EQ(s7::remote_tsap(s7::ConnectionType::kPG, 0, 1), 0x0101);
  EXPECT_EQ(s7::remote_tsap(s7::ConnectionType::kPG, 0, 2), 0x0102);
  EXPECT_EQ(s7::remote_tsap(s7::ConnectionType::kOP, 1, 3), 0x0223);  // 2<<8 | 1<<5 | 3
  EXPECT_EQ(s7::remote_tsap(s7::ConnectionType::kBasic, 7, 31), 0x03FF);
}

TEST(S7Frames, ConnectionRequestBytes) {
  std::array<std::uint8_t, 1024> buf{};
  const auto n = s7::build_connection_request(buf, 0x0100, 0x0101);
  const Bytes expect = {0x03, 0x00, 0x00, 0x16, 0x11, 0xE0, 0x00, 0x00, 0x00, 0x01, 0x00,
                        0xC0, 0x01, 0x0A, 0xC1, 0x02, 0x01, 0x00, 0xC2, 0x02, 0x01, 0x01};
  EXPECT_EQ(built(n, buf), expect);
  std::array<std::uint8_t, 21> small{};
  EXPECT_EQ(s7::build_connection_request(small, 0x0100, 0x0101), 0u);
}

TEST(S7Frames, SetupCommunicationBytes) {
  std::array<std::uint8_t, 1024> buf{};
  const auto n = s7::build_setup_communication(buf, 0x1234, 480);
  const Bytes expect = {0x03, 0x00, 0x00, 0x19, 0x02, 0xF0, 0x80,                    // TPKT, DT
                        0x32, 0x01, 0x00, 0x00, 0x12, 0x34, 0x00, 0x08, 0x00, 0x00,  // job
                        0xF0, 0x00, 0x00, 0x01, 0x00, 0x01, 0x01, 0xE0};
  EXPECT_EQ(built(n, buf), expect);
}

TEST(S7Frames, ReadRequestBytes) {
  std::array<std::uint8_t, 1024> buf{};
  // DB 5, byte 10, 462 bytes: address = 10·8 = 0x50, count 0x01CE.
  const auto n = s7::build_read_request(buf, 7, s7::Area::kDB, 5, 10, 462);
  const Bytes expect = {0x03, 0x00, 0x00, 0x1F, 0x02, 0xF0, 0x80, 0x32, 0x01, 0x00, 0x00,
                        0x00, 0x07, 0x00, 0x0E, 0x00, 0x00, 0x04, 0x01, 0x12, 0x0A, 0x10,
                        0x02, 0x01, 0xCE, 0x00, 0x05, 0x84, 0x00, 0x00, 0x50};
  EXPECT_EQ(built(n, buf), expect);
  EXPECT_EQ(s7::build_read_request(buf, 7, s7::Area::kDB, 5, 0x200000, 1), 0u);  // > 24-bit
  EXPECT_EQ(s7::build_read_request(buf, 7, s7::Area::kDB, 5, 0, 0), 0u);
}

TEST(S7Frames, WriteRequestBytes) {
  std::array<std::uint8_t, 1024> buf{};
  const std::uint8_t data[3] = {0xAA, 0xBB, 0xCC};
  // DB 300 (0x012C), byte 0x1FFFFF (largest): address 0xFFFFF8.
  const auto n = s7::build_write_request(buf, 0xFFFF, s7::Area::kDB, 300, 0x1FFFFF, data);
  const Bytes expect = {0x03, 0x00, 0x00, 0x26, 0x02, 0xF0, 0x80,                    // 38 bytes
                        0x32, 0x01, 0x00, 0x00, 0xFF, 0xFF, 0x00, 0x0E, 0x00, 0x07,  // dl 4+3
                        0x05, 0x01, 0x12, 0x0A, 0x10, 0x02, 0x00, 0x03, 0x01, 0x2C, 0x84,
                        0xFF, 0xFF, 0xF8, 0x00, 0x04, 0x00, 0x18, 0xAA, 0xBB, 0xCC};
  EXPECT_EQ(built(n, buf), expect);
  EXPECT_EQ(n, s7::kIsoHeaderSize + s7::kWriteJobOverhead + 3);
}

// --- parsers -----------------------------------------------------------------

Bytes iso(const Bytes& s7pdu, bool last = true) {
  Bytes f = {0x03, 0x00, 0x00, 0x00, 0x02, 0xF0, static_cast<std::uint8_t>(last ? 0x80 : 0x00)};
  f.insert(f.end(), s7pdu.begin(), s7pdu.end());
  f[2] = static_cast<std::uint8_t>(f.size() >> 8);
  f[3] = static_cast<std::uint8_t>(f.size());
  return f;
}

Bytes read_reply(std::uint16_t ref, std::uint8_t rc, std::uint8_t ts, const Bytes& data,
                 std::uint16_t len_field) {
  Bytes p = {0x32,
             0x03,
             0x00,
             0x00,
             static_cast<std::uint8_t>(ref >> 8),
             static_cast<std::uint8_t>(ref),
             0x00,
             0x02,
             0x00,
             0x00,
             0x00,
             0x00,
             0x04,
             0x01,
             rc,
             ts,
             static_cast<std::uint8_t>(len_field >> 8),
             static_cast<std::uint8_t>(len_field)};
  p.insert(p.end(), data.begin(), data.end());
  const std::size_t dl = 4 + data.size();
  p[8] = static_cast<std::uint8_t>(dl >> 8);
  p[9] = static_cast<std::uint8_t>(dl);
  return p;
}

TEST(S7Parse, ConnectionConfirm) {
  const Bytes cc = {0x03, 0x00, 0x00, 0x16, 0x11, 0xD0, 0x00, 0x01, 0x00, 0x01, 0x00,
                    0xC0, 0x01, 0x0A, 0xC1, 0x02, 0x01, 0x00, 0xC2, 0x02, 0x01, 0x01};
  std::size_t tpdu = 0;
  EXPECT_EQ(s7::parse_connection_confirm(cc, tpdu), TransportStatus::kOk);
  EXPECT_EQ(tpdu, 1024u);
  Bytes dr = cc;
  dr[5] = 0x80;  // Disconnect Request instead of Connection Confirm
  EXPECT_EQ(s7::parse_connection_confirm(dr, tpdu), TransportStatus::kConnectionRejected);
  Bytes lie = cc;
  lie[4] = 0x40;  // LI beyond the frame
  EXPECT_EQ(s7::parse_connection_confirm(lie, tpdu), TransportStatus::kProtocolError);
  Bytes shortened(cc.begin(), cc.end() - 1);  // TPKT length says 22, 21 given
  EXPECT_EQ(s7::parse_connection_confirm(shortened, tpdu), TransportStatus::kProtocolError);
  Bytes bad_opt = cc;
  bad_opt[13] = 0x20;  // TPDU size 2^32
  EXPECT_EQ(s7::parse_connection_confirm(bad_opt, tpdu), TransportStatus::kProtocolError);
}

TEST(S7Parse, SetupReply) {
  const Bytes p = {0x32, 0x03, 0x00, 0x00, 0x00, 0x05, 0x00, 0x08, 0x00, 0x00,
                   0x00, 0x00, 0xF0, 0x00, 0x00, 0x01, 0x00, 0x01, 0x00, 0xF0};
  std::uint16_t pdu = 0;
  s7::ReplyError err;
  EXPECT_EQ(s7::parse_setup_reply(p, 5, pdu, err), TransportStatus::kOk);
  EXPECT_EQ(pdu, 240);
  EXPECT_EQ(s7::parse_setup_reply(p, 6, pdu, err), TransportStatus::kProtocolError);  // ref
  Bytes e = p;
  e[10] = 0x81;
  e[11] = 0x04;
  EXPECT_EQ(s7::parse_setup_reply(e, 5, pdu, err), TransportStatus::kPeerError);
  EXPECT_EQ(err.error_class, 0x81);
  EXPECT_EQ(err.error_code, 0x04);
}

TEST(S7Parse, ReadReplyData) {
  const Bytes data = {1, 2, 3, 4, 5};
  std::array<std::uint8_t, 5> out{};
  s7::ReplyError err;
  // Transport size 04: length in bits (40).
  EXPECT_EQ(s7::parse_read_reply(read_reply(9, 0xFF, 0x04, data, 40), 9, out, err),
            TransportStatus::kOk);
  EXPECT_EQ(Bytes(out.begin(), out.end()), data);
  // Transport size 09: length in bytes.
  out.fill(0);
  EXPECT_EQ(s7::parse_read_reply(read_reply(9, 0xFF, 0x09, data, 5), 9, out, err),
            TransportStatus::kOk);
  EXPECT_EQ(Bytes(out.begin(), out.end()), data);
  // Length field lies: 48 bits for 5 bytes, or 5 bits.
  EXPECT_EQ(s7::parse_read_reply(read_reply(9, 0xFF, 0x04, data, 48), 9, out, err),
            TransportStatus::kProtocolError);
  EXPECT_EQ(s7::parse_read_reply(read_reply(9, 0xFF, 0x04, data, 5), 9, out, err),
            TransportStatus::kProtocolError);
  // Fewer bytes than asked for.
  std::array<std::uint8_t, 6> six{};
  EXPECT_EQ(s7::parse_read_reply(read_reply(9, 0xFF, 0x04, data, 40), 9, six, err),
            TransportStatus::kProtocolError);
  // Wrong PDU reference.
  EXPECT_EQ(s7::parse_read_reply(read_reply(9, 0xFF, 0x04, data, 40), 10, out, err),
            TransportStatus::kProtocolError);
  // Header data length disagrees with the PDU size.
  auto r = read_reply(9, 0xFF, 0x04, data, 40);
  r[9] += 1;
  EXPECT_EQ(s7::parse_read_reply(r, 9, out, err), TransportStatus::kProtocolError);
}

// A read reply whose item carries one byte less than its own length field
// says (header lengths consistent, so only the item check can catch it):
// refused, and the caller's buffer is not touched.
TEST(S7Parse, ReadReplyOneByteShortIsRejected) {
  s7::ReplyError err;
  for (const std::size_t n : {std::size_t{1}, std::size_t{2}, std::size_t{5}, std::size_t{64}}) {
    Bytes data(n - 1);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i + 1);
    std::vector<std::uint8_t> out(n, 0xEE);
    // BYTE transport size (length in bits) and octet string (length in bytes).
    const auto bits = static_cast<std::uint16_t>(8 * n);
    EXPECT_EQ(s7::parse_read_reply(read_reply(3, 0xFF, 0x04, data, bits), 3, out, err),
              TransportStatus::kProtocolError)
        << n;
    EXPECT_EQ(s7::parse_read_reply(read_reply(3, 0xFF, 0x09, data, static_cast<std::uint16_t>(n)),
                                   3, out, err),
              TransportStatus::kProtocolError)
        << n;
    EXPECT_EQ(out, std::vector<std::uint8_t>(n, 0xEE)) << n;
    // The same reply with the byte present is accepted (the check is exact).
    data.push_back(static_cast<std::uint8_t>(n));
    EXPECT_EQ(s7::parse_read_reply(read_reply(3, 0xFF, 0x04, data, bits), 3, out, err),
              TransportStatus::kOk)
        << n;
    EXPECT_EQ(out, data) << n;
  }
  // Header data length one byte more than the PDU holds (the S7 header lies).
  auto r = read_reply(9, 0xFF, 0x04, {1, 2, 3, 4}, 32);
  r.pop_back();
  std::array<std::uint8_t, 4> four{};
  EXPECT_EQ(s7::parse_read_reply(r, 9, four, err), TransportStatus::kProtocolError);
  // A TPKT frame one byte short of its length field is never a whole frame.
  const Bytes f = iso(read_reply(9, 0xFF, 0x04, {1, 2, 3, 4}, 32));
  std::array<std::uint8_t, 256> storage{};
  s7::PduReassembler reasm(storage);
  std::size_t used = 0;
  EXPECT_EQ(s7::consume_frames(Bytes(f.begin(), f.end() - 1), reasm, used),
            TransportStatus::kIncomplete);
  EXPECT_EQ(used, 0u);
  s7::DataTpdu dt;
  EXPECT_EQ(s7::parse_data_tpdu(Bytes(f.begin(), f.end() - 1), dt),
            TransportStatus::kProtocolError);
}

TEST(S7Parse, ReadReplyItemCodes) {
  std::array<std::uint8_t, 4> out{};
  s7::ReplyError err;
  const std::pair<std::uint8_t, TransportStatus> codes[] = {
      {0x0A, TransportStatus::kNoSuchObject},     {0x05, TransportStatus::kAddressError},
      {0x03, TransportStatus::kAccessDenied},     {0x06, TransportStatus::kTypeNotSupported},
      {0x07, TransportStatus::kDataTypeMismatch}, {0x01, TransportStatus::kHardwareFault},
      {0x42, TransportStatus::kItemError}};
  for (const auto& [rc, status] : codes) {
    // Snap7's error item: rc, transport size 0, length 4, no data.
    EXPECT_EQ(s7::parse_read_reply(read_reply(1, rc, 0x00, {}, 4), 1, out, err), status);
    EXPECT_EQ(err.item_return_code, rc);
  }
}

TEST(S7Parse, WriteReply) {
  Bytes p = {0x32, 0x03, 0x00, 0x00, 0x00, 0x02, 0x00, 0x02,
             0x00, 0x01, 0x00, 0x00, 0x05, 0x01, 0xFF};
  s7::ReplyError err;
  EXPECT_EQ(s7::parse_write_reply(p, 2, err), TransportStatus::kOk);
  p[14] = 0x05;
  EXPECT_EQ(s7::parse_write_reply(p, 2, err), TransportStatus::kAddressError);
  p[12] = 0x04;  // a read reply's function code
  EXPECT_EQ(s7::parse_write_reply(p, 2, err), TransportStatus::kProtocolError);
  // Ack (02) with an error class and no parameters: the job failed as a whole.
  const Bytes ack = {0x32, 0x02, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x85, 0x00};
  EXPECT_EQ(s7::parse_write_reply(ack, 2, err), TransportStatus::kPeerError);
  EXPECT_EQ(err.error_class, 0x85);
}

TEST(S7Parse, FragmentedPduIsReassembled) {
  const Bytes data = {10, 20, 30, 40, 50, 60};
  const Bytes pdu = read_reply(3, 0xFF, 0x04, data, 48);
  // Three DT TPDUs: 5 + 10 + rest bytes, only the last with the EOT bit.
  Bytes stream;
  const std::size_t cuts[] = {0, 5, 15, pdu.size()};
  for (int i = 0; i < 3; ++i) {
    const auto f = iso(Bytes(pdu.begin() + static_cast<std::ptrdiff_t>(cuts[i]),
                             pdu.begin() + static_cast<std::ptrdiff_t>(cuts[i + 1])),
                       i == 2);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  std::array<std::uint8_t, 64> storage{};
  s7::PduReassembler r(storage);
  // Every prefix of the stream is incomplete; the whole stream completes.
  for (std::size_t n = 0; n < stream.size(); ++n) {
    r.reset();
    std::size_t used = 0;
    EXPECT_EQ(s7::consume_frames({stream.data(), n}, r, used), TransportStatus::kIncomplete) << n;
    EXPECT_LE(used, n);
  }
  r.reset();
  std::size_t used = 0;
  ASSERT_EQ(s7::consume_frames(stream, r, used), TransportStatus::kOk);
  EXPECT_EQ(used, stream.size());
  std::array<std::uint8_t, 6> out{};
  s7::ReplyError err;
  EXPECT_EQ(s7::parse_read_reply(r.pdu(), 3, out, err), TransportStatus::kOk);
  EXPECT_EQ(Bytes(out.begin(), out.end()), data);
  // Storage too small for the reassembled PDU.
  std::array<std::uint8_t, 20> tiny{};
  s7::PduReassembler rt(tiny);
  EXPECT_EQ(s7::consume_frames(stream, rt, used), TransportStatus::kProtocolError);
}

TEST(S7Parse, DisconnectRequestInDataStream) {
  const Bytes dr = {0x03, 0x00, 0x00, 0x0B, 0x06, 0x80, 0x00, 0x01, 0x00, 0x01, 0x00};
  std::array<std::uint8_t, 64> storage{};
  s7::PduReassembler r(storage);
  std::size_t used = 0;
  EXPECT_EQ(s7::consume_frames(dr, r, used), TransportStatus::kDisconnected);
  const Bytes not_tpkt = {0x04, 0x00, 0x00, 0x07, 0x02, 0xF0, 0x80};
  EXPECT_EQ(s7::consume_frames(not_tpkt, r, used), TransportStatus::kProtocolError);
  const Bytes too_short = {0x03, 0x00, 0x00, 0x06, 0x02, 0xF0};
  EXPECT_EQ(s7::consume_frames(too_short, r, used), TransportStatus::kProtocolError);
}

}  // namespace
