// Feliu-Rattan-Brown feedforward for a non-minimum-phase tip (seed 002 sect. 4.1, 6.4): quasi-parabolic
// profile, Wiener-optimal realisable reference (16)-(18) and the motor-angle feedforward Ĝ_n.
#include "flexlink/traj/wiener_feedforward.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "flexlink/error.hpp"
#include "flexlink/modes/lumped_modes.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

using cd = std::complex<double>;

RealPolynomial multiply(const RealPolynomial& a, const RealPolynomial& b) {
  RealPolynomial c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

// Π (s − r_k), monic; the roots come in conjugate pairs, so the imaginary parts are round-off.
RealPolynomial from_roots(const std::vector<cd>& roots) {
  std::vector<cd> c{1.0};
  for (const cd& r : roots) {
    std::vector<cd> n(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      n[i + 1] += c[i];
      n[i] -= r * c[i];
    }
    c = n;
  }
  RealPolynomial p;
  for (const cd& x : c) p.push_back(x.real());
  return p;
}

RealPolynomial scaled(RealPolynomial p, double k) {
  for (double& x : p) x *= k;
  return p;
}

// Drops highest coefficients that are zero relative to the largest one.
RealPolynomial trimmed(RealPolynomial p) {
  double big = 0.0;
  for (double x : p) big = std::max(big, std::abs(x));
  while (p.size() > 1 && std::abs(p.back()) <= 1e-14 * big) p.pop_back();
  return p;
}

// One phase of the quasi-parabolic profile: duration and constant fourth derivative.
struct Phase {
  double h, snap;
};

// Displacement, final rate and acceleration after the phases (exact polynomial integration).
double run_phases(const std::vector<Phase>& ph, double* rate = nullptr) {
  double y = 0.0, v = 0.0, a = 0.0, j = 0.0;
  for (const Phase& p : ph) {
    const double h = p.h, s = p.snap;
    y += v * h + a * h * h / 2.0 + j * h * h * h / 6.0 + s * h * h * h * h / 24.0;
    v += a * h + j * h * h / 2.0 + s * h * h * h / 6.0;
    a += j * h + s * h * h / 2.0;
    j += s * h;
  }
  if (rate) *rate = v;
  return y;
}

std::vector<Phase> qp_phases(double A, double C, double tc) {
  const double t1 = std::sqrt(A / C), t2 = std::sqrt(2.0 * A / C);  // C t1² = A, C t2² = 2A
  return {{t1, C}, {t1, -C}, {tc, 0.0}, {t2, -C}, {t2, C}, {tc, 0.0}, {t1, C}, {t1, -C}};
}

}  // namespace

std::complex<double> evaluate(const RealPolynomial& p, std::complex<double> s) {
  cd v = 0.0;
  for (auto it = p.rbegin(); it != p.rend(); ++it) v = v * s + *it;
  return v;
}

OutputTrajectory quasi_parabolic_profile(double disp, double A, double C, double y_start) {
  if (disp == 0.0 || !std::isfinite(disp)) throw InputError("trajectory.displacement: must be non-zero and finite");
  if (!(A > 0.0) || !std::isfinite(A)) throw InputError("trajectory.acceleration: must be > 0, got " + format_number(A));
  if (!(C > 0.0) || !std::isfinite(C)) throw InputError("trajectory.snap: the second derivative of the acceleration must be > 0, got " + format_number(C));
  // the displacement is quadratic in the coast time t_c: fit it from t_c = 0, 1, 2 (exact) and solve
  const double d0 = run_phases(qp_phases(A, C, 0.0)), d1 = run_phases(qp_phases(A, C, 1.0)), d2 = run_phases(qp_phases(A, C, 2.0));
  const double a = 0.5 * (d2 - 2.0 * d1 + d0), b = d1 - d0 - a, target = std::abs(disp);
  if (d0 > target)
    throw InputError("trajectory.acceleration: " + format_number(A) + " rad/s² is too large for a displacement of " + format_number(target) +
                     " rad with this snap (the transitions alone cover " + format_number(d0) + " rad)");
  const double tc = (-b + std::sqrt(b * b - 4.0 * a * (d0 - target))) / (2.0 * a);
  const double sign = disp > 0.0 ? 1.0 : -1.0;
  std::vector<OutputTrajectory::Piece> pieces;
  double t = 0.0, acc = 0.0, jerk = 0.0;
  for (const Phase& p : qp_phases(A, C, tc)) {
    if (p.h <= 0.0) continue;
    const double h = p.h, s = sign * p.snap;
    // ÿ(u) = acc + jerk u + s u²/2 in Bernstein form of degree 2
    pieces.push_back({t, h, Bernstein({acc, acc + 0.5 * jerk * h, acc + jerk * h + 0.5 * s * h * h})});
    acc += jerk * h + 0.5 * s * h * h;
    jerk += s * h;
    t += h;
  }
  return OutputTrajectory(std::move(pieces), y_start);
}

