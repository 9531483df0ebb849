#include "flexlink/format.hpp"

#include <cmath>
#include <cstdio>

namespace flexlink {

std::string format_number(double x, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string json_number(double x, int digits) { return std::isfinite(x) ? format_number(x, digits) : "null"; }

}  // namespace flexlink
