#pragma once
/// \file state_io.hpp
/// Binary state for checkpoints. Raw IEEE doubles, so a restart is bit-identical.
///
/// A checkpoint file is a list of named, versioned sections (CheckpointWriter/Reader): each
/// component (the run's bookkeeping, the series, every run-level accumulator, the engine) writes
/// its own section, and every section carries its length and a checksum, so that a truncated or
/// corrupted file is refused with a message naming the section instead of being read as numbers.
///
///     tag "jamscale-checkpoint", u32 format version (kCheckpointFormat)
///     per section: tag name, u32 section version, u64 length, u64 FNV-1a checksum, the bytes
///     tag "end"
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

class StateWriter {
 public:
  explicit StateWriter(std::ostream& out) : out_(out) {}
  template <class T>
  void value(const T& x) {
    out_.write(reinterpret_cast<const char*>(&x), sizeof x);
  }
  void tag(const std::string& s) {
    value(static_cast<std::uint64_t>(s.size()));
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  void vector(const std::vector<double>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
  }
  template <int D>
  void vec(const Vec<D>& v) {
    for (int a = 0; a < D; ++a) value(v[a]);
  }
  template <int D>
  void vec_array(const VecArray<D>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    for (const auto& x : v) vec<D>(x);
  }

 private:
  std::ostream& out_;
};

class StateReader {
 public:
  explicit StateReader(std::istream& in) : in_(in) {}
  template <class T>
  T value() {
    if constexpr (std::is_same_v<T, bool>) {
      // A flag is one byte, 0 or 1: any other byte read straight into a bool is undefined
      // behaviour (UBSan: fuzz_checkpoint_mutation_test), so it is read as a byte and checked.
      const auto b = value<std::uint8_t>();
      if (b > 1) throw std::runtime_error("checkpoint: a flag of value " + std::to_string(b) + " (corrupt)");
      return b == 1;
    } else {
      T x{};
      in_.read(reinterpret_cast<char*>(&x), sizeof x);
      if (!in_) throw std::runtime_error("checkpoint: truncated");
      return x;
    }
  }
  /// A double every state holds finite (a time, a strain origin, an energy, a velocity): a NaN or
  /// an infinity there is a corrupt checkpoint, and the run resumed from it would not fail but
  /// stall (a NaN strain origin: the clock never reaches its target; found by the advance of
  /// fuzz_checkpoint_mutation_test). `what` names it in the message.
  double finite(const char* what) {
    const double x = value<double>();
    if (!std::isfinite(x)) throw std::runtime_error(std::string("checkpoint: ") + what + " is not finite (corrupt)");
    return x;
  }
  /// A double that may be infinite (a time that never comes) but not NaN.
  double not_nan(const char* what) {
    const double x = value<double>();
    if (std::isnan(x)) throw std::runtime_error(std::string("checkpoint: ") + what + " is NaN (corrupt)");
    return x;
  }
  /// An array of vectors every component of which is finite (velocities, forces).
  template <int D>
  void finite_vec_array(VecArray<D>& v, const char* what) {
    vec_array<D>(v);
    for (const auto& x : v) {
      for (int a = 0; a < D; ++a) {
        if (!std::isfinite(x[a])) throw std::runtime_error(std::string("checkpoint: ") + what + " not finite (corrupt)");
      }
    }
  }
  void expect_tag(const std::string& s) {
    const auto n = value<std::uint64_t>();
    if (n > 256) throw std::runtime_error("checkpoint: corrupt tag");
    std::string got(n, '\0');
    in_.read(got.data(), static_cast<std::streamsize>(n));
    if (!in_ || got != s) throw std::runtime_error("checkpoint: expected '" + s + "', found '" + got + "'");
  }
  /// Whether the next item is the tag `s`: consumed if so, left in place (the stream rewound) if
  /// not. For an optional block that a newer build appends to an engine's state.
  bool optional_tag(const std::string& s) {
    const auto at = in_.tellg();
    std::uint64_t n = 0;
    in_.read(reinterpret_cast<char*>(&n), sizeof n);
    if (in_ && n == s.size()) {
      std::string got(n, '\0');
      in_.read(got.data(), static_cast<std::streamsize>(n));
      if (in_ && got == s) return true;
    }
    in_.clear();
    in_.seekg(at);
    if (!in_) throw std::runtime_error("checkpoint: cannot rewind the stream");
    return false;
  }
  void vector(std::vector<double>& v) {
    const auto n = value<std::uint64_t>();
    if (n > (1ull << 32)) throw std::runtime_error("checkpoint: corrupt size");
    check_room(n, sizeof(double));
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(double)));
    if (!in_) throw std::runtime_error("checkpoint: truncated");
  }
  /// A count read from the stream, checked against the bytes left (each item takes at least
  /// `item_bytes`) before anything is allocated: a corrupt count is a truncated checkpoint.
  std::uint64_t count(std::size_t item_bytes) {
    const auto n = value<std::uint64_t>();
    check_room(n, item_bytes);
    return n;
  }
  template <int D>
  Vec<D> vec() {
    Vec<D> v;
    for (int a = 0; a < D; ++a) v[a] = value<double>();
    return v;
  }
  template <int D>
  void vec_array(VecArray<D>& v) {
    const auto n = value<std::uint64_t>();
    if (n > (1ull << 32)) throw std::runtime_error("checkpoint: corrupt size");
    check_room(n, D * sizeof(double));
    v.resize(n);
    for (auto& x : v) x = vec<D>();
  }

 private:
  // A size read from the stream is checked against the bytes left before anything is allocated:
  // a corrupt size must give "truncated", not an allocation of gigabytes.
  void check_room(std::uint64_t items, std::size_t item_bytes) {
    const auto at = in_.tellg();
    if (at < 0) {
      // A stream that cannot tell: the read itself finds the truncation, but the allocation
      // before it must stay plausible (2^32 items: no checkpoint holds more).
      if (items > (1ull << 32)) throw std::runtime_error("checkpoint: corrupt size (" + std::to_string(items) + " items)");
      return;
    }
    in_.seekg(0, std::ios::end);
    const auto end = in_.tellg();
    in_.seekg(at);
    if (end >= at && items > std::uint64_t(end - at) / item_bytes) {
      throw std::runtime_error("checkpoint: truncated (" + std::to_string(items) + " items announced, " +
                               std::to_string(std::uint64_t(end - at)) + " bytes left)");
    }
  }

  std::istream& in_;
};

