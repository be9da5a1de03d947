#pragma once
/// \file paper_values.hpp
/// The numbers the paper prints, stored once as data in paper-checks/ (paper_numbers.tsv,
/// table1.tsv, literature.tsv) and compiled into the theory library, so that the calculator needs
/// no file at run time. See paper-checks/README.md for the format.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace jamscale::theory {

/// One number the paper prints that the theory determines.
struct PaperNumber {
  std::string id;          ///< e.g. "table1.viscous.gamma_z"
  std::string key;         ///< an exponent key (exponents.hpp) or "theta_e.<name>"
  std::string printed;     ///< literally as printed: "0.35", "1/2", "3", "0.423"
  int sign = 1;            ///< printed value × sign = the key's value (relations keep their sign)
  std::string provenance;  ///< section, equation label, table row or caption
  std::vector<std::string> agrees_at;  ///< named θe at which it agrees; empty: at none
  std::string note;

  /// The printed value with its sign applied.
  double value() const;
  /// Half a unit of the printed last digit ("0.35" → 0.005). A number printed without a decimal
  /// point ("3", "1/2") is an exact statement of the theory: round-off, 1e-12.
  double tolerance() const;
};

/// A row of the paper's Table 1.
struct Table1Row {
  std::string id;          ///< e.g. "viscous.gamma_z"
  std::string regime;      ///< Inertial | Viscous | General
  std::string relation;    ///< as printed, e.g. "δz ∼ 𝓙^γ_z"
  std::string prediction;  ///< the prediction column as printed
  std::vector<std::string> numbers;  ///< ids of the PaperNumber entries in the prediction column
};

/// A value from Table 1's other columns (or the paper's text).
struct LiteratureValue {
  std::string row;     ///< Table1Row::id (or a "sec..." id for values quoted in the text)
  std::string column;  ///< experiment | frictionless | frictional
  std::string key;     ///< exponent key the value estimates
  int sign = 1;        ///< value × sign = the key's value
  double value = 0.0;
  std::optional<double> error;  ///< 1σ as quoted, "0.38(4)" → 0.04
  std::string source;  ///< bibliography key of the paper, "this-paper" for underlined values
  std::string note;
};

const std::vector<PaperNumber>& paper_numbers();
const std::vector<Table1Row>& table1_rows();
const std::vector<LiteratureValue>& literature_values();
const PaperNumber* find_paper_number(std::string_view id);

/// The theory's value of a PaperNumber key at θe: an exponent, or a named θe itself.
double paper_quantity(std::string_view key, double theta_e);

/// One paper number checked at one named θe.
struct PaperCheck {
  std::string theta_name;
  double theta_e;
  double theory;      ///< paper_quantity(key, θe)
  double printed;     ///< PaperNumber::value()
  double tolerance;   ///< PaperNumber::tolerance()
  bool agrees;        ///< |theory − printed| ≤ tolerance
};

/// Checks `entry` at every named θe, in the order of named_theta_e_values().
std::vector<PaperCheck> check_paper_number(const PaperNumber& entry);

/// Parses the embedded data; throws TheoryError naming the file, line and field on a format error.
/// (Called once, lazily, by the accessors above; exposed for the tests.)
void parse_paper_data(std::string_view numbers_tsv, std::string_view table1_tsv,
                      std::string_view literature_tsv, std::vector<PaperNumber>& numbers,
                      std::vector<Table1Row>& table1, std::vector<LiteratureValue>& literature);

}  // namespace jamscale::theory