// ---- design -----------------------------------------------------------------------------------------

std::complex<double> WienerDesign::filter(std::complex<double> s) const {
  return evaluate(filter_num, s) / evaluate(filter_den, s);
}
std::complex<double> WienerDesign::feedforward(std::complex<double> s) const {
  return evaluate(feedforward_num, s) / evaluate(feedforward_den, s);
}

WienerDesign wiener_design(const TransferFunction& Gn, int order) {
  if (order < 1 || order > 10) throw InputError("wiener design: profile order must be in [1, 10]");
  if (Gn.gain == 0.0 || !std::isfinite(Gn.gain)) throw InputError("wiener design: G_n has no gain");
  WienerDesign d;
  d.gain = Gn.gain;
  for (const cd& z : Gn.zeros) {
    if (std::abs(z.real()) <= 1e-9 * std::abs(z) + 1e-12) {
      std::ostringstream o;
      o << "wiener design: G_n has a zero on the imaginary axis (" << z.real() << " + " << z.imag()
        << "j): Ĝ_n of (18) would not be bounded";
      throw InputError(o.str());
    }
    (z.real() < 0.0 ? d.stable_zeros : d.unstable_zeros).push_back(z);
  }
  d.poles = from_roots(Gn.poles);
  // Q = Taylor polynomial of degree order − 1 of 1/B(s) = Π (b̄_j + s)/(b_j − s) at 0
  std::vector<cd> q(order, 0.0);
  q[0] = 1.0;
  for (const cd& b : d.unstable_zeros) {
    // (b̄ + s)/(b − s) = (b̄/b)(1 + s/b̄) Σ_k (s/b)^k
    std::vector<cd> f(order, 0.0);
    for (int k = 0; k < order; ++k) {
      f[k] = std::pow(1.0 / b, k);
      if (k > 0) f[k] += std::pow(1.0 / b, k - 1) / std::conj(b);
      f[k] *= std::conj(b) / b;
    }
    std::vector<cd> r(order, 0.0);
    for (int i = 0; i < order; ++i)
      for (int j = 0; i + j < order; ++j) r[i + j] += q[i] * f[j];
    q = r;
  }
  for (const cd& x : q) d.realisable.push_back(x.real());
  const int n2 = static_cast<int>(d.unstable_zeros.size());
  const double parity = n2 % 2 ? -1.0 : 1.0;
  std::vector<cd> mirrored;  // −b̄_j: the poles of the all-pass
  for (const cd& b : d.unstable_zeros) mirrored.push_back(-std::conj(b));
  // G_n Ĝ_n = Q Π(b_j − s)/Π(s + b̄_j), Π(b_j − s) = (−1)^{n_2} Π(s − b_j)   (16)
  d.filter_num = multiply(d.realisable, scaled(from_roots(d.unstable_zeros), parity));
  d.filter_den = from_roots(mirrored);
  // Ĝ_n = Q D/(κ Π(s − a_i) Π(s + b̄_j)), κ = (−1)^{n_2} K   (18)
  d.feedforward_gain = parity * d.gain;
  std::vector<cd> den_roots = d.stable_zeros;
  den_roots.insert(den_roots.end(), mirrored.begin(), mirrored.end());
  d.feedforward_num = multiply(d.realisable, d.poles);
  d.feedforward_den = scaled(from_roots(den_roots), d.feedforward_gain);
  return d;
}

// ---- time-domain filtering of a piecewise-polynomial signal -------------------------------------------

