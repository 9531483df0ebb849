// Geometric stiffening of MultilinkPlant (ArmSpec::geometric_stiffening): the foreshortening integrals,
// the kinematics with u(x) = −½∫₀ˣ w'², the Lagrangian structure (∂H, Christoffel, c and g against the
// numerical Lagrangian, energy), the classical centrifugal stiffening of a spinning cantilever, and the
// De Luca-Panzer bang-bang manoeuvre against an independent geometrically nonlinear Hermite-element
// reference written in this file (and integrated here with a fixed-step RK4).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/modes/make_basis.hpp"
#include "flexlink/modes/modal_integrals.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"
#include "support/geometrically_exact.hpp"
#include "support/paths.hpp"

using namespace flexlink;

namespace {

using test::make_link;

// test::two_link (vertical, as in test_multilink), stiffening on.
ArmSpec two_link(BasisKind kind = BasisKind::Unconstrained, int modes = 2) {
  ArmSpec arm = test::two_link(kind, modes);
  arm.geometric_stiffening = true;
  return arm;
}

void figure(const std::string& name, double value) {
  std::printf("  [figure] %s = %.6g\n", name.c_str(), value);
  ::testing::Test::RecordProperty(name, std::to_string(value));
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// Three links, three bases (pinned-free: φ'(0) ≠ 0; a FEM link with two sections), tilted gravity.
ArmSpec three_link() {
  ArmSpec arm;
  arm.links.push_back(make_link(0.6, 1.5, 12.0, 0.4, 0.02, BasisKind::Unconstrained, 2));
  arm.links.push_back(make_link(0.45, 1.0, 6.0, 0.25, 0.004, BasisKind::PinnedFree, 2));
  LinkSpec fem = make_link(0.3, 0.6, 3.0, 0.15, 0.001, BasisKind::Fem, 2);
  fem.elements = 8;
  fem.sections = {{0.0, 0.15, 0.8, 4.0}, {0.15, 0.3, 0.5, 2.5}};
  arm.links.push_back(fem);
  arm.joints.resize(3);
  arm.payload.mass = 0.1;
  arm.payload.inertia = 5e-4;
  arm.gravity = {2.0, -9.5};
  arm.geometric_stiffening = true;
  return arm;
}

struct Rng {
  std::mt19937 gen;
  std::uniform_real_distribution<double> u{-1.0, 1.0};
  explicit Rng(unsigned seed) : gen(seed) {}
  double operator()() { return u(gen); }
};

// θ in ±π; δ_j = slope·U(−1, 1)/(n_e max|φ_j'|), so |w'| ≤ `slope` (0.2: strongly bent links, where the
// foreshortening terms matter, but within the second-order theory).
Eigen::VectorXd random_q(const MultilinkPlant& p, Rng& rng, double slope = 0.2) {
  Eigen::VectorXd q(p.dofs());
  for (int i = 0; i < p.joints(); ++i) q(i) = M_PI * rng();
  for (int link = 0; link < p.joints(); ++link) {
    const ModalBasis& b = p.basis(link);
    Eigen::VectorXd smax = Eigen::VectorXd::Zero(b.size());
    for (int k = 0; k <= 200; ++k) smax = smax.cwiseMax(b.shape(b.length() * k / 200, 1).cwiseAbs());
    for (int j = 0; j < b.size(); ++j) q(p.offset(link) + j) = slope * rng() / (b.size() * smax(j));
  }
  return q;
}
Eigen::VectorXd random_qd(const MultilinkPlant& p, Rng& rng) {
  Eigen::VectorXd qd(p.dofs());
  for (int i = 0; i < p.joints(); ++i) qd(i) = 2.0 * rng();
  for (int k = p.joints(); k < p.dofs(); ++k) qd(k) = 0.5 * rng();
  return qd;
}

Eigen::MatrixXd H_of(const MultilinkPlant& p, const Eigen::VectorXd& q) {
  Eigen::MatrixXd H(p.dofs(), p.dofs());
  p.inertia_matrix(q, H);
  return H;
}

// G(x) = ∫₀ˣ φ'φ'ᵀ by a fine composite Simpson rule on each piece between the basis's breakpoints
// (test-only brute force).
Eigen::MatrixXd G_brute(const ModalBasis& b, double x, int intervals = 2000) {
  const int n = b.size();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n), phi(n, 4);
  std::vector<double> ends;
  for (double e : b.breakpoints())
    if (e < x) ends.push_back(e);
  ends.push_back(x);
  for (std::size_t p = 0; p + 1 < ends.size(); ++p) {
    const double a = ends[p], len = ends[p + 1] - a;
    const int m = 2 * std::max(2, static_cast<int>(std::ceil(0.5 * intervals * len / x)));
    const double h = len / m;
    for (int k = 0; k <= m; ++k) {
      b.evaluate(a + k * h, phi);
      const double wk = (k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      G += (wk * h / 3.0) * phi.col(1) * phi.col(1).transpose();
    }
  }
  return G;
}

}  // namespace

// ---- the constant integrals and the kinematics -------------------------------------------------------------

// G(ℓ), G_ρ = ∫ρG(x)dx, G_x = ∫ρxG(x)dx (ModalIntegrals) and the tensors P = ∫ρφ⊗G, Q = ∫ρG⊗G
// (ForeshorteningIntegrals) of (unconstrained, clamped, FEM with sections, lumped with point masses) links
// against a brute-force double integral (Simpson in x, on each piece of constant ρ, of a Simpson G(x)):
// G(ℓ) to 1e-9, the others to 1e-6 relative.
TEST(GeometricStiffening, ForeshorteningIntegralsMatchDoubleQuadrature) {
  std::vector<LinkSpec> links;
  links.push_back(test::deluca_panzer(3).links[0]);
  links.push_back(make_link(0.5, 1.2, 8.0, 0.0, 0.01, BasisKind::Constrained, 3));
  LinkSpec fem = make_link(0.6, 1.0, 5.0, 0.0, 0.01, BasisKind::Fem, 3);
  fem.elements = 12;
  fem.sections = {{0.0, 0.2, 1.5, 9.0}, {0.2, 0.6, 0.7, 3.0}};
  links.push_back(fem);
  LinkSpec lumped = make_link(0.8, 0.0, 4.0, 0.0, 0.02, BasisKind::Lumped, 2);
  lumped.point_masses = {{0.4, 0.3}, {0.8, 0.2}};
  links.push_back(lumped);
  for (const LinkSpec& link : links) {
    const auto basis = make_basis(link, link.point_masses.empty() ? TipLoad{0.1, 0.0, 0.0} : TipLoad{});
    const ModalIntegrals mi = modal_integrals(*basis, link);
    const double l = link.length;
    EXPECT_LT(rel(mi.G_tip, G_brute(*basis, l)), 1e-9) << to_string(link.modes.basis);
    // ∫ρ f G(x) dx by Simpson on each piece of constant ρ (G(x) itself by Simpson), plus the point masses
    std::vector<double> ends = {0.0, l};
    for (const LinkSection& sec : link.sections) ends.push_back(sec.end);
    std::sort(ends.begin(), ends.end());
    ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
    const int ne = basis->size();
    Eigen::MatrixXd Gr = Eigen::MatrixXd::Zero(ne, ne), Gx = Gr, P = Eigen::MatrixXd::Zero(ne, ne * ne),
                    Q = Eigen::MatrixXd::Zero(ne * ne, ne * ne);
    auto add = [&](double x, double dm) {
      const Eigen::MatrixXd G = G_brute(*basis, x, 400);
      const Eigen::Map<const Eigen::VectorXd> g(G.data(), ne * ne);
      Gr += dm * G;
      Gx += (dm * x) * G;
      P += dm * basis->shape(x) * g.transpose();
      Q += dm * g * g.transpose();
    };
    for (std::size_t p = 0; p + 1 < ends.size(); ++p) {
      const double a = ends[p], b = ends[p + 1], rho = linear_density_at(link, 0.5 * (a + b));
      const int m = 2 * static_cast<int>(std::ceil(200 * (b - a) / l));
      for (int k = 0; k <= m; ++k) {
        const double x = a + (b - a) * k / m, wk = ((k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0)) * (b - a) / m / 3.0;
        if (rho > 0.0) add(x, wk * rho);
      }
    }
    for (const PointMass& pm : link.point_masses) add(pm.position, pm.mass);
    const ForeshorteningIntegrals fi = foreshortening_integrals(*basis, link);
    EXPECT_LT(rel(fi.P, P), 1e-6) << to_string(link.modes.basis);
    EXPECT_LT(rel(fi.Q, Q), 1e-6) << to_string(link.modes.basis);
    figure(std::string("P_vs_brute_") + to_string(link.modes.basis), rel(fi.P, P));
    figure(std::string("Q_vs_brute_") + to_string(link.modes.basis), rel(fi.Q, Q));
    EXPECT_LT(rel(mi.G_rho, Gr), 1e-6) << to_string(link.modes.basis);
    EXPECT_LT(rel(mi.G_x, Gx), 1e-6) << to_string(link.modes.basis);
    figure(std::string("G_rho_vs_brute_") + to_string(link.modes.basis), rel(mi.G_rho, Gr));
    figure(std::string("G_x_vs_brute_") + to_string(link.modes.basis), rel(mi.G_x, Gx));
  }
}

// On a three-link arm (unconstrained, pinned-free, two-section FEM links) at random states with tip
// deflections of several cm: u_i(x) = −½δᵀG(x)δ against the brute-force G(x) (1e-9 relative), p_i(x) =
// r_i + R(α_i)(x + u, w) and r_{i+1} = p_i(ℓ_i) (1e-14), J_p q̇ = ṗ (1e-13) and a central difference of p
// (1e-8), T = ½q̇ᵀHq̇ (1e-13) and T = ½∫ρ|ṗ|² + point masses by brute-force quadrature of point_velocity
// (1e-9: nothing of the kinetic energy of this kinematics is dropped). And the centreline stays inextensible
// to second order: its length differs from ℓ by far less than without the foreshortening (ratio < 0.1; the
// linear kinematics stretches it by ½∫w'²).
TEST(GeometricStiffening, KinematicsKeepTheForeshortening) {
  const ArmSpec arm = three_link();
  ArmSpec arm_off = arm;
  arm_off.geometric_stiffening = false;
  const MultilinkPlant p(arm), off(arm_off);
  Rng rng(17);
  Eigen::MatrixXd J(2, p.dofs()), r(2, 4);
  Eigen::VectorXd alpha(3);
  double worst_u = 0.0, worst_stretch_ratio = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng);
    const double T = p.kinetic_energy(q, qd);
    EXPECT_NEAR(0.5 * qd.dot(H_of(p, q) * qd), T, 1e-13 * T);
    p.joint_positions(q, r);
    p.frame_angles(q, alpha);
    for (int link = 0; link < 3; ++link) {
      const ModalBasis& b = p.basis(link);
      const double l = b.length();
      const auto d = q.segment(p.offset(link), p.modes(link));
      EXPECT_LT((p.point_position(link, l, q) - r.col(link + 1)).norm(), 1e-14);
      EXPECT_NEAR(p.axial_displacement(link, l, q), -0.5 * d.dot(p.integrals(link).G_tip * d), 1e-15);
      for (double frac : {0.13, 0.5, 0.87}) {
        const double x = frac * l;
        const double u = p.axial_displacement(link, x, q), u_ref = -0.5 * d.dot(G_brute(b, x) * d);
        EXPECT_NEAR(u, u_ref, 1e-9 * std::abs(u_ref)) << link << " " << x;
        worst_u = std::max(worst_u, std::abs(u - u_ref) / std::abs(u_ref));
        const double w = b.shape(x).dot(d), c = std::cos(alpha(link)), s = std::sin(alpha(link));
        const Eigen::Vector2d p_ref = r.col(link) + Eigen::Vector2d(c * (x + u) - s * w, s * (x + u) + c * w);
        EXPECT_LT((p.point_position(link, x, q) - p_ref).norm(), 1e-14);
        p.point_jacobian(link, x, q, J);
        const Eigen::Vector2d v = p.point_velocity(link, x, q, qd);
        EXPECT_LT((J * qd - v).norm(), 1e-13 * (1.0 + v.norm()));
        const double h = 1e-6;
        const Eigen::Vector2d fd = (p.point_position(link, x, q + h * qd) - p.point_position(link, x, q - h * qd)) / (2 * h);
        EXPECT_LT((fd - v).norm(), 1e-8 * (1.0 + v.norm()));
      }
      // centreline length by a fine polygon
      double len = 0.0, len_off = 0.0;
      const int m = 4000;
      for (int k = 0; k < m; ++k) {
        len += (p.point_position(link, l * (k + 1) / m, q) - p.point_position(link, l * k / m, q)).norm();
        len_off += (off.point_position(link, l * (k + 1) / m, q) - off.point_position(link, l * k / m, q)).norm();
      }
      EXPECT_GT(len_off - l, 0.0);
      worst_stretch_ratio = std::max(worst_stretch_ratio, std::abs(len - l) / (len_off - l));
    }
  }
  EXPECT_LT(worst_stretch_ratio, 0.1);
  figure("u_vs_brute_relative", worst_u);
  // T exact for this kinematics: ½Σ∫ρ|ṗ|² (Simpson between the basis's breakpoints, ṗ from point_velocity)
  // + ½Σ m_h|ṙ_i|² + ½m_p|ṙ_{n+1}|², hub and payload inertias set to zero here (their rotation terms are
  // those of the small-deflection model)
  ArmSpec arm0 = arm;
  for (LinkSpec& l : arm0.links) l.hub.inertia = 0.0;
  arm0.payload.inertia = 0.0;
  const MultilinkPlant p0(arm0);
  double worst_T = 0.0;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = random_q(p0, rng), qd = random_qd(p0, rng);
    double twice_t = arm0.payload.mass * p0.point_velocity(2, arm0.links[2].length, q, qd).squaredNorm();
    for (int link = 0; link < 3; ++link) {
      const LinkSpec& spec = arm0.links[link];
      twice_t += spec.hub.mass * p0.point_velocity(link, 0.0, q, qd).squaredNorm();
      std::vector<double> ends = p0.basis(link).breakpoints();
      for (const LinkSection& sec : spec.sections) ends.push_back(sec.end);
      std::sort(ends.begin(), ends.end());
      ends.erase(std::unique(ends.begin(), ends.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }), ends.end());
      for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
        const double a = ends[k], b = ends[k + 1], rho = linear_density_at(spec, 0.5 * (a + b));
        const int m = 2 * std::max(4, static_cast<int>(std::ceil(400 * (b - a) / spec.length)));
        for (int j = 0; j <= m; ++j) {
          const double x = a + (b - a) * j / m, wj = ((j == 0 || j == m) ? 1.0 : (j % 2 ? 4.0 : 2.0)) * (b - a) / m / 3.0;
          twice_t += wj * rho * p0.point_velocity(link, x, q, qd).squaredNorm();
        }
      }
    }
    const double T = p0.kinetic_energy(q, qd);
    EXPECT_NEAR(T, 0.5 * twice_t, 1e-9 * T);
    worst_T = std::max(worst_T, std::abs(T - 0.5 * twice_t) / T);
  }
  figure("T_vs_brute_relative", worst_T);
  figure("stretch_stiffened_over_linear", worst_stretch_ratio);
}

