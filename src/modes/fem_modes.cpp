#include "flexlink/modes/fem_modes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "flexlink/error.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }
bool finite_nonnegative(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace

std::vector<LinkSection> checked_sections(const BeamParameters& p, const std::vector<LinkSection>& sections,
                                          const char* who) {
  const std::string prefix = std::string(who) + ": ";
  auto fail = [&](const std::string& why) { throw InputError(prefix + why); };
  const double l = p.length;
  if (!finite_positive(l)) fail("length = " + format_number(l, 9) + " should be > 0");
  if (!finite_nonnegative(p.hub_inertia)) fail("hub inertia = " + format_number(p.hub_inertia, 9) + " should be >= 0");
  if (!finite_nonnegative(p.tip_mass)) fail("tip mass = " + format_number(p.tip_mass, 9) + " should be >= 0");
  if (!finite_nonnegative(p.tip_inertia)) fail("tip inertia = " + format_number(p.tip_inertia, 9) + " should be >= 0");
  if (!std::isfinite(p.tip_first_moment) ||
      p.tip_first_moment * p.tip_first_moment > p.tip_mass * p.tip_inertia * (1 + 1e-12))
    fail("tip first moment S = " + format_number(p.tip_first_moment, 9) + " needs S^2 <= M_p J_p (a real rigid body)");
  if (sections.empty()) {
    if (!finite_positive(p.linear_density)) fail("linear density = " + format_number(p.linear_density, 9) + " should be > 0");
    if (!finite_positive(p.flexural_rigidity)) fail("EI = " + format_number(p.flexural_rigidity, 9) + " should be > 0");
    return {LinkSection{0.0, l, p.linear_density, p.flexural_rigidity}};
  }
  const double tol = 1e-9 * l;
  std::vector<LinkSection> out = sections;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const LinkSection& s = out[i];
    const std::string name = "section " + std::to_string(i);
    if (!std::isfinite(s.start) || !std::isfinite(s.end) || !(s.end > s.start))
      fail(name + " [" + format_number(s.start, 9) + ", " + format_number(s.end, 9) + "]: end should be > start");
    if (!finite_positive(s.linear_density))
      fail(name + ": linear density = " + format_number(s.linear_density, 9) + " should be > 0");
    if (!finite_positive(s.flexural_rigidity)) fail(name + ": EI = " + format_number(s.flexural_rigidity, 9) + " should be > 0");
    const double previous_end = i == 0 ? 0.0 : out[i - 1].end;
    const std::string previous = i == 0 ? "the joint (x = 0)" : "section " + std::to_string(i - 1) + " (ends at " +
                                                                     format_number(previous_end, 9) + ")";
    const double gap = s.start - previous_end;
    if (gap > tol) fail("gap of " + format_number(gap, 9) + " m between " + previous + " and " + name + " (starts at " + format_number(s.start, 9) + ")");
    if (gap < -tol)
      fail(name + " (starts at " + format_number(s.start, 9) + ") overlaps " + previous + " by " + format_number(-gap, 9) + " m");
    out[i].start = previous_end;  // snap: the sections are exactly contiguous from here on
  }
  const double over = out.back().end - l;
  const std::string last = "section " + std::to_string(out.size() - 1) + " (ends at " + format_number(out.back().end, 9) + ")";
  if (over < -tol) fail("gap of " + format_number(-over, 9) + " m between " + last + " and the tip (x = " + format_number(l, 9) + ")");
  if (over > tol) fail(last + " extends " + format_number(over, 9) + " m beyond the tip (x = " + format_number(l, 9) + ")");
  out.back().end = l;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!(out[i].end > out[i].start)) fail("section " + std::to_string(i) + " has no length");
  return out;
}

