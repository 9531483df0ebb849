// Joint PD regulation with gravity compensation (6.85)-(6.86), Theorem 6.1, through flexlink::simulate.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/paths.hpp"
#include "flexlink/control/joint_pd.hpp"
#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/tables.hpp"
#include "flexlink/io/run.hpp"

using namespace flexlink;

namespace {
Scenario vertical() {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/vertical_two_link.yaml");
  s.simulate.duration = 25.0;
  s.simulate.output_rate = 20.0;
  s.simulate.rtol = 1e-10;
  s.simulate.atol = 1e-12;
  return s;
}
}  // namespace

// Theorem 6.1 on the vertical two-link arm: PD + gravity compensation converges to q_d = (θ_d, δ_d), δ_d the
// static deflection under gravity at θ_d (1e-6 relative on δ, 1e-8 rad on θ); without the compensation the
// arm settles elsewhere (θ error > 1e-2 rad).
TEST(Regulation, PdWithGravityCompensationReachesStaticDeflection) {
  const Scenario s = vertical();
  const auto plant = make_plant(s.arm);
  Eigen::VectorXd q_d;
  equilibrium_gravity_torque(*plant, s.controller.setpoint, &q_d);
  const SimulationResult r = simulate(*plant, s);
  const int n = plant->joints(), ne = plant->dofs() - n;
  for (int j = 0; j < n; ++j)
    EXPECT_NEAR(r.table.column("theta" + std::to_string(j + 1)).back(), q_d(j), 1e-8) << "joint " << j + 1;
  Eigen::VectorXd delta(ne);
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int m = 0; m < plant->basis(i).size(); ++m)
      delta(k++) = r.table.column("delta" + std::to_string(i + 1) + "_" + std::to_string(m + 1)).back();
  EXPECT_GT(q_d.tail(ne).norm(), 1e-3);  // gravity really deflects the links
  EXPECT_LT((delta - q_d.tail(ne)).norm(), 1e-6 * q_d.tail(ne).norm());
  // K δ_d + g_δ(q_d) = 0 at the equilibrium found
  Eigen::VectorXd g(plant->dofs());
  plant->gravity_vector(q_d, g);
  const Eigen::VectorXd residual = plant->stiffness_matrix().bottomRightCorner(ne, ne) * q_d.tail(ne) + g.tail(ne);
  EXPECT_LT(residual.norm(), 1e-10 * g.tail(ne).norm());

  Scenario plain = s;
  plain.controller.gravity_compensation = false;
  const SimulationResult off = simulate(*plant, plain);
  EXPECT_GT(std::abs(off.table.column("theta1").back() - q_d(0)), 1e-2);
}

// Arm frequencies at a configuration: for one link with joints clamped they are the constrained-mode
// frequencies of a clamped basis (the basis's own, 1e-10), and with joints free the unconstrained ones
// when the basis is unconstrained (1e-10).
TEST(Regulation, ArmFrequencyTable) {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/deluca_panzer_2008.yaml");
  const auto plant = make_plant(s.arm);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(plant->dofs());
  const CsvTable free = arm_frequency_table(*plant, q, false);
  for (int i = 0; i < plant->basis(0).size(); ++i)
    EXPECT_NEAR(free.columns[1][i] / plant->basis(0).omega(i), 1.0, 1e-10);
  s.arm.links[0].modes.basis = BasisKind::Constrained;
  const auto clamped_plant = make_plant(s.arm);
  const CsvTable clamped = arm_frequency_table(*clamped_plant, q, true);
  for (int i = 0; i < clamped_plant->basis(0).size(); ++i)
    EXPECT_NEAR(clamped.columns[1][i] / clamped_plant->basis(0).omega(i), 1.0, 1e-10);
}