// ---- Lagrangian structure -----------------------------------------------------------------------------------

// Two- and three-link arms with stiffening, random states (link slopes up to 0.2): H symmetric positive definite,
// ∂H/∂q_k against central differences of H (1e-7), Ḣ − 2C skew (1e-10), Cq̇ = c (1e-10), and c, g against
// the numerical Lagrangian of T(q, q̇) and U(q) (central differences, 1e-6) — so c, C, g are the exact
// derivatives of the energies the plant reports.
TEST(GeometricStiffening, ChristoffelAndNumericalLagrangian) {
  Rng rng(4242);
  const MultilinkPlant arms[] = {MultilinkPlant(two_link()), MultilinkPlant(two_link(BasisKind::Constrained, 3)),
                                 MultilinkPlant(three_link())};
  for (const MultilinkPlant& p : arms) {
    const int nq = p.dofs();
    Eigen::MatrixXd dH(nq, nq), Hdot(nq, nq), C(nq, nq);
    Eigen::VectorXd c(nq), g(nq);
    double worst_fd = 0.0, worst_skew = 0.0, worst_c = 0.0, worst_cl = 0.0, worst_gl = 0.0, worst_ratio = 1.0;
    auto momentum = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
      Eigen::VectorXd m(nq);
      for (int j = 0; j < nq; ++j) {
        Eigen::VectorXd a = qd, b = qd;
        a(j) += 1.0;
        b(j) -= 1.0;
        m(j) = 0.5 * (p.kinetic_energy(q, a) - p.kinetic_energy(q, b));
      }
      return m;
    };
    for (int trial = 0; trial < 40; ++trial) {
      const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng);
      const Eigen::MatrixXd H = H_of(p, q);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
      EXPECT_LT(rel(H, H.transpose()), 1e-13);
      worst_ratio = std::min(worst_ratio, es.eigenvalues()(0) / es.eigenvalues()(nq - 1));
      Hdot.setZero();
      for (int k = 0; k < nq; ++k) {
        p.inertia_derivative(q, k, dH);
        Hdot += qd(k) * dH;
        if (trial < 10) {
          Eigen::VectorXd a = q, b = q;
          a(k) += 1e-6;
          b(k) -= 1e-6;
          worst_fd = std::max(worst_fd, rel((H_of(p, a) - H_of(p, b)) / 2e-6, dH) * dH.cwiseAbs().maxCoeff() /
                                            H.cwiseAbs().maxCoeff());
        }
      }
      p.coriolis_matrix(q, qd, C);
      const Eigen::MatrixXd N = Hdot - 2.0 * C;
      worst_skew = std::max(worst_skew, (N + N.transpose()).cwiseAbs().maxCoeff() / Hdot.cwiseAbs().maxCoeff());
      p.coriolis_vector(q, qd, c);
      worst_c = std::max(worst_c, (C * qd - c).cwiseAbs().maxCoeff() / c.cwiseAbs().maxCoeff());
      const double h = 1e-5;
      const Eigen::VectorXd Hdot_qd = (momentum(q + h * qd, qd) - momentum(q - h * qd, qd)) / (2 * h);
      Eigen::VectorXd dTdq(nq), dUdq(nq);
      for (int i = 0; i < nq; ++i) {
        Eigen::VectorXd a = q, b = q;
        a(i) += h;
        b(i) -= h;
        dTdq(i) = (p.kinetic_energy(a, qd) - p.kinetic_energy(b, qd)) / (2 * h);
        Eigen::VectorXd a2 = q, b2 = q;  // fourth-order differences: U_4's large third derivative
        a2(i) += 2 * h;
        b2(i) -= 2 * h;
        dUdq(i) = (8.0 * (p.potential_energy(a) - p.potential_energy(b)) - (p.potential_energy(a2) - p.potential_energy(b2))) / (12 * h);
      }
      p.gravity_vector(q, g);
      Eigen::VectorXd f4(nq);  // the exact curvature's ∂U_4/∂q (stiffening): U = ½qᵀKq + U_4 + U_g
      p.nonlinear_elastic_force(q, f4);
      g += f4;
      const Eigen::VectorXd c_fd = Hdot_qd - dTdq, g_fd = dUdq - p.stiffness_matrix() * q;
      worst_cl = std::max(worst_cl, (c - c_fd).cwiseAbs().maxCoeff() / c_fd.cwiseAbs().maxCoeff());
      worst_gl = std::max(worst_gl, (g - g_fd).cwiseAbs().maxCoeff() / g_fd.cwiseAbs().maxCoeff());
    }
    EXPECT_GT(worst_ratio, 1e-6) << nq;
    EXPECT_LT(worst_fd, 1e-7) << nq;
    EXPECT_LT(worst_skew, 1e-10) << nq;
    EXPECT_LT(worst_c, 1e-10) << nq;
    EXPECT_LT(worst_cl, 1e-6) << nq;
    EXPECT_LT(worst_gl, 1e-6) << nq;
    const std::string tag = "_nq" + std::to_string(nq);
    figure("dH_vs_fd" + tag, worst_fd);
    figure("skew" + tag, worst_skew);
    figure("c_vs_Cqd" + tag, worst_c);
    figure("c_vs_lagrangian" + tag, worst_cl);
    figure("g_vs_lagrangian" + tag, worst_gl);
  }
}

