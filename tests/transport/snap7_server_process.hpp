// Starts/stops `node snap7_server/server.js PORT DB:SIZE...` for the s7 tests,
// so a test can kill, pause and restart the real Snap7 server mid-run.
#pragma once

#include <gtest/gtest.h>

#include "child_process.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#ifndef RLC_SNAP7_SERVER_DIR
#error "RLC_SNAP7_SERVER_DIR must name tests/transport/snap7_server"
#endif
#ifndef RLC_NODE_EXECUTABLE
#define RLC_NODE_EXECUTABLE "node"
#endif

namespace rlc::test {

class Snap7ServerProcess {
 public:
  Snap7ServerProcess(std::uint16_t port, std::vector<std::pair<int, int>> dbs)
      : port_(port), dbs_(std::move(dbs)) {}
  ~Snap7ServerProcess() { kill_hard(); }
  Snap7ServerProcess(const Snap7ServerProcess&) = delete;
  Snap7ServerProcess& operator=(const Snap7ServerProcess&) = delete;

  /// Why the server cannot run here, or "" when node and node-snap7 are installed.
  static std::string missing_prerequisite() {
    const std::string dir = RLC_SNAP7_SERVER_DIR;
    const std::string hint =
        " — run `bash " + dir + "/install.sh` (needs node, npm, g++, make, python3)";
    struct stat st {};
    if (::stat((dir + "/node_modules/node-snap7/package.json").c_str(), &st) != 0)
      return "node-snap7 is not installed in " + dir + hint;
    const std::string node = RLC_NODE_EXECUTABLE;
    if (node.find('/') != std::string::npos && ::access(node.c_str(), X_OK) != 0)
      return "node (" + node + ") is not executable" + hint;
    return "";
  }

  /// Starts the server and waits for its "ready" line.
  ::testing::AssertionResult start(std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    if (const auto why = missing_prerequisite(); !why.empty())
      return ::testing::AssertionFailure() << why;
    kill_hard();
    int out[2];
    if (::pipe(out) != 0) return ::testing::AssertionFailure() << "pipe failed";
    const std::string script = std::string(RLC_SNAP7_SERVER_DIR) + "/server.js";
    std::vector<std::string> args = {RLC_NODE_EXECUTABLE, script, std::to_string(port_)};
    for (const auto& [db, size] : dbs_)
      args.push_back(std::to_string(db) + ":" + std::to_string(size));
    pid_ = spawn_child(std::move(args), out[1], -1, {out[0], out[1]});
    ::close(out[1]);
    if (pid_ < 0) {
      ::close(out[0]);
      return ::testing::AssertionFailure() << "fork failed";
    }
    std::string got;
    const bool ready = wait_for_token(out[0], "ready", timeout, got);
    ::close(out[0]);
    if (!ready) {
      kill_hard();
      return ::testing::AssertionFailure()
             << "Snap7 server (node " << script << ") did not print 'ready' on port " << port_
             << "; output: '" << got << "'. Is node-snap7 installed? Run `bash "
             << RLC_SNAP7_SERVER_DIR << "/install.sh`.";
    }
    return ::testing::AssertionSuccess();
  }

  /// SIGKILL: the kernel resets/closes every connection of the server.
  void kill_hard() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGCONT);
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  /// SIGSTOP / SIGCONT: connections stay open but nothing is answered.
  /// Returns once the process is really stopped / running again.
  void pause() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGSTOP);
    int st = 0;
    ::waitpid(pid_, &st, WUNTRACED);
  }
  void resume() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGCONT);
    int st = 0;
    ::waitpid(pid_, &st, WCONTINUED);
  }
  std::uint16_t port() const { return port_; }

 private:
  std::uint16_t port_;
  std::vector<std::pair<int, int>> dbs_;
  pid_t pid_{-1};
};

}  // namespace rlc::test