RationalFilterResponse::RationalFilterResponse(RealPolynomial numer, RealPolynomial denom, OutputTrajectory input)
    : input_(std::move(input)) {
  numer = trimmed(std::move(numer));
  denom = trimmed(std::move(denom));
  if (denom.empty() || denom.back() == 0.0) throw InputError("rational filter: zero denominator");
  const double lead = denom.back();
  for (double& x : denom) x /= lead;
  for (double& x : numer) x /= lead;
  const int n = static_cast<int>(denom.size()) - 1;
  if (denom[0] == 0.0) throw InputError("rational filter: a pole at s = 0 (not a bounded filter)");
  dc_ = numer[0] / denom[0];
  // long division num = quotient·den + rem
  RealPolynomial rem = numer;
  if (static_cast<int>(rem.size()) - 1 >= n) {
    quotient_.assign(rem.size() - n, 0.0);
    for (int k = static_cast<int>(rem.size()) - 1; k >= n; --k) {
      const double c = rem[k];
      quotient_[k - n] = c;
      for (int i = 0; i <= n; ++i) rem[k - n + i] -= c * denom[i];
    }
    rem.resize(n);
  }
  rem.resize(std::max(n, 1), 0.0);
  if (n == 0) return;  // pure polynomial
  // controllable canonical form of rem/den
  A_ = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) A_(i, i + 1) = 1.0;
  for (int i = 0; i < n; ++i) A_(n - 1, i) = -denom[i];
  b_ = Eigen::VectorXd::Zero(n);
  b_(n - 1) = 1.0;
  C_ = Eigen::RowVectorXd::Zero(n);
  for (int i = 0; i < n; ++i) C_(i) = rem[i];
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A_, false);
  for (int i = 0; i < n; ++i)
    if (!(es.eigenvalues()(i).real() < 0.0)) throw InputError("rational filter: a pole is not in the open left half-plane");
  int top = 2;
  for (const auto& p : input_.pieces()) top = std::max(top, p.acc.degree() + 3);
  const Eigen::MatrixXd Ainv = A_.inverse();
  Ainv_pow_.push_back(Ainv);
  for (int j = 1; j <= top; ++j) Ainv_pow_.push_back(Ainv_pow_.back() * Ainv);
  // state at each piece start, from rest (the input is taken relative to its start value)
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const int P = static_cast<int>(input_.pieces().size());
  for (int p = 0; p < P; ++p) {
    x0_.push_back(x);
    const double h = input_.pieces()[p].h;
    x = particular(p, 1.0) + (A_ * h).exp() * (x - particular(p, 0.0));
  }
  x0_.push_back(x);
}

Eigen::VectorXd RationalFilterResponse::particular(int p, double s) const {
  const int P = static_cast<int>(input_.pieces().size());
  const double u0 = input_.value_at_start(0);
  if (p == P) return -Ainv_pow_[0] * b_ * (input_.value_at_start(P) - u0);  // constant after the end
  const auto& piece = input_.pieces()[p];
  const double h = piece.h;
  const int top = piece.acc.degree() + 2;  // u has degree acc + 2
  Eigen::VectorXd xp = Eigen::VectorXd::Zero(A_.rows());
  Bernstein d = piece.acc;
  for (int j = 0; j <= top; ++j) {
    double u;
    if (j == 0) u = input_.value_at_start(p) + h * input_.rate_at_start(p) * s - u0 +
                    h * h * input_.velocity_integral(p).integral()(s);
    else if (j == 1) u = input_.rate_at_start(p) + h * input_.velocity_integral(p)(s);
    else {
      u = std::pow(h, -(j - 2)) * d(s);
      d = d.derivative();
    }
    xp -= Ainv_pow_[j] * b_ * u;
  }
  return xp;
}

double RationalFilterResponse::operator()(double t) const {
  const double u0 = input_.value_at_start(0);
  if (t <= input_.start()) return dc_ * u0;
  double out = dc_ * u0;
  // the polynomial part acts on the deviation u − u_0 by derivatives
  for (std::size_t k = 0; k < quotient_.size(); ++k)
    out += quotient_[k] * (k == 0 ? input_.value(t, 0) - u0 : input_.value(t, static_cast<int>(k)));
  if (A_.size() == 0) return out;
  const int P = static_cast<int>(input_.pieces().size());
  Eigen::VectorXd x;
  if (t >= input_.end()) {
    const Eigen::VectorXd xp = particular(P, 0.0);
    x = xp + (A_ * (t - input_.end())).exp() * (x0_[P] - xp);
  } else {
    int p = 0;
    while (p + 1 < P && t > input_.pieces()[p].t0 + input_.pieces()[p].h) ++p;
    const auto& piece = input_.pieces()[p];
    const double s = std::min(1.0, std::max(0.0, (t - piece.t0) / piece.h));
    x = particular(p, s) + (A_ * (s * piece.h)).exp() * (x0_[p] - particular(p, 0.0));
  }
  return out + C_.dot(x);
}