// The stiffened model really differs from the small-deflection one where it should: equal H and g at δ = 0
// (1e-14), different c (the axial velocity-product ü = −δ̇ᵀG δ̇ acts already at δ = 0) and, at δ ≠ 0, H, g.
TEST(GeometricStiffening, AgreesWithSmallDeflectionModelAtZeroDeflection) {
  ArmSpec arm = three_link(), arm_off = three_link();
  arm_off.geometric_stiffening = false;
  const MultilinkPlant p(arm), off(arm_off);
  Rng rng(3);
  const int nq = p.dofs();
  Eigen::VectorXd g1(nq), g2(nq), c1(nq), c2(nq);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = random_q(p, rng);
    const Eigen::VectorXd qd = random_qd(p, rng);
    EXPECT_GT(rel(H_of(p, q), H_of(off, q)), 1e-4);
    p.gravity_vector(q, g1);
    off.gravity_vector(q, g2);
    EXPECT_GT(rel(g1, g2), 1e-4);
    q.tail(nq - 3).setZero();
    EXPECT_LT(rel(H_of(p, q), H_of(off, q)), 1e-14);
    p.gravity_vector(q, g1);
    off.gravity_vector(q, g2);
    EXPECT_LT(rel(g1, g2), 1e-14);
    p.coriolis_vector(q, qd, c1);
    off.coriolis_vector(q, qd, c2);
    EXPECT_GT(rel(c1, c2), 1e-4);
  }
}

// tip_normal_acceleration with stiffening equals the central difference of the tip velocity along a
// trajectory through (q, q̇, q̈), projected on the centreline normal R(α)(−w', 1 − ½w'²)/|·| (1e-7).
TEST(GeometricStiffening, TipNormalAccelerationMatchesDifferences) {
  Rng rng(81);
  const MultilinkPlant p(three_link());
  Eigen::VectorXd alpha(3);
  double worst = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng), qdd = random_qd(p, rng);
    p.frame_angles(q, alpha);
    const double h = 1e-5;
    for (int link = 0; link < 3; ++link) {
      const double l = p.basis(link).length();
      const Eigen::Vector2d acc = (p.point_velocity(link, l, q + h * qd + 0.5 * h * h * qdd, qd + h * qdd) -
                                   p.point_velocity(link, l, q - h * qd + 0.5 * h * h * qdd, qd - h * qdd)) / (2 * h);
      const double slope = p.basis(link).shape(l, 1).dot(q.segment(p.offset(link), p.modes(link)));
      const double c = std::cos(alpha(link)), s = std::sin(alpha(link)), tx = 1.0 - 0.5 * slope * slope;
      const Eigen::Vector2d normal = Eigen::Vector2d(-c * slope - s * tx, -s * slope + c * tx).normalized();
      const double a = p.tip_normal_acceleration(link, q, qd, qdd);
      EXPECT_NEAR(a, acc.dot(normal), 1e-7 * (1.0 + acc.norm())) << link;
      worst = std::max(worst, std::abs(a - acc.dot(normal)) / (1.0 + acc.norm()));
    }
  }
  figure("tip_acceleration_vs_fd", worst);
}

// ---- centrifugal stiffening ---------------------------------------------------------------------------------

