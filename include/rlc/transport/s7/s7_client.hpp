// Header-only S7 client (ISO-on-TCP, POSIX sockets) for reading and writing
// DB byte ranges of a Siemens S7 PLC or a Snap7 server.
//
// - Construction validates the configuration, resolves the host and
//   allocates every buffer (may throw rlc::ConfigError). connect(),
//   read_db() and write_db() never allocate and never throw.
// - Every call takes an absolute deadline; sockets are non-blocking and all
//   waiting is done with ppoll() against that deadline.
// - Large ranges are split into jobs that fit the negotiated PDU: at most
//   PDU − 18 data bytes per read, PDU − 28 per write. Each job carries a new
//   PDU reference, checked in the reply.
// - A call whose deadline has already passed sends nothing (kTimeout): a
//   command must never reach the PLC after its deadline.
// - A job whose reply misses the deadline returns kTimeout but keeps the link:
//   the late reply is awaited (and discarded) at the start of the next call.
//   If it has not arrived within stale_reply_timeout the link is dropped and
//   (auto_reconnect) that call connects again within its own deadline.
// - Link loss (peer closed/reset, COTP disconnect, malformed reply, timeout
//   while sending, stale reply overdue) closes the socket. With auto_reconnect
//   (the default) the next call connects again within its own deadline, at
//   most once per reconnect_interval; otherwise call reconnect().
#pragma once

#include "rlc/core/validation.hpp"
#include "rlc/transport/s7/s7_config.hpp"
#include "rlc/transport/s7/s7_protocol.hpp"
#include "rlc/transport/status.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <span>
#include <string>
#include <vector>

namespace rlc {

/// Status of a failed TCP connect from its errno (connect() or SO_ERROR):
/// refused (host up, port closed), unreachable (no route: ICMP host/network
/// unreachable, no local route), timed out (SYN unanswered), else a lost link.
[[nodiscard]] constexpr TransportStatus tcp_connect_error_status(int err) noexcept {
  switch (err) {
    case ECONNREFUSED:
      return TransportStatus::kConnectionRefused;
    case EHOSTUNREACH:
    case ENETUNREACH:
    case EHOSTDOWN:
    case ENETDOWN:
    case EADDRNOTAVAIL:
      return TransportStatus::kUnreachable;
    case ETIMEDOUT:
      return TransportStatus::kTimeout;
    default:
      return TransportStatus::kDisconnected;
  }
}

/// Counters for diagnostics and tests.
struct S7ClientStats {
  std::uint64_t jobs{0};              ///< Read/Write Var jobs sent
  std::uint64_t connects{0};          ///< successful connects (incl. reconnects)
  std::uint64_t connect_attempts{0};  ///< all connect attempts
  std::uint64_t timeouts{0};          ///< calls that returned kTimeout
  std::uint64_t stale_replies{0};     ///< late replies received and discarded
  std::uint64_t link_drops{0};        ///< times the link was closed after an error
};

class S7Client {
 public:
  explicit S7Client(S7ClientConfig config) : cfg_(std::move(config)) {
    if (cfg_.port == 0) detail::throw_config_error("s7.port", cfg_.port, "must be 1..65535");
    require_in_range("s7.rack", cfg_.rack, 0, 7);
    require_in_range("s7.slot", cfg_.slot, 0, 31);
    const auto ct = static_cast<int>(cfg_.connection_type);
    require_in_range("s7.connection_type", ct, 1, 3);
    require_in_range("s7.requested_pdu", int{cfg_.requested_pdu}, int{s7::kMinPduLength}, 8192);
    require_positive("s7.connect_timeout_ms", cfg_.connect_timeout.count());
    require_positive("s7.stale_reply_timeout_ms", cfg_.stale_reply_timeout.count());
    require_non_negative("s7.reconnect_interval_ms", cfg_.reconnect_interval.count());
    resolve_host();
    called_tsap_ = s7::remote_tsap(cfg_.connection_type, static_cast<unsigned>(cfg_.rack),
                                   static_cast<unsigned>(cfg_.slot));
    // Largest frame we send: a write job filling the PDU; largest we accept:
    // one PDU in one DT TPDU plus room for COTP options.
    tx_.resize(s7::kIsoHeaderSize + cfg_.requested_pdu + 64);
    rx_.resize(s7::kIsoHeaderSize + cfg_.requested_pdu + 256);
    pdu_.resize(cfg_.requested_pdu);
    reassembler_ = s7::PduReassembler(std::span<std::uint8_t>(pdu_));
  }

