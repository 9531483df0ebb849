// The harmonic exosystem of the nonlinear regulator (6.144) and the Fourier fit of a periodic profile.
#include "flexlink/control/exosystem.hpp"

#include <algorithm>
#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/format.hpp"
#include "control/detail/harmonics.hpp"

namespace flexlink {

Exosystem::Exosystem(double period, Eigen::VectorXd offset, Eigen::MatrixXd cos_terms, Eigen::MatrixXd sin_terms)
    : period_(period), y0_(std::move(offset)), a_(std::move(cos_terms)), b_(std::move(sin_terms)) {
  if (!(period_ > 0.0) || !std::isfinite(period_)) throw InputError("exosystem: the period must be > 0 s, got " + format_number(period_));
  if (y0_.size() < 1) throw InputError("exosystem: needs at least one output");
  if (a_.cols() != y0_.size() || b_.cols() != y0_.size() || a_.rows() != b_.rows())
    throw InputError("exosystem: the cosine and sine terms must be harmonics × outputs (" + std::to_string(y0_.size()) +
                     " outputs)");
  if (!y0_.allFinite() || !a_.allFinite() || !b_.allFinite()) throw InputError("exosystem: coefficients must be finite");
  omega_ = 2.0 * 3.14159265358979323846 / period_;
}

void Exosystem::value(double t, int k, Eigen::Ref<Eigen::VectorXd> y) const {
  if (k == 0) y = y0_;
  else y.setZero();
  detail::HarmonicSweep h(omega_ * t);
  for (Eigen::Index m = 0; m < a_.rows(); ++m) {
    h.next();
    const double c = h.c, s = h.s;
    const double w = (m + 1) * omega_;
    double p = 1.0;
    for (int j = 0; j < k; ++j) p *= w;
    // d^k/dt^k of a cos + b sin: the phase advances by kπ/2
    double ck = c, sk = s;
    for (int j = 0; j < k % 4; ++j) {
      const double tmp = ck;
      ck = -sk;
      sk = tmp;
    }
    y += p * (ck * a_.row(m).transpose() + sk * b_.row(m).transpose());
  }
}

Eigen::MatrixXd Exosystem::state_matrix() const {
  const Eigen::Index N = a_.rows();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(2 * N + 1, 2 * N + 1);
  for (Eigen::Index m = 0; m < N; ++m) {
    const double w = (m + 1) * omega_;
    S(1 + 2 * m, 2 + 2 * m) = -w;  // d/dt cos mω₀t = −mω₀ sin mω₀t
    S(2 + 2 * m, 1 + 2 * m) = w;   // d/dt sin mω₀t = mω₀ cos mω₀t
  }
  return S;
}

Exosystem fourier_fit(const std::function<void(double, Eigen::Ref<Eigen::VectorXd>)>& y, int outputs, double period,
                      int harmonics, int samples, double* truncation) {
  if (outputs < 1) throw InputError("fourier_fit: needs at least one output");
  if (harmonics < 1 || harmonics > 100000) throw InputError("fourier_fit: harmonics must be in [1, 100000], got " + std::to_string(harmonics));
  if (samples == 0) samples = std::max(4096, 64 * harmonics);
  if (samples < 2 * harmonics + 1) throw InputError("fourier_fit: needs at least 2·harmonics + 1 samples");
  if (!(period > 0.0) || !std::isfinite(period)) throw InputError("fourier_fit: the period must be > 0 s");
  Eigen::MatrixXd Y(samples, outputs);
  Eigen::VectorXd v(outputs);
  for (int j = 0; j < samples; ++j) {
    y(period * j / samples, v);
    if (!v.allFinite()) throw InputError("fourier_fit: the profile is not finite at t = " + format_number(period * j / samples));
    Y.row(j) = v.transpose();
  }
  const double pi = 3.14159265358979323846;
  Eigen::VectorXd y0 = Y.colwise().mean().transpose();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(harmonics, outputs), b = a;
  for (int m = 1; m <= harmonics; ++m)
    for (int j = 0; j < samples; ++j) {
      const double phase = 2.0 * pi * static_cast<double>((static_cast<long long>(m) * j) % samples) / samples;
      a.row(m - 1) += (2.0 / samples) * std::cos(phase) * Y.row(j);
      b.row(m - 1) += (2.0 / samples) * std::sin(phase) * Y.row(j);
    }
  Exosystem e(period, y0, a, b);
  if (truncation) {
    double worst = 0.0;
    for (int j = 0; j < samples; ++j) {
      e.value(period * j / samples, 0, v);
      worst = std::max(worst, (v - Y.row(j).transpose()).cwiseAbs().maxCoeff());
    }
    *truncation = worst;
  }
  return e;
}

}  // namespace flexlink
