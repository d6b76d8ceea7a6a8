// Output files of the examples: the folder is checked before anything is
// simulated, every write is checked, and each file is written atomically (a
// hidden temporary in the same folder, renamed over the final name only after
// every file of the run was written and closed without error), so a failed
// run leaves nothing that looks complete. Failures throw OutputError naming
// the path and the OS reason; main() prints it on one line and exits 2.
//
// Test hooks (tests/examples only; never set them in a real run):
//  - RLC_TEST_WRITE_LIMIT_BYTES=N makes every output file fail with ENOSPC
//    after N bytes (a full disk where a tmpfs cannot be mounted);
//  - RLC_TEST_FREE_BYTES=N makes free_space() report N bytes instead of the
//    filesystem's figure (a small disk where a tmpfs cannot be mounted, or a
//    disk that fills up after the check on one that can).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <ostream>
#include <streambuf>
#include <string>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

namespace rlc::examples {

struct OutputError {
  std::string message;
};

namespace detail {

[[noreturn]] inline void throw_output_error(const std::string& path, const std::string& what,
                                            int err) {
  throw OutputError{"cannot " + what + " '" + path + "': " + std::strerror(err)};
}

/// Byte budget of the test hook, or -1 (no limit).
inline long long injected_write_limit() {
  const char* v = std::getenv("RLC_TEST_WRITE_LIMIT_BYTES");
  return v ? std::atoll(v) : -1;
}

/// A streambuf over a file descriptor that checks every write(2) and keeps
/// the first errno; the stream goes bad on the first failure.
class CheckedFileBuf : public std::streambuf {
 public:
  explicit CheckedFileBuf(int fd) : fd_(fd), limit_(injected_write_limit()), buffer_(1 << 16) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const char* p = pbase();
    std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    while (n > 0 && error_ == 0) {
      std::size_t chunk = n;
      if (limit_ >= 0 && static_cast<long long>(written_ + chunk) > limit_) {
        chunk = static_cast<std::size_t>(limit_ - static_cast<long long>(written_));
        if (chunk == 0) {
          error_ = ENOSPC;
          break;
        }
      }
      const ssize_t w = ::write(fd_, p, chunk);
      if (w < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        break;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
      written_ += static_cast<std::size_t>(w);
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return error_ == 0;
  }

  int fd_;
  long long limit_;
  std::size_t written_ = 0;
  int error_ = 0;
  std::vector<char> buffer_;
};

}  // namespace detail

/// Creates `dir` (and its parents) and proves a file can be created in it.
inline std::filesystem::path prepare_output_dir(const std::string& dir) {
  if (dir.empty()) detail::throw_output_error(dir, "use output folder", ENOENT);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError{"cannot create output folder '" + dir + "': " + ec.message()};
  if (!std::filesystem::is_directory(dir, ec))
    detail::throw_output_error(dir, "use output folder", ENOTDIR);
  const std::string probe = (std::filesystem::path(dir) / ".rlc-write-probe").string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) detail::throw_output_error(dir, "write in output folder", errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return dir;
}

/// The folder of an output file (e.g. --mjcf path/leg.xml), checked as above.
inline void prepare_output_file(const std::string& file) {
  if (file.empty()) detail::throw_output_error(file, "write", ENOENT);
  const auto parent = std::filesystem::path(file).parent_path();
  prepare_output_dir(parent.empty() ? std::string(".") : parent.string());
}

/// The bytes an unprivileged writer can still put in `dir`
/// (std::filesystem::space's `available`), or the RLC_TEST_FREE_BYTES hook's.
inline std::uintmax_t free_space(const std::filesystem::path& dir) {
  if (const char* v = std::getenv("RLC_TEST_FREE_BYTES"))
    return static_cast<std::uintmax_t>(std::strtoull(v, nullptr, 10));
  std::error_code ec;
  const auto info = std::filesystem::space(dir, ec);
  if (ec)
    throw OutputError{"cannot read the free space of '" + dir.string() + "': " + ec.message()};
  return info.available;
}

/// `bytes` for a message: "840 kB", "1.5 MB", "92.1 GB" (powers of 1000),
/// rounded up (`up`, for what is needed) or down (for what is available).
inline std::string format_bytes(std::uintmax_t bytes, bool up) {
  const double b = static_cast<double>(bytes);
  const auto round = [up](double x) { return up ? std::ceil(x) : std::floor(x); };
  char text[32];
  if (b >= 1e9)
    std::snprintf(text, sizeof text, "%.1f GB", round(b / 1e8) / 10);
  else if (b >= 1e6)
    std::snprintf(text, sizeof text, "%.1f MB", round(b / 1e5) / 10);
  else
    std::snprintf(text, sizeof text, "%.0f kB", round(b / 1e3));
  return text;
}

/// One output file: written to ".<name>.tmp.<pid>" beside it; close() checks
/// every byte went out, publish() renames it over the final name. Destroyed
/// without publish(), it removes the temporary.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path)
      : final_(std::move(final_path)),
        temp_(final_.parent_path() /
              ("." + final_.filename().string() + ".tmp." + std::to_string(::getpid()))) {
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) detail::throw_output_error(final_.string(), "write", errno);
    buf_ = std::make_unique<detail::CheckedFileBuf>(fd_);
    stream_ = std::make_unique<std::ostream>(buf_.get());
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!published_) ::unlink(temp_.c_str());
  }

  std::ostream& stream() { return *stream_; }
  const std::filesystem::path& path() const { return final_; }

  /// Flushes, syncs and closes; throws OutputError on any failed write.
  void close() {
    stream_->flush();
    int err = buf_->error();
    if (err == 0 && !*stream_) err = EIO;
    if (err == 0 && ::fsync(fd_) != 0) err = errno;
    if (::close(fd_) != 0 && err == 0) err = errno;
    fd_ = -1;
    if (err != 0) detail::throw_output_error(final_.string(), "write", err);
  }

  /// Renames the closed temporary over the final name.
  void publish() {
    if (::rename(temp_.c_str(), final_.c_str()) != 0)
      detail::throw_output_error(final_.string(), "write", errno);
    published_ = true;
  }

 private:
  std::filesystem::path final_, temp_;
  int fd_ = -1;
  std::unique_ptr<detail::CheckedFileBuf> buf_;
  std::unique_ptr<std::ostream> stream_;
  bool published_ = false;
};