  S7Client(const S7Client&) = delete;
  S7Client& operator=(const S7Client&) = delete;
  ~S7Client() { close_socket(); }

  const S7ClientConfig& config() const noexcept { return cfg_; }
  /// Called TSAP sent in the Connection Request.
  std::uint16_t called_tsap() const noexcept { return called_tsap_; }
  bool connected() const noexcept { return fd_ >= 0; }
  /// Negotiated PDU length (0 while disconnected).
  std::uint16_t pdu_length() const noexcept { return connected() ? pdu_length_ : 0; }
  /// Data bytes per Read Var job for the negotiated PDU (0 while disconnected:
  /// the next connect negotiates the PDU anew, the last one says nothing).
  std::size_t max_read_chunk() const noexcept {
    return connected() ? pdu_length_ - s7::kReadReplyOverhead : 0;
  }
  /// Data bytes per Write Var job (0 while disconnected).
  std::size_t max_write_chunk() const noexcept {
    return connected() ? pdu_length_ - s7::kWriteJobOverhead : 0;
  }
  const S7ClientStats& stats() const noexcept { return stats_; }
  /// Details of the last reply error (error class/code, item return code).
  const s7::ReplyError& last_reply_error() const noexcept { return last_error_; }
  /// errno of the last failed socket call (0 if none).
  int last_errno() const noexcept { return last_errno_; }

  /// TCP connect, COTP connect (rack/slot TSAP), Setup Communication. Drops
  /// an existing link first. Failures:
  ///  - kConnectionRefused: the host answered, nothing listens on the port;
  ///  - kUnreachable: no route to the host or network;
  ///  - kTimeout: no answer (TCP SYN or COTP connect) before the deadline;
  ///  - kConnectionRejected: the peer refused the ISO connection with a COTP
  ///    Disconnect Request / Error TPDU (an S7 CPU: wrong rack/slot/TSAP);
  ///  - kDisconnected: the peer closed or reset the link during the connect
  ///    (some CPUs do this for a wrong rack/slot; so does a busy or foreign
  ///    server) — see last_errno();
  ///  - kProtocolMismatch: the peer answered, but not as an S7 CPU (not a
  ///    TPKT/COTP Connection Confirm or an S7 Setup Communication reply);
  ///  - kPeerError: the CPU refused Setup Communication (last_reply_error()).
  [[nodiscard]] TransportStatus connect(Deadline deadline) noexcept {
    close_socket();
    ++stats_.connect_attempts;
    const TransportStatus s = do_connect(deadline);
    if (s == TransportStatus::kOk) {
      ++stats_.connects;
    } else {
      if (s == TransportStatus::kTimeout) ++stats_.timeouts;
      close_socket();
      next_reconnect_ = TransportClock::now() + cfg_.reconnect_interval;
    }
    return s;
  }
  [[nodiscard]] TransportStatus connect() noexcept {
    return connect(TransportClock::now() + cfg_.connect_timeout);
  }

  /// Same as connect(deadline): drops the link and connects again.
  [[nodiscard]] TransportStatus reconnect(Deadline deadline) noexcept { return connect(deadline); }

  /// Closes the link (no automatic reconnect until the next call).
  void disconnect() noexcept { close_socket(); }

  /// Reads out.size() bytes of DB `db` from byte `start`.
  [[nodiscard]] TransportStatus read_db(std::uint16_t db, std::uint32_t start,
                                        std::span<std::uint8_t> out, Deadline deadline) noexcept {
    return read_area(s7::Area::kDB, db, start, out, deadline);
  }
  /// Writes data to DB `db` from byte `start`.
  [[nodiscard]] TransportStatus write_db(std::uint16_t db, std::uint32_t start,
                                         std::span<const std::uint8_t> data,
                                         Deadline deadline) noexcept {
    return write_area(s7::Area::kDB, db, start, data, deadline);
  }

  /// Reads a byte range of any area (db ignored outside kDB). On failure the
  /// content of `out` is unspecified (earlier chunks may have been copied).
  [[nodiscard]] TransportStatus read_area(s7::Area area, std::uint16_t db, std::uint32_t start,
                                          std::span<std::uint8_t> out, Deadline deadline) noexcept {
    if (out.empty() || !range_ok(start, out.size())) return TransportStatus::kInvalidArgument;
    if (const auto s = prepare_call(deadline); s != TransportStatus::kOk) return s;
    const std::size_t chunk = max_read_chunk();
    for (std::size_t off = 0; off < out.size(); off += chunk) {
      const std::size_t n = std::min(chunk, out.size() - off);
      const std::uint16_t ref = next_ref();
      const std::size_t len =
          s7::build_read_request(tx_, ref, area, db, static_cast<std::uint32_t>(start + off),
                                 static_cast<std::uint16_t>(n));
      if (const auto s = transact(len, ref, deadline); s != TransportStatus::kOk) return s;
      const auto s =
          s7::parse_read_reply(reassembler_.pdu(), ref, out.subspan(off, n), last_error_);
      reassembler_.reset();
      if (s != TransportStatus::kOk) return job_failed(s);
    }
    return TransportStatus::kOk;
  }

