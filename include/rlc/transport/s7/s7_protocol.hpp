// S7 protocol over ISO-on-TCP (RFC 1006 TPKT + ISO 8073 COTP class 0), the
// subset a Snap7-style client needs: connect, Setup Communication, Read Var
// and Write Var of byte ranges. Wire format: docs/s7-protocol.md; status
// mapping: docs/s7-data-blocks.md, "The link".
//
// Everything here is a pure function over byte spans (no I/O, no allocation,
// noexcept): builders fill a caller's buffer, parsers validate every length
// field against the bytes actually given and return a TransportStatus.
// S7Client drives them over a socket; the fuzz test drives them directly.
#pragma once

#include "rlc/transport/s7/big_endian.hpp"
#include "rlc/transport/status.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace rlc::s7 {

inline constexpr std::size_t kTpktHeaderSize = 4;
inline constexpr std::size_t kCotpDtHeaderSize = 3;                                 // 02 F0 80
inline constexpr std::size_t kIsoHeaderSize = kTpktHeaderSize + kCotpDtHeaderSize;  // 7
inline constexpr std::size_t kJobHeaderSize = 10;  // S7 header of a job
inline constexpr std::size_t kAckHeaderSize = 12;  // S7 header of an ack / ack-data
inline constexpr std::size_t kItemSpecSize = 12;
/// Read Var reply overhead: ack header + function/count + item header.
inline constexpr std::size_t kReadReplyOverhead = kAckHeaderSize + 2 + 4;  // 18
/// Write Var job overhead: job header + function/count + item spec + item header.
inline constexpr std::size_t kWriteJobOverhead = kJobHeaderSize + 2 + kItemSpecSize + 4;  // 28
inline constexpr std::size_t kReadJobSize = kJobHeaderSize + 2 + kItemSpecSize;           // 24
inline constexpr std::size_t kConnectionRequestSize = 22;
inline constexpr std::size_t kSetupJobSize = kJobHeaderSize + 8;  // 18
/// Largest byte address a 24-bit bit address can name.
inline constexpr std::uint32_t kMaxByteAddress = 0x1FFFFF;
/// Smallest negotiated PDU the client accepts.
inline constexpr std::uint16_t kMinPduLength = 64;

/// Connection type in the high byte of the called TSAP.
enum class ConnectionType : std::uint8_t { kPG = 1, kOP = 2, kBasic = 3 };

/// Memory area codes of a Read/Write Var item.
enum class Area : std::uint8_t { kInputs = 0x81, kOutputs = 0x82, kFlags = 0x83, kDB = 0x84 };

/// Called (remote) TSAP = (type << 8) | (rack << 5) | slot; rack 0..7, slot 0..31.
constexpr std::uint16_t remote_tsap(ConnectionType type, unsigned rack, unsigned slot) noexcept {
  return static_cast<std::uint16_t>((unsigned(type) << 8) | ((rack & 0x07u) << 5) | (slot & 0x1Fu));
}

/// Error details of the last reply (for diagnostics next to the status).
struct ReplyError {
  std::uint8_t error_class{0};          ///< S7 header error class (0 = fine)
  std::uint8_t error_code{0};           ///< S7 header error code
  std::uint8_t item_return_code{0xFF};  ///< data item return code (0xFF = success)
};

/// Maps a Read/Write Var item return code to a status (0xFF = kOk): 0x0A no
/// such DB, 0x05 past the DB's end, 0x03 PUT/GET not permitted, 0x06 transport
/// size not supported, 0x07 data type inconsistent, 0x01 hardware fault; any
/// other code is kItemError (S7Client::last_reply_error() keeps it). COTP
/// DR/ER (rack, slot or TSAP refused) is kConnectionRejected, a non-zero error
/// class/code of the job kPeerError.
constexpr TransportStatus map_item_return_code(std::uint8_t rc) noexcept {
  switch (rc) {
    case 0xFF:
      return TransportStatus::kOk;
    case 0x0A:
      return TransportStatus::kNoSuchObject;
    case 0x05:
      return TransportStatus::kAddressError;
    case 0x03:
      return TransportStatus::kAccessDenied;
    case 0x06:
      return TransportStatus::kTypeNotSupported;
    case 0x07:
      return TransportStatus::kDataTypeMismatch;
    case 0x01:
      return TransportStatus::kHardwareFault;
    default:
      return TransportStatus::kItemError;
  }
}

// ---------------------------------------------------------------------------
// Builders. Each returns the frame size written, or 0 when `out` is too small
// or an argument cannot be encoded.

