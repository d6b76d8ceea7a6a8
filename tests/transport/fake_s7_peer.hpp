// A scripted S7 peer on 127.0.0.1 for client tests that a Snap7 server cannot
// stage: refused ISO connects, silent or foreign (non-S7) servers, fragmented
// or trickled replies, late replies, oversized frames, wrong PDU references,
// header error classes. Its framing is written here
// from the wire format, independently of rlc/transport/s7/s7_protocol.hpp.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

namespace rlc::test {

struct FakePeerOptions {
  /// Answer to the COTP Connection Request: confirm; refuse (COTP DR); close
  /// the TCP link; never answer (hold the link open); answer like a web
  /// server (not TPKT); answer a TPKT/COTP Data TPDU instead of a Confirm.
  enum class OnConnect { kConfirm, kDisconnectRequest, kClose, kSilent, kHttp, kDataTpdu };
  OnConnect on_connect{OnConnect::kConfirm};
  std::uint16_t pdu{480};              ///< PDU length answered to Setup Communication
  int fragments{1};                    ///< DT TPDUs per Read/Write reply
  bool trickle{false};                 ///< send replies a few bytes per send()
  std::chrono::milliseconds delay{0};  ///< delay before the reply of job `delay_job`
  int delay_job{-1};            ///< 0-based Read/Write job index (over all connections) to delay
  bool wrong_ref{false};        ///< answer Read/Write with PDU reference + 1
  std::uint8_t error_class{0};  ///< header error class on Read/Write replies
  std::uint8_t error_code{0};
  int disconnect_after_jobs{
      -1};  ///< send a COTP DR instead of reply number N (over all connections)
  std::uint16_t db_number{1};
  std::size_t db_size{2048};
  std::uint64_t mutate_seed{0};  ///< non-zero: corrupt Read/Write replies (see set_mutating)
  /// 0-based Read/Write job index whose reply is a TPKT header announcing
  /// 65535 bytes followed by a few bytes, then silence (link held open).
  int oversize_job{-1};
};

/// One Read/Write Var job as the peer saw it.
struct FakePeerJob {
  std::uint8_t function{0};
  std::uint32_t start{0};
  std::uint32_t count{0};
  std::size_t pdu_size{0};  ///< S7 PDU bytes of the request
};

class FakeS7Peer {
 public:
  explicit FakeS7Peer(FakePeerOptions o)
      : opt_(o), db_(o.db_size, 0), rng_(o.mutate_seed), mutating_(o.mutate_seed != 0) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::listen(listen_fd_, 4);
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeS7Peer() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  std::uint16_t port() const { return port_; }
  std::vector<FakePeerJob> jobs() {
    std::lock_guard<std::mutex> l(m_);
    return jobs_;
  }
  int connections() const { return connections_; }
  /// With options.mutate_seed set: corrupt (true) or send intact (false) replies.
  void set_mutating(bool on) { mutating_ = on; }

 private:
  using Bytes = std::vector<std::uint8_t>;
  static std::uint16_t u16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>(p[0] << 8 | p[1]);
  }
  static void put16(Bytes& b, std::size_t at, std::size_t v) {
    b[at] = static_cast<std::uint8_t>(v >> 8);
    b[at + 1] = static_cast<std::uint8_t>(v);
  }

