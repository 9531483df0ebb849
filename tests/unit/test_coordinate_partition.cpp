// Tip constraints and coordinate partitioning, Rocco-Book (3)-(10), against finite differences, the full
// (unreduced) KKT system and a generalised eigenproblem.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/io/scenario.hpp"
#include "support/errors.hpp"
#include "support/paths.hpp"
#include "support/ralf.hpp"

namespace flexlink {
namespace {

ArmSpec scenario_arm(const char* file) { return load_scenario(test::source_dir() + "/data/scenarios/" + file).arm; }

// RALF (Table 1) at its contact configuration, on the wall x = −3.6 m (seed 001 sect. 5).
using test::ralf_wall;
Eigen::VectorXd ralf_q(const MultilinkPlant& plant) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.dofs());
  q(0) = 1.7661469, q(1) = 1.5369163;
  return q;
}

struct Case {
  const char* file;
  bool stiffening;
};

// A = ∂Φ/∂q and Ȧq̇ = d/dt(A q̇) at q̈ = 0 against central differences, with and without geometric stiffening
// (tolerances: 1e-7 of the scale, the differences' truncation at h = 1e-6).
TEST(TipConstraint, JacobianAndBiasMatchFiniteDifferences) {
  for (const Case c : {Case{"ralf_rocco_book.yaml", false}, Case{"two_link_flexible_forearm.yaml", true}}) {
    ArmSpec arm = scenario_arm(c.file);
    arm.geometric_stiffening = c.stiffening;
    const MultilinkPlant plant(arm);
    const int nq = plant.dofs();
    Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(nq, 0.3, -0.2), qd = Eigen::VectorXd::LinSpaced(nq, -0.7, 0.9);
    q.tail(nq - plant.joints()) *= 0.05;
    const TipConstraint con(plant, {Surface{"a", Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(0.6, 0.8)},
                                    Surface{"b", Eigen::Vector2d(-0.3, 0.0), Eigen::Vector2d(-1.0, 0.2)}});
    Eigen::MatrixXd A(2, nq), Ap(2, nq), Am(2, nq);
    con.jacobian(q, A);
    const double h = 1e-6;
    Eigen::VectorXd pp(2), pm(2);
    for (int k = 0; k < nq; ++k) {
      Eigen::VectorXd a = q, b = q;
      a(k) += h, b(k) -= h;
      con.gap(a, pp), con.gap(b, pm);
      EXPECT_NEAR(A(0, k), (pp(0) - pm(0)) / (2 * h), 1e-7) << c.file << " column " << k;
      EXPECT_NEAR(A(1, k), (pp(1) - pm(1)) / (2 * h), 1e-7) << c.file << " column " << k;
    }
    Eigen::VectorXd bias(2);
    con.bias(q, qd, bias);
    con.jacobian(q + h * qd, Ap), con.jacobian(q - h * qd, Am);
    const Eigen::VectorXd fd = (Ap - Am) * qd / (2 * h);
    EXPECT_NEAR(bias(0), fd(0), 1e-7 * (1 + fd.norm())) << c.file;
    EXPECT_NEAR(bias(1), fd(1), 1e-7 * (1 + fd.norm())) << c.file;
  }
}

