#pragma once
// Internal: numbers in error messages (6 significant digits), shared by the library's sources.
#include <sstream>
#include <string>

namespace flexlink::detail {

inline std::string num(double x) {
  std::ostringstream o;
  o.precision(6);
  o << x;
  return o.str();
}

}  // namespace flexlink::detail