/// Closes every file, then (only if all succeeded) publishes every one.
inline void publish_all(std::initializer_list<AtomicFile*> files) {
  for (auto* f : files) f->close();
  for (auto* f : files) f->publish();
}

/// Writes `text` to `path` atomically.
inline void write_file(const std::filesystem::path& path, const std::string& text) {
  AtomicFile f(path);
  f.stream() << text;
  publish_all({&f});
}

/// An unnamed scratch file in `dir` (unlinked at once): records written in
/// one pass and read back in a second, so a long run needs no memory for them.
class ScratchFile {
 public:
  explicit ScratchFile(const std::filesystem::path& dir) {
    const auto name = dir / (".scratch.tmp." + std::to_string(::getpid()));
    file_ = std::fopen(name.c_str(), "w+b");
    if (!file_) detail::throw_output_error(name.string(), "write", errno);
    ::unlink(name.c_str());
    path_ = name.string();
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  ~ScratchFile() { std::fclose(file_); }

  template <typename Record>
  void write(const Record& r) {
    if (std::fwrite(&r, sizeof r, 1, file_) != 1) detail::throw_output_error(path_, "write", errno);
  }
  void rewind() {
    if (std::fflush(file_) != 0) detail::throw_output_error(path_, "write", errno);
    std::rewind(file_);
  }
  template <typename Record>
  bool read(Record& r) {
    return std::fread(&r, sizeof r, 1, file_) == 1;
  }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace rlc::examples