// (7)-(8): A T ≡ 0; (9)-(10): the reduced acceleration and λ equal the unreduced KKT solution of (4) with Φ̈ = 0,
// [H −Aᵀ; A 0](q̈, λ) = (f, −Ȧq̇) — an independent elimination (tolerance 1e-9 relative: two LU/Cholesky solves).
TEST(CoordinatePartition, ReducedModelEqualsTheKktSystem) {
  const MultilinkPlant plant(scenario_arm("ralf_rocco_book.yaml"));
  const int nq = plant.dofs(), n = plant.joints();
  const TipConstraint con(plant, {ralf_wall()});
  Eigen::VectorXd q = ralf_q(plant);
  q.tail(nq - n) << 0.01, -0.002, 0.005, 0.001;
  const std::vector<int> dep = CoordinatePartition::choose_dependent(con, q);
  const CoordinatePartition part(con, dep);
  Eigen::VectorXd z(part.independent());
  part.reduce(q, z);
  EXPECT_LE(part.solve_positions(z, q), 5);
  Eigen::VectorXd phi(1);
  con.gap(q, phi);
  EXPECT_LT(std::abs(phi(0)), 1e-12);
  Eigen::MatrixXd A(1, nq), T(nq, part.independent());
  con.jacobian(q, A);
  part.tangent(q, T);
  EXPECT_LT((A * T).norm(), 1e-12 * A.norm());  // (8)
  const Eigen::VectorXd zd = Eigen::VectorXd::LinSpaced(part.independent(), 0.2, -0.4);
  Eigen::VectorXd qd(nq);
  part.velocities(q, zd, qd);
  EXPECT_LT(std::abs((A * qd)(0)), 1e-12 * qd.norm());
  const Eigen::Vector2d u(2.0e3, -5.0e2);
  Eigen::VectorXd zdd(part.independent()), qdd(nq), lambda(1);
  part.accelerations(q, qd, u, zdd, qdd, lambda);
  // KKT
  Eigen::MatrixXd H(nq, nq);
  plant.inertia_matrix(q, H);
  Eigen::VectorXd qdd_free(nq), bias(1);
  plant.forward_dynamics(q, qd, u, qdd_free);
  con.bias(q, qd, bias);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nq + 1, nq + 1);
  K.topLeftCorner(nq, nq) = H;
  K.topRightCorner(nq, 1) = -A.transpose();
  K.bottomLeftCorner(1, nq) = A;
  Eigen::VectorXd rhs(nq + 1);
  rhs << H * qdd_free, -bias;
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  EXPECT_LT((qdd - sol.head(nq)).norm(), 1e-9 * sol.head(nq).norm());
  EXPECT_NEAR(lambda(0), sol(nq), 1e-9 * std::abs(sol(nq)));
  for (int j = 0; j < part.independent(); ++j) EXPECT_NEAR(zdd(j), qdd(part.independent_coordinates()[j]), 1e-12 * qdd.norm());
}