namespace detail {
inline void put_iso_dt_header(std::uint8_t* p, std::size_t frame_size) noexcept {
  p[0] = 0x03;
  p[1] = 0x00;
  be::put_u16(p + 2, static_cast<std::uint16_t>(frame_size));
  p[4] = 0x02;  // COTP length indicator
  p[5] = 0xF0;  // DT
  p[6] = 0x80;  // last data unit
}
inline void put_job_header(std::uint8_t* p, std::uint16_t pdu_ref, std::size_t param_len,
                           std::size_t data_len) noexcept {
  p[0] = 0x32;
  p[1] = 0x01;  // job
  p[2] = 0x00;
  p[3] = 0x00;
  be::put_u16(p + 4, pdu_ref);
  be::put_u16(p + 6, static_cast<std::uint16_t>(param_len));
  be::put_u16(p + 8, static_cast<std::uint16_t>(data_len));
}
inline void put_item_spec(std::uint8_t* p, Area area, std::uint16_t db, std::uint32_t start_byte,
                          std::uint16_t count) noexcept {
  p[0] = 0x12;  // variable specification
  p[1] = 0x0A;  // length of the rest
  p[2] = 0x10;  // syntax id: S7ANY
  p[3] = 0x02;  // transport size BYTE
  be::put_u16(p + 4, count);
  be::put_u16(p + 6, area == Area::kDB ? db : std::uint16_t{0});
  p[8] = static_cast<std::uint8_t>(area);
  be::put_u24(p + 9, start_byte << 3);
}
}  // namespace detail

/// COTP Connection Request (22 bytes): TPDU size 1024, calling/called TSAPs.
inline std::size_t build_connection_request(std::span<std::uint8_t> out, std::uint16_t local_tsap,
                                            std::uint16_t called_tsap) noexcept {
  if (out.size() < kConnectionRequestSize) return 0;
  const std::uint8_t f[kConnectionRequestSize] = {0x03,
                                                  0x00,
                                                  0x00,
                                                  0x16,  // TPKT, length 22
                                                  0x11,
                                                  0xE0,
                                                  0x00,
                                                  0x00,
                                                  0x00,
                                                  0x01,
                                                  0x00,  // LI 17, CR, dst ref 0, src ref 1, class 0
                                                  0xC0,
                                                  0x01,
                                                  0x0A,  // TPDU size 2^10
                                                  0xC1,
                                                  0x02,
                                                  static_cast<std::uint8_t>(local_tsap >> 8),
                                                  static_cast<std::uint8_t>(local_tsap),
                                                  0xC2,
                                                  0x02,
                                                  static_cast<std::uint8_t>(called_tsap >> 8),
                                                  static_cast<std::uint8_t>(called_tsap)};
  std::memcpy(out.data(), f, sizeof f);
  return kConnectionRequestSize;
}

/// Setup Communication job (25 bytes): max AmQ 1/1, requested PDU length.
inline std::size_t build_setup_communication(std::span<std::uint8_t> out, std::uint16_t pdu_ref,
                                             std::uint16_t requested_pdu) noexcept {
  constexpr std::size_t size = kIsoHeaderSize + kSetupJobSize;
  if (out.size() < size) return 0;
  std::uint8_t* p = out.data();
  detail::put_iso_dt_header(p, size);
  detail::put_job_header(p + kIsoHeaderSize, pdu_ref, 8, 0);
  std::uint8_t* par = p + kIsoHeaderSize + kJobHeaderSize;
  par[0] = 0xF0;
  par[1] = 0x00;
  be::put_u16(par + 2, 1);  // max AmQ calling
  be::put_u16(par + 4, 1);  // max AmQ called
  be::put_u16(par + 6, requested_pdu);
  return size;
}

/// Read Var job for `count` bytes from `start_byte` (31 bytes).
inline std::size_t build_read_request(std::span<std::uint8_t> out, std::uint16_t pdu_ref, Area area,
                                      std::uint16_t db, std::uint32_t start_byte,
                                      std::uint16_t count) noexcept {
  constexpr std::size_t size = kIsoHeaderSize + kReadJobSize;
  if (out.size() < size || start_byte > kMaxByteAddress || count == 0) return 0;
  std::uint8_t* p = out.data();
  detail::put_iso_dt_header(p, size);
  detail::put_job_header(p + kIsoHeaderSize, pdu_ref, 2 + kItemSpecSize, 0);
  std::uint8_t* par = p + kIsoHeaderSize + kJobHeaderSize;
  par[0] = 0x04;  // Read Var
  par[1] = 0x01;  // one item
  detail::put_item_spec(par + 2, area, db, start_byte, count);
  return size;
}

