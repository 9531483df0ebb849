// The planar n-link flexible arm (6.55)-(6.78): Properties 6.1-6.2, numerical Lagrangian, energy, the
// one-link and rigid two-link limits, Theorem 6.1, singular H, no allocation in forward dynamics, the O(n)
// recursion against the dense path.
//
// This target also compiles src/dynamics/multilink*.cpp itself with EIGEN_RUNTIME_NO_MALLOC and assertions on
// (tests/CMakeLists.txt), so that Eigen::internal::set_is_malloc_allowed(false) really checks it.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/modes/make_basis.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"

using namespace flexlink;

namespace {

using test::make_link;
using test::three_link;
using test::two_link;  // the vertical two-link arm

// n identical links with m modes each (the 6 × 3 arm of the timing figure).
ArmSpec chain(int links, int modes) {
  ArmSpec arm;
  for (int i = 0; i < links; ++i) arm.links.push_back(make_link(0.3, 1.0, 10.0, 0.2, 0.003, BasisKind::Unconstrained, modes));
  arm.joints.resize(links);
  arm.payload.mass = 0.1;
  arm.gravity = {0.0, -9.81};
  return arm;
}

struct Rng {
  std::mt19937 gen;
  std::uniform_real_distribution<double> u{-1.0, 1.0};
  explicit Rng(unsigned seed) : gen(seed) {}
  double operator()() { return u(gen); }
};

// θ in ±π, δ in ±deflection (scaled per mode so the tip moves a few cm at most).
Eigen::VectorXd random_q(const MultilinkPlant& p, Rng& rng, double deflection = 0.02) {
  Eigen::VectorXd q(p.dofs());
  for (int i = 0; i < p.joints(); ++i) q(i) = M_PI * rng();
  for (int k = p.joints(); k < p.dofs(); ++k) q(k) = deflection * rng();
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

// Prints a measured figure next to the test's output (and records it in the XML report).
void figure(const std::string& name, double value) {
  std::printf("  [figure] %s = %.3g\n", name.c_str(), value);
  ::testing::Test::RecordProperty(name, std::to_string(value));
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// q and q̇ of every row of a simulation table.
void state_at(const CsvTable& t, const MultilinkPlant& p, std::size_t row, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  const int n = p.joints();
  q.resize(p.dofs());
  qd.resize(p.dofs());
  for (int j = 0; j < n; ++j) {
    q(j) = t.column("theta" + std::to_string(j + 1))[row];
    qd(j) = t.column("dtheta" + std::to_string(j + 1))[row];
  }
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < p.modes(i); ++k) {
      const std::string s = std::to_string(i + 1) + "_" + std::to_string(k + 1);
      q(p.offset(i) + k) = t.column("delta" + s)[row];
      qd(p.offset(i) + k) = t.column("ddelta" + s)[row];
    }
}

}  // namespace

// ---- Property: H symmetric positive definite ------------------------------------------------------------

// 1000 random configurations each of a 2-link arm with unconstrained and with constrained bases and of a
// 3-link arm (mixed bases): H symmetric to 1e-13 relative, λ_min(H) > 1e-6 λ_max(H).
TEST(Multilink, InertiaSymmetricPositiveDefinite) {
  Rng rng(20240601);
  const MultilinkPlant arms[] = {MultilinkPlant(two_link(BasisKind::Unconstrained)),
                                 MultilinkPlant(two_link(BasisKind::Constrained)), MultilinkPlant(three_link())};
  for (const MultilinkPlant& p : arms) {
    double worst_asym = 0.0, worst_ratio = 1.0;
    for (int trial = 0; trial < 1000; ++trial) {
      const Eigen::MatrixXd H = H_of(p, random_q(p, rng));
      worst_asym = std::max(worst_asym, rel(H, H.transpose()));
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
      worst_ratio = std::min(worst_ratio, es.eigenvalues()(0) / es.eigenvalues()(p.dofs() - 1));
    }
    EXPECT_LT(worst_asym, 1e-13) << p.dofs();
    EXPECT_GT(worst_ratio, 1e-6) << p.dofs();
    figure("asymmetry_nq" + std::to_string(p.dofs()), worst_asym);
    figure("min_eig_ratio_nq" + std::to_string(p.dofs()), worst_ratio);
  }
}

// ½q̇ᵀHq̇ equals the kinetic energy computed from the point velocities (6.62)-(6.65) to 1e-13 relative, and
// the point Jacobian times q̇ equals point_velocity (1e-13) and a central difference of point_position (1e-8).
TEST(Multilink, KineticEnergyAndJacobianConsistent) {
  Rng rng(7);
  const MultilinkPlant p(three_link());
  Eigen::MatrixXd J(2, p.dofs());
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng);
    const double T = p.kinetic_energy(q, qd);
    EXPECT_NEAR(0.5 * qd.dot(H_of(p, q) * qd), T, 1e-13 * T);
    for (int link = 0; link < 3; ++link) {
      const double x = 0.5 * (1.0 + rng()) * p.basis(link).length();
      p.point_jacobian(link, x, q, J);
      const Eigen::Vector2d v = p.point_velocity(link, x, q, qd);
      EXPECT_LT((J * qd - v).norm(), 1e-13 * (1.0 + v.norm()));
      const double h = 1e-6;
      const Eigen::Vector2d fd = (p.point_position(link, x, q + h * qd) - p.point_position(link, x, q - h * qd)) / (2 * h);
      EXPECT_LT((fd - v).norm(), 1e-8 * (1.0 + v.norm()));
    }
  }
}

// tip_normal_acceleration equals the central difference of the tip velocity along a trajectory through
// (q, q̇, q̈) (h = 1e-5, q̈ random of order 1: the identity is kinematic), projected on the tip normal
// R(α_i)(−w', 1)ᵀ/√(1 + w'²), to 1e-7 relative (the difference's own error is ~1e-9).
TEST(Multilink, TipNormalAccelerationMatchesDifferences) {
  Rng rng(8);
  const MultilinkPlant p(three_link());
  Eigen::VectorXd alpha(3);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng), qdd = random_qd(p, rng);
    p.frame_angles(q, alpha);
    const double h = 1e-5;
    for (int link = 0; link < 3; ++link) {
      const double l = p.basis(link).length();
      const Eigen::Vector2d acc = (p.point_velocity(link, l, q + h * qd + 0.5 * h * h * qdd, qd + h * qdd) -
                                   p.point_velocity(link, l, q - h * qd + 0.5 * h * h * qdd, qd - h * qdd)) / (2 * h);
      const double slope = p.basis(link).shape(l, 1).dot(q.segment(p.offset(link), p.modes(link)));
      const double c = std::cos(alpha(link)), s = std::sin(alpha(link));
      const Eigen::Vector2d normal = Eigen::Vector2d(-c * slope - s, -s * slope + c) / std::sqrt(1.0 + slope * slope);
      const double a = p.tip_normal_acceleration(link, q, qd, qdd);
      EXPECT_NEAR(a, acc.dot(normal), 1e-7 * (1.0 + acc.norm())) << link;
      worst = std::max(worst, std::abs(a - acc.dot(normal)) / (1.0 + acc.norm()));
    }
  }
  figure("tip_acceleration_vs_fd", worst);
}

