#include "flexlink/modes/modal_integrals.hpp"

#include <algorithm>
#include <cmath>

#include "flexlink/modes/quadrature.hpp"

namespace flexlink {
namespace {

const LinkSection* section_at(const LinkSpec& link, double x) {
  for (const LinkSection& s : link.sections)
    if (x >= s.start && x <= s.end) return &s;
  return nullptr;
}

// Panel ends (the basis's breakpoints, section ends, point masses) and the largest wavenumber
// β = (ρω²/EI)^(1/4) of the shapes, which sets the panel width for transcendental shapes.
struct Panels {
  std::vector<double> ends;
  double beta_max = 0.0;
};
Panels quadrature_panels(const ModalBasis& basis, const LinkSpec& link);

}  // namespace

double linear_density_at(const LinkSpec& link, double x) {
  const LinkSection* s = section_at(link, x);
  return s ? s->linear_density : link.linear_density;
}

double flexural_rigidity_at(const LinkSpec& link, double x) {
  const LinkSection* s = section_at(link, x);
  return s ? s->flexural_rigidity : link.flexural_rigidity;
}

ModalIntegrals modal_integrals(const ModalBasis& basis, double rho, double EI) {
  LinkSpec link;
  link.length = basis.length();
  link.linear_density = rho;
  link.flexural_rigidity = EI;
  return modal_integrals(basis, link);
}

ModalIntegrals modal_integrals(const ModalBasis& basis, const LinkSpec& link) {
  const int n = basis.size();
  const double l = basis.length();
  // Transcendental shapes: wavenumber β = (ρω²/EI)^(1/4) sets the panel width (β h ≤ 1.5, 10 points).
  // Polynomial shapes of degree p: ⌈(2p + 3)/2⌉ points per interval integrate φφx exactly.
  const int degree = basis.polynomial_degree();
  const Panels panels = quadrature_panels(basis, link);
  const std::vector<double>& ends = panels.ends;
  const double beta_max = panels.beta_max;

  ModalIntegrals mi;
  mi.mu = Eigen::VectorXd::Zero(n);
  mi.nu = Eigen::VectorXd::Zero(n);
  mi.rho = Eigen::MatrixXd::Zero(n, n);
  mi.k = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd phi(n, 4);
  double m = 0.0, s1 = 0.0;
  auto add_mass = [&](double x, double dm) {  // dm: ρ w (quadrature) or a point mass
    m += dm;
    s1 += dm * x;
    mi.I_o += dm * x * x;
    mi.mu += dm * phi.col(0);
    mi.nu += (dm * x) * phi.col(0);
    mi.rho.noalias() += dm * phi.col(0) * phi.col(0).transpose();
  };
  for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
    const double a = ends[k], b = ends[k + 1], mid = 0.5 * (a + b);
    const double rho = linear_density_at(link, mid), EI = flexural_rigidity_at(link, mid);
    const Quadrature q = degree >= 0
                             ? gauss_legendre((2 * degree + 3) / 2 + 1, a, b)
                             : gauss_legendre_composite(10, std::max(1, static_cast<int>(std::ceil(beta_max * (b - a) / 1.5))), a, b);
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      basis.evaluate(q.x[i], phi);
      if (rho > 0.0) add_mass(q.x[i], q.w[i] * rho);
      mi.k.noalias() += (q.w[i] * EI) * phi.col(2) * phi.col(2).transpose();
    }
  }
  for (const PointMass& pm : link.point_masses) {
    basis.evaluate(pm.position, phi);
    add_mass(pm.position, pm.mass);
  }
  mi.m = m;
  mi.r = m > 0.0 ? s1 / m : 0.0;

  // Foreshortening integrals by Fubini, ∫₀^ℓ ρ(x) f(x) ∫₀ˣ φ'φ'ᵀ dξ dx = ∫₀^ℓ φ'φ'ᵀ(ξ) ∫_ξ^ℓ ρ f dx dξ, with
  // the tails m(ξ) = ∫_ξ^ℓ ρ + Σ_{x_k ≥ ξ} m_k and s(ξ) = ∫_ξ^ℓ ρx + Σ_{x_k ≥ ξ} m_k x_k, exact per panel (ρ
  // constant on a panel; point masses are panel ends here, so the tails are polynomials of degree ≤ 2 on
  // each panel and the polynomial rule of degree 2p + 3 stays exact for φ'φ'ᵀ s).
  {
    std::vector<double> gends = ends;
    for (const PointMass& pm : link.point_masses) gends.push_back(pm.position);
    std::sort(gends.begin(), gends.end());
    gends.erase(std::unique(gends.begin(), gends.end(), [&](double a, double b) { return std::abs(a - b) < 1e-12 * l; }),
                gends.end());
    const std::size_t np = gends.size() - 1;
    // tail_m[j] = ∫_{e_j}^ℓ ρ + Σ_{x_k ≥ e_j} m_k (and tail_s with the weight x) at the panel ends e_j
    std::vector<double> tail_m(np + 1, 0.0), tail_s(np + 1, 0.0);
    auto add_point_masses_at = [&](std::size_t j) {
      for (const PointMass& pm : link.point_masses)
        if (std::abs(pm.position - gends[j]) < 1e-12 * l) tail_m[j] += pm.mass, tail_s[j] += pm.mass * pm.position;
    };
    add_point_masses_at(np);
    for (std::size_t k = np; k-- > 0;) {
      const double a = gends[k], b = gends[k + 1], rho = linear_density_at(link, 0.5 * (a + b));
      tail_m[k] = tail_m[k + 1] + rho * (b - a);
      tail_s[k] = tail_s[k + 1] + 0.5 * rho * (b * b - a * a);
      add_point_masses_at(k);
    }
    mi.G_tip = Eigen::MatrixXd::Zero(n, n);
    mi.G_rho = Eigen::MatrixXd::Zero(n, n);
    mi.G_x = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < np; ++k) {
      const double a = gends[k], b = gends[k + 1], rho = linear_density_at(link, 0.5 * (a + b));
      const Quadrature q = degree >= 0
                               ? gauss_legendre((2 * degree + 3) / 2 + 1, a, b)
                               : gauss_legendre_composite(10, std::max(1, static_cast<int>(std::ceil(beta_max * (b - a) / 1.5))), a, b);
      for (std::size_t i = 0; i < q.x.size(); ++i) {
        const double x = q.x[i];
        basis.evaluate(x, phi);
        const double tm = tail_m[k + 1] + rho * (b - x), ts = tail_s[k + 1] + 0.5 * rho * (b * b - x * x);
        const Eigen::MatrixXd pp = phi.col(1) * phi.col(1).transpose();
        mi.G_tip.noalias() += q.w[i] * pp;
        mi.G_rho.noalias() += (q.w[i] * tm) * pp;
        mi.G_x.noalias() += (q.w[i] * ts) * pp;
      }
    }
  }
  basis.evaluate(0.0, phi);
  mi.phi_base_slope = phi.col(1);
  basis.evaluate(l, phi);
  mi.phi_tip = phi.col(0);
  mi.phi_tip_slope = phi.col(1);
  return mi;
}