// A uniform cantilever (clamped basis, 6 modes, no payload) spinning at a constant rate Ω about its root: the
// flexible equations linearised at δ = 0 are ϱδ̈ + (K + K_Ω)δ = 0 with K_Ω = ∂c_δ/∂δ (a central difference of
// coriolis_vector here). With stiffening K_Ω = Ω²(G_x − ϱ) (1e-7), the in-plane Southwell relation
// ω₁² = ω₁₀² + (λ₁ − 1)Ω², and λ₁ at small Ω equals the Rayleigh quotient ∫½ρ(ℓ² − x²)φ₁'²/∫ρφ₁² of the exact
// cantilever mode, computed here from the closed form (β₁ℓ = 1.8751): 1e-4. Without stiffening K_Ω = −Ω²ϱ.
TEST(GeometricStiffening, SpinningCantileverSouthwellCoefficient) {
  ArmSpec arm = test::deluca_panzer(6, BasisKind::Constrained);
  arm.payload = {};
  arm.geometric_stiffening = true;
  ArmSpec arm_off = arm;
  arm_off.geometric_stiffening = false;
  const MultilinkPlant p(arm), off(arm_off);
  const int nq = p.dofs(), ne = nq - 1;
  const Eigen::MatrixXd rho = p.integrals(0).rho, Kdd = p.delta_delta(p.stiffness_matrix());
  auto first_eig = [&](const Eigen::MatrixXd& K) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, rho);
    return es.eigenvalues()(0);
  };
  const double w10 = first_eig(Kdd);
  const double Omega = 0.05 * std::sqrt(w10);
  auto K_Omega = [&](const MultilinkPlant& plant) {
    Eigen::MatrixXd Kw(ne, ne);
    Eigen::VectorXd qd = Eigen::VectorXd::Zero(nq), c1(nq), c2(nq);
    qd(0) = Omega;
    for (int j = 0; j < ne; ++j) {
      Eigen::VectorXd a = Eigen::VectorXd::Zero(nq), b = a;
      a(1 + j) = 1e-6;
      b(1 + j) = -1e-6;
      plant.coriolis_vector(a, qd, c1);
      plant.coriolis_vector(b, qd, c2);
      Kw.col(j) = (c1 - c2).tail(ne) / 2e-6;
    }
    return Kw;
  };
  const Eigen::MatrixXd Kw = K_Omega(p), Kw_off = K_Omega(off);
  EXPECT_LT(rel(Kw, Omega * Omega * (p.integrals(0).G_x - rho)), 1e-7);
  EXPECT_LT(rel(Kw_off, -Omega * Omega * rho), 1e-7);
  const double slope = (first_eig(Kdd + Kw) - w10) / (Omega * Omega);
  const double slope_off = (first_eig(Kdd + Kw_off) - w10) / (Omega * Omega);
  // Rayleigh quotient of the exact clamped-free mode (test-only closed form and Simpson quadrature)
  const double l = 0.7, bl = 1.87510406871196, beta = bl / l;
  const double sig = (std::cosh(bl) + std::cos(bl)) / (std::sinh(bl) + std::sin(bl));
  auto phi = [&](double x) { return std::cosh(beta * x) - std::cos(beta * x) - sig * (std::sinh(beta * x) - std::sin(beta * x)); };
  auto dphi = [&](double x) {
    return beta * (std::sinh(beta * x) + std::sin(beta * x) - sig * (std::cosh(beta * x) - std::cos(beta * x)));
  };
  double num = 0.0, den = 0.0;
  const int m = 4000;
  for (int k = 0; k <= m; ++k) {
    const double x = l * k / m, wk = ((k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0)) * l / m / 3.0;
    num += wk * 0.5 * (l * l - x * x) * dphi(x) * dphi(x);
    den += wk * phi(x) * phi(x);
  }
  const double southwell = num / den;
  EXPECT_NEAR(slope + 1.0, southwell, 1e-4);
  EXPECT_NEAR(slope_off, -1.0, 1e-9);
  figure("southwell_lambda1_model", slope + 1.0);
  figure("southwell_lambda1_rayleigh", southwell);
  figure("softening_slope_without_stiffening", slope_off);
}

// ---- energy ------------------------------------------------------------------------------------------------

namespace {
// max |T + U − E(0)| / max T of a free, undamped, unforced simulation (Adams, rtol 1e-11) of `duration`.
double free_energy_drift(const ArmSpec& arm, const InitialSpec& initial, double duration, double* t_max_out) {
  const MultilinkPlant plant(arm);
  Scenario s;
  s.name = "free";
  s.arm = arm;
  s.initial = initial;
  s.simulate.duration = duration;
  s.simulate.integrator = Integrator::CvodeAdams;
  s.simulate.rtol = 1e-11;
  s.simulate.atol = 1e-13;
  s.simulate.output_rate = 200.0;
  s.output.energy = true;
  const SimulationResult r = simulate(plant, s);
  const auto& T = r.table.column("kinetic_energy");
  const auto& U = r.table.column("potential_energy");
  double t_max = 0.0, worst = 0.0;
  for (double t : T) t_max = std::max(t_max, t);
  for (std::size_t k = 0; k < T.size(); ++k) worst = std::max(worst, std::abs(T[k] + U[k] - T[0] - U[0]) / t_max);
  if (t_max_out) *t_max_out = t_max;
  return worst;
}
}  // namespace

// Free motion with stiffening through flexlink::simulate (Adams, rtol 1e-11) over 5 s: T + U constant to
// 1e-7 of the largest kinetic energy — the De Luca-Panzer arm (4 modes) spinning at 2 rad/s with a 8 cm
// initial tip deflection, and the vertical two-link arm swinging under gravity with bent links.
TEST(GeometricStiffening, EnergyConservedInFreeMotion) {
  {
    ArmSpec arm = test::deluca_panzer(4);
    arm.geometric_stiffening = true;
    const MultilinkPlant p(arm);
    InitialSpec init;
    init.theta = {0.0};
    init.theta_dot = {2.0};
    init.delta = {0.08 / p.integrals(0).phi_tip(0), 0.0, 0.0, 0.0};
    init.delta_dot = {0.0, 0.3, 0.0, 0.0};
    double t_max = 0.0;
    const double drift = free_energy_drift(arm, init, 5.0, &t_max);
    EXPECT_LT(drift, 1e-7);
    EXPECT_GT(t_max, 0.5);
    figure("energy_drift_deluca_panzer", drift);
  }
  {
    const ArmSpec arm = two_link();
    InitialSpec init;
    init.theta = {0.3, 0.5};
    init.delta = {0.02, 0.0, -0.02, 0.0};
    double t_max = 0.0;
    const double drift = free_energy_drift(arm, init, 5.0, &t_max);
    EXPECT_LT(drift, 1e-7);
    EXPECT_GT(t_max, 1.0);
    figure("energy_drift_two_link_gravity", drift);
  }
}

// ---- the exact curvature's quartic bending energy U_4 = ½∫EI w''²w'² --------------------------------------------

namespace {

// Two monomial shapes φ = (x/ℓ)², (x/ℓ)³ (clamped at the hub), so that U_4 has a closed form.
class MonomialBasis final : public ModalBasis {
 public:
  explicit MonomialBasis(double l) : l_(l) {}
  int size() const override { return 2; }
  double length() const override { return l_; }
  double omega(int j) const override { return 10.0 * (j + 1); }
  int polynomial_degree() const override { return 3; }
  void evaluate(double x, Eigen::Ref<Eigen::MatrixXd> out) const override {
    const double s = x / l_;
    out.setZero();
    out.row(0) << s * s, 2 * s / l_, 2 / (l_ * l_), 0.0;
    out.row(1) << s * s * s, 3 * s * s / l_, 6 * s / (l_ * l_), 6 / (l_ * l_ * l_);
  }

 private:
  double l_;
};

// U_4 for w = a s² + b s³ (s = x/ℓ): ½EI/ℓ⁵ ∫₀¹ (2a + 6bs)²(2as + 3bs²)² ds, the polynomial expanded and integrated
// term by term.
double monomial_u4(double EI, double l, double a, double b) {
  const std::vector<double> wpp = {2 * a, 6 * b}, wp = {0.0, 2 * a, 3 * b};  // ℓ²w'', ℓw' in powers of s
  auto mul = [](const std::vector<double>& x, const std::vector<double>& y) {
    std::vector<double> z(x.size() + y.size() - 1, 0.0);
    for (std::size_t i = 0; i < x.size(); ++i)
      for (std::size_t j = 0; j < y.size(); ++j) z[i + j] += x[i] * y[j];
    return z;
  };
  const std::vector<double> poly = mul(mul(wpp, wpp), mul(wp, wp));
  double integral = 0.0;
  for (std::size_t k = 0; k < poly.size(); ++k) integral += poly[k] / (k + 1.0);
  return 0.5 * EI * integral / std::pow(l, 5);
}

}  // namespace

