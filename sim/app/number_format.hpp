#pragma once
/// \file number_format.hpp
/// Numbers as jamscale-sim writes them: decimal text that reads back as the same double
/// (timeseries.tsv, the accumulators' tables, the bench's output, the LAMMPS input it writes),
/// and summary.json's numbers (null where not finite: JSON has no NaN).
#include <nlohmann/json.hpp>
#include <string>

namespace jamscale::simapp {

/// 17 significant digits ("%.17g"): enough for every double to read back as itself.
std::string exact_decimal(double x);

/// The value when finite, null otherwise.
nlohmann::json number_or_null(double x);

}  // namespace jamscale::simapp
