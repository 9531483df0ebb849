// Linearisation about an equilibrium (6.99)-(6.102) with the static deflection (6.86), the analytic gravity
// Jacobian ∂g/∂q, controllability, and the arm frequencies with gravity stiffness (issue #4).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "support/paths.hpp"
#include "flexlink/dynamics/linear_link.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/tables.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {

using test::make_link;
using test::three_link;

// test::two_link (vertical, as test_multilink's) with 2 % damping in every mode.
ArmSpec two_link(BasisKind kind = BasisKind::Unconstrained, int modes = 2) { return test::two_link(kind, modes, 0.02); }

ArmSpec with(ArmSpec a, bool stiffening, InertiaApproximation approx = InertiaApproximation::Exact) {
  a.geometric_stiffening = stiffening;
  a.inertia_approximation = approx;
  return a;
}

Scenario scenario(const char* name) {
  return load_scenario(test::source_dir() + "/data/scenarios/" + name);
}

struct Rng {
  std::mt19937 gen;
  std::uniform_real_distribution<double> u{-1.0, 1.0};
  explicit Rng(unsigned seed) : gen(seed) {}
  double operator()() { return u(gen); }
};

Eigen::VectorXd random_q(const Plant& p, Rng& rng, double deflection) {
  Eigen::VectorXd q(p.dofs());
  for (int i = 0; i < p.joints(); ++i) q(i) = M_PI * rng();
  for (int k = p.joints(); k < p.dofs(); ++k) q(k) = deflection * rng();
  return q;
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

void figure(const std::string& name, double value) {
  std::printf("  [figure] %s = %.4g\n", name.c_str(), value);
  ::testing::Test::RecordProperty(name, std::to_string(value));
}

// Central differences of gravity_vector (test level only), step h per coordinate.
Eigen::MatrixXd gravity_differences(const Plant& p, const Eigen::VectorXd& q, double h) {
  const int nq = p.dofs();
  Eigen::MatrixXd G(nq, nq);
  Eigen::VectorXd gp(nq), gm(nq), x = q;
  for (int k = 0; k < nq; ++k) {
    x(k) = q(k) + h;
    p.gravity_vector(x, gp);
    x(k) = q(k) - h;
    p.gravity_vector(x, gm);
    x(k) = q(k);
    G.col(k) = (gp - gm) / (2.0 * h);
  }
  return G;
}

// ẋ = f(x, u) of the plant: (q̇, q̈).
Eigen::VectorXd state_rate(const Plant& p, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  const int nq = p.dofs();
  Eigen::VectorXd f(2 * nq), qdd(nq);
  p.forward_dynamics(x.head(nq), x.tail(nq), u, qdd);
  f << x.tail(nq), qdd;
  return f;
}

}  // namespace