// Gravity compensation on a pinned arm (RALF, pinned-pinned links: the torque also drives the flexible
// equations, B_δ = φ'(0) ≠ 0, and the encoder reads θ + φ'(0)ᵀδ): started at the equilibrium
// equilibrium_gravity_torque() finds, PD + compensation must stay there — the hub angles at their set points
// (1e-9 rad), δ at δ_d (1e-9 relative), at rest. The flexible rows hold: K δ_d + g_δ = B_δᵀ u_d (1e-10).
TEST(Regulation, GravityCompensationHoldsAPinnedArmAtItsSetPoint) {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/ralf_rocco_book.yaml");
  const auto plant = make_plant(s.arm);
  const int n = plant->joints(), nq = plant->dofs(), ne = nq - n;
  Eigen::VectorXd q_d;
  const Eigen::VectorXd u_d = equilibrium_gravity_torque(*plant, s.controller.setpoint, &q_d);
  for (int j = 0; j < n; ++j) EXPECT_NEAR(plant->joint_angle(j, q_d), s.controller.setpoint[j], 1e-12);
  Eigen::VectorXd g(nq);
  plant->gravity_vector(q_d, g);
  const Eigen::MatrixXd Bt = dynamic_cast<const MultilinkPlant&>(*plant).input_matrix();
  const Eigen::VectorXd flexible = (plant->stiffness_matrix() * q_d + g - Bt * u_d).tail(ne);
  EXPECT_GT(Bt.bottomRows(ne).norm(), 1e-3) << "a pinned basis feeds the flexible equations";
  EXPECT_LT(flexible.norm(), 1e-10 * g.norm());
  s.initial.theta.assign(q_d.data(), q_d.data() + n);
  s.initial.delta.assign(q_d.data() + n, q_d.data() + nq);
  s.simulate.duration = 2.0;
  s.simulate.output_rate = 50.0;
  s.simulate.rtol = 1e-10;
  s.simulate.atol = 1e-12;
  const SimulationResult r = simulate(*plant, s);
  const Eigen::RowVectorXd q_end = r.q().bottomRows(1);
  for (int j = 0; j < n; ++j)
    EXPECT_NEAR(plant->joint_angle(j, q_end.transpose()), s.controller.setpoint[j], 1e-9) << "joint " << j + 1;
  EXPECT_LT((q_end.tail(ne).transpose() - q_d.tail(ne)).norm(), 1e-9 * q_d.tail(ne).norm());
  EXPECT_LT(r.qd().bottomRows(1).norm(), 1e-8);
}

// ---- Theorem 6.1 with (6.87) satisfied: kp = 100 on both joints (α of (6.83) is 55 N m/rad here, λ_min(K) 102) ----

namespace {
Scenario theorem61() {
  Scenario s = vertical();
  s.controller.kp = {100.0, 100.0};
  s.controller.rate = 0.0;  // the continuous law of the theorem
  return s;
}

// V of (6.92): ½q̇ᵀHq̇ + ½(q_d − q)ᵀK_q(q_d − q) + U_g(q) − U_g(q_d) + (q_d − q)ᵀg(q_d), K_q = diag(K_P, K).
struct Lyapunov61 {
  const Plant& plant;
  Eigen::VectorXd q_d, kp, g_d;
  Eigen::MatrixXd K;
  double gravity_energy(const Eigen::VectorXd& q) const {
    const int n = plant.joints();
    return plant.potential_energy(q) - 0.5 * q.tail(q.size() - n).dot(K * q.tail(q.size() - n));
  }
  double operator()(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    const int n = plant.joints();
    const Eigen::VectorXd e = q_d - q;
    return plant.kinetic_energy(q, qd) + 0.5 * e.head(n).dot(kp.cwiseProduct(e.head(n))) +
           0.5 * e.tail(e.size() - n).dot(K * e.tail(e.size() - n)) + gravity_energy(q) - gravity_energy(q_d) + e.dot(g_d);
  }
};
}  // namespace

