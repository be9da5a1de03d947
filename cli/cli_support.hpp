#pragma once
/// \file cli_support.hpp
/// Small helpers shared by the command-line tools (no dependency beyond the standard library):
/// aligned text tables that are also written as TSV, number formatting, near-miss suggestions,
/// the build id of an executable.

#include <filesystem>
#include <iosfwd>
#include <span>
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

/// Writes `content` to `path` through a temporary file in the same directory and a rename, so a
/// reader never sees a half-written file. Throws std::runtime_error naming the file on failure
/// (and leaves no temporary behind).
void write_atomic(const std::filesystem::path& path, const std::string& content);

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

}  // namespace jamscale::cli
