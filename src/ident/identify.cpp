#include "flexlink/ident/identify.hpp"

#include <unsupported/Eigen/FFT>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "flexlink/error.hpp"

namespace flexlink {

namespace {

using cd = std::complex<double>;
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
constexpr double kStudent95_3 = 3.182;  // t_{0.975} with 3 degrees of freedom (four quarters)

// The segment minus its least-squares line (NaN samples as the line: no contribution).
std::vector<double> detrended(const std::vector<double>& x, std::size_t first, std::size_t L) {
  double st = 0, sx = 0, stt = 0, stx = 0, n = 0;
  for (std::size_t k = 0; k < L; ++k) {
    const double v = x[first + k];
    if (!std::isfinite(v)) continue;
    const double t = static_cast<double>(k);
    st += t, sx += v, stt += t * t, stx += t * v, n += 1;
  }
  const double den = n * stt - st * st;
  const double b = den > 0 ? (n * stx - st * sx) / den : 0.0, a = n > 0 ? (sx - b * st) / n : 0.0;
  std::vector<double> out(L);
  for (std::size_t k = 0; k < L; ++k) {
    const double v = x[first + k];
    out[k] = std::isfinite(v) ? v - a - b * static_cast<double>(k) : 0.0;
  }
  return out;
}

// The poles in the real basis of vector fitting: real ones, and complex ones by their member with Im > 0.
struct Poles {
  std::vector<double> real;
  std::vector<cd> pairs;
  int basis() const { return static_cast<int>(real.size() + 2 * pairs.size()); }
};

// φ_k(s): 1/(s − a) for a real pole; 1/(s − a) + 1/(s − ā) and j/(s − a) − j/(s − ā) for a pair.
void basis_row(const Poles& p, cd s, std::vector<cd>& phi) {
  phi.clear();
  for (double a : p.real) phi.push_back(1.0 / (s - a));
  for (const cd& a : p.pairs) {
    const cd u = 1.0 / (s - a), v = 1.0 / (s - std::conj(a));
    phi.push_back(u + v);
    phi.push_back(cd(0, 1) * (u - v));
  }
}

// The data of one fit: bins s (scaled by ω_s), per output the response and its weight.
struct FitData {
  std::vector<cd> s;
  std::vector<std::vector<cd>> F;
  std::vector<std::vector<double>> W;
};

// One pole relocation (the linear least squares of σ f ≈ p, then the zeros of σ as the new poles).
Poles relocate(const FitData& d, const Poles& p, bool direct) {
  const int n = p.basis(), P = static_cast<int>(d.F.size()), M = static_cast<int>(d.s.size());
  const int per = n + (direct ? 1 : 0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * M * P, P * per + n);
  Eigen::VectorXd b(2 * M * P);
  std::vector<cd> phi;
  for (int m = 0; m < M; ++m) {
    basis_row(p, d.s[m], phi);
    for (int j = 0; j < P; ++j) {
      const double w = d.W[j][m];
      const cd f = d.F[j][m];
      const int r = 2 * (j * M + m);
      for (int k = 0; k < n; ++k) {
        const cd a = w * phi[k], c = -w * f * phi[k];
        A(r, j * per + k) = a.real(), A(r + 1, j * per + k) = a.imag();
        A(r, P * per + k) = c.real(), A(r + 1, P * per + k) = c.imag();
      }
      if (direct) A(r, j * per + n) = w;
      b(r) = w * f.real(), b(r + 1) = w * f.imag();
    }
  }
  // column scaling for the least squares' conditioning
  Eigen::VectorXd scale = A.colwise().norm().transpose();
  for (int c = 0; c < scale.size(); ++c) scale(c) = scale(c) > 0 ? 1.0 / scale(c) : 1.0;
  const Eigen::VectorXd x = (A * scale.asDiagonal()).colPivHouseholderQr().solve(b).cwiseProduct(scale);
  const Eigen::VectorXd ct = x.tail(n);
  // σ(s) = 1 + c̃ᵀ (sI − Â)⁻¹ b̂ in real form; its zeros are eig(Â − b̂ c̃ᵀ)
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd bb = Eigen::VectorXd::Zero(n);
  int k = 0;
  for (double a : p.real) H(k, k) = a, bb(k) = 1.0, ++k;
  for (const cd& a : p.pairs) {
    H(k, k) = a.real(), H(k, k + 1) = a.imag(), H(k + 1, k) = -a.imag(), H(k + 1, k + 1) = a.real();
    bb(k) = 2.0;
    k += 2;
  }
  H -= bb * ct.transpose();
  const Eigen::VectorXcd z = Eigen::EigenSolver<Eigen::MatrixXd>(H).eigenvalues();
  Poles out;
  for (int i = 0; i < z.size(); ++i) {
    cd a = z(i);
    if (std::abs(a) > 1.0) a = 1.0 / std::conj(a);  // a stable model: zeros outside the unit circle are reflected
    if (std::abs(a.imag()) <= 1e-9) out.real.push_back(a.real());
    else if (a.imag() > 0) out.pairs.push_back(a);
  }
  return out;
}

// Residues (and direct terms) with the poles fixed, per output; returns the scaled model.
RationalModel residues(const FitData& d, const Poles& p, bool direct) {
  const int n = p.basis(), M = static_cast<int>(d.s.size()), per = n + (direct ? 1 : 0);
  RationalModel model;
  for (double a : p.real) model.poles.push_back(a);
  for (const cd& a : p.pairs) model.poles.push_back(a), model.poles.push_back(std::conj(a));
  std::vector<cd> phi;
  for (std::size_t j = 0; j < d.F.size(); ++j) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * M, per);
    Eigen::VectorXd b(2 * M);
    for (int m = 0; m < M; ++m) {
      basis_row(p, d.s[m], phi);
      const double w = d.W[j][m];
      for (int k = 0; k < n; ++k) A(2 * m, k) = w * phi[k].real(), A(2 * m + 1, k) = w * phi[k].imag();
      if (direct) A(2 * m, n) = w;
      b(2 * m) = w * d.F[j][m].real(), b(2 * m + 1) = w * d.F[j][m].imag();
    }
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    std::vector<cd> r;
    int k = 0;
    for (std::size_t i = 0; i < p.real.size(); ++i) r.push_back(x(k++));
    for (std::size_t i = 0; i < p.pairs.size(); ++i, k += 2) {
      const cd c(x(k), x(k + 1));
      r.push_back(c), r.push_back(std::conj(c));
    }
    model.residues.push_back(r);
    model.direct.push_back(direct ? x(n) : 0.0);
  }
  return model;
}

