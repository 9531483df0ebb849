#include "flexlink/modes/quadrature.hpp"

#include <cmath>

#include "flexlink/error.hpp"

namespace flexlink {

Quadrature gauss_legendre(int n, double a, double b) {
  if (n < 1) throw Error("gauss_legendre: n = " + std::to_string(n) + " should be >= 1");
  Quadrature q;
  q.x.resize(n);
  q.w.resize(n);
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    // Newton on P_n from the Tricomi initial guess; converges in a few steps for every root.
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double pk = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = pk;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    const double wi = 2.0 / ((1.0 - z * z) * dp * dp);
    q.x[i] = mid - half * z;
    q.x[n - 1 - i] = mid + half * z;
    q.w[i] = q.w[n - 1 - i] = half * wi;
  }
  return q;
}

Quadrature gauss_legendre_composite(int n, int panels, double a, double b) {
  if (panels < 1) throw Error("gauss_legendre_composite: panels should be >= 1");
  Quadrature all;
  all.x.reserve(static_cast<std::size_t>(n) * panels);
  all.w.reserve(static_cast<std::size_t>(n) * panels);
  const double h = (b - a) / panels;
  for (int p = 0; p < panels; ++p) {
    const Quadrature one = gauss_legendre(n, a + p * h, a + (p + 1) * h);
    all.x.insert(all.x.end(), one.x.begin(), one.x.end());
    all.w.insert(all.w.end(), one.w.begin(), one.w.end());
  }
  return all;
}

}  // namespace flexlink