FemModes::FemModes(const FemParameters& p, int count) : p_(p) {
  const BeamParameters& b = p.beam;
  const std::vector<LinkSection> sections = checked_sections(b, p.sections, "fem modes");
  if (p.elements < 1 || p.elements > 1000)
    throw InputError("fem modes: elements = " + std::to_string(p.elements) + " should be in [1, 1000]");
  if (count < 1) throw InputError("fem modes: mode count = " + std::to_string(count) + " should be >= 1");
  const double l = b.length;

  // Elements per section: one each, then every further element to the section whose elements are the
  // longest (ties to the first), so that a uniform split is reproduced exactly.
  const std::size_t ns = sections.size();
  std::vector<int> per(ns, 1);
  for (int extra = static_cast<int>(ns); extra < p.elements; ++extra) {
    std::size_t best = 0;
    for (std::size_t s = 1; s < ns; ++s) {
      const double hs = (sections[s].end - sections[s].start) / per[s];
      if (hs > (sections[best].end - sections[best].start) / per[best]) best = s;
    }
    ++per[best];
  }
  std::vector<double> rho, ei;  // per element
  for (std::size_t s = 0; s < ns; ++s) {
    const double a = sections[s].start, len = sections[s].end - a;
    for (int i = 0; i < per[s]; ++i) {
      nodes_.push_back(a + len * i / per[s]);
      rho.push_back(sections[s].linear_density);
      ei.push_back(sections[s].flexural_rigidity);
    }
  }
  nodes_.push_back(l);
  const int ne = elements();
  const int dofs = 2 * (ne + 1);

  // Nodal mass matrix (header): consistent element masses, hub and payload terms.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(dofs, dofs);
  for (int e = 0; e < ne; ++e) {
    const double h = nodes_[e + 1] - nodes_[e];
    Eigen::Matrix4d me;
    me << 156, 22 * h, 54, -13 * h,  //
        22 * h, 4 * h * h, 13 * h, -3 * h * h,  //
        54, 13 * h, 156, -22 * h,  //
        -13 * h, -3 * h * h, -22 * h, 4 * h * h;
    M.block<4, 4>(2 * e, 2 * e) += (rho[e] * h / 420.0) * me;
  }
  const int wl = 2 * ne, sl = 2 * ne + 1;  // tip DOFs
  if (b.base == BeamBase::Hub) M(1, 1) += b.hub_inertia;
  if (b.tip == BeamTip::Loaded) {
    M(wl, wl) += b.tip_mass;
    M(wl, sl) += b.tip_first_moment;
    M(sl, wl) += b.tip_first_moment;
  }
  M(sl, sl) += b.tip_inertia;

  // Curvature coordinates z = (α, a_0, b_0, …, a_{N−1}, b_{N−1}): the hub rotation α (absent when clamped)
  // and w'' at both ends of every element. w(0) = 0 and w'(0) = α hold by construction, the nodal values
  // follow by integration (T, cumulative sums: no cancellation) and the stiffness is exact and block
  // diagonal, ∫EI w''² = Σ EI_e h_e (a² + ab + b²)/3, with an exactly zero row for the rigid rotation.
  // Assembling K in nodal DOFs instead would cost the low modes a relative error ~ ε ω_max²/ω_1² (1e-7
  // for ω_1 at 128 elements) and bury the rigid eigenvalue in rounding.
  const bool rotates = b.base != BeamBase::Clamped;
  const int r0 = rotates ? 1 : 0, nz = r0 + 2 * ne;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(dofs, nz), K = Eigen::MatrixXd::Zero(nz, nz);
  if (rotates) T(1, 0) = 1.0;
  for (int e = 0; e < ne; ++e) {
    const double h = nodes_[e + 1] - nodes_[e];
    const int a = r0 + 2 * e;
    T.row(2 * e + 2) = T.row(2 * e) + h * T.row(2 * e + 1);
    T(2 * e + 2, a) += h * h / 3.0;
    T(2 * e + 2, a + 1) += h * h / 6.0;
    T.row(2 * e + 3) = T.row(2 * e + 1);
    T(2 * e + 3, a) += h / 2.0;
    T(2 * e + 3, a + 1) += h / 2.0;
    K(a, a) = K(a + 1, a + 1) = ei[e] * h / 3.0;
    K(a, a + 1) = K(a + 1, a) = ei[e] * h / 6.0;
  }
  Eigen::MatrixXd MT = Eigen::MatrixXd::Zero(dofs, nz);  // M T, using M's bandwidth 3
  for (int i = 0; i < dofs; ++i)
    for (int j = std::max(0, i - 3); j <= std::min(dofs - 1, i + 3); ++j)
      if (M(i, j) != 0.0) MT.row(i) += M(i, j) * T.row(j);
  Eigen::MatrixXd Mz = T.transpose() * MT;

  // Pinned tip: z = Z y with Z an orthonormal basis of {z : w(ℓ) = T_wl z = 0} (Householder QR).
  const bool pinned_tip = b.tip == BeamTip::Pinned;
  Eigen::MatrixXd Z;
  if (pinned_tip) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(T.row(wl).transpose());
    const Eigen::MatrixXd Q = qr.householderQ();
    Z = Q.rightCols(nz - 1);
    K = Z.transpose() * K * Z;
    Mz = Z.transpose() * Mz * Z;
  }
  const int nf = static_cast<int>(K.rows());
  const int rigid_expected = rotates && !pinned_tip ? 1 : 0;
  if (count > nf - rigid_expected)
    throw InputError("fem modes: " + std::to_string(count) + " modes asked, but " + std::to_string(ne) +
                     " elements carry only " + std::to_string(nf - rigid_expected) + " flexible modes");

  // Shift-inverted, Jacobi-scaled generalised problem (header): M v = μ (K + σM) v.
  double mass = b.tip_mass + 2.0 * std::abs(b.tip_first_moment) / l + b.tip_inertia / (l * l), ei_min = ei[0];
  for (const LinkSection& s : sections) {
    mass += s.linear_density * (s.end - s.start);
    ei_min = std::min(ei_min, s.flexural_rigidity);
  }
  const double sigma = ei_min / (mass * l * l * l);
  Eigen::MatrixXd B = K + sigma * Mz;
  const Eigen::VectorXd scale = B.diagonal().cwiseSqrt().cwiseInverse();
  B = scale.asDiagonal() * B * scale.asDiagonal();
  const Eigen::MatrixXd A = scale.asDiagonal() * Mz * scale.asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(A, B);
  if (es.info() != Eigen::Success) throw Error("fem modes: the generalised eigensolver failed");

  // Largest μ first = lowest ω²; rigid modes (|ω²| ≤ 1e-6 σ) are dropped.
  int rigid = 0;
  for (int i = nf - 1; i >= 0 && size() < count; --i) {
    const double w2 = 1.0 / es.eigenvalues()(i) - sigma;
    if (std::abs(w2) <= 1e-6 * sigma) {
      ++rigid;
      continue;
    }
    if (w2 < 0.0) throw Error("fem modes: negative eigenvalue ω² = " + format_number(w2, 9) + " (ill-conditioned data?)");
    Eigen::VectorXd z = scale.cwiseProduct(es.eigenvectors().col(i));
    if (pinned_tip) z = Z * z;
    Eigen::VectorXd v = T * z;  // nodal (w, w')
    v /= std::sqrt(v.dot(M * v));  // unit generalised mass, hub and payload included
    double k = rotates ? v(1) : 0.0;
    const double tip = v(wl) - (b.hub_frame() ? l * k : 0.0);  // φ(ℓ)
    if (pinned_tip ? k < 0.0 : tip < 0.0) {
      v = -v;
      k = -k;
    }
    omega_.push_back(std::sqrt(w2));
    k_.push_back(k);
    y_nodes_.conservativeResize(size(), dofs);
    y_nodes_.row(size() - 1) = v.transpose();
  }
  if (rigid != rigid_expected || size() < count)
    throw Error("fem modes: found " + std::to_string(rigid) + " rigid modes where the boundary conditions give " +
                std::to_string(rigid_expected) + " (ill-conditioned data?)");
  phi_nodes_ = y_nodes_;
  if (b.hub_frame()) {  // φ = Y − x Y'(0): subtract the rigid rotation, exactly interpolated (w = x, w' = 1)
    for (int j = 0; j < size(); ++j)
      for (int n = 0; n <= ne; ++n) {
        phi_nodes_(j, 2 * n) -= nodes_[n] * k_[j];
        phi_nodes_(j, 2 * n + 1) -= k_[j];
      }
  }
}