WienerFeedforward::WienerFeedforward(const WienerDesign& design, const OutputTrajectory& profile)
    : design_(design), tip_(design.filter_num, design.filter_den, profile),
      motor_(design.feedforward_num, design.feedforward_den, profile) {}

namespace {
RealPolynomial times_s(RealPolynomial p) {
  p.insert(p.begin(), 0.0);
  return p;
}
}  // namespace

WienerMotorPlan::WienerMotorPlan(const WienerDesign& design, const OutputTrajectory& profile)
    : ff_(design, profile), motor_rate_(times_s(design.feedforward_num), design.feedforward_den, profile) {
  // the slowest pole of Ĝ_n (a_i, −b̄_j) and of G_n Ĝ_n (−b̄_j): e^{−σ t} < 1e-12 after 27.6/σ
  double sigma = std::numeric_limits<double>::infinity();
  for (const auto& a : design.stable_zeros) sigma = std::min(sigma, -a.real());
  for (const auto& b : design.unstable_zeros) sigma = std::min(sigma, b.real());
  const double tail = std::isfinite(sigma) ? 27.6 / sigma : 0.0;
  duration_ = profile.end() + tail;
}

std::vector<double> WienerMotorPlan::breakpoints() const {
  std::vector<double> b;  // the profile's pieces: θ_mr jumps there
  for (const auto& p : motor_rate_.input().pieces()) b.push_back(p.t0);
  b.push_back(motor_rate_.input().end());
  b.push_back(duration_);
  return b;
}

double WienerMotorPlan::hub_angle(double t) const { return ff_.motor_reference(t) - ff_.profile(-1.0); }
double WienerMotorPlan::hub_rate(double t) const { return motor_rate_(t); }
double WienerMotorPlan::tip_reference(double t) const { return ff_.tip_reference(t) - ff_.profile(-1.0); }
double WienerMotorPlan::profile(double t) const { return ff_.profile(t) - ff_.profile(-1.0); }

NestedLoopReference nested_loop_reference(const OneLinkPlant& model, const OutputTrajectory& profile, double rate,
                                          double duration) {
  const auto* lumped = dynamic_cast<const LumpedModes*>(&model.basis(0));
  if (!lumped) throw InputError("nested loop: the references need a lumped-mass model (modes: {basis: lumped})");
  if (!(rate > 0.0) || !std::isfinite(rate)) throw InputError("nested loop: the rate must be > 0 Hz");
  if (!(duration > 0.0) || !std::isfinite(duration)) throw InputError("nested loop: the duration must be > 0 s");
  const std::vector<PointMass>& masses = lumped->masses();
  const double tip_x = masses.back().position;
  const WienerDesign d = wiener_design(motor_angle_transfer(model, tip_x));
  const RationalFilterResponse motor(d.feedforward_num, d.feedforward_den, profile);
  const RationalFilterResponse motor_rate(times_s(d.feedforward_num), d.feedforward_den, profile);
  std::vector<RationalFilterResponse> angle, angle_rate;
  for (const PointMass& p : masses) {
    const TransferFunction G = motor_angle_transfer(model, p.position);
    const RealPolynomial num = multiply(scaled(from_roots(G.zeros), G.gain), d.realisable);  // K_i N_i Q
    angle.emplace_back(num, d.feedforward_den, profile);
    angle_rate.emplace_back(times_s(num), d.feedforward_den, profile);
  }
  NestedLoopReference r;
  r.rate = rate;
  const Eigen::Index samples = static_cast<Eigen::Index>(std::floor(duration * rate + 1e-9)) + 1;
  const Eigen::Index n = static_cast<Eigen::Index>(masses.size());
  r.motor.resize(samples);
  r.motor_rate.resize(samples);
  r.angle.resize(samples, n);
  r.angle_rate.resize(samples, n);
  for (Eigen::Index k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) / rate;
    r.motor(k) = motor(t);
    r.motor_rate(k) = motor_rate(t);
    for (Eigen::Index i = 0; i < n; ++i) {
      r.angle(k, i) = angle[static_cast<std::size_t>(i)](t);
      r.angle_rate(k, i) = angle_rate[static_cast<std::size_t>(i)](t);
    }
  }
  return r;
}

}  // namespace flexlink