TEST(Regulation, Theorem61ConvergesFromTwentyRandomStatesAndVNeverIncreases) {
  // 20 initial states: θ uniform over a full turn per joint, rates in ±1 rad/s, links straight at rest (seed 61).
  // Each run: 40 s of the continuous PD + gravity compensation; the end within 1e-6 rad of θ_d and 1e-6 relative
  // of δ_d; V of (6.92) along the rows never rises by more than 1e-9 of V(0) (the integrator's tolerance).
  Scenario s = theorem61();
  const auto plant = make_plant(s.arm);
  const int n = plant->joints(), nq = plant->dofs(), ne = nq - n;
  ASSERT_TRUE(pd_stability(*plant, s.controller.kp).holds());
  Lyapunov61 V{*plant, {}, Eigen::Vector2d(100.0, 100.0), Eigen::VectorXd(nq), plant->stiffness_matrix().bottomRightCorner(ne, ne)};
  equilibrium_gravity_torque(*plant, s.controller.setpoint, &V.q_d);
  plant->gravity_vector(V.q_d, V.g_d);
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> turn(-M_PI, M_PI), rate(-1.0, 1.0);
  s.simulate.duration = 40.0;
  for (int trial = 0; trial < 20; ++trial) {
    s.initial.theta = {turn(rng), turn(rng)};
    s.initial.theta_dot = {rate(rng), rate(rng)};
    const SimulationResult r = simulate(*plant, s);
    const Eigen::MatrixXd q = r.q(), qd = r.qd();
    const Eigen::Index last = q.rows() - 1;
    for (int j = 0; j < n; ++j) EXPECT_NEAR(q(last, j), V.q_d(j), 1e-6) << "trial " << trial << ", joint " << j + 1;
    EXPECT_LT((q.row(last).tail(ne).transpose() - V.q_d.tail(ne)).norm(), 1e-6 * V.q_d.tail(ne).norm()) << "trial " << trial;
    const double v0 = V(q.row(0).transpose(), qd.row(0).transpose());
    double previous = v0, worst_rise = 0.0;
    for (Eigen::Index k = 1; k <= last; ++k) {
      const double v = V(q.row(k).transpose(), qd.row(k).transpose());
      worst_rise = std::max(worst_rise, v - previous);
      previous = v;
    }
    EXPECT_LE(worst_rise, 1e-9 * v0) << "trial " << trial;
    EXPECT_GE(previous, -1e-12 * v0);  // V ≥ 0, vanishing at q_d
  }
}