/// 64-bit FNV-1a of a byte string (the sections' checksum: cheap, and any flipped byte or
/// truncation changes it).
inline std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

inline constexpr const char* kCheckpointMagic = "jamscale-checkpoint";
inline constexpr std::uint32_t kCheckpointFormat = 4;

/// Thrown for a checkpoint that cannot be read (truncated, corrupted, of another format).
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CheckpointWriter {
 public:
  CheckpointWriter() : w_(out_) {
    w_.tag(kCheckpointMagic);
    w_.value(kCheckpointFormat);
  }
  /// Appends a section (names are unique).
  void section(const std::string& name, std::uint32_t version, const std::string& bytes) {
    w_.tag(name);
    w_.value(version);
    w_.value(static_cast<std::uint64_t>(bytes.size()));
    w_.value(fnv1a64(bytes));
    out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  /// The whole file.
  std::string finish() {
    w_.tag("end");
    return out_.str();
  }

 private:
  std::ostringstream out_{std::ios::binary};
  StateWriter w_;
};

class CheckpointReader {
 public:
  /// The tag a checkpoint file starts with: kCheckpointMagic for this format,
  /// "jamscale-checkpoint-v3" for the positional one of earlier builds, "" if neither fits.
  static std::string leading_tag(const std::string& bytes) {
    std::uint64_t n = 0;
    if (bytes.size() < sizeof n) return "";
    std::copy_n(bytes.data(), sizeof n, reinterpret_cast<char*>(&n));
    if (n > 256 || bytes.size() < sizeof n + n) return "";
    return bytes.substr(sizeof n, n);
  }
  /// Parses every section and checks its checksum; throws CheckpointError naming what is wrong.
  explicit CheckpointReader(const std::string& bytes) {
    std::istringstream in(bytes, std::ios::binary);
    StateReader r(in);
    try {
      r.expect_tag(kCheckpointMagic);
      const auto format = r.value<std::uint32_t>();
      if (format != kCheckpointFormat) {
        throw CheckpointError("format " + std::to_string(format) + ", this build reads " +
                              std::to_string(kCheckpointFormat) + " (and the positional v3)");
      }
      for (;;) {
        const std::string name = read_name(r, in);
        if (name == "end") break;
        Section s;
        s.version = r.value<std::uint32_t>();
        const auto length = r.value<std::uint64_t>();
        const auto checksum = r.value<std::uint64_t>();
        if (length > bytes.size()) throw CheckpointError("section '" + name + "' is truncated");
        s.bytes.resize(length);
        in.read(s.bytes.data(), static_cast<std::streamsize>(length));
        if (!in) throw CheckpointError("section '" + name + "' is truncated");
        if (fnv1a64(s.bytes) != checksum) throw CheckpointError("section '" + name + "' is corrupt (checksum)");
        if (!sections_.emplace(name, std::move(s)).second) {
          throw CheckpointError("section '" + name + "' appears twice");
        }
      }
    } catch (const CheckpointError&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw CheckpointError(std::string("truncated or corrupt: ") + e.what());
    }
  }
  bool has(const std::string& name) const { return sections_.count(name) > 0; }
  /// The bytes of a section whose version this build reads (≤ `newest`); throws if absent.
  std::string bytes(const std::string& name, std::uint32_t newest) const {
    const auto it = sections_.find(name);
    if (it == sections_.end()) throw CheckpointError("no section '" + name + "'");
    if (it->second.version > newest) {
      throw CheckpointError("section '" + name + "' has version " + std::to_string(it->second.version) +
                            ", newer than this build's " + std::to_string(newest));
    }
    return it->second.bytes;
  }
  std::uint32_t version(const std::string& name) const { return sections_.at(name).version; }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& [k, v] : sections_) n.push_back(k);
    return n;
  }

 private:
  struct Section {
    std::uint32_t version = 0;
    std::string bytes;
  };
  static std::string read_name(StateReader& r, std::istream& in) {
    const auto n = r.value<std::uint64_t>();
    if (n > 256) throw CheckpointError("corrupt section name");
    std::string name(n, '\0');
    in.read(name.data(), static_cast<std::streamsize>(n));
    if (!in) throw CheckpointError("truncated");
    return name;
  }
  std::map<std::string, Section> sections_;
};