// ---- Property 6.2 and (6.78) ------------------------------------------------------------------------------

// ∂H/∂q_k equals a central difference of H (h = 1e-6) to 1e-7 relative; Ḣ − 2C (Ḣ = Σ q̇_k ∂H/∂q_k) is
// skew-symmetric to 1e-10 (relative to |Ḣ|); c = Cq̇ to 1e-10 relative — 200 random states per arm.
TEST(Multilink, ChristoffelFactorisation) {
  Rng rng(42);
  const MultilinkPlant arms[] = {MultilinkPlant(two_link(BasisKind::Unconstrained)),
                                 MultilinkPlant(two_link(BasisKind::Constrained)), MultilinkPlant(three_link())};
  for (const MultilinkPlant& p : arms) {
    const int nq = p.dofs();
    Eigen::MatrixXd dH(nq, nq), Hdot(nq, nq), C(nq, nq);
    Eigen::VectorXd c(nq);
    double worst_fd = 0.0, worst_skew = 0.0, worst_c = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng);
      Hdot.setZero();
      for (int k = 0; k < nq; ++k) {
        p.inertia_derivative(q, k, dH);
        Hdot += qd(k) * dH;
        if (trial < 20) {
          Eigen::VectorXd a = q, b = q;
          a(k) += 1e-6;
          b(k) -= 1e-6;
          const Eigen::MatrixXd fd = (H_of(p, a) - H_of(p, b)) / 2e-6;
          worst_fd = std::max(worst_fd, (fd - dH).cwiseAbs().maxCoeff() / H_of(p, q).cwiseAbs().maxCoeff());
        }
      }
      p.coriolis_matrix(q, qd, C);
      const Eigen::MatrixXd N = Hdot - 2.0 * C;
      worst_skew = std::max(worst_skew, (N + N.transpose()).cwiseAbs().maxCoeff() / Hdot.cwiseAbs().maxCoeff());
      p.coriolis_vector(q, qd, c);
      worst_c = std::max(worst_c, (C * qd - c).cwiseAbs().maxCoeff() / c.cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_fd, 1e-7) << nq;
    EXPECT_LT(worst_skew, 1e-10) << nq;
    EXPECT_LT(worst_c, 1e-10) << nq;
    figure("dH_vs_fd_nq" + std::to_string(nq), worst_fd);
    figure("skew_nq" + std::to_string(nq), worst_skew);
    figure("c_vs_Cqd_nq" + std::to_string(nq), worst_c);
  }
}

// c and g against the Lagrangian by central differences of T and U (in this test only): ∇_q̇T by a unit
// step (T is quadratic in q̇), Ḣq̇ as its derivative along q̇ (h = 1e-5), ∂T/∂q and ∂U/∂q with h = 1e-5;
// c = Ḣq̇ − ∂T/∂q and g = ∂U/∂q − Kq to 1e-6 relative (50 random states per arm).
TEST(Multilink, MatchesNumericalLagrangian) {
  Rng rng(1234);
  const MultilinkPlant arms[] = {MultilinkPlant(two_link(BasisKind::Unconstrained)),
                                 MultilinkPlant(two_link(BasisKind::Constrained)), MultilinkPlant(three_link())};
  for (const MultilinkPlant& p : arms) {
    const int nq = p.dofs();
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
    double worst_c = 0.0, worst_g = 0.0;
    Eigen::VectorXd c(nq), g(nq);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng);
      const double h = 1e-5;
      const Eigen::VectorXd Hdot_qd = (momentum(q + h * qd, qd) - momentum(q - h * qd, qd)) / (2 * h);
      Eigen::VectorXd dTdq(nq), dUdq(nq);
      for (int i = 0; i < nq; ++i) {
        Eigen::VectorXd a = q, b = q;
        a(i) += h;
        b(i) -= h;
        dTdq(i) = (p.kinetic_energy(a, qd) - p.kinetic_energy(b, qd)) / (2 * h);
        dUdq(i) = (p.potential_energy(a) - p.potential_energy(b)) / (2 * h);
      }
      p.coriolis_vector(q, qd, c);
      p.gravity_vector(q, g);
      const Eigen::VectorXd c_fd = Hdot_qd - dTdq, g_fd = dUdq - p.stiffness_matrix() * q;
      worst_c = std::max(worst_c, (c - c_fd).cwiseAbs().maxCoeff() / c_fd.cwiseAbs().maxCoeff());
      worst_g = std::max(worst_g, (g - g_fd).cwiseAbs().maxCoeff() / g_fd.cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_c, 1e-6) << nq;
    EXPECT_LT(worst_g, 1e-6) << nq;
    figure("c_vs_lagrangian_nq" + std::to_string(nq), worst_c);
    figure("g_vs_lagrangian_nq" + std::to_string(nq), worst_g);
  }
}

// Inverse dynamics of a forward-dynamics step returns the applied torques (1e-10) and a zero flexible
// residual (1e-10), with viscous and Coulomb friction and a pinned basis (input map with φ'(0) ≠ 0).
TEST(Multilink, InverseDynamicsInvertsForwardDynamics) {
  ArmSpec arm = three_link();
  for (auto& j : arm.joints) j.friction = {0.05, 0.02, 0.01};
  const MultilinkPlant p(arm);
  Rng rng(99);
  Eigen::VectorXd u(3), u_back(3), res(p.dofs() - 3), qdd(p.dofs());
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng);
    u << rng(), rng(), rng();
    p.forward_dynamics(q, qd, u, qdd);
    p.inverse_dynamics(q, qd, qdd, u_back, res);
    EXPECT_LT((u_back - u).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT(res.cwiseAbs().maxCoeff(), 1e-10);
  }
}

// ---- energy ------------------------------------------------------------------------------------------------