/// Write Var job of `data` to `start_byte` (35 + data.size() bytes).
inline std::size_t build_write_request(std::span<std::uint8_t> out, std::uint16_t pdu_ref,
                                       Area area, std::uint16_t db, std::uint32_t start_byte,
                                       std::span<const std::uint8_t> data) noexcept {
  const std::size_t n = data.size();
  const std::size_t size = kIsoHeaderSize + kWriteJobOverhead + n;
  if (out.size() < size || start_byte > kMaxByteAddress || n == 0 || n > 0x1FFF) return 0;
  std::uint8_t* p = out.data();
  detail::put_iso_dt_header(p, size);
  detail::put_job_header(p + kIsoHeaderSize, pdu_ref, 2 + kItemSpecSize, 4 + n);
  std::uint8_t* par = p + kIsoHeaderSize + kJobHeaderSize;
  par[0] = 0x05;  // Write Var
  par[1] = 0x01;
  detail::put_item_spec(par + 2, area, db, start_byte, static_cast<std::uint16_t>(n));
  std::uint8_t* d = par + 2 + kItemSpecSize;
  d[0] = 0x00;  // reserved
  d[1] = 0x04;  // transport size BYTE/WORD/DWORD: length in bits
  be::put_u16(d + 2, static_cast<std::uint16_t>(n * 8));
  std::memcpy(d + 4, data.data(), n);
  return size;
}

// ---------------------------------------------------------------------------
// Frame parsers (ISO layers).

/// Reads a TPKT header: kIncomplete when fewer than 4 bytes, kProtocolError
/// unless `03 00` and a length >= 7; else kOk with the whole frame's size.
inline TransportStatus parse_tpkt_header(std::span<const std::uint8_t> bytes,
                                         std::size_t& frame_size) noexcept {
  if (bytes.size() < kTpktHeaderSize) return TransportStatus::kIncomplete;
  if (bytes[0] != 0x03 || bytes[1] != 0x00) return TransportStatus::kProtocolError;
  const std::size_t len = be::get_u16(bytes.data() + 2);
  if (len < kIsoHeaderSize) return TransportStatus::kProtocolError;
  frame_size = len;
  return TransportStatus::kOk;
}

/// Checks a whole COTP Connection Confirm frame. A Disconnect Request or an
/// Error TPDU instead means the peer refused the connection (kConnectionRejected).
/// `max_tpdu_size` receives the peer's TPDU size parameter (C0), 65535 if absent.
inline TransportStatus parse_connection_confirm(std::span<const std::uint8_t> frame,
                                                std::size_t& max_tpdu_size) noexcept {
  std::size_t frame_size = 0;
  if (const auto s = parse_tpkt_header(frame, frame_size); s != TransportStatus::kOk)
    return s == TransportStatus::kIncomplete ? TransportStatus::kProtocolError : s;
  if (frame_size != frame.size()) return TransportStatus::kProtocolError;
  const std::size_t li = frame[4];
  const std::uint8_t type = frame[5] & 0xF0;
  if (type == 0x80 || type == 0x70) return TransportStatus::kConnectionRejected;  // DR / ER
  if (type != 0xD0) return TransportStatus::kProtocolError;
  // Fixed part: type, dst ref (2), src ref (2), class = 6 bytes; then options.
  if (li < 6 || kTpktHeaderSize + 1 + li > frame.size()) return TransportStatus::kProtocolError;
  std::size_t tpdu = 65535;
  std::size_t pos = kTpktHeaderSize + 1 + 6;
  const std::size_t end = kTpktHeaderSize + 1 + li;
  while (pos < end) {
    if (end - pos < 2) return TransportStatus::kProtocolError;
    const std::uint8_t code = frame[pos];
    const std::size_t plen = frame[pos + 1];
    if (end - pos - 2 < plen) return TransportStatus::kProtocolError;
    if (code == 0xC0) {
      if (plen != 1 || frame[pos + 2] < 7 || frame[pos + 2] > 13)
        return TransportStatus::kProtocolError;
      tpdu = std::size_t{1} << frame[pos + 2];
    }
    pos += 2 + plen;
  }
  max_tpdu_size = tpdu;
  return TransportStatus::kOk;
}