// The energy against its closed form, the force against the energy's differences, the tangent stiffness against
// the force's differences; U_4 is quartic (U_4(2δ) = 16 U_4(δ)) and absent without stiffening.
TEST(GeometricStiffening, CurvatureEnergyForceAndTangent) {
  ArmSpec arm = test::deluca_panzer(2);
  arm.geometric_stiffening = true;
  const LinkSpec& L = arm.links[0];
  std::vector<std::unique_ptr<ModalBasis>> bases;
  bases.push_back(std::make_unique<MonomialBasis>(L.length));
  const MultilinkPlant p(arm, std::move(bases));
  Eigen::VectorXd q(3), f(3), fa(3), fb(3);
  q << 0.3, 0.05, -0.02;
  const Eigen::Vector2d d = q.tail(2);
  const double u4 = p.elastic_energy(q) - 0.5 * d.dot(p.stiffness_matrix().bottomRightCorner(2, 2) * d);
  const double exact = monomial_u4(L.flexural_rigidity, L.length, d(0), d(1));
  EXPECT_NEAR(u4, exact, 1e-12 * exact);
  figure("u4_vs_closed_form", std::abs(u4 - exact) / exact);
  p.nonlinear_elastic_force(q, f);
  EXPECT_EQ(f(0), 0.0);
  Eigen::MatrixXd k(3, 3);
  p.nonlinear_elastic_jacobian(q, k);
  const double h = 1e-6;
  for (int i = 1; i < 3; ++i) {
    Eigen::Vector2d a = d, b = d;
    a(i - 1) += h, b(i - 1) -= h;
    const double fd = (monomial_u4(L.flexural_rigidity, L.length, a(0), a(1)) - monomial_u4(L.flexural_rigidity, L.length, b(0), b(1))) / (2 * h);
    EXPECT_NEAR(f(i), fd, 1e-7 * f.cwiseAbs().maxCoeff()) << i;
    Eigen::VectorXd qa = q, qb = q;
    qa(i) += h, qb(i) -= h;
    p.nonlinear_elastic_force(qa, fa);
    p.nonlinear_elastic_force(qb, fb);
    EXPECT_LT(((fa - fb) / (2 * h) - k.col(i)).cwiseAbs().maxCoeff(), 1e-7 * k.cwiseAbs().maxCoeff()) << i;
  }
  EXPECT_LT((k - k.transpose()).cwiseAbs().maxCoeff(), 1e-14 * k.cwiseAbs().maxCoeff());
  Eigen::VectorXd q2 = q;
  q2.tail(2) *= 2.0;
  EXPECT_NEAR(p.elastic_energy(q2) - 0.5 * (2 * d).dot(p.stiffness_matrix().bottomRightCorner(2, 2) * (2 * d)), 16 * u4, 1e-12 * u4);
  arm.geometric_stiffening = false;
  std::vector<std::unique_ptr<ModalBasis>> b2;
  b2.push_back(std::make_unique<MonomialBasis>(L.length));
  const MultilinkPlant flat(arm, std::move(b2));
  flat.nonlinear_elastic_force(q, f);
  EXPECT_EQ(f.cwiseAbs().maxCoeff(), 0.0);
}

// ---- the independent reference ------------------------------------------------------------------------------

namespace {

// A rotating uniform beam clamped to a hub (inertia J0) with a tip point mass Mp, discretised by N Hermite
// cubic elements in the hub frame: q = (θ, w_1, w_1', …, w_N, w_N') (node 0 clamped). Geometrically
// nonlinear kinematics, kept in full: the point x sits at R(θ)(x + u(x), w(x)) with u(x) = −½∫₀ˣ w'² dξ, and
// the kinetic energy ½∫ρ|ṗ|² + ½J0θ̇² + ½Mp|ṗ(ℓ)|² is integrated exactly in every term (including
// u², uẇ, wu̇, u̇²) by Gauss quadrature on the elements, the partial integrals of w'², w'N' and ẇ'² up to each
// quadrature point by a 3-point rule on [x_e, x] (exact: their integrands are quartics). Mass matrix and
// velocity-product forces from the point Jacobians and accelerations: M = Σ w ρ JᵀJ, b = Σ w ρ Jᵀ a_vp, with
// J = ∂(Rᵀp)/∂q and a_vp = −θ̇²s + 2θ̇Sṡ + (−∫₀ˣẇ'², 0) in the link frame (s = (x + u, w)). Elastic energy
// ½eᵀK_e e with the textbook element stiffness EI/h³[12 6h −12 6h; …] and, with the full kinematics, the exact
// curvature's U_4 = ½∫EI w''²w'² (5-point Gauss per element, exact for its degree 6).
class HermiteBeamReference {
 public:
  enum Kinematics {
    Full,         // u kept in every term (the reference)
    SecondOrder,  // diagnostic: the library's truncation (beam: linear kinematics + θ̇²∫ρxu; tip mass: full)
    Linear,       // diagnostic: u ≡ 0 (the small-deflection model)
  };
  HermiteBeamReference(double length, double rho, double EI, double J0, double Mp, int elements, Kinematics kin = Full)
      : l_(length), rho_(rho), EI_(EI), J0_(J0), Mp_(Mp), N_(elements), h_(length / elements), nq_(1 + 2 * elements), kin_(kin) {
    K_ = Eigen::MatrixXd::Zero(nq_, nq_);
    const double h = h_;
    Eigen::Matrix4d ke;
    ke << 12, 6 * h, -12, 6 * h, 6 * h, 4 * h * h, -6 * h, 2 * h * h, -12, -6 * h, 12, -6 * h, 6 * h, 2 * h * h, -6 * h,
        4 * h * h;
    ke *= EI / (h * h * h);
    for (int e = 0; e < N_; ++e)
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
          const int ia = dof(e, a), ib = dof(e, b);
          if (ia >= 0 && ib >= 0) K_(ia, ib) += ke(a, b);
        }
    // 5-point Gauss on [0, 1] for the element integrals, 3-point for the partial ones
    const double g5[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
    const double w5[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                          0.2369268850561891};
    for (int i = 0; i < 5; ++i) gx_[i] = 0.5 * (1.0 + g5[i]), gw_[i] = 0.5 * w5[i];
    const double g3[3] = {-0.7745966692414834, 0.0, 0.7745966692414834}, w3[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    for (int i = 0; i < 3; ++i) px_[i] = 0.5 * (1.0 + g3[i]), pw_[i] = 0.5 * w3[i];
    M_.resize(nq_, nq_);
    b_.resize(nq_);
    gb_.resize(nq_);
  }
  int dofs() const { return nq_; }
  int tip_index() const { return nq_ - 2; }  // w_N
  const Eigen::MatrixXd& stiffness() const { return K_; }

  //! M(q) and b(q, q̇) into M_, b_. Per element, the dense part of the x-row jx = −(gb + ℓ_p) (gb =
  //! ∫₀^{x_e} N'w' of the elements before, ℓ_p = (w; ∫_{x_e}^x N'w') local) is summed once over its points.
  void assemble(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    M_.setZero();
    b_.setZero();
    M_(0, 0) = J0_;
    const double th_d = qd(0);
    gb_.setZero();
    double u_before = 0.0, vv_before = 0.0, ud_before = 0.0;  // u(x_e), ∫₀^{x_e} ẇ'², u̇(x_e)
    for (int e = 0; e < N_; ++e) {
      Eigen::Vector4d a, ad;
      int idx[5] = {0, dof(e, 0), dof(e, 1), dof(e, 2), dof(e, 3)};
      for (int k = 0; k < 4; ++k) {
        a(k) = idx[k + 1] >= 0 ? q(idx[k + 1]) : 0.0;
        ad(k) = idx[k + 1] >= 0 ? qd(idx[k + 1]) : 0.0;
      }
      auto partial = [&](double xi, Eigen::Vector4d& gl, double& uu, double& vv) {  // ∫_{x_e}^{x_e + ξh}
        gl.setZero();
        uu = vv = 0.0;
        for (int j = 0; j < 3; ++j) {
          const double z = xi * px_[j], wt = xi * pw_[j] * h_;
          Eigen::Vector4d N, dN;
          shapes(z, N, dN);
          const double wp = dN.dot(a), wpd = dN.dot(ad);
          gl += (wt * wp) * dN;
          uu -= 0.5 * wt * wp * wp;
          vv += wt * wpd * wpd;
        }
      };
      double S0 = 0.0, Sb = 0.0;  // Σ m and the coefficient of gb in b over the points using u
      Eigen::Matrix<double, 5, 1> s1 = Eigen::Matrix<double, 5, 1>::Zero(), bl = s1;
      Eigen::Matrix<double, 5, 5> ml = Eigen::Matrix<double, 5, 5>::Zero();
      auto add_point = [&](double xi, double m, bool tip) {  // a mass m at x_e + ξh
        Eigen::Vector4d N, dN, gl;
        double uu, vv;
        shapes(xi, N, dN);
        partial(xi, gl, uu, vv);
        const double x = (e + xi) * h_, w = N.dot(a), wd = N.dot(ad);
        double u = u_before + uu, ud = ud_before - gl.dot(ad), udd_vp = -(vv_before + vv);
        Eigen::Matrix<double, 5, 1> ell, jy;
        ell << w, gl;
        if (kin_ == SecondOrder && !tip) {  // T ⊃ θ̇² m x u: M_θθ += 2mxu, b_θ += 2θ̇ m x u̇, b_e += θ̇² m x g
          M_(0, 0) += 2.0 * m * x * u;
          b_(0) += 2.0 * th_d * m * x * ud;
          Sb += th_d * th_d * m * x;
          bl.tail<4>() += (th_d * th_d * m * x) * gl;
        }
        const bool use_u = kin_ == Full || (kin_ == SecondOrder && tip);
        if (!use_u) {
          u = ud = udd_vp = 0.0;
          ell.tail<4>().setZero();
        }
        jy << x + u, N;
        // velocity-product acceleration in the link frame
        const double ax = -th_d * th_d * (x + u) - 2.0 * th_d * wd + udd_vp;
        const double ay = -th_d * th_d * w + 2.0 * th_d * ud;
        if (use_u) {
          S0 += m;
          Sb -= m * ax;
          s1 += m * ell;
        }
        ml.noalias() += m * (ell * ell.transpose() + jy * jy.transpose());
        bl += m * (ay * jy - ax * ell);
      };
      for (int g = 0; g < 5; ++g) add_point(gx_[g], rho_ * h_ * gw_[g], false);
      if (e == N_ - 1) add_point(1.0, Mp_, true);  // payload at the tip
      const int me = 1 + 2 * e;  // gb is zero beyond the DOFs of node e
      const auto gb = gb_.head(me);
      M_.topLeftCorner(me, me).noalias() += S0 * gb * gb.transpose();
      b_.head(me) += Sb * gb;
      for (int r = 0; r < 5; ++r) {
        if (idx[r] < 0) continue;
        M_.col(idx[r]).head(me) += s1(r) * gb;
        M_.row(idx[r]).head(me) += s1(r) * gb.transpose();
        b_(idx[r]) += bl(r);
        for (int c = 0; c < 5; ++c)
          if (idx[c] >= 0) M_(idx[r], idx[c]) += ml(r, c);
      }
      // advance the cumulative integrals over the whole element
      Eigen::Vector4d gl;
      double uu, vv;
      partial(1.0, gl, uu, vv);
      for (int k = 0; k < 4; ++k)
        if (idx[k + 1] >= 0) gb_(idx[k + 1]) += gl(k);
      u_before += uu;
      vv_before += vv;
      ud_before = -gb_.dot(qd);
    }
  }
  void dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double tau, Eigen::VectorXd& qdd) {
    assemble(q, qd);
    Eigen::VectorXd rhs = -b_ - K_ * q;
    if (kin_ == Full) rhs -= curvature_force(q);
    rhs(0) += tau;
    llt_.compute(M_);
    qdd = llt_.solve(rhs);
  }
  double kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    assemble(q, qd);
    return 0.5 * qd.dot(M_ * qd);
  }
  double potential_energy(const Eigen::VectorXd& q) const {
    double u4 = 0.0;
    if (kin_ == Full) curvature_force(q, &u4);
    return 0.5 * q.dot(K_ * q) + u4;
  }
  //! ∂U_4/∂q, U_4 = ½∫EI w''²w'² (and U_4 itself into *energy).
  Eigen::VectorXd curvature_force(const Eigen::VectorXd& q, double* energy = nullptr) const {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(nq_);
    double u = 0.0;
    for (int e = 0; e < N_; ++e) {
      Eigen::Vector4d a;
      for (int k = 0; k < 4; ++k) a(k) = dof(e, k) >= 0 ? q(dof(e, k)) : 0.0;
      for (int g = 0; g < 5; ++g) {
        const double xi = gx_[g], wt = gw_[g] * h_ * EI_;
        Eigen::Vector4d N, dN, ddN;
        shapes(xi, N, dN);
        ddN << (-6 + 12 * xi) / (h_ * h_), (-4 + 6 * xi) / h_, (6 - 12 * xi) / (h_ * h_), (-2 + 6 * xi) / h_;
        const double wp = dN.dot(a), wpp = ddN.dot(a);
        u += 0.5 * wt * wpp * wpp * wp * wp;
        const Eigen::Vector4d grad = wt * (wpp * wp * wp * ddN + wpp * wpp * wp * dN);
        for (int k = 0; k < 4; ++k)
          if (dof(e, k) >= 0) f(dof(e, k)) += grad(k);
      }
    }
    if (energy) *energy = u;
    return f;
  }
  const Eigen::MatrixXd& mass() const { return M_; }
  const Eigen::VectorXd& bias() const { return b_; }