// At a static equilibrium in contact (q̇ = 0, the reduced static equations Tᵀf = 0 solved by Newton), the
// multiplier (10) balances the full model: Bᵀu − g − Kq + Aᵀλ = 0 to 1e-8 of |Bᵀu| (here Jᵀ(λn) = g + Kq − Bᵀu).
TEST(CoordinatePartition, StaticContactForceBalancesTheJointTorques) {
  const MultilinkPlant plant(scenario_arm("ralf_rocco_book.yaml"));
  const int nq = plant.dofs();
  const TipConstraint con(plant, {ralf_wall()});
  Eigen::VectorXd q = ralf_q(plant);
  const CoordinatePartition part(con, CoordinatePartition::choose_dependent(con, q));
  const int nz = part.independent();
  // torques: gravity at the contact configuration plus a push towards the wall by the tip Jacobian
  Eigen::VectorXd g(nq), push(nq);
  plant.gravity_vector(q, g);
  Eigen::MatrixXd A(1, nq);
  con.jacobian(q, A);
  const Eigen::Vector2d u = g.head(2) - 100.0 * A.leftCols(2).transpose();  // ~100 N into the wall
  Eigen::VectorXd z(nz), zd = Eigen::VectorXd::Zero(nz), qd = Eigen::VectorXd::Zero(nq);
  part.reduce(q, z);
  Eigen::MatrixXd Mc(nz, nz), J(nz, nz);
  Eigen::VectorXd r(nz), rp(nz), rm(nz);
  for (int it = 0; it < 30; ++it) {  // Newton on r(z) = Tᵀf(z) (q̇ = 0, s = 0) with a difference Jacobian
    part.solve_positions(z, q);
    part.reduced_model(q, qd, u, Mc, r);
    if (r.norm() < 1e-11 * u.norm()) break;
    for (int k = 0; k < nz; ++k) {
      Eigen::VectorXd a = z, b = z, qa = q, qb = q;
      a(k) += 1e-7, b(k) -= 1e-7;
      part.solve_positions(a, qa), part.solve_positions(b, qb);
      part.reduced_model(qa, qd, u, Mc, rp), part.reduced_model(qb, qd, u, Mc, rm);
      J.col(k) = (rp - rm) / 2e-7;
    }
    z -= J.fullPivLu().solve(r);
  }
  part.solve_positions(z, q);
  Eigen::VectorXd lambda(1), qdd(nq), f(nq);
  part.multipliers(q, qd, u, lambda);
  plant.gravity_vector(q, g);
  con.jacobian(q, A);
  f = plant.input_matrix() * u - g - plant.stiffness_matrix() * q;
  EXPECT_LT((f + A.transpose() * lambda).norm(), 1e-8 * (plant.input_matrix() * u).norm()) << "lambda " << lambda(0);
  EXPECT_GT(lambda(0), 50.0);  // pushing: the wall pushes back (λ > 0), of the order of the 100 N asked
  // (13) evaluated at q_f = 0 on the rigid configuration with the tip on the wall predicts the equilibrium's elastic
  // forces K δ to first order in δ (the static Newton solution keeps every δ term): 1.5e-4 of |Kδ| measured, 1e-3
  // allowed
  Eigen::VectorXd qr = q;
  qr.tail(nq - 2).setZero();
  Eigen::VectorXd zr(nz);
  part.reduce(qr, zr);
  part.solve_positions(zr, qr);  // q̄_r1 = Ω(q̄_r2, 0)
  const Eigen::VectorXd zeta_bar = part.slow_manifold(qr.head(2), Eigen::Vector2d::Zero(), u);
  const Eigen::VectorXd zeta = plant.stiffness_matrix().bottomRightCorner(nq - 2, nq - 2) * q.tail(nq - 2);
  EXPECT_LT((zeta_bar - zeta).norm(), 1e-3 * zeta.norm()) << "zeta " << zeta.transpose() << " zeta_bar " << zeta_bar.transpose();
  RecordProperty("slow_manifold_relative_error", test::sci((zeta_bar - zeta).norm() / zeta.norm()));
}

