#pragma once
/// \file cli_support.hpp
/// Small helpers shared by the command-line tools (no dependency beyond the standard library):
/// aligned text tables that are also written as TSV, number formatting, near-miss suggestions,
/// the build id of an executable.

#include <chrono>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace jamscale::cli {

/// Output formats every tool accepts with --format.
enum class Format { kText, kJson, kTsv };

/// A table of strings: `print_text` aligns columns (by displayed characters, so UTF-8 symbols
/// line up), `print_tsv` writes tab-separated rows that gnuplot reads as they are.
struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  void print_text(std::ostream& out) const;
  void print_tsv(std::ostream& out) const;
  void print_markdown(std::ostream& out) const;
};

/// %.*g formatting with `significant` digits; "inf", "-inf", "nan" spelled out.
std::string format_g(double x, int significant = 6);
/// Fixed-point with `decimals` digits.
std::string format_fixed(double x, int decimals);

/// Number of displayed characters of a UTF-8 string (combining marks count zero).
std::size_t display_width(std::string_view s);

/// A file that could not be written: the message names the path, the call that failed and the
/// system's reason (strerror of errno: "No space left on device", "Read-only file system", ...).
class WriteError : public std::runtime_error {
 public:
  WriteError(const std::filesystem::path& path, const std::string& what_failed, int error_number);
  int error_number() const { return errno_; }

 private:
  int errno_;
};

/// Writes `content` to `path` through a temporary file in the same directory, flushed to disk
/// (fsync) and renamed over `path`, so a reader never sees a half-written file and a crash leaves
/// the old file or the new one. Throws WriteError on failure (and leaves no temporary behind;
/// `path` is then untouched).
void write_atomic(const std::filesystem::path& path, const std::string& content);

/// Appends `content` to `path` (created if missing). Throws WriteError on a failed or short
/// write; what was appended before the failure stays (the caller truncates if it must).
void append_file(const std::filesystem::path& path, const std::string& content);

/// An exclusive lock on a directory: flock(2) on `dir`/.lock, which then holds the holder's pid.
/// The kernel releases it when the holder exits, however it exits (kill -9 included), so a stale
/// lock file never blocks anyone. Throws LockHeld when another process holds it and WriteError
/// when the lock file cannot be made.
class DirectoryLock {
 public:
  class LockHeld : public std::runtime_error {
   public:
    using std::runtime_error::runtime_error;
  };
  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// Levenshtein distance between two strings.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` within edit distance 3, or "" (for "did you mean" hints).
std::string closest_match(std::string_view word, std::span<const std::string> candidates);

/// The build id of an executable: FNV-1a 64 over the bytes of the file, as 16 lowercase hex
/// digits. A rebuild that changes the binary changes it (up to FNV's 2^-64 collisions), so a
/// result can say which build made it and a reader can compare it with the binary it would run.
/// Throws std::runtime_error naming the file if it cannot be read.
std::string executable_build_id(const std::filesystem::path& exe);

/// The build id of the running executable (/proc/self/exe), computed once per process.
const std::string& running_build_id();

/// A duration for people: "42 s", "3 min 20 s", "2 h 05 min", "--" when unknown (not finite or
/// negative).
std::string format_duration(double seconds);

/// The progress line of a long run: "strain 1.2 / 3 (40%)  0.52 strain/s  1 min 05 s left".
/// `rate` ≤ 0 or not finite: no rate and no time left yet.
std::string format_progress(std::string_view unit, double done, double total, double rate);

/// The one-line progress on stderr: drawn only when stderr is a terminal and not `quiet`, redrawn
/// at most four times a second, in place ('\r' and erase to the end of the line); finish() ends
/// the line. Logs (stderr not a terminal) get none of it.
class ProgressLine {
 public:
  ProgressLine(bool quiet, double total, std::string unit);
  bool enabled() const { return enabled_; }
  void start(double done);
  void update(double done, bool force);
  void finish();

 private:
  bool enabled_;
  double total_;
  std::string unit_;
  double done0_ = 0;
  std::chrono::steady_clock::time_point start_, last_;
  bool shown_ = false;
};

}  // namespace jamscale::cli