  /// Writes a byte range of any area (db ignored outside kDB).
  [[nodiscard]] TransportStatus write_area(s7::Area area, std::uint16_t db, std::uint32_t start,
                                           std::span<const std::uint8_t> data,
                                           Deadline deadline) noexcept {
    if (data.empty() || !range_ok(start, data.size())) return TransportStatus::kInvalidArgument;
    if (const auto s = prepare_call(deadline); s != TransportStatus::kOk) return s;
    const std::size_t chunk = max_write_chunk();
    for (std::size_t off = 0; off < data.size(); off += chunk) {
      const std::size_t n = std::min(chunk, data.size() - off);
      const std::uint16_t ref = next_ref();
      const std::size_t len = s7::build_write_request(
          tx_, ref, area, db, static_cast<std::uint32_t>(start + off), data.subspan(off, n));
      if (const auto s = transact(len, ref, deadline); s != TransportStatus::kOk) return s;
      const auto s = s7::parse_write_reply(reassembler_.pdu(), ref, last_error_);
      reassembler_.reset();
      if (s != TransportStatus::kOk) return job_failed(s);
    }
    return TransportStatus::kOk;
  }

 private:
  static bool range_ok(std::uint32_t start, std::size_t size) noexcept {
    return size <= std::size_t{s7::kMaxByteAddress} + 1 &&
           std::size_t{start} <= std::size_t{s7::kMaxByteAddress} + 1 - size;
  }

  void resolve_host() {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    const int rc = ::getaddrinfo(cfg_.host.c_str(), nullptr, &hints, &res);
    if (rc != 0 || res == nullptr)
      detail::throw_config_error("s7.host", cfg_.host, "cannot be resolved to an IPv4 address");
    std::memcpy(&addr_, res->ai_addr, sizeof addr_);
    ::freeaddrinfo(res);
    addr_.sin_port = htons(cfg_.port);
  }

  std::uint16_t next_ref() noexcept {
    if (++pdu_ref_ == 0) pdu_ref_ = 1;
    return pdu_ref_;
  }

  void close_socket() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    rx_len_ = 0;
    reassembler_.reset();
    pending_ = false;
  }

  /// Closes the link after an error that leaves the byte stream in doubt.
  TransportStatus drop_link(TransportStatus s) noexcept {
    if (fd_ >= 0) ++stats_.link_drops;
    close_socket();
    next_reconnect_ = TransportClock::now();  // first automatic attempt right away
    return s;
  }

  /// Item / peer errors keep the link; malformed replies drop it.
  TransportStatus job_failed(TransportStatus s) noexcept {
    if (s == TransportStatus::kProtocolError || s == TransportStatus::kDisconnected)
      return drop_link(s);
    return s;
  }

  TransportStatus expired() noexcept {
    ++stats_.timeouts;
    return TransportStatus::kTimeout;
  }

  /// Start of every read/write: nothing at all once the deadline has passed
  /// (not even a reconnect); else the previous job's late reply, then the link.
  TransportStatus prepare_call(Deadline deadline) noexcept {
    if (TransportClock::now() >= deadline) return expired();
    if (pending_)
      if (const auto s = drain_pending(deadline); s != TransportStatus::kOk) return s;
    return ensure_connected(deadline);
  }

  TransportStatus ensure_connected(Deadline deadline) noexcept {
    if (connected()) return TransportStatus::kOk;
    if (!cfg_.auto_reconnect || TransportClock::now() < next_reconnect_)
      return TransportStatus::kDisconnected;
    return connect(deadline);
  }

  /// Waits until fd_ is ready for `events` or the deadline passes.
  TransportStatus wait_fd(short events, Deadline deadline) noexcept {
    for (;;) {
      const auto now = TransportClock::now();
      if (now >= deadline) return TransportStatus::kTimeout;
      const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count();
      pollfd p{fd_, events, 0};
#if defined(__linux__)
      timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
      const int r = ::ppoll(&p, 1, &ts, nullptr);
#else
      const int r = ::poll(&p, 1, static_cast<int>((ns + 999999) / 1000000));
#endif
      if (r > 0) return TransportStatus::kOk;
      if (r < 0 && errno != EINTR) {
        last_errno_ = errno;
        return TransportStatus::kDisconnected;
      }
    }
  }

