#pragma once
// Small helpers the tests share: the message of the InputError a call throws, and a number for RecordProperty.
#include <cstdio>
#include <string>

#include "flexlink/error.hpp"

namespace flexlink::test {

//! what() of the InputError `f()` throws, or "no error".
template <class F>
std::string input_error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

//! x with four significant digits, for RecordProperty.
inline std::string sci(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

}  // namespace flexlink::test
