#include "flexlink/parse.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "flexlink/error.hpp"

namespace flexlink {
namespace {

// from_chars takes no '+': skip one that a digit or point follows.
const char* skip_plus(const char* first, const char* last) {
  return (last - first > 1 && *first == '+' && first[1] != '+' && first[1] != '-') ? first + 1 : first;
}

}  // namespace

ParsedReal parse_real(std::string_view text) {
  ParsedReal r;
  if (text.empty()) return r.status = NumberStatus::Empty, r;
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(skip_plus(text.data(), last), last, r.value);
  if (ec == std::errc::result_out_of_range) r.status = NumberStatus::OutOfRange;
  else if (ec != std::errc() || end != last) r.status = NumberStatus::NotANumber;
  else r.status = std::isfinite(r.value) ? NumberStatus::Ok : NumberStatus::NotFinite;
  return r;
}

ParsedInteger parse_integer(std::string_view text) {
  ParsedInteger r;
  if (text.empty()) return r.status = NumberStatus::Empty, r;
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(skip_plus(text.data(), last), last, r.value);
  if (ec == std::errc::result_out_of_range) r.status = NumberStatus::OutOfRange;
  else if (ec != std::errc() || end != last) r.status = NumberStatus::NotANumber;
  else r.status = NumberStatus::Ok;
  return r;
}

double real_option(const std::string& name, const std::string& text, double lower) {
  const ParsedReal r = parse_real(text);
  if (r.status != NumberStatus::Ok || !(r.value >= lower)) {
    std::ostringstream o;
    o << "option " << name << ": expected a number >= " << lower << ", got '" << text << "'";
    throw InputError(o.str());
  }
  return r.value;
}

long integer_option(const std::string& name, const std::string& text, long lower) {
  const ParsedInteger r = parse_integer(text);
  if (r.status != NumberStatus::Ok || r.value < lower)
    throw InputError("option " + name + ": expected an integer >= " + std::to_string(lower) + ", got '" + text + "'");
  return r.value;
}

}  // namespace flexlink
