#pragma once
/// \file parse.hpp
/// The one strict reading of a number from text, shared by the scenario loader, the CSV reader, the apps'
/// options and the truth plant's effect specifications (each words its own error message). Strict: the whole
/// text, no surrounding blanks, an optional sign (a leading '+' too), decimal digits with an optional point
/// and exponent for a real — what std::from_chars reads —; nothing else (no hex, no "2.5" for an integer).

#include <string>
#include <string_view>

namespace flexlink {

enum class NumberStatus {
  Ok,
  Empty,       ///< no text
  NotANumber,  ///< anything but the whole text as a number
  OutOfRange,  ///< a number beyond the type's range
  NotFinite,   ///< "nan", "inf", "infinity" (any case): the value is NaN or ±inf
};

struct ParsedReal {
  NumberStatus status = NumberStatus::NotANumber;
  double value = 0.0;
};
struct ParsedInteger {
  NumberStatus status = NumberStatus::NotANumber;
  long value = 0;
};

ParsedReal parse_real(std::string_view text);
ParsedInteger parse_integer(std::string_view text);

//! A command-line option's value: a finite real ≥ `lower` (InputError "option NAME: expected a number >= LOWER,
//! got 'TEXT'" otherwise).
double real_option(const std::string& name, const std::string& text, double lower);
//! An integer option ≥ `lower` (InputError "option NAME: expected an integer >= LOWER, got 'TEXT'").
long integer_option(const std::string& name, const std::string& text, long lower);

}  // namespace flexlink
