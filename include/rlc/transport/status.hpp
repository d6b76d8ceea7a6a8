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

/// Result of a transport call (connect, read, write) or of a protocol reply
/// parser, in the transport's neutral terms (an S7 link maps its codes in
/// transport/s7/s7_protocol.hpp, map_item_return_code). The numeric values
/// are stable (they are recorded as FaultRecord::detail): new codes are appended.
enum class TransportStatus : std::uint8_t {
  kOk = 0,
  kTimeout,             ///< deadline passed before the exchange completed (connect: no answer)
  kDisconnected,        ///< not connected, or the peer closed/reset the link (also during connect)
  kConnectionRefused,   ///< TCP connect refused: the host is up, nothing listens on the port
  kConnectionRejected,  ///< TCP up, the peer refused the session (wrong station or address)
  kProtocolError,       ///< malformed or unexpected reply on an established link
  kPeerError,           ///< job refused as a whole (the peer reported an error)
  kNoSuchObject,        ///< the addressed object (block) does not exist
  kAddressError,        ///< address out of range (past the block's end)
  kAccessDenied,        ///< access denied (remote access not permitted by the PLC)
  kTypeNotSupported,    ///< the requested data type is not supported
  kDataTypeMismatch,    ///< data type / size inconsistent
  kHardwareFault,       ///< the peer reports a hardware fault
  kItemError,           ///< any other per-item error the peer reports
  kInvalidArgument,   ///< the caller's request cannot be sent (empty range, beyond 24-bit address)
  kBadBlock,          ///< the block failed to encode/decode (see the CodecStatus)
  kIncomplete,        ///< parsers only: more bytes are needed (never returned by a client call)
  kUnreachable,       ///< no route to the host or network (EHOSTUNREACH, ENETUNREACH, ...)
  kProtocolMismatch,  ///< connect: the peer speaks TCP but not the PLC protocol (not an S7 CPU)
  /// The feedback block was read across a PLC update (half old, half new):
  /// discarded, counts as no fresh feedback (not as corrupt data).
  kTornBlock,
};

/// Result of encoding or decoding a command/feedback data block.
enum class CodecStatus : std::uint8_t {
  kOk = 0,
  kBadLayoutVersion,  ///< layout version INT differs from the one this code speaks
  kNonFinite,         ///< a REAL is NaN/Inf (decode) or a value is not finite (encode)
  kOutOfRange,        ///< a value does not fit its S7 type (e.g. beyond float range)
  kBadMode,           ///< mode INT is not one of the documented modes
  kBadLegMask,        ///< leg mask has bits above the supported legs
  kTornBlock,         ///< feedback cycle_counter differs at the two ends: read across a PLC update
};

/// snake_case name of a TransportStatus (for logs and messages).
[[nodiscard]] constexpr std::string_view to_string(TransportStatus s) noexcept {
  switch (s) {
    case TransportStatus::kOk:
      return "ok";
    case TransportStatus::kTimeout:
      return "timeout";
    case TransportStatus::kDisconnected:
      return "disconnected";
    case TransportStatus::kConnectionRefused:
      return "connection_refused";
    case TransportStatus::kConnectionRejected:
      return "connection_rejected";
    case TransportStatus::kProtocolError:
      return "protocol_error";
    case TransportStatus::kPeerError:
      return "peer_error";
    case TransportStatus::kNoSuchObject:
      return "no_such_object";
    case TransportStatus::kAddressError:
      return "address_error";
    case TransportStatus::kAccessDenied:
      return "access_denied";
    case TransportStatus::kTypeNotSupported:
      return "type_not_supported";
    case TransportStatus::kDataTypeMismatch:
      return "data_type_mismatch";
    case TransportStatus::kHardwareFault:
      return "hardware_fault";
    case TransportStatus::kItemError:
      return "item_error";
    case TransportStatus::kInvalidArgument:
      return "invalid_argument";
    case TransportStatus::kBadBlock:
      return "bad_block";
    case TransportStatus::kIncomplete:
      return "incomplete";
    case TransportStatus::kUnreachable:
      return "unreachable";
    case TransportStatus::kTornBlock:
      return "torn_block";
    case TransportStatus::kProtocolMismatch:
      return "protocol_mismatch";
  }
  return "unknown";
}

/// snake_case name of a CodecStatus.
[[nodiscard]] constexpr std::string_view to_string(CodecStatus s) noexcept {
  switch (s) {
    case CodecStatus::kOk:
      return "ok";
    case CodecStatus::kBadLayoutVersion:
      return "bad_layout_version";
    case CodecStatus::kNonFinite:
      return "non_finite";
    case CodecStatus::kOutOfRange:
      return "out_of_range";
    case CodecStatus::kBadMode:
      return "bad_mode";
    case CodecStatus::kBadLegMask:
      return "bad_leg_mask";
    case CodecStatus::kTornBlock:
      return "torn_block";
  }
  return "unknown";
}

}  // namespace rlc