// ∂g/∂q analytic = central differences of g (step 1e-6) to 1e-6 relative (to max |∂g/∂q|), symmetric to 1e-12, at
// 20 random configurations of a vertical 2-link arm (unconstrained and constrained), a 3-link mixed-basis arm
// under tilted gravity, RALF and the vertical_two_link scenario's arm, each exact, with geometric stiffening and
// with the Property 6.4 approximation (a); the one-link closed form (OneLinkPlant) likewise and equal to the
// MultilinkPlant's (1e-12).
TEST(Linearize, GravityJacobianMatchesDifferences) {
  std::vector<std::pair<std::string, ArmSpec>> arms = {{"two_link_unconstrained", two_link()},
                                                       {"two_link_constrained", two_link(BasisKind::Constrained)},
                                                       {"three_link_mixed", three_link()},
                                                       {"ralf", scenario("ralf_rocco_book.yaml").arm},
                                                       {"vertical_two_link", scenario("vertical_two_link.yaml").arm}};
  double worst = 0.0, worst_sym = 0.0;
  for (const auto& [name, base] : arms)
    for (int variant = 0; variant < 3; ++variant) {
      const ArmSpec a = variant == 0   ? base
                        : variant == 1 ? with(base, true)
                                       : with(base, false, InertiaApproximation::Undeformed);
      const MultilinkPlant p(a);
      Rng rng(11 + variant);
      // deflections of ~5 % of the length at the tip (δ is in the bases' own units: scale by the tip shape)
      double tip = 0.0;
      for (int i = 0; i < p.joints(); ++i)
        tip = std::max({tip, p.integrals(i).phi_tip.cwiseAbs().maxCoeff(),
                        a.links[i].length * p.integrals(i).phi_tip_slope.cwiseAbs().maxCoeff()});
      for (int trial = 0; trial < 20; ++trial) {
        const Eigen::VectorXd q = random_q(p, rng, 0.05 * a.links[0].length / tip);
        Eigen::MatrixXd G(p.dofs(), p.dofs());
        p.gravity_jacobian(q, G);
        const Eigen::MatrixXd Gfd = gravity_differences(p, q, 1e-6);
        const double e = rel(G, Gfd), s = rel(G.transpose(), G);
        worst = std::max(worst, e);
        worst_sym = std::max(worst_sym, s);
        EXPECT_LT(e, 1e-6) << name << " variant " << variant;
        EXPECT_LT(s, 1e-12) << name << " variant " << variant;
        EXPECT_LT(rel(gravity_jacobian(p, q), G), 1e-15) << name;  // the free function dispatches to it
      }
    }
  figure("gravity_jacobian_vs_differences", worst);
  figure("gravity_jacobian_asymmetry", worst_sym);

  for (BasisKind kind : {BasisKind::Unconstrained, BasisKind::Constrained, BasisKind::PinnedFree}) {
    ArmSpec arm = test::deluca_panzer(3, kind);
    arm.gravity = {1.5, -9.81};
    const OneLinkPlant one(arm);
    const MultilinkPlant multi(arm);
    Rng rng(5);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = random_q(one, rng, 0.05);
      const Eigen::MatrixXd G = gravity_jacobian(one, q);
      EXPECT_LT(rel(G, gravity_differences(one, q, 1e-6)), 1e-6) << to_string(kind);
      EXPECT_LT(rel(G, gravity_jacobian(multi, q)), 1e-12) << to_string(kind);
    }
  }
}

// One link, no gravity: A of the linearisation (MultilinkPlant and OneLinkPlant) is the state matrix of the
// linear model (6.47) (unconstrained modes) and (6.52) (constrained), [0 I; −M⁻¹K −M⁻¹D] from the closed forms
// of linear_link.hpp, with modal damping and joint viscous friction, to 1e-10 per block (relative to the
// block's largest entry); B = [0; M⁻¹e_1] likewise; and the (6.100)-(6.102) momentum form is the same system,
// A_p T = T A with T = diag(I, H) (1e-12), with B_p = [0; Bᵀ].
TEST(Linearize, OneLinkEqualsLinearModelStateMatrix) {
  for (bool clamped : {false, true}) {
    const BasisKind kind = clamped ? BasisKind::Constrained : BasisKind::Unconstrained;
    ArmSpec arm = test::deluca_panzer(4, kind, 0.01);
    arm.joints[0].friction.viscous = 0.02;
    const LinearLinkModel lm = linear_link_model(BeamModes(test::deluca_panzer_beam(clamped), 4), arm.links[0].modes.damping_ratio, 0.02);
    const int nq = 5;
    const Eigen::MatrixXd Minv = lm.M.inverse();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * nq, 2 * nq), B = Eigen::MatrixXd::Zero(2 * nq, 1);
    A.topRightCorner(nq, nq).setIdentity();
    A.bottomLeftCorner(nq, nq) = -Minv * lm.K;
    A.bottomRightCorner(nq, nq) = -Minv * lm.D;
    B.bottomRows(nq) = Minv * lm.B;
    const MultilinkPlant multi(arm);
    const OneLinkPlant one(arm);
    for (const Plant* p : {static_cast<const Plant*>(&multi), static_cast<const Plant*>(&one)}) {
      const Linearization L = linearize(*p, Eigen::VectorXd::Zero(nq));
      const double e_k = rel(L.A.bottomLeftCorner(nq, nq), A.bottomLeftCorner(nq, nq));
      const double e_d = rel(L.A.bottomRightCorner(nq, nq), A.bottomRightCorner(nq, nq));
      EXPECT_LT(e_k, 1e-10) << "clamped " << clamped;
      EXPECT_LT(e_d, 1e-10) << "clamped " << clamped;
      EXPECT_EQ(L.A.topRightCorner(nq, nq), Eigen::MatrixXd::Identity(nq, nq));
      EXPECT_EQ(L.A.topLeftCorner(nq, nq).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_LT(rel(L.B, B), 1e-10) << "clamped " << clamped;
      EXPECT_NEAR(L.u_d(0), 0.0, 1e-15);
      figure(std::string(clamped ? "constrained" : "unconstrained") + "_A_vs_closed_form", std::max(e_k, e_d));
      Eigen::MatrixXd T = Eigen::MatrixXd::Identity(2 * nq, 2 * nq);
      T.bottomRightCorner(nq, nq) = L.H;
      EXPECT_LT(rel(L.A_momentum * T, T * L.A), 1e-12);
      EXPECT_LT(rel(L.B_momentum, T * L.B), 1e-12);
    }
  }
}