cd evaluate(const RationalModel& m, std::size_t j, cd s) {
  cd v = m.direct[j];
  for (std::size_t k = 0; k < m.poles.size(); ++k) v += m.residues[j][k] / (s - m.poles[k]);
  return v;
}

// Weighted squared error of a scaled model on the bins where `use` holds.
double weighted_sse(const FitData& d, const RationalModel& m, const std::vector<char>& use, std::size_t* count = nullptr) {
  double e = 0.0;
  std::size_t c = 0;
  for (std::size_t j = 0; j < d.F.size(); ++j)
    for (std::size_t k = 0; k < d.s.size(); ++k) {
      if (!use[k]) continue;
      e += std::norm(d.W[j][k] * (d.F[j][k] - evaluate(m, j, d.s[k]))), ++c;
    }
  if (count) *count = c;
  return e;
}

FitData subset(const FitData& d, const std::vector<char>& use) {
  FitData out;
  out.F.resize(d.F.size()), out.W.resize(d.F.size());
  for (std::size_t k = 0; k < d.s.size(); ++k) {
    if (!use[k]) continue;
    out.s.push_back(d.s[k]);
    for (std::size_t j = 0; j < d.F.size(); ++j) out.F[j].push_back(d.F[j][k]), out.W[j].push_back(d.W[j][k]);
  }
  return out;
}

// Starting poles: N lightly damped pairs log-spaced over the band [lo, hi] rad/s, the real ones log-spaced below
// it, mapped to z = e^{sTs}.
Poles start_poles(int N, int nreal, double lo, double hi, double Ts) {
  Poles p;
  for (int i = 0; i < N; ++i) {
    const double w = N == 1 ? std::sqrt(lo * hi) : lo * std::pow(hi / lo, static_cast<double>(i) / (N - 1));
    p.pairs.push_back(std::exp(cd(-0.01 * w, w) * Ts));
  }
  for (int i = 0; i < nreal; ++i) p.real.push_back(std::exp(-lo * std::pow(10.0, -i) * Ts));
  return p;
}

Poles fit_poles(const FitData& train, Poles p, bool direct, int iterations) {
  for (int it = 0; it < iterations; ++it) p = relocate(train, p, direct);
  return p;
}

