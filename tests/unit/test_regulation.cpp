// Joint PD regulation with gravity compensation (6.85)-(6.86), Theorem 6.1, through flexlink::simulate.
#include <gtest/gtest.h>

#include <cmath>

#include "support/paths.hpp"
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