 private:
  // global index of local DOF k (w_e, w_e', w_{e+1}, w_{e+1}') of element e; −1 for the clamped node 0
  int dof(int e, int k) const {
    const int node = e + (k >= 2 ? 1 : 0);
    return node == 0 ? -1 : 1 + 2 * (node - 1) + (k % 2);
  }
  void shapes(double xi, Eigen::Vector4d& N, Eigen::Vector4d& dN) const {
    const double x2 = xi * xi, x3 = x2 * xi, h = h_;
    N << 1 - 3 * x2 + 2 * x3, h * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, h * (-x2 + x3);
    dN << (-6 * xi + 6 * x2) / h, 1 - 4 * xi + 3 * x2, (6 * xi - 6 * x2) / h, -2 * xi + 3 * x2;
  }
  double l_, rho_, EI_, J0_, Mp_;
  int N_;
  double h_;
  int nq_;
  Kinematics kin_;
  Eigen::MatrixXd K_, M_;
  Eigen::VectorXd b_, gb_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  double gx_[5], gw_[5], px_[3], pw_[3];
};

// The De Luca-Panzer bang-bang: +0.6274 N m on [0, 1) s, −0.6274 on [1, 2), 0 after.
constexpr double kTorque = 0.6274;
double bang_bang(double t) { return t < 1.0 ? kTorque : (t < 2.0 ? -kTorque : 0.0); }

// Peak |y| of a uniformly sampled signal, refined by the parabola through the largest sample and its neighbours.
double peak_abs(const std::vector<double>& y) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < y.size(); ++i)
    if (std::abs(y[i]) > std::abs(y[k])) k = i;
  if (k == 0 || k + 1 == y.size()) return std::abs(y[k]);
  const double a = std::abs(y[k - 1]), b = std::abs(y[k]), c = std::abs(y[k + 1]);
  const double den = a - 2.0 * b + c;
  return den < 0.0 ? b - 0.125 * (a - c) * (a - c) / den : b;
}

struct ReferenceRun {
  std::vector<double> tip;  // w(ℓ) at every step
  double dt = 0.0;
  double energy_drift_after_input = 0.0;  // max |E − E(2 s)| / E(2 s) over the unforced part
};

ReferenceRun run_reference(HermiteBeamReference& ref, double duration, double dt) {
  const int nq = ref.dofs();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * nq), k1(2 * nq), k2(2 * nq), k3(2 * nq), k4(2 * nq), a(nq);
  auto f = [&](double t, const Eigen::VectorXd& s, Eigen::VectorXd& sd) {
    ref.dynamics(s.head(nq), s.tail(nq), bang_bang(t), a);
    sd << s.tail(nq), a;
  };
  ReferenceRun run;
  run.dt = dt;
  const long steps = std::lround(duration / dt);
  const long switch_off = std::lround(2.0 / dt);
  double e_off = 0.0;
  run.tip.push_back(0.0);
  for (long n = 0; n < steps; ++n) {
    // the torque switches at multiples of dt (1 s and 2 s are step boundaries), so RK4 never straddles a jump
    const double t = n * dt, tm = t + 0.5 * dt, eps = 1e-9 * dt;
    f(t + eps, x, k1);
    f(tm, x + 0.5 * dt * k1, k2);
    f(tm, x + 0.5 * dt * k2, k3);
    f(t + dt - eps, x + dt * k3, k4);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    run.tip.push_back(x(ref.tip_index()));
    if (n + 1 >= switch_off && (n + 1 - switch_off) % 200 == 0) {
      const double e = ref.kinetic_energy(x.head(nq), x.tail(nq)) + ref.potential_energy(x.head(nq));
      if (n + 1 == switch_off) e_off = e;
      run.energy_drift_after_input = std::max(run.energy_drift_after_input, std::abs(e - e_off) / e_off);
    }
  }
  return run;
}