// Free, undamped, unforced 2-link arm swinging under gravity from rest (θ = (0.3, 0.5), δ = 0), through
// flexlink::simulate with Adams at rtol 1e-11: T + U constant to 1e-7 of the largest kinetic energy over 10 s.
TEST(Multilink, EnergyConservedSwingingUnderGravity) {
  const ArmSpec arm = two_link(BasisKind::Unconstrained, 2);
  const MultilinkPlant plant(arm);
  Scenario s;
  s.name = "two_link_swing";
  s.arm = arm;
  s.initial.theta = {0.3, 0.5};
  s.simulate.duration = 10.0;
  s.simulate.integrator = Integrator::CvodeAdams;
  s.simulate.rtol = 1e-11;
  s.simulate.atol = 1e-13;
  s.simulate.output_rate = 100.0;
  s.output.energy = true;
  const SimulationResult r = simulate(plant, s);
  const auto& T = r.table.column("kinetic_energy");
  const auto& U = r.table.column("potential_energy");
  const double e0 = T[0] + U[0];
  double t_max = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < T.size(); ++k) t_max = std::max(t_max, T[k]);
  for (std::size_t k = 0; k < T.size(); ++k) worst = std::max(worst, std::abs(T[k] + U[k] - e0) / t_max);
  EXPECT_GT(t_max, 1.0);  // it really swings (J)
  EXPECT_LT(worst, 1e-7);
  figure("energy_drift_relative", worst);
  figure("max_kinetic_energy", t_max);
}

// With modal damping (ζ = 0.02), joint viscous friction (0.05 N m s) and a torque step u = (0.3, −0.1) N m
// from t = 0, under gravity: E(t) − E(0) = ∫q̇ᵀBᵀu − ∫q̇ᵀDq̇ to 1e-6 of the input work, at every even row of
// a 10 kHz output over 3 s (the input work is uᵀB(q(t) − q(0)) exactly, B constant and u constant; the
// dissipation by composite Simpson).
TEST(Multilink, EnergyBalanceWithDampingAndInput) {
  ArmSpec arm = two_link(BasisKind::Unconstrained, 2, 0.02);
  for (auto& j : arm.joints) j.friction.viscous = 0.05;
  const MultilinkPlant plant(arm);
  Scenario s;
  s.name = "two_link_balance";
  s.arm = arm;
  s.initial.theta = {-0.4, 0.7};
  s.input.kind = InputKind::Step;
  s.input.amplitude = {0.3, -0.1};
  s.input.start = 0.0;
  s.simulate.duration = 3.0;
  s.simulate.integrator = Integrator::CvodeAdams;
  s.simulate.rtol = 1e-11;
  s.simulate.atol = 1e-13;
  s.simulate.output_rate = 10000.0;
  s.output.energy = true;
  const SimulationResult r = simulate(plant, s);
  const CsvTable& t = r.table;
  const auto& T = t.column("kinetic_energy");
  const auto& U = t.column("potential_energy");
  const std::size_t rows = T.size();
  ASSERT_EQ(rows % 2, 1u);
  const double h = 1.0 / s.simulate.output_rate;
  Eigen::Vector2d u(0.3, -0.1);
  Eigen::VectorXd q0, qd0, q, qd;
  state_at(t, plant, 0, q0, qd0);
  std::vector<double> power(rows);
  for (std::size_t k = 0; k < rows; ++k) {
    state_at(t, plant, k, q, qd);
    power[k] = qd.dot(plant.damping_matrix() * qd);
  }
  double dissipated = 0.0, worst = 0.0, work_max = 0.0;
  std::vector<double> residual;
  for (std::size_t k = 2; k < rows; k += 2) {
    dissipated += h / 3.0 * (power[k - 2] + 4.0 * power[k - 1] + power[k]);
    state_at(t, plant, k, q, qd);
    const double work = u.dot(plant.input_matrix().transpose() * (q - q0));
    work_max = std::max(work_max, std::abs(work));
    residual.push_back(T[k] + U[k] - (T[0] + U[0]) - work + dissipated);
  }
  for (double e : residual) worst = std::max(worst, std::abs(e));
  EXPECT_GT(dissipated, 0.01 * work_max);  // damping matters in the balance
  EXPECT_LT(worst / work_max, 1e-6);
  figure("energy_balance_relative", worst / work_max);
  figure("dissipated_over_work", dissipated / work_max);
}

// ---- limits ------------------------------------------------------------------------------------------------

// A one-link MultilinkPlant equals OneLinkPlant's linear model (6.47)/(6.52) (and the pinned-free one):
// H at δ = 0 (any θ), K, B, D to 1e-10 relative, g at random q (δ ≠ 0) to 1e-10, and q̈ at δ = 0, θ̇ = 0.
TEST(Multilink, OneLinkEqualsLinearModel) {
  Rng rng(5);
  for (BasisKind kind : {BasisKind::Unconstrained, BasisKind::Constrained, BasisKind::PinnedFree}) {
    ArmSpec arm = test::deluca_panzer(4, kind, 0.01);
    arm.gravity = {1.0, -9.81};
    arm.joints[0].friction.viscous = 0.02;
    const OneLinkPlant one(arm);
    const MultilinkPlant multi(arm);
    const LinearLinkModel& lm = one.linear_model();
    const int nq = multi.dofs();
    ASSERT_EQ(nq, one.dofs());
    EXPECT_LT(rel(multi.stiffness_matrix(), lm.K), 1e-10) << to_string(kind);
    EXPECT_LT(rel(multi.input_matrix(), lm.B), 1e-10) << to_string(kind);
    EXPECT_LT(rel(multi.damping_matrix(), lm.D), 1e-10) << to_string(kind);
    Eigen::VectorXd g1(nq), g2(nq), a1(nq), a2(nq), u(1);
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd q = random_q(multi, rng), qd = random_qd(multi, rng);
      one.gravity_vector(q, g1);
      multi.gravity_vector(q, g2);
      EXPECT_LT(rel(g2, g1), 1e-10) << to_string(kind);
      q.tail(nq - 1).setZero();
      qd(0) = 0.0;
      EXPECT_LT(rel(H_of(multi, q), lm.M), 1e-10) << to_string(kind);
      u << rng();
      one.forward_dynamics(q, qd, u, a1);
      multi.forward_dynamics(q, qd, u, a2);
      EXPECT_LT(rel(a2, a1), 1e-10) << to_string(kind);
      // the sensors agree for any state
      const Eigen::VectorXd qs = random_q(multi, rng), qds = random_qd(multi, rng), qdds = random_qd(multi, rng);
      EXPECT_NEAR(multi.tip_normal_acceleration(0, qs, qds, qdds), one.tip_normal_acceleration(0, qs, qds, qdds),
                  1e-10 * (1.0 + std::abs(one.tip_normal_acceleration(0, qs, qds, qdds))));
      EXPECT_LT((multi.point_position(0, 0.45, qs) - one.point_position(0, 0.45, qs)).norm(), 1e-14);
      EXPECT_NEAR(multi.curvature(0, 0.3, qs), one.curvature(0, 0.3, qs), 1e-14);
      EXPECT_NEAR(multi.joint_angle(0, qs), one.joint_angle(0, qs), 1e-14);
    }
  }
}

