// plc_loop as a child process for the session tests over TCP: a scratch
// folder, its stdout and stderr in files, its exit code with a deadline, and
// the training cycles of its --json report.
#pragma once

#include "child_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#if !defined(RLC_PLC_LOOP_EXE) || !defined(RLC_SCENARIO_DIR)
#error "RLC_PLC_LOOP_EXE and RLC_SCENARIO_DIR must name plc_loop and examples/scenarios"
#endif

namespace rlc::test {

/// A fresh folder under the temporary directory, removed at the end.
struct Scratch {
  std::filesystem::path dir;
  explicit Scratch(const std::string& name)
      : dir(std::filesystem::temp_directory_path() / (name + "." + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string file(const std::string& n) const { return (dir / n).string(); }
};

inline std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

/// `examples/scenarios/<shipped>` with each `from` text replaced by its `to`,
/// written to `s`/`name`; the empty string when a `from` is missing.
inline std::string edited_scenario(const std::string& shipped, const Scratch& s,
                                   const std::string& name,
                                   const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = read_text(std::string(RLC_SCENARIO_DIR) + "/" + shipped);
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    if (at == std::string::npos) return {};
    text.replace(at, from.size(), to);
  }
  const std::string path = s.file(name);
  std::ofstream(path) << text;
  return path;
}

/// `examples/scenarios/default.toml` edited (edited_scenario).
inline std::string edited_default_scenario(
    const Scratch& s, const std::string& name,
    const std::vector<std::pair<std::string, std::string>>& edits) {
  return edited_scenario("default.toml", s, name, edits);
}

/// plc_loop running as a child process, stdout and stderr to files.
struct PlcLoopProcess {
  pid_t pid{-1};
  std::string out, err;
  /// `exe`: plc_loop, or another tool run the same way (plc_probe).
  PlcLoopProcess(const Scratch& s, std::vector<std::string> args,
                 const std::string& exe = RLC_PLC_LOOP_EXE)
      : out(s.file("stdout.txt")), err(s.file("stderr.txt")) {
    args.insert(args.begin(), exe);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid = spawn_child(std::move(args), o, e, {});
    ::close(o);
    ::close(e);
  }
  ~PlcLoopProcess() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  /// Exit code, or -1 when it did not exit within `timeout` (then killed).
  int wait(std::chrono::seconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
};

/// RMS (rad) of each training cycle of a --json report, hip and knee.
inline std::vector<std::array<double, 2>> training_rms(const nlohmann::json& j) {
  std::vector<std::array<double, 2>> out;
  for (const auto& c : j.at("cycles"))
    if (c.at("state") == "training")
      out.push_back({c["pos_rms_rad"][0].get<double>(), c["pos_rms_rad"][1].get<double>()});
  return out;
}

/// Two sessions of one training cycle each (plc_loop with `args`) in a row,
/// 500 ms apart (5x the PLC's 100 ms watchdog time with nobody writing): each
/// ends done after its cycle, with no operator action in between.
inline void expect_two_sessions_in_a_row(const Scratch& s, std::vector<std::string> args) {
  for (const char* a : {"--cycles", "1", "--ramp-s", "1", "--json"}) args.push_back(a);
  for (int run = 0; run < 2; ++run) {
    PlcLoopProcess p(s, args);
    ASSERT_EQ(p.wait(std::chrono::seconds(60)), 0) << "run " << run << ": " << read_text(p.err);
    const nlohmann::json j = nlohmann::json::parse(read_text(p.out));
    EXPECT_EQ(j.at("state"), "done") << run;
    EXPECT_EQ(training_rms(j).size(), 1u) << run;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

}  // namespace rlc::test