// The library model under the same torque through flexlink::simulate (CVODE Adams, tight tolerances).
std::vector<double> library_tip(const ArmSpec& arm, double duration, double rate) {
  const MultilinkPlant plant(arm);
  Scenario s;
  s.name = "deluca_panzer_bang_bang";
  s.arm = arm;
  s.input.kind = InputKind::Function;
  s.input.function = [](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = bang_bang(t); };
  s.input.function_breakpoints = {1.0, 2.0};
  s.simulate.duration = duration;
  s.simulate.integrator = Integrator::CvodeAdams;
  s.simulate.rtol = 1e-10;
  s.simulate.atol = 1e-12;
  s.simulate.output_rate = rate;
  const SimulationResult r = simulate(plant, s);
  const Eigen::VectorXd phi_l = plant.integrals(0).phi_tip;
  std::vector<double> tip(r.table.column("t").size(), 0.0);
  for (int k = 0; k < plant.modes(0); ++k) {
    const auto& d = r.table.column("delta1_" + std::to_string(k + 1));
    for (std::size_t i = 0; i < tip.size(); ++i) tip[i] += phi_l(k) * d[i];
  }
  return tip;
}

}  // namespace

// The reference itself: linearised at rest its frequencies are the exact unconstrained ones of the
// De Luca-Panzer arm (4.052, 12.34, 22.87 Hz, the library's closed-form modes) to 3e-5 with the 20 elements
// of the check (the highest, ω_max ≈ 3.7e4 rad/s, sets the RK4 step there); its velocity forces
// are the Lagrangian ones of its own T = ½q̇ᵀM(q)q̇ (central differences, 1e-6) at a strongly bent state.
TEST(GeometricStiffening, HermiteReferenceIsConsistent) {
  const ArmSpec arm = test::deluca_panzer(3);
  const LinkSpec& L = arm.links[0];
  HermiteBeamReference ref(L.length, L.linear_density, L.flexural_rigidity, L.hub.inertia, arm.payload.mass, 20);
  const int nq = ref.dofs();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq), qd = q;
  ref.assemble(q, qd);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(ref.stiffness(), ref.mass());
  const MultilinkPlant lib(arm);
  for (int j = 0; j < 3; ++j) {
    const double w = std::sqrt(std::max(es.eigenvalues()(j + 1), 0.0));
    EXPECT_NEAR(w, lib.basis(0).omega(j), 3e-5 * lib.basis(0).omega(j)) << j;
    figure("reference_omega_" + std::to_string(j + 1), w);
  }
  EXPECT_LT(std::abs(es.eigenvalues()(0)), 1e-8);  // the rigid rotation
  figure("reference_omega_max", std::sqrt(es.eigenvalues()(nq - 1)));
  // a bent state: tip deflection ~ 0.1 m along the static shape, rates of order 1
  Rng rng(5);
  for (int i = 1; i < nq; i += 2) {
    const double x = (i + 1) / 2 * L.length / 20;
    q(i) = 0.1 * (x / L.length) * (x / L.length) * (3 - x / L.length) / 2;
    q(i + 1) = 0.1 * 3 * (x / L.length) * (2 - x / L.length) / (2 * L.length);
  }
  for (int i = 0; i < nq; ++i) qd(i) = (i == 0 ? 2.0 : 0.3) * rng();
  auto momentum = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& vv) {
    ref.assemble(qq, vv);
    return Eigen::VectorXd(ref.mass() * vv);
  };
  const double h = 1e-6;
  const Eigen::VectorXd Hdot_qd = (momentum(q + h * qd, qd) - momentum(q - h * qd, qd)) / (2 * h);
  Eigen::VectorXd dTdq(nq);
  for (int i = 0; i < nq; ++i) {
    Eigen::VectorXd a = q, b = q;
    a(i) += h;
    b(i) -= h;
    dTdq(i) = (ref.kinetic_energy(a, qd) - ref.kinetic_energy(b, qd)) / (2 * h);
  }
  ref.assemble(q, qd);
  const Eigen::VectorXd c_fd = Hdot_qd - dTdq;
  const double err = (ref.bias() - c_fd).cwiseAbs().maxCoeff() / c_fd.cwiseAbs().maxCoeff();
  EXPECT_LT(err, 1e-6);
  figure("reference_bias_vs_lagrangian", err);
}

// The check: De Luca-Panzer arm, rigid bang-bang ±0.6274 N m (1 s each, then free) for 3 s.
// Reference: 20 Hermite elements, geometrically nonlinear, RK4 at 6.25e-5 s (below its stability limit
// 2.8/ω_max, ω_max ≈ 3.7e4 rad/s; its energy drift once the input stops is < 1e-6), and the same reference
// with u ≡ 0, which must reproduce the library's small-deflection model (0.5 %: the comparison itself is
// sound). Library: 3, 4 and 5 unconstrained modes through flexlink::simulate (Adams, rtol 1e-10, 10 kHz
// output). Both carry the exact curvature's U_4 (a check of its modal implementation against elements, not of
// the physics: AgainstTheGeometricallyExactBeam is that). The peak tip deflection |w(ℓ)| (about 12 % of ℓ) of the
// stiffened model with 4 and 5 modes matches the reference's within 1 % and its whole history within 2 % of the
// peak (measured: 0.15 % and 0.03 % for the peak); 3 modes are not enough for the nonlinear terms (2.2 %, guarded at 3 %: the error
// falls monotonically with the modes, while the small-deflection model is converged at 3 modes). The
// small-deflection model's peak differs by more than 2 % (13-14 %) and its history by more than 30 % of
// the peak. (OneLinkPlant's fully linear (6.47), without the α̇²δᵀϱδ softening, lands at about 1 %: the
// small-deflection model keeps that second-order term but not the foreshortening of the same order.)
TEST(GeometricStiffening, DeLucaPanzerBangBangAgainstNonlinearReference) {
  const double duration = 3.0, dt = 6.25e-5, rate = 10000.0;
  const ArmSpec dp = test::deluca_panzer(4);
  const LinkSpec& L = dp.links[0];
  HermiteBeamReference ref(L.length, L.linear_density, L.flexural_rigidity, L.hub.inertia, dp.payload.mass, 20);
  HermiteBeamReference ref_lin(L.length, L.linear_density, L.flexural_rigidity, L.hub.inertia, dp.payload.mass, 20,
                               HermiteBeamReference::Linear);
  const ReferenceRun rr = run_reference(ref, duration, dt), rl = run_reference(ref_lin, duration, dt);
  const double peak_ref = peak_abs(rr.tip), peak_ref_lin = peak_abs(rl.tip);
  // history difference on the common 1 ms grid
  auto history_error = [&](const std::vector<double>& lib, const std::vector<double>& r) {
    double worst = 0.0;
    for (int k = 0; k <= static_cast<int>(duration * 1000.0); ++k)
      worst = std::max(worst, std::abs(lib[k * static_cast<int>(rate / 1000.0)] - r[k * static_cast<int>(1e-3 / dt + 0.5)]));
    return worst;
  };
  figure("peak_tip_reference_m", peak_ref);
  figure("peak_over_length", peak_ref / L.length);
  figure("peak_tip_reference_linear_kinematics_m", peak_ref_lin);
  figure("reference_energy_drift_after_input", rr.energy_drift_after_input);
  EXPECT_GT(peak_ref / L.length, 0.1);
  EXPECT_LT(rr.energy_drift_after_input, 1e-6);
  for (int modes : {3, 4, 5}) {
    ArmSpec arm = test::deluca_panzer(modes);
    const std::vector<double> tip_lin = library_tip(arm, duration, rate);
    arm.geometric_stiffening = true;
    const std::vector<double> tip_stiff = library_tip(arm, duration, rate);
    const double peak_lin = peak_abs(tip_lin), peak_stiff = peak_abs(tip_stiff);
    const double err_stiff = std::abs(peak_stiff - peak_ref) / peak_ref, err_lin = std::abs(peak_lin - peak_ref) / peak_ref;
    const double hist_stiff = history_error(tip_stiff, rr.tip) / peak_ref, hist_lin = history_error(tip_lin, rr.tip) / peak_ref;
    const double lin_vs_ref_lin = std::abs(peak_lin - peak_ref_lin) / peak_ref_lin;
    const std::string tag = "_" + std::to_string(modes) + "_modes";
    figure("peak_tip_stiffened_m" + tag, peak_stiff);
    figure("peak_tip_linear_m" + tag, peak_lin);
    figure("stiffened_vs_reference" + tag, err_stiff);
    figure("linear_vs_reference" + tag, err_lin);
    figure("history_stiffened_vs_reference" + tag, hist_stiff);
    figure("history_linear_vs_reference" + tag, hist_lin);
    figure("linear_vs_reference_linear_kinematics" + tag, lin_vs_ref_lin);
    EXPECT_LT(err_stiff, modes >= 4 ? 0.01 : 0.03) << modes;
    EXPECT_GT(err_lin, 0.02) << modes;
    EXPECT_LT(hist_stiff, modes >= 4 ? 0.02 : 0.05) << modes;
    EXPECT_GT(hist_lin, 0.3) << modes;
    EXPECT_LT(lin_vs_ref_lin, 0.005) << modes;
  }
  // for the record: OneLinkPlant's fully linear model (6.47) (make_plant of a one-link arm)
  {
    Scenario s;
    s.arm = dp;
    s.input.kind = InputKind::Function;
    s.input.function = [](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = bang_bang(t); };
    s.input.function_breakpoints = {1.0, 2.0};
    s.simulate.duration = duration;
    s.simulate.integrator = Integrator::CvodeAdams;
    s.simulate.rtol = 1e-10;
    s.simulate.atol = 1e-12;
    s.simulate.output_rate = rate;
    const SimulationResult r = simulate(s);
    const MultilinkPlant plant(dp);
    std::vector<double> tip(r.table.column("t").size(), 0.0);
    for (int k = 0; k < plant.modes(0); ++k) {
      const auto& d = r.table.column("delta1_" + std::to_string(k + 1));
      for (std::size_t i = 0; i < tip.size(); ++i) tip[i] += plant.integrals(0).phi_tip(k) * d[i];
    }
    figure("peak_tip_onelink_linear_m", peak_abs(tip));
    figure("onelink_linear_vs_reference", std::abs(peak_abs(tip) - peak_ref) / peak_ref);
  }
}