// Very stiff links (EI × 1e8, one mode each), at rest on their static deflection δ = −K⁻¹g_δ(θ) (≈ 1e-9)
// with δ̇ = 0: the rigid block is the textbook rigid two-link arm (rods with hubs and a payload, link 2 as one
// body of mass M_2, first moment s_2 and inertia J_2 about joint 2): H_θθ, C_θθ (h = −ℓ_1 s_2 sin θ_2) and
// g_θ to 1e-9 relative (g relative to the largest gravity torque g(m_1ℓ_1/2 + M_2ℓ_1 + s_2), since a component
// of g_θ passes through zero). The deviation is the static deflection's and scales as 1/EI (≈ 5e-2 at the
// nominal EI).
TEST(Multilink, StiffTwoLinkIsRigidTwoLink) {
  const ArmSpec arm = two_link(BasisKind::Unconstrained, 1, 0.0, 1e8);
  const MultilinkPlant p(arm);
  const LinkSpec &L1 = arm.links[0], &L2 = arm.links[1];
  const double l1 = L1.length, l2 = L2.length, m1 = L1.linear_density * l1, m2 = L2.linear_density * l2;
  const double mp = arm.payload.mass, g = 9.81;
  const double J1 = L1.hub.inertia + m1 * l1 * l1 / 3.0;
  const double M2 = L2.hub.mass + m2 + mp, s2 = m2 * l2 / 2.0 + mp * l2;
  const double J2 = L2.hub.inertia + m2 * l2 * l2 / 3.0 + mp * l2 * l2 + arm.payload.inertia;
  Rng rng(11);
  const int nq = p.dofs();
  Eigen::MatrixXd C(nq, nq);
  Eigen::VectorXd gv(nq);
  const Eigen::MatrixXd Kdd = p.delta_delta(p.stiffness_matrix());
  double worst_static = 0.0, worst_H = 0.0, worst_g = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nq), qd = Eigen::VectorXd::Zero(nq);
    q(0) = M_PI * rng();
    q(1) = M_PI * rng();
    qd(0) = 2.0 * rng();
    qd(1) = 2.0 * rng();
    p.gravity_vector(q, gv);
    q.tail(nq - 2) = -Kdd.lu().solve(gv.tail(nq - 2));
    worst_static = std::max(worst_static, q.tail(nq - 2).cwiseAbs().maxCoeff());
    const double c2 = std::cos(q(1)), sn2 = std::sin(q(1)), h = -l1 * s2 * sn2;
    Eigen::Matrix2d H_ref, C_ref;
    H_ref << J1 + J2 + M2 * l1 * l1 + 2.0 * l1 * s2 * c2, J2 + l1 * s2 * c2, J2 + l1 * s2 * c2, J2;
    C_ref << h * qd(1), h * (qd(0) + qd(1)), -h * qd(0), 0.0;
    const Eigen::Vector2d g_ref(g * ((m1 * l1 / 2.0 + M2 * l1) * std::cos(q(0)) + s2 * std::cos(q(0) + q(1))),
                                g * s2 * std::cos(q(0) + q(1)));
    p.coriolis_matrix(q, qd, C);
    p.gravity_vector(q, gv);
    EXPECT_LT(rel(p.theta_theta(H_of(p, q)), H_ref), 1e-9);
    EXPECT_LT((p.theta_theta(C) - C_ref).cwiseAbs().maxCoeff(), 1e-9 * H_ref.cwiseAbs().maxCoeff() * qd.norm());
    const double g_scale = g * (m1 * l1 / 2.0 + M2 * l1 + s2);
    EXPECT_LT((gv.head(2) - g_ref).cwiseAbs().maxCoeff(), 1e-9 * g_scale);
    worst_H = std::max(worst_H, rel(p.theta_theta(H_of(p, q)), H_ref));
    worst_g = std::max(worst_g, (gv.head(2) - g_ref).cwiseAbs().maxCoeff() / g_scale);
  }
  figure("rigid_H_relative", worst_H);
  figure("rigid_g_relative", worst_g);
  EXPECT_GT(worst_static, 0.0);
  figure("static_deflection_max", worst_static);
}

// ---- Theorem 6.1 -------------------------------------------------------------------------------------------

