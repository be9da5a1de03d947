#include "jamscale/verification/axis.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace jamscale::verification {

using nlohmann::json;

namespace {

// A recursive-descent parser over the grammar of axis.hpp; powers accumulate per name in order
// of first appearance.
class AxisParser {
 public:
  explicit AxisParser(const std::string& text) : s_(text) {}

  std::vector<ObservableTerm> parse() {
    skip();
    if (pos_ == s_.size()) fail("an empty expression");
    std::vector<ObservableTerm> terms = expr();
    skip();
    if (pos_ != s_.size()) fail("'" + symbol() + "' where '*', '/' or the end was expected");
    if (terms.empty()) fail("no observable (a constant has no exponent to fit)");
    for (const auto& t : terms) {
      if (t.power == 0.0)
        throw VerificationError("axis '" + s_ + "': the powers of '" + t.name + "' cancel");
    }
    return terms;
  }

 private:
  using Terms = std::vector<ObservableTerm>;

  // The position in characters (UTF-8 code points, not bytes), 1-based; the end of the text is
  // named as such.
  [[noreturn]] void fail(const std::string& what) const {
    std::size_t chars = 0;
    for (std::size_t k = 0; k < pos_ && k < s_.size(); ++k) {
      if ((static_cast<unsigned char>(s_[k]) & 0xC0) != 0x80) ++chars;
    }
    throw VerificationError("axis '" + s_ + "': " + what +
                            (pos_ >= s_.size() ? std::string(" at the end")
                                               : " at character " + std::to_string(chars + 1)));
  }
  // The whole UTF-8 character at pos_ (a lone byte of it would make the message invalid UTF-8,
  // which the report's JSON refuses).
  std::string symbol() const {
    std::size_t end = pos_ + 1;
    while (end < s_.size() && (static_cast<unsigned char>(s_[end]) & 0xC0) == 0x80) ++end;
    return s_.substr(pos_, end - pos_);
  }
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  // into += sign · from, a name's powers added (first appearance keeps its place).
  static void merge(Terms& into, const Terms& from, double sign) {
    for (const auto& f : from) {
      auto it = std::find_if(into.begin(), into.end(),
                             [&](const ObservableTerm& t) { return t.name == f.name; });
      if (it == into.end())
        into.push_back({f.name, sign * f.power});
      else
        it->power += sign * f.power;
    }
  }
  Terms expr() {
    Terms r = term();
    for (;;) {
      skip();
      if (pos_ == s_.size() || (s_[pos_] != '*' && s_[pos_] != '/')) return r;
      const bool divide = s_[pos_++] == '/';
      merge(r, term(), divide ? -1.0 : 1.0);
    }
  }
  Terms term() {
    skip();
    if (pos_ == s_.size()) fail("the end where a name or '(' was expected");
    const char c = s_[pos_];
    Terms r;
    if (c == '(') {
      ++pos_;
      r = expr();
      skip();
      if (pos_ == s_.size() || s_[pos_] != ')') fail("a '(' without its ')'");
      ++pos_;
    } else if (c == '1' &&
               (pos_ + 1 == s_.size() || !std::isalnum(static_cast<unsigned char>(s_[pos_ + 1])))) {
      ++pos_;  // the constant 1, as in "1 / inertial_number^2"
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = pos_;
      while (pos_ < s_.size() &&
             (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
        ++pos_;
      r.push_back({s_.substr(start, pos_ - start), 1.0});
    } else {
      fail("'" + symbol() + "' where a name or '(' was expected");
    }
    const double p = power();
    for (auto& t : r) t.power *= p;
    return r;
  }
  // An optional "^ number" (1 without it).
  double power() {
    skip();
    if (pos_ == s_.size() || s_[pos_] != '^') return 1.0;
    ++pos_;
    skip();
    // A signed decimal (std::from_chars: no locale, no hexadecimal, no leading '+').
    const char* begin = s_.data() + pos_;
    const char* last = s_.data() + s_.size();
    double p = 0.0;
    const auto [end, ec] = std::from_chars(begin, last, p, std::chars_format::general);
    if (ec != std::errc() || end == begin || !std::isfinite(p))
      fail("a power that is not a number");
    pos_ += static_cast<std::size_t>(end - begin);
    return p;
  }

  std::string s_;
  std::size_t pos_ = 0;
};

json constant(double mean, double error, const std::string& how) {
  return {{"mean", mean}, {"error", error}, {"error_converged", true}, {"estimator", how}};
}

}  // namespace

std::vector<ObservableTerm> parse_axis(const std::string& text) {
  return AxisParser(text).parse();
}

bool is_single_observable(const std::vector<ObservableTerm>& terms) {
  return terms.size() == 1 && terms[0].power == 1.0;
}

Observed observed_axis(const PointObservables& p, const std::vector<ObservableTerm>& terms) {
  for (const auto& t : terms) {
    if (!p.observables.contains(t.name)) {
      throw VerificationError("point '" + p.id + "' has no observable '" + t.name +
                              "' (nor is it a scene constant: " + kSceneConstants + ")");
    }
  }
  if (is_single_observable(terms)) return observed(p, terms[0].name);
  Observed r{1.0, 0.0, true};
  double rel2 = 0.0;
  for (const auto& t : terms) {
    const Observed o = observed(p, t.name);
    // A power law's axis: a finite factor ≤ 0 has no real power (and a 0 makes the log error
    // infinite) — refused loudly rather than a NaN that the fit would drop in silence. A NaN
    // factor (not measured at this point) makes the product NaN, as a single observable would.
    if (std::isfinite(o.mean) && !(o.mean > 0.0)) {
      throw VerificationError("point '" + p.id + "': the factor '" + t.name +
                              "' of a product axis is " + std::to_string(o.mean) +
                              " (a product of powers needs positive factors)");
    }
    r.mean *= std::pow(o.mean, t.power);
    // A factor without an error (non-finite) leaves the product's error unknown: not converged,
    // never exact.
    if (!std::isfinite(o.error)) r.converged = false;
    rel2 += std::pow(t.power * (std::isfinite(o.error) ? o.error : 0.0) / o.mean, 2);
    r.converged = r.converged && o.converged;
    r.window_tested = r.window_tested && o.window_tested;
  }
  r.error = std::abs(r.mean) * std::sqrt(rel2);
  return r;
}

void add_scene_constants(const json& summary, json& observables) {
  if (!summary.is_object() || !summary.contains("scene") || !summary["scene"].is_object()) return;
  const json& scene = summary["scene"];
  const auto section = [&](const char* name) { return scene.value(name, json::object()); };
  const json system = section("system"), model = section("model"), drive = section("drive");
  const auto number = [](const json& t, const char* key) {
    return t.contains(key) && t[key].is_number() ? t[key].get<double>() : std::nan("");
  };
  const auto put = [&](const char* name, double mean, double error, const std::string& how) {
    if (!observables.contains(name) && std::isfinite(mean))
      observables[name] = constant(mean, error, how);
  };
  const double rho = number(model, "density");
  put("density", rho, 0.0, "the scene's [model] density");

  double d_mean = std::nan(""), d_error = 0.0;
  std::string d_how;
  const std::string initial = system.value("initial", std::string("random"));
  const std::string dispersity = system.value("dispersity", std::string());
  const double n = number(system, "particles"), r = number(system, "size_ratio");
  if (initial == "random" && n >= 1) {
    if (dispersity == "monodisperse") {
      d_mean = 1.0;
      d_how = "monodisperse: every diameter 1";
    } else if (dispersity == "bidisperse" && r >= 1) {
      const double small = std::floor(n / 2);
      d_mean = (small + (n - small) * r) / n;
      d_how = "bidisperse: floor(N/2) diameters 1, the rest size_ratio";
    } else if (dispersity == "polydisperse" && r >= 1) {
      d_mean = 0.5 * (1.0 + r);
      d_error = (r - 1.0) / std::sqrt(12.0 * n);
      d_how =
          "polydisperse: the mean of N diameters uniform in [1, size_ratio], (1 + r)/2 +- (r - "
          "1)/sqrt(12 N)";
    }
  }
  put("mean_diameter", d_mean, d_error, d_how);

  const double rate = number(drive, "shear_rate");
  const double pt = number(drive, "pressure");
  const int dim = system.value("dimension", 0);
  if (rate > 0) {
    put("shear_rate", rate, 0.0, "the scene's [drive] shear_rate");
  } else if (const double i = number(drive, "inertial_number");
             i > 0 && pt > 0 && rho > 0 && d_mean > 0) {
    const double v = i * std::sqrt(pt / rho) / d_mean;
    put("shear_rate", v, v * d_error / d_mean,
        "resolved from [drive] inertial_number at the target pressure: I sqrt(p_t/rho)/<d>");
  } else if (const double j = number(drive, "viscous_number");
             j > 0 && pt > 0 && d_mean > 0 && dim >= 2) {
    const double xi = number(model, "drag");
    if (xi > 0) {
      const double v = j * pt * std::pow(d_mean, dim - 2) / xi;
      put("shear_rate", v, v * std::abs(dim - 2) * d_error / d_mean,
          "resolved from [drive] viscous_number at the target pressure: J p_t <d>^(d-2)/xi");
    }
  }
}

}  // namespace jamscale::verification