// The vertical two-link arm under gravity at θ_d = (0.8, −0.4) with its static deflection: q_d is an
// equilibrium (|q̈(q_d, 0, u_d)| < 1e-9 of g's scale), and A·v, B·e_j equal central differences of
// forward_dynamics about (q_d, 0, u_d) to 1e-6 relative for random directions v (exact and with geometric
// stiffening); likewise the three-link mixed arm (pinned-free link: the equilibrium has B_δ u_d ≠ 0).
TEST(Linearize, MatchesForwardDynamicsDifferences) {
  const Scenario s = scenario("vertical_two_link.yaml");
  std::vector<std::pair<std::string, ArmSpec>> arms = {
      {"vertical_two_link", s.arm}, {"vertical_two_link_stiffening", with(s.arm, true)}, {"three_link_mixed", three_link()}};
  double worst = 0.0;
  for (const auto& [name, arm] : arms) {
    const MultilinkPlant p(arm);
    const int n = p.joints(), nq = p.dofs();
    Eigen::VectorXd theta(n);
    if (n == 2) theta << 0.8, -0.4;
    else theta << 0.7, -0.5, 0.4;
    const Eigen::VectorXd q_d = static_equilibrium(p, theta);
    EXPECT_GT(q_d.tail(nq - n).norm(), 1e-6) << name;  // gravity deflects the links
    const Linearization L = linearize(p, q_d);
    Eigen::VectorXd x_d = Eigen::VectorXd::Zero(2 * nq);
    x_d.head(nq) = q_d;
    const Eigen::VectorXd f0 = state_rate(p, x_d, L.u_d);
    EXPECT_LT(f0.norm(), 1e-9 * (1.0 + L.K.cwiseAbs().maxCoeff())) << name;
    // directions scaled like the state: θ ~ 0.1 rad, δ ~ the static deflection, rates ~ 1 /s of those
    Eigen::VectorXd scale(2 * nq);
    for (int k = 0; k < nq; ++k) scale(k) = k < n ? 0.1 : std::max(std::abs(q_d(k)), 1e-3 * q_d.tail(nq - n).norm());
    scale.tail(nq) = scale.head(nq);
    Rng rng(7);
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::VectorXd v(2 * nq);
      for (int k = 0; k < 2 * nq; ++k) v(k) = scale(k) * rng();
      const double eps = 1e-4;
      const Eigen::VectorXd fd = (state_rate(p, x_d + eps * v, L.u_d) - state_rate(p, x_d - eps * v, L.u_d)) / (2.0 * eps);
      const double e = (L.A * v - fd).norm() / fd.norm();
      worst = std::max(worst, e);
      EXPECT_LT(e, 1e-6) << name;
    }
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd up = L.u_d, um = L.u_d;
      up(j) += 1e-3;
      um(j) -= 1e-3;
      const Eigen::VectorXd fd = (state_rate(p, x_d, up) - state_rate(p, x_d, um)) / 2e-3;
      EXPECT_LT((L.B.col(j) - fd).norm(), 1e-6 * fd.norm()) << name;
    }
  }
  figure("A_vs_forward_dynamics_differences", worst);
}