TEST(Regulation, Theorem61LyapunovDerivativeIsTheDissipation) {
  // (6.94): V̇ = −θ̇ᵀK_Dθ̇ − δ̇ᵀDδ̇ at 10 random states, V̇ the derivative of (6.92) along the closed-loop vector field
  // (q̈ from forward_dynamics under the PD torque (6.85)) — to 1e-8 relative to the dissipation's terms. Checks the
  // law, the gravity compensation (6.86) and the model's energy balance (H, Ḣ, g, K against forward_dynamics).
  const Scenario s = theorem61();
  const auto plant = make_plant(s.arm);
  const int n = plant->joints(), nq = plant->dofs(), ne = nq - n;
  Lyapunov61 V{*plant, {}, Eigen::Vector2d(100.0, 100.0), Eigen::VectorXd(nq), plant->stiffness_matrix().bottomRightCorner(ne, ne)};
  const Eigen::VectorXd u_d = equilibrium_gravity_torque(*plant, s.controller.setpoint, &V.q_d);
  plant->gravity_vector(V.q_d, V.g_d);
  const Eigen::MatrixXd D = linearize(*plant, V.q_d).D.bottomRightCorner(ne, ne);
  const Eigen::Vector2d kd(s.controller.kd[0], s.controller.kd[1]);
  auto qdd_of = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    Eigen::VectorXd u(n), qdd(nq);
    for (int j = 0; j < n; ++j) u(j) = V.kp(j) * (V.q_d(j) - q(j)) - kd(j) * qd(j) + u_d(j);  // (6.85)
    plant->forward_dynamics(q, qd, u, qdd);
    return qdd;
  };
  std::mt19937_64 rng(94);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(nq), qd(nq);
    for (int i = 0; i < nq; ++i) q(i) = i < n ? normal(rng) : 0.01 * normal(rng), qd(i) = i < n ? normal(rng) : 0.1 * normal(rng);
    const Eigen::VectorXd qdd = qdd_of(q, qd);
    // (6.93)'s first line: V̇ = q̇ᵀ(Hq̈ + ½Ḣq̇) − q̇ᵀK_q(q_d − q) + q̇ᵀ(g(q) − g(q_d)), with Ḣ = dH(q + εq̇)/dε by a
    // 5-point difference (step 1e-3: truncation ~1e-13, H being smooth of order 1 in q)
    auto H_at = [&](double e) {
      Eigen::MatrixXd H(nq, nq);
      plant->inertia_matrix(q + e * qd, H);
      return H;
    };
    const double h = 1e-3;
    const Eigen::MatrixXd H = H_at(0.0), H_dot = (-H_at(2 * h) + 8 * H_at(h) - 8 * H_at(-h) + H_at(-2 * h)) / (12 * h);
    Eigen::VectorXd g(nq), Kq_e(nq);
    plant->gravity_vector(q, g);
    const Eigen::VectorXd e = V.q_d - q;
    Kq_e << V.kp.cwiseProduct(e.head(n)), V.K * e.tail(ne);
    const double v_dot = qd.dot(H * qdd + 0.5 * H_dot * qd) - qd.dot(Kq_e) + qd.dot(g - V.g_d);
    const Eigen::VectorXd thd = qd.head(n), dd = qd.tail(ne);
    const double theta_part = thd.dot(kd.cwiseProduct(thd)), delta_part = dd.dot(D * dd);
    EXPECT_NEAR(v_dot, -theta_part - delta_part, 1e-8 * (theta_part + delta_part)) << "trial " << trial;
  }
}

TEST(Regulation, Alpha683BoundsTheGravityJacobianAndViolatingGainsAreWarned) {
  // α of (6.83) (pd_stability) is at least the spectral norm of ∂g/∂q at 200 random configurations with δ at the
  // static deflection (within 5 %: α is a grid maximum); the shipped gains (kp 20, 10) violate (6.87) and the
  // summary says so; kp 100 satisfies it and the summary says that.
  Scenario s = vertical();
  const auto plant = make_plant(s.arm);
  const PdStability c = pd_stability(*plant, s.controller.kp);
  std::mt19937_64 rng(83);
  std::uniform_real_distribution<double> turn(-M_PI, M_PI);
  double sampled = 0.0;
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd theta(2);
    theta << turn(rng), turn(rng);
    sampled = std::max(sampled, gravity_jacobian(*plant, static_equilibrium(*plant, theta)).operatorNorm());
  }
  EXPECT_GE(c.alpha, 0.95 * sampled);
  EXPECT_LE(c.alpha, 1.5 * sampled);
  EXPECT_FALSE(c.holds());
  s.simulate.duration = 0.5;
  const std::string warned = simulation_summary(*plant, s, simulate(*plant, s), "");
  EXPECT_NE(warned.find("WARNING: 6.87 fails, lambda_min(K_P) 10 <= alpha"), std::string::npos) << warned;
  const Scenario good = theorem61();
  EXPECT_TRUE(pd_stability(*plant, good.controller.kp).holds());
  Scenario brief = good;
  brief.simulate.duration = 0.5;
  EXPECT_NE(simulation_summary(*plant, brief, simulate(*plant, brief), "").find("(6.87 holds: lambda_min(K_P) 100"), std::string::npos);
  // no gravity: α = 0
  EXPECT_EQ(pd_stability(*make_plant(load_scenario(test::source_dir() + "/data/scenarios/two_link_flexible_forearm.yaml").arm), {1.0}).alpha, 0.0);
}
