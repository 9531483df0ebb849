#include "flexlink/traj/bernstein.hpp"

namespace flexlink {

double Bernstein::operator()(double s) const {
  if (b_.empty()) return 0.0;
  std::vector<double> w = b_;  // small (≤ 40): the copy is cheaper than being clever
  for (int r = 1; r < static_cast<int>(w.size()); ++r)
    for (int k = 0; k + r < static_cast<int>(w.size()); ++k) w[k] = (1.0 - s) * w[k] + s * w[k + 1];
  return w[0];
}

Bernstein Bernstein::derivative() const {
  const int n = degree();
  if (n <= 0) return Bernstein({0.0});
  std::vector<double> d(n);
  for (int k = 0; k < n; ++k) d[k] = n * (b_[k + 1] - b_[k]);
  return Bernstein(std::move(d));
}

Bernstein Bernstein::integral() const {
  const int n = degree();
  std::vector<double> c(n + 2, 0.0);
  for (int k = 1; k <= n + 1; ++k) c[k] = c[k - 1] + b_[k - 1] / (n + 1);
  return Bernstein(std::move(c));
}

Bernstein Bernstein::smoothstep(int m) {
  std::vector<double> b(2 * m + 2, 0.0);
  for (int k = m + 1; k <= 2 * m + 1; ++k) b[k] = 1.0;
  return Bernstein(std::move(b));
}

Bernstein Bernstein::affine(double a, double b) const {
  std::vector<double> c = b_;
  for (double& x : c) x = a + (b - a) * x;
  return Bernstein(std::move(c));
}

}  // namespace flexlink