/// One COTP Data TPDU: its payload (inside the frame) and the last-unit flag.
struct DataTpdu {
  std::span<const std::uint8_t> payload{};
  bool last{false};
};

/// Parses a whole TPKT frame holding a COTP DT TPDU. A Disconnect Request
/// gives kDisconnected; any other TPDU type kProtocolError.
inline TransportStatus parse_data_tpdu(std::span<const std::uint8_t> frame,
                                       DataTpdu& out) noexcept {
  std::size_t frame_size = 0;
  if (const auto s = parse_tpkt_header(frame, frame_size); s != TransportStatus::kOk)
    return s == TransportStatus::kIncomplete ? TransportStatus::kProtocolError : s;
  if (frame_size != frame.size()) return TransportStatus::kProtocolError;
  const std::size_t li = frame[4];
  const std::uint8_t type = frame[5] & 0xF0;
  if (type == 0x80) return TransportStatus::kDisconnected;
  if (frame[5] != 0xF0 || li != 2) return TransportStatus::kProtocolError;
  out.payload = frame.subspan(kIsoHeaderSize);
  out.last = (frame[6] & 0x80) != 0;
  return TransportStatus::kOk;
}

/// Concatenates DT payloads into caller storage until the last-unit flag.
class PduReassembler {
 public:
  PduReassembler() = default;
  explicit PduReassembler(std::span<std::uint8_t> storage) noexcept : storage_(storage) {}

  void reset() noexcept { size_ = 0; }

  /// kIncomplete after a middle fragment, kOk once the PDU is complete,
  /// kProtocolError when it would exceed the storage (then reset()).
  TransportStatus feed(const DataTpdu& dt) noexcept {
    if (dt.payload.size() > storage_.size() - size_) {
      size_ = 0;
      return TransportStatus::kProtocolError;
    }
    if (!dt.payload.empty())
      std::memcpy(storage_.data() + size_, dt.payload.data(), dt.payload.size());
    size_ += dt.payload.size();
    return dt.last ? TransportStatus::kOk : TransportStatus::kIncomplete;
  }

  std::span<const std::uint8_t> pdu() const noexcept { return {storage_.data(), size_}; }
  std::size_t capacity() const noexcept { return storage_.size(); }

 private:
  std::span<std::uint8_t> storage_{};
  std::size_t size_{0};
};

/// Consumes whole TPKT/DT frames from the front of `stream` into `r`.
/// kOk: a PDU is complete (r.pdu()); kIncomplete: every whole frame was used
/// and more bytes are needed; else the error. `consumed` = bytes used.
inline TransportStatus consume_frames(std::span<const std::uint8_t> stream, PduReassembler& r,
                                      std::size_t& consumed) noexcept {
  consumed = 0;
  for (;;) {
    const auto rest = stream.subspan(consumed);
    std::size_t frame_size = 0;
    if (const auto s = parse_tpkt_header(rest, frame_size); s != TransportStatus::kOk) return s;
    if (rest.size() < frame_size) return TransportStatus::kIncomplete;
    DataTpdu dt;
    if (const auto s = parse_data_tpdu(rest.first(frame_size), dt); s != TransportStatus::kOk)
      return s;
    consumed += frame_size;
    const auto s = r.feed(dt);
    if (s != TransportStatus::kIncomplete) return s;
  }
}

// ---------------------------------------------------------------------------
// S7 reply parsers. `pdu` is the reassembled S7 PDU (starting at 0x32).

/// Header fields of an ack / ack-data PDU, with its parameter and data parts.
struct AckHeader {
  std::uint8_t rosctr{0};
  std::uint16_t pdu_ref{0};
  std::uint8_t error_class{0};
  std::uint8_t error_code{0};
  std::span<const std::uint8_t> params{};
  std::span<const std::uint8_t> data{};
};

/// PDU reference of any S7 PDU (kProtocolError unless it starts 0x32 and has one).
inline TransportStatus peek_pdu_ref(std::span<const std::uint8_t> pdu,
                                    std::uint16_t& ref) noexcept {
  if (pdu.size() < 6 || pdu[0] != 0x32) return TransportStatus::kProtocolError;
  ref = be::get_u16(pdu.data() + 4);
  return TransportStatus::kOk;
}