  TransportStatus send_all(std::size_t len, Deadline deadline) noexcept {
    std::size_t sent = 0;
    while (sent < len) {
      const ssize_t n = ::send(fd_, tx_.data() + sent, len - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        if (const auto s = wait_fd(POLLOUT, deadline); s != TransportStatus::kOk) return s;
        continue;
      }
      last_errno_ = errno;
      return TransportStatus::kDisconnected;
    }
    return TransportStatus::kOk;
  }

  /// Reads whatever is available (waiting up to the deadline) into rx_.
  TransportStatus read_some(Deadline deadline) noexcept {
    if (rx_len_ == rx_.size()) return TransportStatus::kProtocolError;  // frame larger than ours
    for (;;) {
      const ssize_t n = ::recv(fd_, rx_.data() + rx_len_, rx_.size() - rx_len_, 0);
      if (n > 0) {
        rx_len_ += static_cast<std::size_t>(n);
        return TransportStatus::kOk;
      }
      if (n == 0) return TransportStatus::kDisconnected;  // orderly close by the peer
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        if (const auto s = wait_fd(POLLIN, deadline); s != TransportStatus::kOk) return s;
        continue;
      }
      last_errno_ = errno;
      return TransportStatus::kDisconnected;
    }
  }

  void drop_rx(std::size_t n) noexcept {
    if (n == 0) return;
    std::memmove(rx_.data(), rx_.data() + n, rx_len_ - n);
    rx_len_ -= n;
  }

  /// kProtocolError at once when the frame at the front of rx_ announces more
  /// bytes than rx_ holds: it can never complete, waiting would only burn
  /// the deadline.
  TransportStatus check_front_frame_fits() const noexcept {
    std::size_t frame_size = 0;
    if (s7::parse_tpkt_header({rx_.data(), rx_len_}, frame_size) == TransportStatus::kOk &&
        frame_size > rx_.size())
      return TransportStatus::kProtocolError;
    return TransportStatus::kOk;
  }

  /// Receives one S7 PDU into reassembler_ (partial state survives a timeout).
  TransportStatus receive_pdu(Deadline deadline) noexcept {
    for (;;) {
      std::size_t used = 0;
      const auto s = s7::consume_frames({rx_.data(), rx_len_}, reassembler_, used);
      drop_rx(used);
      if (s != TransportStatus::kIncomplete) return s;
      if (const auto f = check_front_frame_fits(); f != TransportStatus::kOk) return f;
      if (const auto r = read_some(deadline); r != TransportStatus::kOk) return r;
    }
  }

  /// Receives one whole TPKT frame at the front of rx_ (for the COTP confirm).
  TransportStatus receive_frame(Deadline deadline, std::size_t& frame_size) noexcept {
    for (;;) {
      const auto s = s7::parse_tpkt_header({rx_.data(), rx_len_}, frame_size);
      if (s == TransportStatus::kOk && frame_size <= rx_len_) return s;
      if (s != TransportStatus::kOk && s != TransportStatus::kIncomplete) return s;
      if (const auto f = check_front_frame_fits(); f != TransportStatus::kOk) return f;
      if (const auto r = read_some(deadline); r != TransportStatus::kOk) return r;
    }
  }

  /// Discards the reply of a job that timed out earlier. kOk also when the
  /// reply is overdue (stale_reply_timeout): the link is dropped and the
  /// caller goes on to reconnect within its own deadline, so the give-up
  /// time of the old job never cuts the new call short.
  TransportStatus drain_pending(Deadline deadline) noexcept {
    const Deadline give_up = pending_since_ + cfg_.stale_reply_timeout;
    const auto s = receive_pdu(std::min(deadline, give_up));
    if (s == TransportStatus::kTimeout) {
      if (TransportClock::now() >= give_up) {
        drop_link(TransportStatus::kTimeout);
        return TransportStatus::kOk;
      }
      return expired();  // this call's own deadline came first
    }
    if (s != TransportStatus::kOk) return drop_link(s);
    std::uint16_t ref = 0;
    const auto r = s7::peek_pdu_ref(reassembler_.pdu(), ref);
    reassembler_.reset();
    if (r != TransportStatus::kOk || ref != pending_ref_)
      return drop_link(TransportStatus::kProtocolError);
    pending_ = false;
    ++stats_.stale_replies;
    return TransportStatus::kOk;
  }

  /// Sends tx_[0, len) and receives the reply PDU into reassembler_.
  TransportStatus transact(std::size_t len, std::uint16_t ref, Deadline deadline) noexcept {
    if (len == 0) return TransportStatus::kInvalidArgument;
    // Checked before every job of a split range too: never send late.
    if (TransportClock::now() >= deadline) return expired();
    ++stats_.jobs;
    if (const auto s = send_all(len, deadline); s != TransportStatus::kOk) {
      if (s == TransportStatus::kTimeout) ++stats_.timeouts;
      return drop_link(s);
    }
    const auto s = receive_pdu(deadline);
    if (s == TransportStatus::kTimeout) {
      ++stats_.timeouts;
      pending_ = true;
      pending_ref_ = ref;
      pending_since_ = TransportClock::now();
      return s;
    }
    if (s != TransportStatus::kOk) return drop_link(s);
    return s;
  }

  TransportStatus do_connect(Deadline deadline) noexcept {
    last_errno_ = 0;
    last_error_ = s7::ReplyError{};
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) {
      last_errno_ = errno;
      return TransportStatus::kDisconnected;
    }
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr_), sizeof addr_) != 0) {
      if (errno != EINPROGRESS && errno != EINTR) {
        last_errno_ = errno;
        return tcp_connect_error_status(last_errno_);
      }
      if (const auto s = wait_fd(POLLOUT, deadline); s != TransportStatus::kOk) return s;
      int err = 0;
      socklen_t err_len = sizeof err;
      ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &err_len);
      if (err != 0) {
        last_errno_ = err;
        return tcp_connect_error_status(err);
      }
    }
    // From here the peer speaks TCP: a reply that is not S7 means a foreign
    // server on the port (kProtocolMismatch), a close/reset stays
    // kDisconnected, only an explicit COTP refusal is kConnectionRejected.
    const auto not_s7 = [](TransportStatus s) {
      return s == TransportStatus::kProtocolError ? TransportStatus::kProtocolMismatch : s;
    };
    // ISO (COTP) connection with the rack/slot TSAP.
    std::size_t len = s7::build_connection_request(tx_, cfg_.local_tsap, called_tsap_);
    if (const auto s = send_all(len, deadline); s != TransportStatus::kOk) return s;
    std::size_t frame_size = 0;
    if (const auto s = receive_frame(deadline, frame_size); s != TransportStatus::kOk)
      return not_s7(s);
    std::size_t tpdu_size = 0;
    const auto cc = s7::parse_connection_confirm({rx_.data(), frame_size}, tpdu_size);
    drop_rx(frame_size);
    if (cc != TransportStatus::kOk) return not_s7(cc);
    // Setup Communication: PDU negotiation.
    const std::uint16_t ref = next_ref();
    len = s7::build_setup_communication(tx_, ref, cfg_.requested_pdu);
    if (const auto s = send_all(len, deadline); s != TransportStatus::kOk) return s;
    if (const auto s = receive_pdu(deadline); s != TransportStatus::kOk) return not_s7(s);
    std::uint16_t negotiated = 0;
    const auto s = s7::parse_setup_reply(reassembler_.pdu(), ref, negotiated, last_error_);
    reassembler_.reset();
    if (s != TransportStatus::kOk) return not_s7(s);
    const std::size_t usable =
        std::min<std::size_t>({negotiated, cfg_.requested_pdu, tpdu_size - s7::kCotpDtHeaderSize});
    if (usable < s7::kMinPduLength) return TransportStatus::kProtocolError;
    pdu_length_ = static_cast<std::uint16_t>(usable);
    return TransportStatus::kOk;
  }

  S7ClientConfig cfg_;
  sockaddr_in addr_{};
  std::uint16_t called_tsap_{0};
  int fd_{-1};
  std::uint16_t pdu_length_{s7::kMinPduLength};
  std::uint16_t pdu_ref_{0};
  std::vector<std::uint8_t> tx_;
  std::vector<std::uint8_t> rx_;
  std::size_t rx_len_{0};
  std::vector<std::uint8_t> pdu_;
  s7::PduReassembler reassembler_;
  bool pending_{false};
  std::uint16_t pending_ref_{0};
  Deadline pending_since_{};
  Deadline next_reconnect_{};
  s7::ReplyError last_error_{};
  int last_errno_{0};
  S7ClientStats stats_{};
};

}  // namespace rlc