// ---- against the geometrically exact beam (issue #15) -----------------------------------------------------------

namespace {

// The library's w(ℓ) (the tip normal to the hub frame: the constrained basis is clamped there) under the
// bang-bang × scale, at 1 kHz: make_plant's model (OneLinkPlant, small deflection) or MultilinkPlant stiffened.
std::vector<double> model_tip(int modes, bool stiffening, double scale, double duration) {
  ArmSpec arm = test::deluca_panzer(modes, BasisKind::Constrained);
  arm.geometric_stiffening = stiffening;
  const std::unique_ptr<Plant> plant = stiffening ? std::make_unique<MultilinkPlant>(arm) : make_plant(arm);
  Scenario s;
  s.arm = arm;
  s.input.kind = InputKind::Function;
  s.input.function = [scale](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = scale * bang_bang(t); };
  s.input.function_breakpoints = {1.0, 2.0};
  s.simulate.duration = duration;
  s.simulate.rtol = 1e-9;
  s.simulate.atol = 1e-12;
  s.simulate.output_rate = 1000.0;
  const SimulationResult r = simulate(*plant, s);
  const MultilinkPlant shapes(test::deluca_panzer(modes, BasisKind::Constrained));
  std::vector<double> tip(r.table.column("t").size(), 0.0);
  for (int k = 0; k < modes; ++k) {
    const auto& d = r.table.column("delta1_" + std::to_string(k + 1));
    for (std::size_t i = 0; i < tip.size(); ++i) tip[i] += shapes.integrals(0).phi_tip(k) * d[i];
  }
  return tip;
}

double max_error(const std::vector<double>& a, const std::vector<double>& b, std::size_t from, std::size_t to) {
  double e = 0.0;
  for (std::size_t i = from; i < to && i < a.size() && i < b.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

double max_abs(const std::vector<double>& a, std::size_t from, std::size_t to) {
  double e = 0.0;
  for (std::size_t i = from; i < to && i < a.size(); ++i) e = std::max(e, std::abs(a[i]));
  return e;
}

}  // namespace

// The De Luca-Panzer arm (constrained basis) under the rigid bang-bang ±0.6274 N m against the geometrically exact
// beam of tests/reference/geometrically-exact (Exudyn ANCF, 64 elements; its own accuracy 2.4e-4 of the peak from
// the mesh, 1.1 % against a Reissner beam). Max |w_tip − w_ref| over 3 s / the reference's peak, 10 modes (6 leave
// 0.6 %, the linear regime's modal truncation): stiffened ≤ 1 % at full torque (measured 0.22 %) and ≤ 0.1 % at
// 1/10 (0.077 %), where the small-deflection model is 4.8 % and 0.12 %. The nonlinear correction at 1/10 torque,
// w(0.1) − 10 w(0.01) (the linear part cancels; its own cubic part is 1 % of it), within 20 % of the reference's in
// every 0.25 s window up to 1 s (measured ≤ 0.4 %; before the exact curvature's U_4 it was 4.5-5.7 times too large).
TEST(GeometricStiffening, AgainstTheGeometricallyExactBeam) {
  const int modes = 10;
  const std::vector<double> ref_full = test::exact_beam_tip("bang_bang_full.csv"), ref_tenth = test::exact_beam_tip("bang_bang_tenth.csv"),
                            ref_hundredth = test::exact_beam_tip("bang_bang_hundredth.csv");
  ASSERT_EQ(ref_full.size(), 3001u);
  const std::size_t n = 3001;
  const double peak_full = max_abs(ref_full, 0, n), peak_tenth = max_abs(ref_tenth, 0, n);
  EXPECT_NEAR(peak_full, 0.08479, 5e-5);  // the data read right (its README: 84.82 mm, between the 1 ms samples)
  const double stiff_full = max_error(model_tip(modes, true, 1.0, 3.0), ref_full, 0, n) / peak_full;
  const double lin_full = max_error(model_tip(modes, false, 1.0, 3.0), ref_full, 0, n) / peak_full;
  const std::vector<double> tenth = model_tip(modes, true, 0.1, 3.0);
  const double stiff_tenth = max_error(tenth, ref_tenth, 0, n) / peak_tenth;
  const double lin_tenth = max_error(model_tip(modes, false, 0.1, 3.0), ref_tenth, 0, n) / peak_tenth;
  figure("exact_beam_full_stiffened", stiff_full);
  figure("exact_beam_full_small_deflection", lin_full);
  figure("exact_beam_tenth_stiffened", stiff_tenth);
  figure("exact_beam_tenth_small_deflection", lin_tenth);
  EXPECT_LT(stiff_full, 0.01);
  EXPECT_LT(stiff_tenth, 0.001);
  EXPECT_LT(stiff_full, lin_full);    // more accurate than the small-deflection model at every level
  EXPECT_LT(stiff_tenth, lin_tenth);
  EXPECT_GT(lin_full, 0.04);          // the small-deflection model's 4.8 % is what the stiffening removes
  // the nonlinear correction at 1/10 torque, window by window
  const std::vector<double> hundredth = model_tip(modes, true, 0.01, 1.0);
  std::vector<double> corr_model(1001), corr_ref(1001);
  for (std::size_t i = 0; i <= 1000; ++i) {
    corr_model[i] = tenth[i] - 10.0 * hundredth[i];
    corr_ref[i] = ref_tenth[i] - 10.0 * ref_hundredth[i];
  }
  for (int k = 0; k < 4; ++k) {
    const std::size_t from = 250 * k, to = 250 * (k + 1);
    const double ratio = max_error(corr_model, corr_ref, from, to) / max_abs(corr_ref, from, to);
    figure("exact_beam_correction_window_" + std::to_string(k), ratio);
    EXPECT_LT(ratio, 0.2) << "window " << k;
  }
}
