#pragma once
// Private to the control layer: cos mφ, sin mφ for m = 1, 2, … by rotation, one pair of trigonometric calls per sweep
// (the exosystem's outputs and the regulator's Fourier series).
#include <cmath>

namespace flexlink::detail {

struct HarmonicSweep {
  explicit HarmonicSweep(double phase) : c1(std::cos(phase)), s1(std::sin(phase)) {}
  //! Advances to the next harmonic: (c, s) = (cos mφ, sin mφ) after the m-th call.
  void next() {
    const double cn = c * c1 - s * s1;
    s = s * c1 + c * s1;
    c = cn;
  }
  double c1, s1, c = 1.0, s = 0.0;
};

}  // namespace flexlink::detail