// The response and weights in the band, at z = e^{jωTs}.
FitData band_data(const FrequencyResponse& fr, double f_lo, double f_hi, double Ts) {
  FitData d;
  d.F.resize(fr.G.size()), d.W.resize(fr.G.size());
  for (std::size_t k = 0; k < fr.f.size(); ++k) {
    if (fr.f[k] < f_lo || fr.f[k] > f_hi || fr.f[k] <= 0.0) continue;
    d.s.push_back(std::exp(cd(0.0, 2.0 * M_PI * fr.f[k] * Ts)));
    for (std::size_t j = 0; j < fr.G.size(); ++j) {
      const double g2 = std::clamp(fr.coherence[j][k], 1e-6, 0.9999);
      const double mag = std::max(std::abs(fr.G[j][k]), 1e-300);
      d.F[j].push_back(fr.G[j][k]);
      d.W[j].push_back(std::sqrt(2.0 * fr.averages * g2 / (1.0 - g2)) / mag);
    }
  }
  return d;
}

// The modes of a z-domain model: s = ln(z)/Ts per pole with Im z > 0; the static gain of each, f(z = 1).
std::vector<IdentifiedMode> modes_of(const RationalModel& m) {
  std::vector<IdentifiedMode> out;
  for (std::size_t k = 0; k < m.poles.size(); ++k) {
    const cd a = m.poles[k];
    if (!(a.imag() > 0)) continue;
    IdentifiedMode md;
    const cd sk = std::log(a) / m.sample_period;
    const double w = std::abs(sk);
    md.frequency = w / (2.0 * M_PI);
    md.damping = -sk.real() / w;
    for (std::size_t j = 0; j < m.residues.size(); ++j) md.gain.push_back(2.0 * (m.residues[j][k] / (1.0 - a)).real());
    out.push_back(md);
  }
  std::sort(out.begin(), out.end(), [](const IdentifiedMode& x, const IdentifiedMode& y) { return x.frequency < y.frequency; });
  return out;
}

}  // namespace

std::complex<double> RationalModel::operator()(std::size_t output, double f_hz) const {
  return evaluate(*this, output, std::exp(cd(0.0, 2.0 * M_PI * f_hz * sample_period)));
}

FrequencyResponse frequency_response(const std::vector<double>& u, const std::vector<std::vector<double>>& y, double Ts,
                                     int segment) {
  const std::size_t n = u.size();
  if (n < 64) throw InputError("identify: " + std::to_string(n) + " samples; at least 64 are needed");
  if (!(Ts > 0.0)) throw InputError("identify: the sample period must be positive");
  std::size_t L = segment > 0 ? static_cast<std::size_t>(segment) : 16;
  if (segment <= 0)
    while (2 * L <= n / 4) L *= 2;
  if (L > n) throw InputError("identify: a segment of " + std::to_string(L) + " samples is longer than the recording (" + std::to_string(n) + ")");
  if (L < 16) throw InputError("identify: a segment needs at least 16 samples");
  std::vector<double> win(L);
  for (std::size_t k = 0; k < L; ++k) win[k] = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(k) / static_cast<double>(L));
  const std::size_t bins = L / 2 + 1, P = y.size();
  std::vector<double> Suu(bins, 0.0);
  std::vector<std::vector<cd>> Syu(P, std::vector<cd>(bins, 0.0));
  std::vector<std::vector<double>> Syy(P, std::vector<double>(bins, 0.0));
  Eigen::FFT<double> fft;
  FrequencyResponse fr;
  std::vector<cd> U, Y;
  for (std::size_t first = 0; first + L <= n; first += L / 2) {
    std::vector<double> us = detrended(u, first, L);
    for (std::size_t k = 0; k < L; ++k) us[k] *= win[k];
    fft.fwd(U, us);
    for (std::size_t b = 0; b < bins; ++b) Suu[b] += std::norm(U[b]);
    for (std::size_t j = 0; j < P; ++j) {
      std::vector<double> ys = detrended(y[j], first, L);
      for (std::size_t k = 0; k < L; ++k) ys[k] *= win[k];
      fft.fwd(Y, ys);
      for (std::size_t b = 0; b < bins; ++b) Syu[j][b] += Y[b] * std::conj(U[b]), Syy[j][b] += std::norm(Y[b]);
    }
    ++fr.averages;
  }
  double umax = 0.0;
  for (double v : Suu) umax = std::max(umax, v);
  if (!(umax > 0.0)) throw InputError("identify: the input is constant (no excitation to identify from)");
  fr.G.assign(P, {});
  fr.coherence.assign(P, {});
  for (std::size_t b = 0; b < bins; ++b) {
    fr.f.push_back(static_cast<double>(b) / (static_cast<double>(L) * Ts));
    for (std::size_t j = 0; j < P; ++j) {
      const bool ok = Suu[b] > 1e-14 * umax;
      fr.G[j].push_back(ok ? Syu[j][b] / Suu[b] : cd(kUnset, kUnset));
      fr.coherence[j].push_back(ok && Syy[j][b] > 0 ? std::norm(Syu[j][b]) / (Suu[b] * Syy[j][b]) : 0.0);
    }
  }
  return fr;
}