// Joint PD + constant gravity compensation (6.85)-(6.86) on the vertical two-link arm (ζ = 0.05): from
// rest at θ = 0, δ = 0 it converges to q_d = (θ_d, δ_d), with δ_d solving Kδ_d + g_δ(θ_d, δ_d) = 0 (6.86):
// this model's exact g_δ depends weakly on δ, so δ_d is its fixed point (10 iterations; it moves 0.5 % from
// the first iterate −K⁻¹g_δ(θ_d, 0)). The law is written here and integrated with a fixed-step RK4 (h = 5e-4 s) over 30 s:
// |θ − θ_d| < 1e-6 rad, |δ − δ_d| < 1e-6 |δ_d|, |q̇| < 1e-5.
TEST(Multilink, JointPdWithGravityCompensationConverges) {
  const ArmSpec arm = two_link(BasisKind::Unconstrained, 2, 0.05, 4.0);
  const MultilinkPlant p(arm);
  const int n = 2, nq = p.dofs(), ne = nq - n;
  const Eigen::Vector2d theta_d(0.8, -0.6);
  const Eigen::Matrix2d Kp = Eigen::Vector2d(30.0, 12.0).asDiagonal(), Kd = Eigen::Vector2d(5.0, 2.0).asDiagonal();
  const Eigen::MatrixXd Kdd = p.stiffness_matrix().bottomRightCorner(ne, ne);
  Eigen::VectorXd qd_ = Eigen::VectorXd::Zero(nq), g(nq);
  qd_.head(n) = theta_d;
  double first_step = 0.0;
  for (int it = 0; it < 10; ++it) {  // δ_d = −K⁻¹ g_δ(θ_d, δ_d)
    p.gravity_vector(qd_, g);
    const Eigen::VectorXd next = -Kdd.lu().solve(g.tail(ne));
    if (it == 0) first_step = next.norm();
    qd_.tail(ne) = next;
  }
  p.gravity_vector(qd_, g);
  ASSERT_LT((Kdd * qd_.tail(ne) + g.tail(ne)).norm(), 1e-12 * g.tail(ne).norm());
  const Eigen::Vector2d u_ff = g.head(n);
  const Eigen::VectorXd delta_d = qd_.tail(ne);
  EXPECT_GT(delta_d.norm(), 1e-4);  // gravity really bends the arm
  EXPECT_LT(std::abs(delta_d.norm() - first_step), 0.05 * first_step);

  auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& xd) {
    const auto q = x.head(nq), v = x.tail(nq);
    const Eigen::Vector2d u = Kp * (theta_d - q.head(n)) - Kd * v.head(n) + u_ff;  // (6.85)
    Eigen::VectorXd a(nq);
    p.forward_dynamics(q, v, u, a);
    xd.resize(2 * nq);
    xd << v, a;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * nq), k1, k2, k3, k4;
  const double dt = 5e-4;
  for (int step = 0; step < 60000; ++step) {
    f(x, k1);
    f(x + 0.5 * dt * k1, k2);
    f(x + 0.5 * dt * k2, k3);
    f(x + dt * k3, k4);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  EXPECT_LT((x.head(n) - theta_d).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((x.segment(n, ne) - delta_d).norm(), 1e-6 * delta_d.norm());
  EXPECT_LT(x.tail(nq).cwiseAbs().maxCoeff(), 1e-5);
  figure("theta_error", (x.head(n) - theta_d).cwiseAbs().maxCoeff());
  figure("delta_error_relative", (x.segment(n, ne) - delta_d).norm() / delta_d.norm());
  figure("delta_d_norm", delta_d.norm());
  figure("delta_d_fixed_point_shift", std::abs(delta_d.norm() - first_step) / first_step);
}

// ---- errors and allocation --------------------------------------------------------------------------------

// Massless links without hub inertia or payload (bases built for a unit density, integrals with ρ = 0):
// H = 0, so forward_dynamics throws InputError naming q instead of returning NaN.
TEST(Multilink, SingularInertiaIsInputError) {
  ArmSpec arm = two_link(BasisKind::Unconstrained, 1);
  std::vector<std::unique_ptr<ModalBasis>> bases;
  for (LinkSpec& l : arm.links) {
    bases.push_back(make_basis(l, TipLoad{}));
    l.linear_density = 0.0;
    l.hub = {};
  }
  arm.payload = {};
  const MultilinkPlant p(arm, std::move(bases));
  Eigen::VectorXd q(4), qd = Eigen::VectorXd::Zero(4), qdd(4), u = Eigen::VectorXd::Zero(2);
  q << 0.25, -1.5, 0.001, 0.002;
  try {
    p.forward_dynamics(q, qd, u, qdd);
    FAIL() << "no exception; q̈ = " << qdd.transpose();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not positive definite"), std::string::npos) << what;
    EXPECT_NE(what.find("q = (0.25, -1.5, 0.001, 0.002)"), std::string::npos) << what;
  }
}

// A state a motion diverged to is named as such, not as an arm without mass: a non-finite q is an Error (a failure
// while running, exit code 1) saying so; a finite q where H̃ loses definiteness on an arm that has mass (H(0) positive
// definite) — approximation (b) with the elbow at 1.5 rad, far beyond its ~0.3 rad — says the deflection is beyond
// what the model holds.
TEST(Multilink, ADivergedStateIsNamedAsOne) {
  const MultilinkPlant p(two_link(BasisKind::Unconstrained, 1));
  Eigen::VectorXd q(4), qd = Eigen::VectorXd::Zero(4), qdd(4), u = Eigen::VectorXd::Zero(2);
  q << 0.1, 0.2, std::nan(""), 0.0;
  try {
    p.forward_dynamics(q, qd, u, qdd);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    FAIL() << "a diverged state is not bad input: " << e.what();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is not finite (the motion diverged)"), std::string::npos) << e.what();
  }
  ArmSpec frozen = two_link(BasisKind::Unconstrained, 1);
  frozen.inertia_approximation = InertiaApproximation::ConstantDeltaDelta;
  const MultilinkPlant b(frozen);
  q << 0.0, 1.5, 0.05, 0.05;
  try {
    b.forward_dynamics(q, qd, u, qdd);
    FAIL() << "no exception; q̈ = " << qdd.transpose();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("beyond what the model holds"), std::string::npos) << what;
    EXPECT_EQ(what.find("without mass"), std::string::npos) << what;
  }
}

// make_plant builds a MultilinkPlant for two or more links and a OneLinkPlant for one.
TEST(Multilink, MakePlantDispatches) {
  EXPECT_NE(dynamic_cast<MultilinkPlant*>(make_plant(two_link()).get()), nullptr);
  EXPECT_NE(dynamic_cast<OneLinkPlant*>(make_plant(test::deluca_panzer()).get()), nullptr);
}

#ifdef EIGEN_RUNTIME_NO_MALLOC
// The check is live in this target: an allocation with malloc forbidden aborts.
TEST(MultilinkDeathTest, MallocCheckIsLive) {
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::VectorXd v(1000);
        v.setOnes();
        std::printf("%g\n", v.sum());
      },
      "heap allocation is forbidden");
}

// forward_dynamics (and the other per-step evaluations) of the 2 × 2, 2 × 8 and 6 × 3 arms with malloc forbidden.
TEST(Multilink, EvaluationDoesNotAllocate) {
  // two_link(…, 8): links with more than 6 modes take the recursion's dynamic-size path
  for (const ArmSpec& arm : {two_link(BasisKind::Unconstrained, 2), two_link(BasisKind::Unconstrained, 8), chain(6, 3),
                             three_link()}) {
    ArmSpec a = arm;
    for (auto& j : a.joints) j.friction = {0.01, 0.01, 0.01};
    const MultilinkPlant p(a);
    Rng rng(3);
    const Eigen::VectorXd q = random_q(p, rng), qd = random_qd(p, rng);
    Eigen::VectorXd u = Eigen::VectorXd::Constant(p.joints(), 0.1), qdd(p.dofs()), c(p.dofs()), g(p.dofs());
    Eigen::VectorXd uu(p.joints()), res(p.dofs() - p.joints());
    Eigen::MatrixXd H(p.dofs(), p.dofs());
    Eigen::internal::set_is_malloc_allowed(false);
    p.forward_dynamics(q, qd, u, qdd);
    p.inertia_matrix(q, H);
    p.coriolis_vector(q, qd, c);
    p.gravity_vector(q, g);
    p.inverse_dynamics(q, qd, qdd, uu, res);
    const double e = p.kinetic_energy(q, qd) + p.potential_energy(q);
    const double s = p.tip_normal_acceleration(p.joints() - 1, q, qd, qdd) + p.joint_angle(0, q) +
                     p.point_position(0, 0.1, q).x() + p.curvature(0, 0.1, q);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_TRUE(std::isfinite(e + s + qdd.sum()));
    // the same with a workspace of the caller's (plant.hpp): made once, then evaluation allocates nothing
    const auto ws = p.make_workspace();
    Eigen::VectorXd qdd_ws(p.dofs());
    Eigen::internal::set_is_malloc_allowed(false);
    p.forward_dynamics(*ws, q, qd, u, qdd_ws);
    p.inertia_matrix(*ws, q, H);
    p.coriolis_vector(*ws, q, qd, c);
    p.gravity_vector(*ws, q, g);
    p.inverse_dynamics(*ws, q, qd, qdd_ws, uu, res);
    const double e_ws = p.kinetic_energy(*ws, q, qd) + p.potential_energy(*ws, q);
    const double s_ws = p.tip_normal_acceleration(*ws, p.joints() - 1, q, qd, qdd_ws) + p.joint_angle(0, q) +
                        p.point_position(*ws, 0, 0.1, q).x() + p.curvature(*ws, 0, 0.1, q);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(qdd_ws, qdd);
    EXPECT_EQ(e_ws, e);
    EXPECT_EQ(s_ws, s);
  }
}
#else
TEST(Multilink, EvaluationDoesNotAllocate) { GTEST_SKIP() << "built without EIGEN_RUNTIME_NO_MALLOC"; }
#endif

