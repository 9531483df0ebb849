#include "flexlink/modes/beam_modes.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "flexlink/error.hpp"
#include "flexlink/modes/quadrature.hpp"
#include "flexlink/modes/root_finding.hpp"

namespace flexlink {
namespace {

// n-th derivative (with respect to s = λξ) of the four bounded basis functions at s, for a given λ.
Eigen::Vector4d basis_row(int n, double s, double lambda) {
  const double phase = s + 0.5 * M_PI * n;
  return {std::sin(phase), std::cos(phase), (n % 2 ? -1.0 : 1.0) * std::exp(-s), std::exp(-(lambda - s))};
}

// Scaled boundary-condition matrix M(λ) of beam_modes.hpp: rows Y(0), hub, tip moment, tip shear.
Eigen::Matrix4d boundary_matrix(const BeamParameters& p, double lambda) {
  const double rho_l = p.linear_density * p.length;
  const double rho_l3 = rho_l * p.length * p.length;
  const double l3 = lambda * lambda * lambda;
  Eigen::Matrix4d m;
  m.row(0) = basis_row(0, 0.0, lambda);
  switch (p.base) {
    case BeamBase::Clamped: m.row(1) = basis_row(1, 0.0, lambda); break;
    case BeamBase::Pinned: m.row(1) = basis_row(2, 0.0, lambda); break;
    case BeamBase::Hub: {
      const double j0 = p.hub_inertia / rho_l3 * l3;
      m.row(1) = (basis_row(2, 0.0, lambda) + j0 * basis_row(1, 0.0, lambda)) / (1.0 + j0);
      break;
    }
  }
  const double jp = p.tip_inertia / rho_l3 * l3;
  const double sp = p.tip == BeamTip::Pinned ? 0.0 : p.tip_first_moment / (rho_l * p.length) * lambda * lambda;
  m.row(2) = (basis_row(2, lambda, lambda) - jp * basis_row(1, lambda, lambda) - sp * basis_row(0, lambda, lambda)) /
             (1.0 + jp + std::abs(sp));
  if (p.tip == BeamTip::Pinned) {
    m.row(3) = basis_row(0, lambda, lambda);
  } else {
    const double mp = p.tip_mass / rho_l * lambda;
    m.row(3) = (basis_row(3, lambda, lambda) + mp * basis_row(0, lambda, lambda) + sp * basis_row(1, lambda, lambda)) /
               (1.0 + mp + std::abs(sp));
  }
  return m;
}

void check_parameters(const BeamParameters& p, int count) {
  std::ostringstream why;
  if (!(p.length > 0.0) || !std::isfinite(p.length)) why << "length = " << p.length << " should be > 0";
  else if (!(p.linear_density > 0.0) || !std::isfinite(p.linear_density))
    why << "linear density = " << p.linear_density << " should be > 0";
  else if (!(p.flexural_rigidity > 0.0) || !std::isfinite(p.flexural_rigidity))
    why << "EI = " << p.flexural_rigidity << " should be > 0";
  else if (!(p.hub_inertia >= 0.0) || !std::isfinite(p.hub_inertia))
    why << "hub inertia = " << p.hub_inertia << " should be >= 0";
  else if (!(p.tip_mass >= 0.0) || !std::isfinite(p.tip_mass)) why << "tip mass = " << p.tip_mass << " should be >= 0";
  else if (!(p.tip_inertia >= 0.0) || !std::isfinite(p.tip_inertia))
    why << "tip inertia = " << p.tip_inertia << " should be >= 0";
  else if (!std::isfinite(p.tip_first_moment) ||
           p.tip_first_moment * p.tip_first_moment > p.tip_mass * p.tip_inertia * (1 + 1e-12))
    why << "tip first moment S = " << p.tip_first_moment << " needs S^2 <= M_p J_p (a real rigid body)";
  else if (count < 1 || count > 1000) why << "mode count = " << count << " should be in [1, 1000]";
  if (!why.str().empty()) throw InputError("beam modes: " + why.str());
}

}  // namespace

Eigen::Matrix4d beam_boundary_matrix(const BeamParameters& p, double lambda) { return boundary_matrix(p, lambda); }
Eigen::Vector4d beam_basis_row(int d, double s, double lambda) { return basis_row(d, s, lambda); }

double beam_characteristic(const BeamParameters& p, double lambda) {
  return boundary_matrix(p, lambda).determinant();
}

std::vector<double> beam_eigenvalues(const BeamParameters& p, int count) {
  check_parameters(p, count);
  // Grid fine enough that two roots never share a cell: consecutive roots are ≈ π apart (and at least
  // ≈ π/2 apart for the first ones under heavy payloads). Below λ ≈ 0.02 the determinant vanishes like a
  // power of λ and its sign is rounding noise; the first root is > 0.02 for payloads up to ~1e5 ρℓ.
  const double step = M_PI / 32.0;
  const double lambda_max = (count + 8) * M_PI;
  auto f = [&](double l) { return beam_characteristic(p, l); };
  std::vector<double> roots;
  double a = 0.02, fa = f(a);
  while (static_cast<int>(roots.size()) < count && a < lambda_max) {
    const double b = a + step, fb = f(b);
    if (fa == 0.0) {
      roots.push_back(a);
    } else if (fa * fb < 0.0) {
      roots.push_back(brent_root(f, a, b, fa, fb, 1e-15));
    }
    a = b;
    fa = fb;
  }
  if (static_cast<int>(roots.size()) < count)
    throw Error("beam modes: found only " + std::to_string(roots.size()) + " of " + std::to_string(count) +
                " roots of the characteristic equation below λ = " + std::to_string(lambda_max));
  return roots;
}

BeamModes::BeamModes(const BeamParameters& p, int count) : p_(p) {
  lambda_ = beam_eigenvalues(p, count);
  const double l = p.length;
  const double c = std::sqrt(p.flexural_rigidity / (p.linear_density * l * l * l * l));
  for (double lam : lambda_) {
    omega_.push_back(lam * lam * c);  // ω = β² √(EI/ρ)
    Eigen::JacobiSVD<Eigen::Matrix4d> svd(boundary_matrix(p, lam), Eigen::ComputeFullV);
    Eigen::Vector4d a = svd.matrixV().col(3);
    // Unit generalised mass (header): ∫ρY² by composite Gauss-Legendre, panels with λh ≤ 1.5.
    const int panels = std::max(2, static_cast<int>(std::ceil(lam / 1.5)));
    const Quadrature q = gauss_legendre_composite(10, panels, 0.0, 1.0);
    double mass = 0.0;
    for (std::size_t k = 0; k < q.x.size(); ++k) {
      const double y = a.dot(basis_row(0, lam * q.x[k], lam));
      mass += q.w[k] * y * y;
    }
    mass *= p.linear_density * l;
    const double beta = lam / l;
    const double y0p = beta * a.dot(basis_row(1, 0.0, lam));
    const double ylp = beta * a.dot(basis_row(1, lam, lam));
    const double yl = a.dot(basis_row(0, lam, lam));
    if (p.base == BeamBase::Hub) mass += p.hub_inertia * y0p * y0p;
    if (p.tip == BeamTip::Loaded) mass += p.tip_mass * yl * yl + 2.0 * p.tip_first_moment * yl * ylp;
    mass += p.tip_inertia * ylp * ylp;
    a /= std::sqrt(mass);
    double k = p.base == BeamBase::Clamped ? 0.0 : beta * a.dot(basis_row(1, 0.0, lam));
    const double tip = a.dot(basis_row(0, lam, lam)) - (p.hub_frame() ? l * k : 0.0);  // φ(ℓ)
    const bool flip = p.tip == BeamTip::Pinned ? k < 0.0 : tip < 0.0;
    if (flip) {
      a = -a;
      k = -k;
    }
    a_.push_back(a);
    k_.push_back(k);
  }
}

double BeamModes::absolute_shape(int j, double x, int d) const {
  const double lam = lambda_[j];
  return std::pow(lam / p_.length, d) * a_[j].dot(basis_row(d, lam * x / p_.length, lam));
}

void BeamModes::evaluate(double x, Eigen::Ref<Eigen::MatrixXd> out) const {
  for (int j = 0; j < size(); ++j) {
    const double lam = lambda_[j], beta = lam / p_.length, s = lam * x / p_.length;
    double scale = 1.0;
    for (int d = 0; d < 4; ++d) {
      out(j, d) = scale * a_[j].dot(basis_row(d, s, lam));
      scale *= beta;
    }
    if (p_.hub_frame()) {  // hub frame: φ = Y − x Y'(0)
      out(j, 0) -= x * k_[j];
      out(j, 1) -= k_[j];
    }
  }
}

}  // namespace flexlink
