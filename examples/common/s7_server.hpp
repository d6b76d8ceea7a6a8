// A real S7 server (Snap7's, in its resource-less mode) whose every PUT and
// GET job on a DB is answered by a callback. Its own translation unit
// (s7_server.cpp, C++14): Snap7's headers open namespace std.
#pragma once

#include <cstdint>
#include <string>

namespace rlc {
namespace examples {

class S7Server {
 public:
  /// One job: write (PUT) or read (GET) `size` bytes at byte `start` of DB
  /// `db`, from or into `data`. Returns false to refuse it. Snap7 calls it
  /// from its own threads, one job at a time.
  using Job = bool (*)(void* user, bool write, int db, int start, int size, std::uint8_t* data);

  S7Server(Job job, void* user);
  ~S7Server();
  S7Server(const S7Server&) = delete;
  S7Server& operator=(const S7Server&) = delete;

  /// Listens on host:port; the empty string when it does, else Snap7's reason.
  std::string start(const std::string& host, std::uint16_t port);
  void stop();

  /// Snap7's callback lands here.
  bool handle(bool write, int db, int start, int size, std::uint8_t* data) const {
    return job_(user_, write, db, start, size, data);
  }

 private:
  Job job_;
  void* user_;
  std::uintptr_t server_;
};

}  // namespace examples
}  // namespace rlc