// ---- Property 6.4 approximations (ArmSpec::inertia_approximation) ------------------------------------------

namespace {

ArmSpec approximated(ArmSpec arm, InertiaApproximation a, bool stiffening = false) {
  arm.inertia_approximation = a;
  arm.geometric_stiffening = stiffening;
  return arm;
}

const char* name_of(InertiaApproximation a) {
  switch (a) {
    case InertiaApproximation::Exact: return "exact";
    case InertiaApproximation::Undeformed: return "a_undeformed";
    case InertiaApproximation::ConstantDeltaDelta: return "b_constant_Hdd";
    case InertiaApproximation::ConstantCoupling: return "c_constant_Htd";
  }
  return "?";
}

constexpr InertiaApproximation kApproximations[] = {InertiaApproximation::Undeformed,
                                                     InertiaApproximation::ConstantDeltaDelta,
                                                     InertiaApproximation::ConstantCoupling};

// (b) and (c) freeze, at θ = 0, couplings that H_θθ(θ) and H_θδ(θ) keep (the translation of a joint by the
// inner link's deflection against the outer link's rotation, ∝ cos θ_j): H̃ is positive definite only near
// the straight arm (for these arms up to |θ_j| ≈ 0.2-0.4 rad, j ≥ 2). Their states keep θ_1 free and
// |θ_j| ≤ 0.15 for the outer joints.
Eigen::VectorXd random_q_for(const MultilinkPlant& p, Rng& rng) {
  Eigen::VectorXd q = random_q(p, rng);
  if (p.inertia_approximation() == InertiaApproximation::ConstantDeltaDelta ||
      p.inertia_approximation() == InertiaApproximation::ConstantCoupling)
    for (int j = 1; j < p.joints(); ++j) q(j) = 0.15 * rng();
  return q;
}

}  // namespace

// The structure each approximation promises, on the two-link (unconstrained) and three-link (mixed bases)
// arms at random states, against the exact model of the same arm: (a) H̃(θ, δ) = H(θ, 0) for any δ (1e-14);
// (b) also H̃_δδ = H_δδ(0, 0) for any θ; (c) also H̃_θδ = H_θδ(0, 0). And the velocity terms of Property 6.4:
// (a) c̃_δ has no δ̇δ̇ part (c̃_δ(q, (0, δ̇)) = 0); (b) neither has c̃_θ, and c̃_δ depends on θ̇ only; (c) c̃_δ ≡ 0
// and c̃_θ = C̃_θθθ̇ depends on θ̇ only. Zero means below 1e-13 of the vector's scale.
TEST(Multilink, PropertySixFourApproximationsHaveTheirStructure) {
  Rng rng(64);
  for (const ArmSpec& base : {two_link(BasisKind::Unconstrained, 2), three_link()}) {
    const MultilinkPlant exact(base);
    for (InertiaApproximation a : kApproximations) {
      const MultilinkPlant p(approximated(base, a));
      const int n = p.joints(), nq = p.dofs(), ne = nq - n;
      const Eigen::MatrixXd H00 = H_of(exact, Eigen::VectorXd::Zero(nq));
      Eigen::VectorXd c(nq), c2(nq);
      for (int trial = 0; trial < 20; ++trial) {
        const Eigen::VectorXd q = random_q(p, rng), q2 = random_q(p, rng), qd = random_qd(p, rng);
        Eigen::VectorXd q_same_theta = q2, q_theta0 = q;
        q_same_theta.head(n) = q.head(n);
        q_theta0.tail(ne).setZero();
        const Eigen::MatrixXd H = H_of(p, q), H0 = H_of(exact, q_theta0);
        EXPECT_LT(rel(H, H.transpose()), 1e-14) << name_of(a);
        EXPECT_LT(rel(H_of(p, q_same_theta), H), 1e-14) << name_of(a);  // independent of δ
        EXPECT_LT(rel(p.theta_theta(H), exact.theta_theta(H0)), 1e-14) << name_of(a);
        const bool b_or_c = a != InertiaApproximation::Undeformed;
        const Eigen::MatrixXd Hdd_expected = b_or_c ? exact.delta_delta(H00) : exact.delta_delta(H0);
        const Eigen::MatrixXd Htd_expected =
            a == InertiaApproximation::ConstantCoupling ? exact.theta_delta(H00) : exact.theta_delta(H0);
        EXPECT_LT(rel(p.delta_delta(H), Hdd_expected), 1e-14) << name_of(a);
        EXPECT_LT(rel(p.theta_delta(H), Htd_expected), 1e-14) << name_of(a);
        // velocity terms
        p.coriolis_vector(q, qd, c);
        const double scale = c.cwiseAbs().maxCoeff();
        Eigen::VectorXd v = qd;
        v.head(n).setZero();  // (0, δ̇)
        p.coriolis_vector(q, v, c2);
        EXPECT_LT(c2.tail(ne).cwiseAbs().maxCoeff(), 1e-13 * scale) << name_of(a);
        if (b_or_c) {
          EXPECT_LT(c2.head(n).cwiseAbs().maxCoeff(), 1e-13 * scale) << name_of(a);
        }
        v = qd;
        v.tail(ne).setZero();  // (θ̇, 0)
        p.coriolis_vector(q, v, c2);
        if (b_or_c) {
          EXPECT_LT((c2 - c).tail(ne).cwiseAbs().maxCoeff(), 1e-13 * scale) << name_of(a);
        }
        if (a == InertiaApproximation::ConstantCoupling) {
          EXPECT_LT(c.tail(ne).cwiseAbs().maxCoeff(), 1e-13 * scale);
          EXPECT_LT((c2 - c).cwiseAbs().maxCoeff(), 1e-13 * scale);
        } else {
          EXPECT_GT(c.tail(ne).cwiseAbs().maxCoeff(), 1e-6 * scale) << name_of(a);  // not trivially zero
        }
      }
    }
  }
}

