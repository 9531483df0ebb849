#pragma once
/// \file format.hpp
/// The one writing of a number into a message, summary or report, beside parse.hpp's reading: `digits`
/// significant digits as printf's %g (6 in error messages, 4 in summaries, 9 where a time or frequency must keep
/// its digits). The CSV writer's numbers are shortest round-trip instead (io/csv.hpp), so they read back exactly.

#include <string>

namespace flexlink {

//! x with `digits` significant digits (%g: "0.0012", "1.5e+06", "inf", "nan").
std::string format_number(double x, int digits = 6);
//! The same for JSON: null for NaN and ±inf, which JSON has no literal for.
std::string json_number(double x, int digits = 6);

}  // namespace flexlink
