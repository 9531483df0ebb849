#pragma once
/// \file error.hpp
/// One exception hierarchy for the whole library. Apps map InputError to exit code 2 and every other
/// Error (a failure while running, e.g. a solver that gives up) to exit code 1.

#include <stdexcept>
#include <string>

#include "flexlink/format.hpp"

namespace flexlink {

//! Base of every exception flexlink throws; what() is one line saying what failed and where.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

//! Bad input: a scenario key, a recording cell, a command-line option or an argument out of range.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(message) {}
};

//! A numerical failure while running (integrator, factorisation); the message carries the simulated time.
class SolverError : public Error {
 public:
  SolverError(const std::string& message, double time) : Error(message + " at t = " + format_number(time, 9) + " s"), time_(time) {}
  //! Simulated time [s] at which the failure happened.
  double time() const { return time_; }

 private:
  double time_;
};

}  // namespace flexlink