/// Validates an ack (02) / ack-data (03) header: protocol id, lengths that add
/// up exactly, the expected PDU reference, then the error class/code
/// (non-zero: kPeerError with `err` filled).
inline TransportStatus parse_ack_header(std::span<const std::uint8_t> pdu,
                                        std::uint16_t expected_ref, AckHeader& h,
                                        ReplyError& err) noexcept {
  err = ReplyError{};
  if (pdu.size() < kAckHeaderSize || pdu[0] != 0x32) return TransportStatus::kProtocolError;
  h.rosctr = pdu[1];
  if (h.rosctr != 0x02 && h.rosctr != 0x03) return TransportStatus::kProtocolError;
  h.pdu_ref = be::get_u16(pdu.data() + 4);
  const std::size_t pl = be::get_u16(pdu.data() + 6);
  const std::size_t dl = be::get_u16(pdu.data() + 8);
  if (kAckHeaderSize + pl + dl != pdu.size()) return TransportStatus::kProtocolError;
  if (h.pdu_ref != expected_ref) return TransportStatus::kProtocolError;
  h.error_class = pdu[10];
  h.error_code = pdu[11];
  h.params = pdu.subspan(kAckHeaderSize, pl);
  h.data = pdu.subspan(kAckHeaderSize + pl, dl);
  if (h.error_class != 0 || h.error_code != 0) {
    err.error_class = h.error_class;
    err.error_code = h.error_code;
    return TransportStatus::kPeerError;
  }
  if (h.rosctr != 0x03) return TransportStatus::kProtocolError;  // ack-data expected
  return TransportStatus::kOk;
}

/// Setup Communication reply: the negotiated PDU length (> 0).
inline TransportStatus parse_setup_reply(std::span<const std::uint8_t> pdu,
                                         std::uint16_t expected_ref, std::uint16_t& pdu_length,
                                         ReplyError& err) noexcept {
  AckHeader h;
  if (const auto s = parse_ack_header(pdu, expected_ref, h, err); s != TransportStatus::kOk)
    return s;
  if (h.params.size() != 8 || h.params[0] != 0xF0 || !h.data.empty())
    return TransportStatus::kProtocolError;
  const std::uint16_t len = be::get_u16(h.params.data() + 6);
  if (len == 0) return TransportStatus::kProtocolError;
  pdu_length = len;
  return TransportStatus::kOk;
}

/// Read Var reply with one item: copies exactly dest.size() bytes into `dest`
/// on success; an item return code other than 0xFF maps to its status.
inline TransportStatus parse_read_reply(std::span<const std::uint8_t> pdu,
                                        std::uint16_t expected_ref, std::span<std::uint8_t> dest,
                                        ReplyError& err) noexcept {
  AckHeader h;
  if (const auto s = parse_ack_header(pdu, expected_ref, h, err); s != TransportStatus::kOk)
    return s;
  if (h.params.size() != 2 || h.params[0] != 0x04 || h.params[1] != 0x01)
    return TransportStatus::kProtocolError;
  if (h.data.size() < 4) return TransportStatus::kProtocolError;
  const std::uint8_t rc = h.data[0];
  err.item_return_code = rc;
  if (rc != 0xFF) return map_item_return_code(rc);
  const std::uint8_t ts = h.data[1];
  std::size_t n = be::get_u16(h.data.data() + 2);
  switch (ts) {
    case 0x04:  // BYTE/WORD/DWORD: length in bits
    case 0x05:  // INT: length in bits
      if (n % 8 != 0) return TransportStatus::kProtocolError;
      n /= 8;
      break;
    case 0x07:  // REAL: bytes
    case 0x09:  // octet string: bytes
      break;
    default:
      return TransportStatus::kProtocolError;
  }
  // Exactly the bytes asked for; one fill byte after odd data is tolerated.
  if (n != dest.size() || h.data.size() < 4 + n || h.data.size() > 4 + n + 1)
    return TransportStatus::kProtocolError;
  if (n != 0) std::memcpy(dest.data(), h.data.data() + 4, n);
  return TransportStatus::kOk;
}

/// Write Var reply with one item return code.
inline TransportStatus parse_write_reply(std::span<const std::uint8_t> pdu,
                                         std::uint16_t expected_ref, ReplyError& err) noexcept {
  AckHeader h;
  if (const auto s = parse_ack_header(pdu, expected_ref, h, err); s != TransportStatus::kOk)
    return s;
  if (h.params.size() != 2 || h.params[0] != 0x05 || h.params[1] != 0x01 || h.data.size() != 1)
    return TransportStatus::kProtocolError;
  err.item_return_code = h.data[0];
  return map_item_return_code(h.data[0]);
}

}  // namespace rlc::s7