Identification identify(const std::vector<double>& u, const std::vector<std::vector<double>>& y,
                        const std::vector<std::string>& outputs, double Ts, const IdentifyOptions& opt) {
  if (y.empty()) throw InputError("identify: no output to identify");
  for (const auto& c : y)
    if (c.size() != u.size()) throw InputError("identify: an output has " + std::to_string(c.size()) + " samples, the input " + std::to_string(u.size()));
  if (opt.max_modes < 1) throw InputError("identify: max_modes must be at least 1");
  if (opt.real_poles < 0) throw InputError("identify: real_poles must not be negative");
  Identification id;
  id.outputs = outputs;
  id.response = frequency_response(u, y, Ts, opt.segment);
  const FrequencyResponse& fr = id.response;
  const double f_lo = opt.f_min > 0 ? opt.f_min : fr.f.at(1);
  const double f_hi = opt.f_max > 0 ? opt.f_max : 0.8 * 0.5 / Ts;
  if (!(f_hi > f_lo)) throw InputError("identify: the band " + std::to_string(f_lo) + "-" + std::to_string(f_hi) + " Hz is empty");
  FitData all = band_data(fr, f_lo, f_hi, Ts);
  // bins where no output has a finite response (no excitation there) are left out
  FitData d;
  {
    std::vector<char> ok(all.s.size(), 1);
    for (std::size_t k = 0; k < all.s.size(); ++k)
      for (std::size_t j = 0; j < all.F.size(); ++j)
        if (!std::isfinite(all.F[j][k].real()) || !std::isfinite(all.W[j][k])) ok[k] = 0;
    d = subset(all, ok);
  }
  const std::size_t M = d.s.size();
  // at least three bins per pole (two per mode) beyond a margin of 8
  if (M < static_cast<std::size_t>(8 + 3 * (2 * opt.max_modes + opt.real_poles)))
    throw InputError("identify: " + std::to_string(M) + " frequency bins in the band, too few for " + std::to_string(opt.max_modes) +
                     " modes (longer recording, a longer --segment or fewer --max-modes)");
  std::vector<char> train(M), held(M);
  for (std::size_t k = 0; k < M; ++k) held[k] = k % 3 == 1, train[k] = !held[k];
  const FitData tr = subset(d, train);
  const double lo = 2.0 * M_PI * std::max(f_lo, fr.f.at(1)), hi = 2.0 * M_PI * f_hi;

  // ---- every order, and the diagnosis' rule to choose among them ----------------------------------------
  std::vector<RationalModel> fits;
  std::vector<double> sse_train;
  std::size_t n_obs = 0;
  for (int N = 1; N <= opt.max_modes; ++N) {
    const Poles p = fit_poles(tr, start_poles(N, opt.real_poles, lo, hi, Ts), opt.direct_term, opt.iterations);
    RationalModel m = residues(tr, p, opt.direct_term);
    m.sample_period = Ts;
    std::size_t ct = 0, ch = 0;
    const double et = weighted_sse(d, m, train, &ct), eh = weighted_sse(d, m, held, &ch);
    OrderCandidate oc;
    oc.modes = N;
    oc.pairs = static_cast<int>(p.pairs.size());
    oc.train = std::sqrt(et / std::max<std::size_t>(ct, 1));
    oc.heldout = std::sqrt(eh / std::max<std::size_t>(ch, 1));
    id.orders.push_back(oc);
    fits.push_back(m);
    sse_train.push_back(et);
    n_obs = 2 * ct;
  }
  auto params = [&](const RationalModel& m) {
    const double np = static_cast<double>(m.poles.size());
    return np + static_cast<double>(y.size()) * (np + (opt.direct_term ? 1.0 : 0.0));
  };
  std::size_t best = 0;
  for (std::size_t i = 1; i < fits.size(); ++i) {
    const double dbic = static_cast<double>(n_obs) * std::log(std::max(sse_train[i], 1e-300) / std::max(sse_train[best], 1e-300)) +
                        (params(fits[i]) - params(fits[best])) * std::log(static_cast<double>(n_obs));
    id.orders[i].delta_bic = dbic;
    if (id.orders[i].heldout <= 0.8 * id.orders[best].heldout && dbic < -10.0) best = i;
  }
  id.orders[best].kept = true;
  // the chosen order refitted on every bin
  Poles pb;
  for (const cd& a : fits[best].poles) {
    if (a.imag() > 0) pb.pairs.push_back(a);
    else if (a.imag() == 0.0) pb.real.push_back(a.real());
  }
  // (kept only when it keeps the number of modes: a relocation may turn a weak pair into two real poles or back)
  const Poles refit = fit_poles(d, pb, opt.direct_term, 3);
  if (refit.pairs.size() == pb.pairs.size()) pb = refit;
  id.model = residues(d, pb, opt.direct_term);
  id.model.sample_period = Ts;
  const RationalModel& scaled = id.model;
  id.modes = modes_of(id.model);
  for (const cd& a : id.model.poles)
    if (a.imag() == 0.0) id.real_poles.push_back(std::log(std::abs(a)) / Ts);

  // ---- what the residual still holds ----------------------------------------------------------------------
  {
    double total = 0.0, peak = 0.0;
    for (std::size_t k = 0; k < M; ++k) {
      double e = 0.0;
      for (std::size_t j = 0; j < d.F.size(); ++j) e += std::norm(d.W[j][k] * (d.F[j][k] - evaluate(scaled, j, d.s[k])));
      total += e;
      if (e > peak) peak = e, id.residual_peak_hz = std::arg(d.s[k]) / (2.0 * M_PI * Ts);
    }
    id.residual_peak_share = total > 0 ? peak / total : 0.0;
  }

  // ---- intervals: the four time quarters, each fitted from the whole fit's poles ------------------------------
  const std::size_t n = u.size(), q = n / 4;
  std::vector<std::vector<IdentifiedMode>> quarters;
  for (int i = 0; i < 4; ++i) {
    std::vector<double> uq(u.begin() + i * q, u.begin() + (i + 1) * q);
    std::vector<std::vector<double>> yq;
    for (const auto& c : y) yq.emplace_back(c.begin() + i * q, c.begin() + (i + 1) * q);
    try {
      int Lq = 16;
      while (2 * Lq <= static_cast<int>(q) / 2 && 2 * Lq <= static_cast<int>(fr.f.size() - 1) * 2) Lq *= 2;
      const FrequencyResponse fq = frequency_response(uq, yq, Ts, Lq);
      FitData dq = band_data(fq, f_lo, f_hi, Ts);
      std::vector<char> ok(dq.s.size(), 1);
      for (std::size_t k = 0; k < dq.s.size(); ++k)
        for (std::size_t j = 0; j < dq.F.size(); ++j)
          if (!std::isfinite(dq.F[j][k].real()) || !std::isfinite(dq.W[j][k])) ok[k] = 0;
      dq = subset(dq, ok);
      if (dq.s.size() < static_cast<std::size_t>(3 * pb.basis() + 8)) continue;
      RationalModel mq = residues(dq, fit_poles(dq, pb, opt.direct_term, 5), opt.direct_term);
      mq.sample_period = Ts;
      quarters.push_back(modes_of(mq));
    } catch (const InputError&) {
    }
  }
  for (IdentifiedMode& md : id.modes) {
    md.frequency_low = md.frequency_high = md.damping_low = md.damping_high = kUnset;
    if (quarters.size() < 4) continue;
    std::vector<double> fq, zq;
    for (const auto& qm : quarters) {
      const IdentifiedMode* nearest = nullptr;
      for (const IdentifiedMode& c : qm)
        if (!nearest || std::abs(c.frequency - md.frequency) < std::abs(nearest->frequency - md.frequency)) nearest = &c;
      if (!nearest || std::abs(nearest->frequency - md.frequency) > 0.2 * md.frequency) break;
      fq.push_back(nearest->frequency), zq.push_back(nearest->damping);
    }
    if (fq.size() < 4) continue;
    auto sd = [](const std::vector<double>& v) {
      double m = 0, s = 0;
      for (double x : v) m += x;
      m /= static_cast<double>(v.size());
      for (double x : v) s += (x - m) * (x - m);
      return std::sqrt(s / static_cast<double>(v.size() - 1));
    };
    const double hf = kStudent95_3 * sd(fq) / 2.0, hz = kStudent95_3 * sd(zq) / 2.0;
    md.frequency_low = md.frequency - hf, md.frequency_high = md.frequency + hf;
    md.damping_low = std::max(0.0, md.damping - hz), md.damping_high = md.damping + hz;
  }
  return id;
}

}  // namespace flexlink
