// Starts/stops rlc_virtual_robot (or another stand-in that prints "ready",
// e.g. virtual_s7_1200) for the tests: a free loopback port, the "ready"
// line, its stderr and exit status, all with deadlines (never hangs).
#pragma once

#include <gtest/gtest.h>

#include "../transport/snap7_server_process.hpp"
#include "child_process.hpp"

#include <rlc/transport/s7/data_block_codec.hpp>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#ifndef RLC_VIRTUAL_ROBOT_EXE
#error "RLC_VIRTUAL_ROBOT_EXE must name the rlc_virtual_robot executable"
#endif

namespace rlc::test {

class VirtualRobotProcess {
 public:
  explicit VirtualRobotProcess(std::vector<std::string> args,
                               std::string exe = RLC_VIRTUAL_ROBOT_EXE)
      : exe_(std::move(exe)), args_(std::move(args)) {}
  ~VirtualRobotProcess() { kill_hard(); }
  VirtualRobotProcess(const VirtualRobotProcess&) = delete;
  VirtualRobotProcess& operator=(const VirtualRobotProcess&) = delete;

  /// Starts the process and waits for its "ready" line.
  ::testing::AssertionResult start(std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    int out[2], err[2];
    if (::pipe(out) != 0 || ::pipe(err) != 0) return ::testing::AssertionFailure() << "pipe";
    std::vector<std::string> a = {exe_};
    a.insert(a.end(), args_.begin(), args_.end());
    pid_ = spawn_child(std::move(a), out[1], err[1], {out[0], out[1], err[0], err[1]});
    ::close(out[1]);
    ::close(err[1]);
    err_fd_ = err[0];
    ::fcntl(err_fd_, F_SETFL, O_NONBLOCK);
    std::string got;
    const bool ready = pid_ > 0 && wait_for_token(out[0], "ready", timeout, got);
    ::close(out[0]);
    if (!ready) {
      kill_hard();
      return ::testing::AssertionFailure() << exe_ << " did not print 'ready'; stdout '" << got
                                           << "' stderr '" << stderr_text() << "'";
    }
    return ::testing::AssertionSuccess();
  }

  /// Waits for the process to exit; its exit code (128 + signal when killed),
  /// or nullopt when it is still running at the deadline.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    if (exit_code_) return exit_code_;
    if (pid_ <= 0) return std::nullopt;
    const auto until = std::chrono::steady_clock::now() + timeout;
    do {
      drain_stderr();
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        exit_code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        drain_stderr();
        return exit_code_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    } while (std::chrono::steady_clock::now() < until);
    return std::nullopt;
  }

  /// Everything the process wrote on stderr so far.
  const std::string& stderr_text() {
    drain_stderr();
    return err_;
  }

  /// SIGTERM: the process should stop by itself (then wait_exit).
  void terminate() {
    if (pid_ > 0) ::kill(pid_, SIGTERM);
  }

  void kill_hard() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    if (err_fd_ >= 0) {
      drain_stderr();
      ::close(err_fd_);
      err_fd_ = -1;
    }
  }

 private:
  void drain_stderr() {
    if (err_fd_ < 0) return;
    char buf[512];
    ssize_t n;
    while ((n = ::read(err_fd_, buf, sizeof buf)) > 0)
      err_.append(buf, static_cast<std::size_t>(n));
  }

  std::string exe_;
  std::vector<std::string> args_;
  pid_t pid_{-1};
  int err_fd_{-1};
  std::string err_;
  std::optional<int> exit_code_;
};

/// The node-snap7 server with the command and feedback DBs and the virtual
/// robot behind it, on a fresh loopback port (`extra`: more robot arguments).
struct VirtualRobotRig {
  static constexpr int kCommandDb = 100;
  static constexpr int kFeedbackDb = 101;
  std::uint16_t port{free_loopback_port()};
  Snap7ServerProcess server{
      port, {{kCommandDb, int(command_layout::kSize)}, {kFeedbackDb, int(feedback_layout::kSize)}}};
  VirtualRobotProcess robot;
  explicit VirtualRobotRig(std::vector<std::string> extra = {})
      : robot([&] {
          std::vector<std::string> a = {"--port", std::to_string(port), "--idle-timeout-s", "20"};
          a.insert(a.end(), extra.begin(), extra.end());
          return a;
        }()) {}
  ::testing::AssertionResult start() {
    if (port == 0) return ::testing::AssertionFailure() << "no free loopback port";
    if (auto r = server.start(); !r) return r;
    return robot.start();
  }
};

}  // namespace rlc::test