// Controllability (6.103): PBH test on the linearisations of RALF (pinned-pinned, at its contact configuration)
// and the vertical two-link arm (at its set point), both at the static deflection under gravity: for every
// eigenvalue λ of A the left eigenvector w (wᴴA = λwᴴ) has |wᴴB| > 1e-6 |w||B| — no mode the torques cannot reach.
// (The rank of [A − λI, B] by SVD is scale-bound here: A's entries span ω² ≈ 1e6 against B's 1/J ≈ 1e-3.)
TEST(Linearize, ControllableRalfAndVerticalTwoLink) {
  for (const char* file : {"ralf_rocco_book.yaml", "vertical_two_link.yaml"}) {
    const Scenario s = scenario(file);
    const auto plant = make_plant(s.arm);
    const int n = plant->joints(), nq = plant->dofs();
    Eigen::VectorXd theta(n);
    for (int j = 0; j < n; ++j) theta(j) = s.controller.setpoint.at(j);
    const Linearization L = linearize(*plant, static_equilibrium(*plant, theta));
    const Eigen::EigenSolver<Eigen::MatrixXd> left(L.A.transpose());
    const Eigen::MatrixXcd B = L.B.cast<std::complex<double>>();
    double worst = 1e300;
    for (int k = 0; k < 2 * nq; ++k) {
      const Eigen::VectorXcd w = left.eigenvectors().col(k);
      worst = std::min(worst, (w.adjoint() * B).norm() / (w.norm() * L.B.norm()));
    }
    EXPECT_GT(worst, 1e-6) << file;
    figure(std::string("pbh_min_modal_input_") + file, worst);
  }
}

// A stiff one-link arm (EI × 1e6) hanging under gravity (θ = −π/2) with its joint free: A's slowest pair is ±iω_p
// with the compound-pendulum ω_p² = g(∫ρx + M_pℓ)/(J_0 + ∫ρx² + M_pℓ² + J_p) to 1e-6; standing up (θ = π/2) that
// eigenvalue is real, +ω_p (it falls); horizontal (held by u_d) it is ≈ 0 (< 0.01 ω_p: the sag's lever). The same ω_p is the first row of the
// free-joint arm frequency table. At the nominal EI the pendulum frequency shifts down by the coupling with the
// flexible modes (reported). With geometric stiffening the hanging link's first clamped frequency rises (tension)
// and the standing one's falls (compression) relative to the horizontal arm.
TEST(Linearize, PendulumLimit) {
  ArmSpec arm = test::deluca_panzer(2);
  arm.gravity = {0.0, -9.81};
  arm.payload.inertia = 1e-4;
  const LinkSpec& l = arm.links[0];
  const double F = l.linear_density * l.length * l.length / 2.0 + arm.payload.mass * l.length;
  const double J = l.hub.inertia + l.linear_density * std::pow(l.length, 3) / 3.0 + arm.payload.mass * l.length * l.length +
                   arm.payload.inertia;
  const double wp = std::sqrt(9.81 * F / J);
  for (double ei_scale : {1e6, 1.0}) {
    ArmSpec a = arm;
    a.links[0].flexural_rigidity *= ei_scale;
    const OneLinkPlant plant(a);
    Eigen::VectorXd th(1);
    th << -M_PI / 2;
    const Linearization hang = linearize(plant, static_equilibrium(plant, th));
    const Eigen::VectorXcd ev = hang.A.eigenvalues();
    double slowest = 1e300;
    for (int k = 0; k < ev.size(); ++k) slowest = std::min(slowest, std::abs(ev(k)));
    if (ei_scale > 1.0) {
      EXPECT_NEAR(slowest / wp, 1.0, 1e-6);
      figure("pendulum_relative_error_stiff", slowest / wp - 1.0);
      for (int k = 0; k < ev.size(); ++k)
        if (std::abs(ev(k)) < 2.0 * wp) {
          EXPECT_LT(std::abs(ev(k).real()), 1e-6 * wp);  // undamped: ±iω_p (rounding of the stiff A's QR)
        }
      th << M_PI / 2;
      const Linearization up = linearize(plant, static_equilibrium(plant, th));
      EXPECT_NEAR(up.A.eigenvalues().real().maxCoeff() / wp, 1.0, 1e-6);
      th << 0.0;
      const Linearization flat = linearize(plant, static_equilibrium(plant, th));
      EXPECT_LT(flat.A.eigenvalues().cwiseAbs().minCoeff(), 1e-2 * wp);  // only the sag's tiny lever
      EXPECT_NEAR(flat.u_d(0), 9.81 * F, 1e-9 * 9.81 * F);  // the holding torque
      Eigen::VectorXd q0 = Eigen::VectorXd::Zero(plant.dofs());
      q0(0) = -M_PI / 2;
      const CsvTable t = arm_frequency_table(plant, q0, false);
      ASSERT_EQ(t.columns[1].size(), static_cast<std::size_t>(plant.dofs()));
      EXPECT_NEAR(t.columns[1][0] / wp, 1.0, 1e-6);
    } else {
      figure("pendulum_frequency_shift_nominal_EI", slowest / wp - 1.0);
    }
  }
  ArmSpec a = arm;
  a.geometric_stiffening = true;
  const MultilinkPlant p(a);
  double f[3];
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd th(1);
    th << (k - 1) * M_PI / 2;  // hanging, horizontal, standing
    f[k] = std::sqrt(natural_frequencies_squared(p, static_equilibrium(p, th), true)(0));
  }
  EXPECT_GT(f[0], f[1] * (1.0 + 1e-4));
  EXPECT_LT(f[2], f[1] * (1.0 - 1e-4));
  figure("stiffening_hanging_over_horizontal_omega1", f[0] / f[1]);
  figure("stiffening_standing_over_horizontal_omega1", f[2] / f[1]);
}

