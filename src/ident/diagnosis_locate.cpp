#include "ident/detail/diagnosis_locate.hpp"

#include <algorithm>
#include <cmath>

#include "ident/detail/hann_spectrum.hpp"

#include "flexlink/format.hpp"

namespace flexlink::detail {

std::vector<ResidualWindow> locate_windows(const ReplayProblem& P, const Channels& sim) {
  const std::size_t N = P.samples();
  const double T = P.rec->t.back() - P.rec->t.front();
  const int nw = std::clamp(static_cast<int>(std::round(T / 0.5)), 4, 40);
  std::vector<ResidualWindow> w(static_cast<std::size_t>(nw));
  std::vector<double> energy(static_cast<std::size_t>(nw), 0.0);
  double total = 0.0;
  for (std::size_t c = 0; c < P.channels.size(); ++c) {
    const double v = P.variance(c, 2);
    for (std::size_t k = 0; k < N; ++k) {
      const double r = P.measured[c][k] - sim[c][k];
      if (!std::isfinite(r)) continue;
      const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(nw) - 1, k * static_cast<std::size_t>(nw) / N);
      energy[i] += r * r / v;
      total += r * r / v;
    }
  }
  // What the arm does in each window, from the measured joint angle (first joint_angle channel).
  int angle = -1;
  for (std::size_t c = 0; c < P.nominal.sensors.size(); ++c)
    if (P.nominal.sensors[c].kind == SensorKind::JointAngle) { angle = P.rec->channel(P.nominal.sensors[c].name); break; }
  std::vector<double> rate(N, 0.0);
  double peak_rate = 0.0;
  if (angle >= 0) {
    const auto& th = P.rec->channels[static_cast<std::size_t>(angle)];
    const std::size_t h = std::max<std::size_t>(1, static_cast<std::size_t>(std::round(0.01 / P.rec->sample_period)));
    for (std::size_t k = h; k + h < N; ++k) {
      const double d = (th[k + h] - th[k - h]) / (P.rec->t[k + h] - P.rec->t[k - h]);
      rate[k] = std::isfinite(d) ? d : 0.0;
      peak_rate = std::max(peak_rate, std::abs(rate[k]));
    }
  }
  for (int i = 0; i < nw; ++i) {
    const std::size_t a = static_cast<std::size_t>(i) * N / static_cast<std::size_t>(nw);
    const std::size_t b = static_cast<std::size_t>(i + 1) * N / static_cast<std::size_t>(nw);
    ResidualWindow& x = w[static_cast<std::size_t>(i)];
    x.start = P.rec->t[a] - P.rec->t.front();
    x.end = P.rec->t[b - 1] - P.rec->t.front();
    x.share = total > 0.0 ? energy[static_cast<std::size_t>(i)] / total : 0.0;
    double mx = 0.0;
    bool reversal = false;
    for (std::size_t k = a; k < b; ++k) {
      mx = std::max(mx, std::abs(rate[k]));
      if (k > a && rate[k] * rate[k - 1] < 0.0 && std::abs(rate[k]) > 0.02 * peak_rate) reversal = true;
    }
    x.what = angle < 0 ? "—" : mx < 0.05 * peak_rate ? "rest" : reversal ? "motion reversal" : mx > 0.5 * peak_rate ? "fast slew" : "moving";
  }
  std::sort(w.begin(), w.end(), [](const ResidualWindow& a, const ResidualWindow& b) { return a.share > b.share; });
  return w;
}

// Resonance peaks of a signal (above 0.5 Hz): local maxima of the Hann-windowed amplitude spectrum within
// 20 % of the largest, with their half-power bandwidths.
namespace {
struct Peak { double hz, width, height; };
std::vector<Peak> peaks(const std::vector<double>& y_in, double dt) {
  const std::size_t N = y_in.size();
  const std::vector<double> a = detail::hann_fft_magnitude(y_in, mean_of(y_in));
  const double df = 1.0 / (static_cast<double>(N) * dt);
  double top = 0.0;
  const std::size_t k0 = static_cast<std::size_t>(std::ceil(0.5 / df)) + 1;
  for (std::size_t k = k0; k < a.size(); ++k) top = std::max(top, a[k]);
  std::vector<Peak> out;
  for (std::size_t k = std::max<std::size_t>(k0, 2); k + 2 < a.size(); ++k) {
    if (!(a[k] > a[k - 1] && a[k] >= a[k + 1] && a[k] > a[k - 2] && a[k] >= a[k + 2] && a[k] > 0.2 * top)) continue;
    // parabolic interpolation of the peak in log amplitude
    const double l = std::log(a[k - 1]), c = std::log(a[k]), r = std::log(a[k + 1]);
    const double d = 0.5 * (l - r) / (l - 2.0 * c + r);
    std::size_t lo = k, hi = k;
    while (lo > 0 && a[lo] > a[k] / std::sqrt(2.0)) --lo;
    while (hi + 1 < a.size() && a[hi] > a[k] / std::sqrt(2.0)) ++hi;
    out.push_back({(static_cast<double>(k) + d) * df, static_cast<double>(hi - lo) * df, a[k]});
  }
  return out;
}

}  // namespace

std::vector<SpectralFinding> locate_spectra(const ReplayProblem& P, const Channels& sim) {
  std::vector<SpectralFinding> out;
  for (std::size_t c = 0; c < P.channels.size(); ++c) {
    if (P.channels[c].rfind("tau", 0) == 0) continue;
    const std::vector<Peak> pm = peaks(P.measured[c], P.rec->sample_period);
    const std::vector<Peak> ps = peaks(sim[c], P.rec->sample_period);
    for (const Peak& m : pm) {
      const Peak* best = nullptr;
      for (const Peak& s : ps)
        if (!best || std::abs(s.hz - m.hz) < std::abs(best->hz - m.hz)) best = &s;
      SpectralFinding f;
      f.channel = P.channels[c];
      f.measured_hz = m.hz;
      f.measured_decay = m.width;
      if (best && std::abs(best->hz - m.hz) < 0.25 * m.hz) {
        f.model_hz = best->hz;
        f.model_decay = best->width;
        const double shift = (m.hz - best->hz) / best->hz;
        f.what = std::abs(shift) > 0.01 ? "resonance shifted by " + format_number(100.0 * shift) + " %"
                                        : "resonance where the model has it";
        if (m.width > 1.5 * best->width + 1e-9) f.what += "; decays faster than the model";
      } else {
        f.what = "extra resonance: no model peak within 25 %";
      }
      out.push_back(f);
    }
  }
  return out;
}

}  // namespace flexlink::detail
