#pragma once
// Internal (diagnosis and its report): |FFT| of a Hann-windowed signal, missing samples (NaN) as 0, after
// subtracting `offset` from every sample. Bins k = 0 … N/2 − 1, spacing 1/(N dt).
#include <unsupported/Eigen/FFT>
#include <cmath>
#include <complex>
#include <vector>

namespace flexlink::detail {

inline std::vector<double> hann_fft_magnitude(const std::vector<double>& y_in, double offset = 0.0) {
  std::vector<double> y;
  y.reserve(y_in.size());
  for (double v : y_in) y.push_back(std::isfinite(v) ? v - offset : 0.0);
  const std::size_t N = y.size();
  for (std::size_t k = 0; k < N; ++k) y[k] *= 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(k) / static_cast<double>(N - 1));
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> Y;
  fft.fwd(Y, y);
  std::vector<double> a(N / 2);
  for (std::size_t k = 0; k < N / 2; ++k) a[k] = std::abs(Y[k]);
  return a;
}

}  // namespace flexlink::detail