ForeshorteningIntegrals foreshortening_integrals(const ModalBasis& basis, const LinkSpec& link) {
  const int n = basis.size(), n2 = n * n;
  const double l = basis.length();
  const int degree = basis.polynomial_degree();
  const Panels panels = quadrature_panels(basis, link);
  const std::vector<double>& ends = panels.ends;
  const double beta_max = panels.beta_max;
  // G has degree 2p − 1 on a piece, G G degree 4p − 2: 2p points; φ'φ'ᵀ (degree 2p − 2) inside: p + 1.
  const int points = degree >= 0 ? std::max(2 * degree, degree + 2) : 10;

  ForeshorteningIntegrals fi;
  fi.P = Eigen::MatrixXd::Zero(n, n2);
  fi.Q = Eigen::MatrixXd::Zero(n2, n2);
  Eigen::MatrixXd phi(n, 4), G0 = Eigen::MatrixXd::Zero(n, n), G(n, n);
  auto add = [&](double dm) {  // mass dm at a point where φ is in `phi` and G(x) in G
    const Eigen::Map<const Eigen::VectorXd> g(G.data(), n2);
    fi.P.noalias() += dm * phi.col(0) * g.transpose();
    fi.Q.noalias() += dm * g * g.transpose();
  };
  auto cumulative = [&](double a, double x) {  // G(x) = G(a) + ∫_a^x φ'φ'ᵀ
    G = G0;
    if (x <= a) return;
    const Quadrature r = gauss_legendre(points, a, x);
    for (std::size_t j = 0; j < r.x.size(); ++j) {
      basis.evaluate(r.x[j], phi);
      G.noalias() += r.w[j] * phi.col(1) * phi.col(1).transpose();
    }
  };
  for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
    const double a = ends[k], b = ends[k + 1], rho = linear_density_at(link, 0.5 * (a + b));
    const int panels = degree >= 0 ? 1 : std::max(1, static_cast<int>(std::ceil(beta_max * (b - a) / 1.5)));
    for (int p = 0; p < panels; ++p) {
      const double pa = a + (b - a) * p / panels, pb = a + (b - a) * (p + 1) / panels;
      if (rho > 0.0) {
        const Quadrature q = gauss_legendre(points, pa, pb);
        for (std::size_t i = 0; i < q.x.size(); ++i) {
          cumulative(pa, q.x[i]);
          basis.evaluate(q.x[i], phi);
          add(q.w[i] * rho);
        }
      }
      cumulative(pa, pb);
      G0 = G;
    }
    for (const PointMass& pm : link.point_masses)  // G0 = G(b) now
      if (std::abs(pm.position - b) < 1e-12 * l) {
        G = G0;
        basis.evaluate(b, phi);
        add(pm.mass);
      }
  }
  return fi;
}

namespace {

Panels quadrature_panels(const ModalBasis& basis, const LinkSpec& link) {
  const double l = basis.length();
  Panels p;
  p.ends = basis.breakpoints();
  for (const LinkSection& s : link.sections) p.ends.push_back(s.start), p.ends.push_back(s.end);
  for (const PointMass& pm : link.point_masses) p.ends.push_back(pm.position);
  p.ends.push_back(0.0);
  p.ends.push_back(l);
  std::sort(p.ends.begin(), p.ends.end());
  p.ends.erase(std::unique(p.ends.begin(), p.ends.end(), [&](double a, double b) { return std::abs(a - b) < 1e-12 * l; }),
               p.ends.end());
  double rho_min = 1e300, ei_max = 0.0;
  for (std::size_t k = 0; k + 1 < p.ends.size(); ++k) {
    const double mid = 0.5 * (p.ends[k] + p.ends[k + 1]);
    rho_min = std::min(rho_min, std::max(linear_density_at(link, mid), 1e-300));
    ei_max = std::max(ei_max, flexural_rigidity_at(link, mid));
  }
  for (int j = 0; j < basis.size(); ++j)
    p.beta_max = std::max(p.beta_max, std::pow(std::max(rho_min, 1e-12) * basis.omega(j) * basis.omega(j) / ei_max, 0.25));
  return p;
}

}  // namespace

}  // namespace flexlink
