#include "cli_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace jamscale::cli {
namespace {

std::string pad(const std::string& s, std::size_t width) {
  const std::size_t w = display_width(s);
  return w >= width ? s : s + std::string(width - w, ' ');
}

}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

WriteError::WriteError(const std::filesystem::path& path, const std::string& what_failed, int error_number)
    : std::runtime_error("cannot write " + path.string() + ": " + what_failed + ": " + std::strerror(error_number)),
      errno_(error_number) {}

namespace {

// write(2) until every byte is written; false (errno set) on an error or a write of 0 bytes.
bool write_all(int fd, const std::string& content) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      return false;
    }
    p += n;
    left -= std::size_t(n);
  }
  return true;
}

}  // namespace

void write_atomic(const std::filesystem::path& path, const std::string& content) {
  const auto tmp = path.parent_path() /
                   ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(path, "open " + tmp.filename().string(), errno);
  auto fail = [&](const char* what) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw WriteError(path, what, e);
  };
  if (!write_all(fd, content)) fail("write");
  if (::fsync(fd) != 0) fail("fsync");
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw WriteError(path, "close", e);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw WriteError(path, "rename", e);
  }
}

void append_file(const std::filesystem::path& path, const std::string& content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(path, "open", errno);
  const bool ok = write_all(fd, content);
  const int e = errno;
  if (::close(fd) != 0 && ok) throw WriteError(path, "close", errno);
  if (!ok) throw WriteError(path, "write", e);
}

DirectoryLock::DirectoryLock(const std::filesystem::path& dir) : path_(dir / ".lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw WriteError(path_, "open", errno);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string pid = n > 0 ? std::string(buf, std::size_t(n)) : std::string("?");
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK) {
      throw LockHeld(dir.string() + " is in use by another run (pid " + pid + " holds the lock " + path_.string() +
                     "): wait for it to end, or use another --out");
    }
    throw WriteError(path_, "flock", e);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw WriteError(path_, "write", e);
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

std::size_t display_width(std::string_view s) {
  std::size_t width = 0;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : 4;
    unsigned cp = 0;
    if (len == 2 && i + 1 < s.size()) cp = ((c & 0x1Fu) << 6) | (s[i + 1] & 0x3Fu);
    const bool combining = len == 2 && cp >= 0x300 && cp <= 0x36F;
    if (!combining) ++width;
    i += len;
  }
  return width;
}

void TextTable::print_text(std::ostream& out) const {
  std::vector<std::size_t> widths(header.size(), 0);
  auto measure = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size() && i < widths.size(); ++i) {
      widths[i] = std::max(widths[i], display_width(row[i]));
    }
  };
  measure(header);
  for (const auto& r : rows) measure(r);
  auto line = [&](const std::vector<std::string>& row) {
    std::string s;
    for (std::size_t i = 0; i < row.size(); ++i) {
      s += (i + 1 < row.size()) ? pad(row[i], widths[i]) + "  " : row[i];
    }
    out << s << '\n';
  };
  line(header);
  std::vector<std::string> rule;
  for (auto w : widths) rule.emplace_back(w, '-');
  line(rule);
  for (const auto& r : rows) line(r);
}

void TextTable::print_tsv(std::ostream& out) const {
  auto line = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) out << (i ? "\t" : "") << row[i];
    out << '\n';
  };
  line(header);
  for (const auto& r : rows) line(r);
}

void TextTable::print_markdown(std::ostream& out) const {
  auto line = [&](const std::vector<std::string>& row) {
    out << '|';
    for (const auto& cell : row) {
      std::string c = cell;
      std::size_t pos = 0;
      while ((pos = c.find('|', pos)) != std::string::npos) {
        c.replace(pos, 1, "\\|");
        pos += 2;
      }
      out << ' ' << c << " |";
    }
    out << '\n';
  };
  line(header);
  out << '|';
  for (std::size_t i = 0; i < header.size(); ++i) out << "---|";
  out << '\n';
  for (const auto& r : rows) line(r);
}

std::string format_g(double x, int significant) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, x);
  return buf;
}

std::string format_fixed(double x, int decimals) {
  if (!std::isfinite(x)) return format_g(x);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

std::string closest_match(std::string_view word, std::span<const std::string> candidates) {
  std::string best;
  std::size_t best_d = 4;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string executable_build_id(const std::filesystem::path& exe) {
  // FNV-1a 64 (Fowler, Noll, Vo): the offset basis and prime of the 64-bit variant.
  constexpr std::uint64_t kOffsetBasis = 0xcbf29ce484222325ULL;
  constexpr std::uint64_t kPrime = 0x100000001b3ULL;
  std::ifstream in(exe, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + exe.string() + " for its build id");
  std::uint64_t h = kOffsetBasis;
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    const auto got = static_cast<std::size_t>(in.gcount());
    for (std::size_t i = 0; i < got; ++i) {
      h ^= static_cast<unsigned char>(buffer[i]);
      h *= kPrime;
    }
  }
  if (in.bad()) throw std::runtime_error("cannot read " + exe.string() + " for its build id");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

const std::string& running_build_id() {
  static const std::string id = executable_build_id("/proc/self/exe");
  return id;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  char b[48];
  const auto s = static_cast<long long>(std::llround(seconds));
  if (s < 60) {
    std::snprintf(b, sizeof b, "%lld s", s);
  } else if (s < 3600) {
    std::snprintf(b, sizeof b, "%lld min %02lld s", s / 60, s % 60);
  } else if (s < 100LL * 3600) {
    std::snprintf(b, sizeof b, "%lld h %02lld min", s / 3600, (s % 3600) / 60);
  } else {
    std::snprintf(b, sizeof b, "%lld d %02lld h", s / 86400, (s % 86400) / 3600);
  }
  return b;
}

std::string format_progress(std::string_view unit, double done, double total, double rate) {
  const double fraction = total > 0 ? std::clamp(done / total, 0.0, 1.0) : 0.0;
  char b[160];
  std::snprintf(b, sizeof b, "%.*s %.4g / %.4g (%.0f%%)", int(unit.size()), unit.data(), done, total,
                std::floor(100 * fraction + 1e-9));  // 1.2 / 3 is 0.39999…: 40%, not 39%
  std::string line = b;
  if (std::isfinite(rate) && rate > 0) {
    std::snprintf(b, sizeof b, "  %.3g/s", rate);
    line += b;
    line += "  " + format_duration(std::max(0.0, total - done) / rate) + " left";
  }
  return line;
}

ProgressLine::ProgressLine(bool quiet, double total, std::string unit)
    : enabled_(!quiet && ::isatty(STDERR_FILENO)), total_(total), unit_(std::move(unit)) {}

void ProgressLine::start(double done) {
  done0_ = done;
  start_ = last_ = std::chrono::steady_clock::now();
}

void ProgressLine::update(double done, bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && shown_ && now - last_ < std::chrono::milliseconds(250)) return;
  last_ = now;
  const double t = std::chrono::duration<double>(now - start_).count();
  const double rate = t > 0 ? (done - done0_) / t : 0.0;
  std::fprintf(stderr, "\r%s\033[K", format_progress(unit_, done, total_, rate).c_str());
  std::fflush(stderr);
  shown_ = true;
}

void ProgressLine::finish() {
  if (shown_) std::fputs("\n", stderr);
  shown_ = false;
}

}  // namespace jamscale::cli
