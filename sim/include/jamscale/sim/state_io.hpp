#pragma once
/// \file state_io.hpp
/// Binary state for checkpoints. Raw IEEE doubles, so a restart is bit-identical.
#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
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
    T x{};
    in_.read(reinterpret_cast<char*>(&x), sizeof x);
    if (!in_) throw std::runtime_error("checkpoint: truncated");
    return x;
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
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(double)));
    if (!in_) throw std::runtime_error("checkpoint: truncated");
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
    v.resize(n);
    for (auto& x : v) x = vec<D>();
  }

 private:
  std::istream& in_;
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

/// Reads what write_configuration wrote; throws std::runtime_error when the tag, the dimension
/// or the diameters (those of the scene, `diameter`) do not match.
template <int D>
void read_configuration(StateReader& r, const std::string& engine, VecArray<D>& position,
                        const std::vector<double>& diameter, LeesEdwardsBox<D>& box) {
  r.expect_tag(engine);
  if (r.value<int>() != D) throw std::runtime_error("checkpoint: dimension differs from the scene");
  r.vec_array<D>(position);
  std::vector<double> diam;
  r.vector(diam);
  if (diam != diameter) throw std::runtime_error("checkpoint: particle diameters differ from the scene");
  const Vec<D> lengths = r.vec<D>();
  const double strain = r.value<double>();
  const double origin = r.value<double>();
  box = LeesEdwardsBox<D>(lengths, strain, origin);
}

}  // namespace jamscale::sim