// (14): the fast frequencies are the nonzero roots of the generalised eigenproblem (blkdiag(0, K_ff), M_c) —
// the joints (free, unsprung) eliminated by a Schur complement instead of an inverse (1e-9 relative).
TEST(CoordinatePartition, FastFrequenciesEqualTheSchurComplementEigenproblem) {
  const MultilinkPlant plant(scenario_arm("ralf_rocco_book.yaml"));
  const int nq = plant.dofs(), n = plant.joints(), nf = nq - n;
  const TipConstraint con(plant, {ralf_wall()});
  const Eigen::VectorXd q = ralf_q(plant);
  const CoordinatePartition part(con, CoordinatePartition::choose_dependent(con, q));
  const Eigen::VectorXd wc = part.fast_frequencies(q), wf = fast_frequencies(plant, q);
  ASSERT_EQ(wc.size(), nf);
  // independent: Schur complement of the joint block of M (free) or M_c (in contact)
  auto schur_roots = [&](const Eigen::MatrixXd& M, int nr) {
    const Eigen::MatrixXd S = M.bottomRightCorner(nf, nf) -
                              M.bottomLeftCorner(nf, nr) * M.topLeftCorner(nr, nr).inverse() * M.topRightCorner(nr, nf);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(plant.stiffness_matrix().bottomRightCorner(nf, nf), S);
    return Eigen::VectorXd(es.eigenvalues().cwiseSqrt());
  };
  Eigen::MatrixXd H(nq, nq), T(nq, part.independent());
  plant.inertia_matrix(q, H);
  part.tangent(q, T);
  const Eigen::VectorXd sf = schur_roots(H, n), sc = schur_roots(T.transpose() * H * T, n - 1);
  for (int i = 0; i < nf; ++i) {
    EXPECT_NEAR(wf(i), sf(i), 1e-9 * sf(i));
    EXPECT_NEAR(wc(i), sc(i), 1e-9 * sc(i));
  }
  // fixing one joint combination leaves more of each mode's inertia in the Schur complement: each constrained
  // frequency is at most the free one (Rayleigh quotients over a smaller joint space)
  for (int i = 0; i < nf; ++i) EXPECT_LE(wc(i), wf(i) * (1 + 1e-12));
  // Rocco-Book sect. 5 give 288, 327, 1070, 1089 rad/s "in this configuration" (hydraulic actuators through a
  // parallelogram, which this torque-driven model does not have). Three of the four are the free fast system's
  // to 0.2 % (288.1, 326.6, 1088.5); its fourth is 1568, and the wall lowers all four (255.7, 317.6, 1015.4, 1520).
  EXPECT_NEAR(wf(0), 288.0, 0.002 * 288.0);
  EXPECT_NEAR(wf(1), 327.0, 0.002 * 327.0);
  EXPECT_NEAR(wf(2), 1089.0, 0.002 * 1089.0);
  std::printf("RALF fast frequencies [rad/s]: free %.1f %.1f %.1f %.1f, on the wall %.1f %.1f %.1f %.1f (seed: 288 327 1070 1089)\n",
              wf(0), wf(1), wf(2), wf(3), wc(0), wc(1), wc(2), wc(3));
}

// Bad input: a partition whose A_r1 is singular names the joint; no joint choice works on a straight arm
// pushing along itself; more surfaces than joints and parallel surfaces are refused.
TEST(CoordinatePartition, SingularPartitionsAndBadSurfacesAreErrors) {
  const MultilinkPlant plant(scenario_arm("ralf_rocco_book.yaml"));
  const Eigen::VectorXd straight = Eigen::VectorXd::Zero(plant.dofs());  // tip at (6.096, 0), moving only in y
  const TipConstraint radial(plant, {Surface{"end", Eigen::Vector2d(6.096, 0.0), Eigen::Vector2d(-1.0, 0.0)}});
  const std::string e1 = test::input_error_of([&] { CoordinatePartition::choose_dependent(radial, straight); });
  EXPECT_NE(e1.find("A_r1 is singular"), std::string::npos) << e1;
  const CoordinatePartition p1(radial, {0});
  Eigen::VectorXd z(p1.independent()), q = straight;
  p1.reduce(q, z);
  const std::string e2 = test::input_error_of([&] { p1.solve_positions(z, q); });
  EXPECT_NE(e2.find("dependent joint(s) 1"), std::string::npos) << e2;
  const std::string e3 = test::input_error_of([&] {
    TipConstraint(plant, {ralf_wall(), Surface{"floor", Eigen::Vector2d::Zero(), Eigen::Vector2d(0, 1)},
                          Surface{"roof", Eigen::Vector2d(0, 9), Eigen::Vector2d(1, -1)}});
  });
  EXPECT_NE(e3.find("only 2 joints"), std::string::npos) << e3;
  const std::string e4 = test::input_error_of([&] {
    TipConstraint(plant, {ralf_wall(), Surface{"back", Eigen::Vector2d(1, 0), Eigen::Vector2d(-2, 0)}});
  });
  EXPECT_NE(e4.find("parallel"), std::string::npos) << e4;
  const std::string e5 = test::input_error_of([&] { CoordinatePartition(TipConstraint(plant, {ralf_wall()}), {2}); });
  EXPECT_NE(e5.find("out of range"), std::string::npos) << e5;
}

}  // namespace
}  // namespace flexlink
