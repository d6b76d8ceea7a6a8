// Status values of the PLC transport and of the data-block codec. The
// real-time calls return these; they never throw.
#pragma once

#include <chrono>
#include <cstdint>
#include <string_view>

namespace rlc {

/// Absolute deadline of one transport call (monotonic clock).
using TransportClock = std::chrono::steady_clock;
using Deadline = TransportClock::time_point;

/// Result of a transport call (connect, read, write) or of an S7 reply parser.
enum class TransportStatus : std::uint8_t {
  kOk = 0,
  kTimeout,             ///< deadline passed before the exchange completed
  kDisconnected,        ///< not connected, peer closed/reset the link, or COTP disconnect
  kConnectionRefused,   ///< TCP connect refused (nothing listens on host:port)
  kConnectionRejected,  ///< TCP up but the ISO (COTP) connect was refused: wrong rack/slot/TSAP
  kProtocolError,       ///< malformed or unexpected reply (bad framing, PDU reference mismatch)
  kPeerError,           ///< job refused as a whole: non-zero S7 error class/code in the reply
  kNoSuchObject,        ///< item return code 0x0A: the DB does not exist
  kAddressError,        ///< item return code 0x05: address out of range (past the DB end)
  kAccessDenied,        ///< item return code 0x03: access denied (PUT/GET not permitted)
  kTypeNotSupported,    ///< item return code 0x06: transport size not supported
  kDataTypeMismatch,    ///< item return code 0x07: data type / size inconsistent
  kHardwareFault,       ///< item return code 0x01: hardware fault
  kItemError,           ///< any other item return code (see S7Client::last_error())
  kInvalidArgument,  ///< the caller's request cannot be sent (empty range, beyond 24-bit address)
  kBadBlock,         ///< the block failed to encode/decode (see the CodecStatus)
  kIncomplete,       ///< parsers only: more bytes are needed (never returned by a client call)
};

/// Result of encoding or decoding a command/feedback data block.
enum class CodecStatus : std::uint8_t {
  kOk = 0,
  kBadLayoutVersion,  ///< layout version INT differs from the one this code speaks
  kNonFinite,         ///< a REAL is NaN/Inf (decode) or a value is not finite (encode)
  kOutOfRange,        ///< a value does not fit its S7 type (e.g. beyond float range)
  kBadMode,           ///< mode INT is not one of the documented modes
  kBadLegMask,        ///< leg mask has bits above the supported legs
};

constexpr std::string_view to_string(TransportStatus s) noexcept {
  switch (s) {
    case TransportStatus::kOk:
      return "ok";
    case TransportStatus::kTimeout:
      return "timeout";
    case TransportStatus::kDisconnected:
      return "disconnected";
    case TransportStatus::kConnectionRefused:
      return "connection refused";
    case TransportStatus::kConnectionRejected:
      return "ISO connection rejected (rack/slot/TSAP)";
    case TransportStatus::kProtocolError:
      return "protocol error";
    case TransportStatus::kPeerError:
      return "peer error (S7 error class/code)";
    case TransportStatus::kNoSuchObject:
      return "object does not exist";
    case TransportStatus::kAddressError:
      return "address out of range";
    case TransportStatus::kAccessDenied:
      return "access denied";
    case TransportStatus::kTypeNotSupported:
      return "transport size not supported";
    case TransportStatus::kDataTypeMismatch:
      return "data type inconsistent";
    case TransportStatus::kHardwareFault:
      return "hardware fault";
    case TransportStatus::kItemError:
      return "item error";
    case TransportStatus::kInvalidArgument:
      return "invalid argument";
    case TransportStatus::kBadBlock:
      return "bad data block";
    case TransportStatus::kIncomplete:
      return "incomplete";
  }
  return "unknown";
}

constexpr std::string_view to_string(CodecStatus s) noexcept {
  switch (s) {
    case CodecStatus::kOk:
      return "ok";
    case CodecStatus::kBadLayoutVersion:
      return "bad layout version";
    case CodecStatus::kNonFinite:
      return "non-finite value";
    case CodecStatus::kOutOfRange:
      return "value out of range";
    case CodecStatus::kBadMode:
      return "bad mode";
    case CodecStatus::kBadLegMask:
      return "bad leg mask";
  }
  return "unknown";
}

}  // namespace rlc