// Each approximation (and (b) with geometric stiffening) is a Lagrangian model of its own: H̃ positive
// definite (for (b), (c) near the straight arm, see random_q_for), ∂H̃/∂q_k against central differences of
// H̃ (1e-7), Ḣ̃ − 2C̃ skew (1e-10), C̃q̇ = c̃ (1e-10), c̃ and g against the numerical Lagrangian of the reported
// T̃ and U (1e-6 of max(|c̃|, T̃): with the outer joints near straight c̃ ∝ sin θ_j can be far below the
// differences' rounding T̃ε/h), and inverse dynamics inverting forward dynamics (1e-10 (1 + |q̈|)) — 30
// random states per arm.
TEST(Multilink, PropertySixFourApproximationsAreLagrangian) {
  Rng rng(4646);
  std::vector<ArmSpec> arms;
  for (InertiaApproximation a : kApproximations) {
    arms.push_back(approximated(two_link(BasisKind::Unconstrained, 2), a));
    arms.push_back(approximated(three_link(), a));
  }
  arms.push_back(approximated(three_link(), InertiaApproximation::ConstantDeltaDelta, true));
  for (const ArmSpec& arm : arms) {
    const MultilinkPlant p(arm);
    const int nq = p.dofs(), n = p.joints();
    const std::string tag = std::string(name_of(arm.inertia_approximation)) + (arm.geometric_stiffening ? "_stiff" : "") +
                            "_nq" + std::to_string(nq);
    Eigen::MatrixXd dH(nq, nq), Hdot(nq, nq), C(nq, nq);
    Eigen::VectorXd c(nq), g(nq), u(n), u_back(n), res(nq - n), qdd(nq);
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
    double worst_fd = 0.0, worst_skew = 0.0, worst_c = 0.0, worst_cl = 0.0, worst_gl = 0.0, worst_inv = 0.0;
    for (int trial = 0; trial < 30; ++trial) {
      const Eigen::VectorXd q = random_q_for(p, rng), qd = random_qd(p, rng);
      const Eigen::MatrixXd H = H_of(p, q);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
      EXPECT_GT(es.eigenvalues()(0), 1e-6 * es.eigenvalues()(nq - 1)) << tag;
      Hdot.setZero();
      for (int k = 0; k < nq; ++k) {
        p.inertia_derivative(q, k, dH);
        Hdot += qd(k) * dH;
        if (trial < 10) {
          Eigen::VectorXd a = q, b = q;
          a(k) += 1e-6;
          b(k) -= 1e-6;
          worst_fd = std::max(worst_fd, ((H_of(p, a) - H_of(p, b)) / 2e-6 - dH).cwiseAbs().maxCoeff() /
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
        dUdq(i) = (p.potential_energy(a) - p.potential_energy(b)) / (2 * h);
      }
      p.gravity_vector(q, g);
      Eigen::VectorXd f4(nq);  // the exact curvature's ∂U_4/∂q (stiffening): U = ½qᵀKq + U_4 + U_g
      p.nonlinear_elastic_force(q, f4);
      g += f4;
      const Eigen::VectorXd c_fd = Hdot_qd - dTdq, g_fd = dUdq - p.stiffness_matrix() * q;
      const double c_scale = std::max(c_fd.cwiseAbs().maxCoeff(), p.kinetic_energy(q, qd));
      worst_cl = std::max(worst_cl, (c - c_fd).cwiseAbs().maxCoeff() / c_scale);
      worst_gl = std::max(worst_gl, (g - g_fd).cwiseAbs().maxCoeff() / g_fd.cwiseAbs().maxCoeff());
      for (int j = 0; j < n; ++j) u(j) = rng();
      p.forward_dynamics(q, qd, u, qdd);
      p.inverse_dynamics(q, qd, qdd, u_back, res);
      worst_inv = std::max({worst_inv, (u_back - u).cwiseAbs().maxCoeff() / (1.0 + qdd.cwiseAbs().maxCoeff()),
                            res.cwiseAbs().maxCoeff() / (1.0 + qdd.cwiseAbs().maxCoeff())});
    }
    EXPECT_LT(worst_fd, 1e-7) << tag;
    EXPECT_LT(worst_skew, 1e-10) << tag;
    EXPECT_LT(worst_c, 1e-10) << tag;
    EXPECT_LT(worst_cl, 1e-6) << tag;
    EXPECT_LT(worst_gl, 1e-6) << tag;
    EXPECT_LT(worst_inv, 1e-10) << tag;
    figure("skew_" + tag, worst_skew);
    figure("c_vs_lagrangian_" + tag, worst_cl);
  }
}

// Free, undamped, unforced two-link arm under gravity for 10 s (Adams, rtol 1e-11), for each approximation:
// T̃ + U constant to 1e-7 of the largest kinetic energy. (a) swings from θ = (0.3, 0.5) as the exact model
// does; (b) and (c) swing about the hanging position from θ = (−π/2 + 0.2, 0.12), where the elbow stays within
// 0.2 rad of straight (checked) and H̃ positive definite (from (−π/2 + 0.4, 0.05) the elbow reaches 0.3 rad,
// H̃ nears singularity there and CVODE gives up: the range of (b), (c) is that of their frozen couplings).
TEST(Multilink, PropertySixFourApproximationsConserveEnergy) {
  for (InertiaApproximation a : kApproximations) {
    const ArmSpec arm = approximated(two_link(BasisKind::Unconstrained, 2), a);
    const MultilinkPlant plant(arm);
    const bool near_straight = a != InertiaApproximation::Undeformed;
    Scenario s;
    s.name = "two_link_swing_approximated";
    s.arm = arm;
    s.initial.theta = near_straight ? std::vector<double>{-M_PI / 2 + 0.2, 0.12} : std::vector<double>{0.3, 0.5};
    s.simulate.duration = 10.0;
    s.simulate.integrator = Integrator::CvodeAdams;
    s.simulate.rtol = 1e-11;
    s.simulate.atol = 1e-13;
    s.simulate.output_rate = 100.0;
    s.output.energy = true;
    const SimulationResult r = simulate(plant, s);
    const auto& T = r.table.column("kinetic_energy");
    const auto& U = r.table.column("potential_energy");
    double t_max = 0.0, worst = 0.0;
    for (double t : T) t_max = std::max(t_max, t);
    for (std::size_t k = 0; k < T.size(); ++k) worst = std::max(worst, std::abs(T[k] + U[k] - T[0] - U[0]) / t_max);
    double elbow = 0.0;
    for (double th : r.table.column("theta2")) elbow = std::max(elbow, std::abs(th));
    EXPECT_GT(t_max, near_straight ? 0.1 : 1.0) << name_of(a);
    if (near_straight) {
      EXPECT_LT(elbow, 0.2) << name_of(a);
    }
    EXPECT_LT(worst, 1e-7) << name_of(a);
    figure(std::string("energy_drift_") + name_of(a), worst);
    figure(std::string("max_kinetic_energy_") + name_of(a), t_max);
  }
}

#ifdef EIGEN_RUNTIME_NO_MALLOC
// The per-step evaluations with geometric stiffening and with each Property 6.4 approximation (the 2 × 2,
// 6 × 3 and mixed three-link arms) do not allocate either.
TEST(Multilink, StiffeningAndApproximationsDoNotAllocate) {
  std::vector<ArmSpec> arms;
  for (const ArmSpec& base : {two_link(BasisKind::Unconstrained, 2), chain(6, 3), three_link()}) {
    arms.push_back(approximated(base, InertiaApproximation::Exact, true));
    for (InertiaApproximation a : kApproximations) arms.push_back(approximated(base, a));
    arms.push_back(approximated(base, InertiaApproximation::ConstantCoupling, true));
  }
  for (ArmSpec& a : arms) {
    for (auto& j : a.joints) j.friction = {0.01, 0.01, 0.01};
    const MultilinkPlant p(a);
    Rng rng(3);
    Eigen::VectorXd q = random_q_for(p, rng);
    const Eigen::VectorXd qd = random_qd(p, rng);
    if (a.inertia_approximation == InertiaApproximation::ConstantDeltaDelta ||
        a.inertia_approximation == InertiaApproximation::ConstantCoupling)
      q.segment(1, p.joints() - 1).setZero();  // the six-link chain loses H̃ > 0 by |θ_j| ≈ 0.03 already
    Eigen::VectorXd u = Eigen::VectorXd::Constant(p.joints(), 0.1), qdd(p.dofs()), c(p.dofs()), g(p.dofs());
    Eigen::VectorXd uu(p.joints()), res(p.dofs() - p.joints());
    Eigen::MatrixXd H(p.dofs(), p.dofs()), C(p.dofs(), p.dofs()), dH(p.dofs(), p.dofs()), J(2, p.dofs());
    Eigen::internal::set_is_malloc_allowed(false);
    p.forward_dynamics(q, qd, u, qdd);
    p.inertia_matrix(q, H);
    p.inertia_derivative(q, 0, dH);
    p.inertia_derivative(q, p.dofs() - 1, dH);
    p.coriolis_vector(q, qd, c);
    p.coriolis_matrix(q, qd, C);
    p.gravity_vector(q, g);
    p.gravity_jacobian(q, dH);
    p.inverse_dynamics(q, qd, qdd, uu, res);
    p.point_jacobian(0, 0.1, q, J);
    const double e = p.kinetic_energy(q, qd) + p.potential_energy(q);
    const double s = p.tip_normal_acceleration(p.joints() - 1, q, qd, qdd) + p.joint_angle(0, q) +
                     p.point_position(0, 0.1, q).x() + p.point_velocity(0, 0.2, q, qd).y() +
                     p.axial_displacement(0, 0.15, q) + p.curvature(0, 0.1, q);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_TRUE(std::isfinite(e + s + qdd.sum() + C.sum() + J.sum()));
  }
}
#endif

// ---- the O(n) recursion (issue #16 item 3) ----------------------------------------------------------------

namespace {

// Six links of every basis kind the multilink model takes, with different lengths, densities, hubs, mode
// counts and damping, joint friction on every joint.
ArmSpec mixed_six() {
  const BasisKind kinds[] = {BasisKind::Unconstrained, BasisKind::PinnedFree, BasisKind::Constrained,
                             BasisKind::Polynomial,    BasisKind::Fem,        BasisKind::PinnedPinned};
  ArmSpec arm;
  for (int i = 0; i < 6; ++i)
    arm.links.push_back(make_link(0.5 - 0.05 * i, 1.4 - 0.15 * i, 12.0 - 1.5 * i, 0.3 - 0.04 * i, 0.01 / (i + 1), kinds[i],
                                  1 + i % 3, 0.02));
  arm.joints.resize(6);
  for (auto& j : arm.joints) j.friction = {0.02, 0.01, 0.02};
  arm.payload = {0.15, 8e-4};
  arm.gravity = {1.0, -9.8};
  return arm;
}

}  // namespace

// forward_dynamics (the articulated-body recursion) equals forward_dynamics_dense (H(q) assembled and factorised)
// on random states of 1-, 2-, 3- and 6-link arms with mixed bases, each with and without gravity, geometric
// stiffening and payload, torques and friction on (1 to 8 modes a link: the fixed-size paths and the dynamic one):
// max |Δq̈| ≤ 1e-10 |q̈|∞ (rounding of two different
// algorithms; the dense path alone is checked against the numerical Lagrangian above).
TEST(Multilink, RecursiveForwardDynamicsEqualsDense) {
  ArmSpec one;
  one.links.push_back(make_link(0.7, 1.1, 9.0, 0.4, 0.02, BasisKind::Unconstrained, 8, 0.01));  // > 6: the dynamic-size path
  one.joints.resize(1);
  one.payload = {0.3, 2e-3};
  one.gravity = {0.0, -9.81};
  ArmSpec two = two_link(BasisKind::PinnedPinned, 2, 0.02);
  two.links[1].modes.basis = BasisKind::Unconstrained;
  two.links[1].modes.count = 5;
  two.links[1].modes.damping_ratio.assign(5, 0.02);
  double worst = 0.0;
  int cases = 0;
  for (const ArmSpec& base : {one, two, three_link(), mixed_six()})
    for (int variant = 0; variant < 8; ++variant) {
      ArmSpec arm = base;
      if (variant & 1) arm.gravity = Eigen::Vector2d::Zero();
      arm.geometric_stiffening = (variant & 2) != 0;
      if (variant & 4) arm.payload = {};
      const MultilinkPlant p(arm);
      Rng rng(11 + variant);
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::VectorXd q = random_q(p, rng, 0.05), qd = random_qd(p, rng);
        Eigen::VectorXd u(p.joints()), fast(p.dofs()), dense(p.dofs());
        for (int j = 0; j < p.joints(); ++j) u(j) = 0.5 * rng();
        p.forward_dynamics(q, qd, u, fast);
        p.forward_dynamics_dense(q, qd, u, dense);
        const double err = (fast - dense).cwiseAbs().maxCoeff() / dense.cwiseAbs().maxCoeff();
        EXPECT_LE(err, 1e-10) << arm.links.size() << " links, variant " << variant << ", trial " << trial;
        worst = std::max(worst, err);
        ++cases;
      }
    }
  EXPECT_EQ(cases, 4 * 8 * 5);
  figure("recursive_vs_dense_max_rel", worst);
}