  bool wait_readable(int fd) {
    while (!stop_) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 20) > 0) return true;
    }
    return false;
  }
  /// Holds the link open without answering until the client closes it.
  void hold(int fd) {
    std::uint8_t sink[256];
    while (wait_readable(fd))
      if (::recv(fd, sink, sizeof sink, 0) <= 0) return;
  }
  bool recv_exact(int fd, std::uint8_t* p, std::size_t n) {
    while (n > 0) {
      if (!wait_readable(fd)) return false;
      const ssize_t r = ::recv(fd, p, n, 0);
      if (r <= 0) return false;
      p += r;
      n -= static_cast<std::size_t>(r);
    }
    return true;
  }
  bool recv_frame(int fd, Bytes& f) {
    f.assign(4, 0);
    if (!recv_exact(fd, f.data(), 4)) return false;
    const std::size_t len = u16(&f[2]);
    if (f[0] != 3 || len < 7) return false;
    f.resize(len);
    return recv_exact(fd, f.data() + 4, len - 4);
  }
  void send_bytes(int fd, const Bytes& b) {
    if (!opt_.trickle) {
      ::send(fd, b.data(), b.size(), MSG_NOSIGNAL);
      return;
    }
    for (std::size_t i = 0; i < b.size(); i += 3) {
      ::send(fd, b.data() + i, std::min<std::size_t>(3, b.size() - i), MSG_NOSIGNAL);
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
  }
  /// Bit flips, truncation, trailing garbage or pure garbage.
  void corrupt(Bytes& b) {
    switch (rng_() % 5) {
      case 0:
        for (int k = 0; k < 1 + static_cast<int>(rng_() % 4); ++k)
          b[rng_() % b.size()] ^= static_cast<std::uint8_t>(1u << (rng_() % 8));
        break;
      case 1:
        b.resize(rng_() % b.size());
        break;
      case 2:
        for (int k = 0; k < 1 + static_cast<int>(rng_() % 40); ++k)
          b.push_back(static_cast<std::uint8_t>(rng_()));
        break;
      case 3:
        b[rng_() % 4] = static_cast<std::uint8_t>(rng_());  // TPKT header lies
        break;
      default:
        for (auto& x : b) x = static_cast<std::uint8_t>(rng_());
        break;
    }
  }
  /// Sends an S7 PDU as `parts` DT TPDUs (EOT on the last one only).
  void send_pdu(int fd, const Bytes& pdu, int parts, bool may_corrupt = false) {
    Bytes out;
    const std::size_t step =
        (pdu.size() + static_cast<std::size_t>(parts) - 1) / static_cast<std::size_t>(parts);
    for (std::size_t off = 0; off < pdu.size(); off += step) {
      const std::size_t n = std::min(step, pdu.size() - off);
      Bytes f = {0x03,
                 0x00,
                 0x00,
                 0x00,
                 0x02,
                 0xF0,
                 static_cast<std::uint8_t>(off + n == pdu.size() ? 0x80 : 0x00)};
      f.insert(f.end(), pdu.begin() + static_cast<std::ptrdiff_t>(off),
               pdu.begin() + static_cast<std::ptrdiff_t>(off + n));
      put16(f, 2, f.size());
      out.insert(out.end(), f.begin(), f.end());
    }
    if (may_corrupt && mutating_ && !out.empty()) corrupt(out);
    send_bytes(fd, out);
  }
  Bytes ack_data(std::uint16_t ref, const Bytes& params, const Bytes& data, std::uint8_t ec = 0,
                 std::uint8_t ecode = 0) {
    Bytes p = {0x32, 0x03, 0, 0, 0, 0, 0, 0, 0, 0, ec, ecode};
    put16(p, 4, ref);
    put16(p, 6, params.size());
    put16(p, 8, data.size());
    p.insert(p.end(), params.begin(), params.end());
    p.insert(p.end(), data.begin(), data.end());
    return p;
  }

  void serve(int fd) {
    Bytes f;
    if (!recv_frame(fd, f) || f.size() < 7 || f[5] != 0xE0) return;
    if (opt_.on_connect == FakePeerOptions::OnConnect::kClose) return;
    if (opt_.on_connect == FakePeerOptions::OnConnect::kSilent) return hold(fd);
    if (opt_.on_connect == FakePeerOptions::OnConnect::kHttp) {
      const char reply[] = "HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n";
      send_bytes(fd, Bytes(reply, reply + sizeof reply - 1));
      return hold(fd);
    }
    if (opt_.on_connect == FakePeerOptions::OnConnect::kDataTpdu) {
      send_bytes(fd, {0x03, 0x00, 0x00, 0x0A, 0x02, 0xF0, 0x80, 0x32, 0x07, 0x00});
      return hold(fd);
    }
    if (opt_.on_connect == FakePeerOptions::OnConnect::kDisconnectRequest) {
      send_bytes(fd, {0x03, 0x00, 0x00, 0x0B, 0x06, 0x80, 0x00, 0x01, 0x00, 0x01, 0x00});
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      return;
    }
    Bytes cc = f;
    cc[5] = 0xD0;
    std::swap(cc[6], cc[8]);
    std::swap(cc[7], cc[9]);
    send_bytes(fd, cc);
    int& job = job_;  // counts over all connections
    while (recv_frame(fd, f)) {
      if (f[5] != 0xF0 || f.size() < 17 || f[7] != 0x32) return;
      const Bytes pdu(f.begin() + 7, f.end());
      const std::uint16_t ref = u16(&pdu[4]);
      const std::uint8_t fn = pdu[10];
      if (fn == 0xF0) {
        Bytes par(pdu.begin() + 10, pdu.begin() + 18);
        put16(par, 6, opt_.pdu);
        send_pdu(fd, ack_data(ref, par, {}), 1);
        continue;
      }
      // Read (04) or Write (05), one item: spec at pdu[12..24).
      const std::uint8_t* item = &pdu[12];
      FakePeerJob j;
      j.function = fn;
      j.count = u16(item + 4);
      j.start = (std::uint32_t{item[9]} << 16 | std::uint32_t{item[10]} << 8 | item[11]) >> 3;
      j.pdu_size = pdu.size();
      const std::uint16_t db = u16(item + 6);
      {
        std::lock_guard<std::mutex> l(m_);
        jobs_.push_back(j);
      }
      const int this_job = job++;
      if (this_job == opt_.delay_job) std::this_thread::sleep_for(opt_.delay);
      if (this_job == opt_.oversize_job) {
        send_bytes(fd, {0x03, 0x00, 0xFF, 0xFF, 0x02, 0xF0, 0x80, 0x32, 0x03, 0x00});
        return hold(fd);
      }
      if (this_job == opt_.disconnect_after_jobs) {
        send_bytes(fd, {0x03, 0x00, 0x00, 0x0B, 0x06, 0x80, 0x00, 0x01, 0x00, 0x01, 0x00});
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return;
      }
      const std::uint16_t rref = opt_.wrong_ref ? static_cast<std::uint16_t>(ref + 1) : ref;
      std::uint8_t rc = 0xFF;
      if (db != opt_.db_number)
        rc = 0x0A;
      else if (j.start + j.count > db_.size())
        rc = 0x05;
      if (fn == 0x04) {
        Bytes data = {rc, 0x00, 0x00, 0x04};
        if (rc == 0xFF) {
          data[1] = 0x04;
          put16(data, 2, j.count * 8);
          data.insert(data.end(), db_.begin() + j.start, db_.begin() + j.start + j.count);
        }
        send_pdu(fd, ack_data(rref, {0x04, 0x01}, data, opt_.error_class, opt_.error_code),
                 opt_.fragments, true);
      } else {
        if (rc == 0xFF)
          std::copy(pdu.begin() + 28, pdu.begin() + 28 + j.count, db_.begin() + j.start);
        send_pdu(fd, ack_data(rref, {0x05, 0x01}, {rc}, opt_.error_class, opt_.error_code),
                 opt_.fragments, true);
      }
    }
  }

  void run() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd < 0) continue;
      ++connections_;
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      serve(fd);
      ::close(fd);
    }
  }

  FakePeerOptions opt_;
  Bytes db_;
  std::mt19937_64 rng_;
  std::atomic<bool> mutating_{false};
  int listen_fd_{-1};
  std::uint16_t port_{0};
  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0};
  int job_{0};
  std::mutex m_;
  std::vector<FakePeerJob> jobs_;
  std::thread thread_;
};

}  // namespace rlc::test