int FemModes::element_of(double x) const {
  // First interior node > x, minus one: element e holds [x_e, x_{e+1}); x outside [0, ℓ] extrapolates.
  const auto it = std::upper_bound(nodes_.begin() + 1, nodes_.end() - 1, x);
  return static_cast<int>(it - nodes_.begin()) - 1;
}

void FemModes::hermite(int e, double x, double b[4][4]) const {
  const double h = nodes_[e + 1] - nodes_[e], t = (x - nodes_[e]) / h, t2 = t * t, t3 = t2 * t;
  const double ih = 1.0 / h, ih2 = ih * ih, ih3 = ih2 * ih;
  // w_e, w'_e, w_{e+1}, w'_{e+1} shape functions and their x-derivatives.
  const double v[4][4] = {{1 - 3 * t2 + 2 * t3, (-6 * t + 6 * t2) * ih, (-6 + 12 * t) * ih2, 12 * ih3},
                          {h * (t - 2 * t2 + t3), 1 - 4 * t + 3 * t2, (-4 + 6 * t) * ih, 6 * ih2},
                          {3 * t2 - 2 * t3, (6 * t - 6 * t2) * ih, (6 - 12 * t) * ih2, -12 * ih3},
                          {h * (t3 - t2), -2 * t + 3 * t2, (-2 + 6 * t) * ih, 6 * ih2}};
  for (int a = 0; a < 4; ++a)
    for (int d = 0; d < 4; ++d) b[a][d] = v[a][d];
}

void FemModes::evaluate(double x, Eigen::Ref<Eigen::MatrixXd> out) const {
  const int e = element_of(x);
  double b[4][4];
  hermite(e, x, b);
  const int n = size();
  for (int d = 0; d < 4; ++d)
    for (int j = 0; j < n; ++j) {
      double s = 0.0;
      for (int a = 0; a < 4; ++a) s += phi_nodes_(j, 2 * e + a) * b[a][d];
      out(j, d) = s;
    }
}

double FemModes::absolute_shape(int j, double x, int d) const {
  const int e = element_of(x);
  double b[4][4];
  hermite(e, x, b);
  double s = 0.0;
  for (int a = 0; a < 4; ++a) s += y_nodes_(j, 2 * e + a) * b[a][d];
  return s;
}

}  // namespace flexlink