// The arm frequency table under gravity (what `flexmodes --arm` prints for vertical_two_link): with the joints
// free its dofs rows are the ω of the undamped A at the static deflection, ±iω (1e-8); clamped, the δδ problem's;
// without gravity the table is unchanged (the n rigid-body zeros left out).
TEST(Linearize, ArmFrequencyTableWithGravity) {
  const Scenario s = scenario("vertical_two_link.yaml");
  const auto plant = make_plant(s.arm);
  const int n = plant->joints(), nq = plant->dofs();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  const CsvTable free = arm_frequency_table(*plant, q, false);
  ASSERT_EQ(free.columns[1].size(), static_cast<std::size_t>(nq));
  Linearization L = linearize(*plant, static_equilibrium(*plant, q.head(n)));
  Eigen::MatrixXd A0 = L.A;
  A0.bottomRightCorner(nq, nq).setZero();  // undamped
  Eigen::VectorXd w = A0.eigenvalues().imag().cwiseAbs();
  std::sort(w.data(), w.data() + w.size());
  for (int i = 0; i < nq; ++i) EXPECT_NEAR(free.columns[1][i] / w(2 * i), 1.0, 1e-8) << "mode " << i + 1;
  const CsvTable clamped = arm_frequency_table(*plant, q, true);
  EXPECT_EQ(clamped.columns[1].size(), static_cast<std::size_t>(nq - n));
  Scenario flat = s;
  flat.arm.gravity = {0.0, 0.0};
  const auto p0 = make_plant(flat.arm);
  const CsvTable free0 = arm_frequency_table(*p0, q, false);
  ASSERT_EQ(free0.columns[1].size(), static_cast<std::size_t>(nq - n));
  figure("vertical_two_link_pendulum_1_rad_s", free.columns[1][0]);
  figure("vertical_two_link_pendulum_2_rad_s", free.columns[1][1]);
  figure("vertical_two_link_flexible_1_rad_s_gravity", free.columns[1][n]);
  figure("vertical_two_link_flexible_1_rad_s_no_gravity", free0.columns[1][0]);
}

// q_d off the static deflection is an InputError pointing at static_equilibrium().
TEST(Linearize, NotAnEquilibriumIsInputError) {
  const MultilinkPlant p(two_link());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(p.dofs());
  q(0) = 0.3;
  try {
    linearize(p, q);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("static_equilibrium"), std::string::npos) << e.what();
  }
}