/// The part of an engine's checkpoint every engine shares: a tag, the dimension, positions,
/// diameters and the box (lengths, strain, offset origin).
template <int D>
void write_configuration(StateWriter& w, const std::string& engine, const VecArray<D>& position,
                         const std::vector<double>& diameter, const LeesEdwardsBox<D>& box) {
  w.tag(engine);
  w.value(D);
  w.vec_array<D>(position);
  w.vector(diameter);
  w.vec<D>(box.lengths());
  w.value(box.strain());
  w.value(box.offset_origin());
}

/// Reads what write_configuration wrote; throws std::runtime_error when the tag, the dimension,
/// the number of positions or the diameters (those of the scene, `diameter`) do not match. Every
/// per-particle array an engine keeps has the scene's N = diameter.size(): positions of another
/// count would be indexed past their end (review r9; fuzz_checkpoint_mutation_test).
template <int D>
void read_configuration(StateReader& r, const std::string& engine, VecArray<D>& position,
                        const std::vector<double>& diameter, LeesEdwardsBox<D>& box) {
  r.expect_tag(engine);
  if (r.value<int>() != D) throw std::runtime_error("checkpoint: dimension differs from the scene");
  r.vec_array<D>(position);
  if (position.size() != diameter.size()) {
    throw std::runtime_error("checkpoint: positions of " + std::to_string(position.size()) +
                             " particles, the scene has " + std::to_string(diameter.size()));
  }
  std::vector<double> diam;
  r.vector(diam);
  if (diam != diameter) throw std::runtime_error("checkpoint: particle diameters differ from the scene");
  const Vec<D> lengths = r.vec<D>();
  const double strain = r.value<double>();
  const double origin = r.value<double>();
  // Values no run makes: the box's rounding (box.hpp) is exact only for |x| < 2^62, and a corrupt
  // value there is undefined behaviour, not an error (found by scripts/fuzz, target checkpoint:
  // tests/corpus/checkpoint/position-9e215). The bounds are far beyond any scene's.
  constexpr double kMaxLength = 1e9, kMaxStrain = 1e9;
  for (int a = 0; a < D; ++a) {
    if (!(lengths[a] > 0 && lengths[a] <= kMaxLength)) throw std::runtime_error("checkpoint: corrupt box length");
  }
  if (!(std::abs(strain) <= kMaxStrain) || !(std::abs(origin) <= kMaxLength)) {
    throw std::runtime_error("checkpoint: corrupt box strain or offset");
  }
  for (const auto& x : position) {
    for (int a = 0; a < D; ++a) {
      if (!(std::abs(x[a]) <= kMaxLength)) throw std::runtime_error("checkpoint: corrupt particle position");
    }
  }
  box = LeesEdwardsBox<D>(lengths, strain, origin);
}

}  // namespace jamscale::sim
