// Controller::update() must not allocate (controller.hpp): every built-in law, after reset(), through 100 updates —
// counted at malloc for the whole process (support/count_malloc.hpp; not under AddressSanitizer).
#include <gtest/gtest.h>

#include "flexlink/control/inversion.hpp"
#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/control/joint_pd.hpp"
#include "flexlink/control/state_feedback.hpp"
#include "flexlink/control/tip_regulation.hpp"
#include "flexlink/control/two_time_scale.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "support/count_malloc.hpp"
#include "support/paths.hpp"

namespace flexlink {
namespace {

long allocations_in_updates(Controller& c, const Plant& plant) {
  c.reset(plant);
  Measurement m;
  size_measurement(c, plant, m);
  m.q.setConstant(0.01);
  m.qd.setConstant(0.02);
  m.joint_angle.setConstant(0.1);
  m.joint_rate.setConstant(0.2);
  m.sensors.setConstant(1e-5);
  if (c.reads().contact_forces) m.contact_force = Eigen::VectorXd::Constant(1, 40.0);  // one surface (ralf_force_step)
  Eigen::VectorXd tau(plant.joints());
  c.update(m, tau);  // the first sample may take a different path: it must not allocate either
  const long before = test::g_heap_allocations;
  for (int k = 0; k < 100; ++k) {
    m.t = 1e-3 * k;
    c.update(m, tau);
  }
  EXPECT_TRUE(tau.allFinite()) << c.name();
  return test::g_heap_allocations - before;
}

TEST(ControllerAllocations, EveryBuiltInLawUpdatesWithoutAllocating) {
#if !FLEXLINK_COUNT_MALLOC
  GTEST_SKIP() << "allocations are not counted here (AddressSanitizer owns malloc)";
#else
  const std::string dir = test::source_dir() + "/data/scenarios/";
  for (const char* file : {"default.yaml", "vertical_two_link.yaml", "deluca_panzer_state_feedback.yaml", "deluca_panzer_observer.yaml",
                           "two_link_inversion.yaml", "two_link_inversion_feedforward.yaml", "two_link_two_time_scale.yaml",
                           "vertical_tip_regulation.yaml", "deluca_panzer_regulator.yaml",
                           "feliu_nested_loop_1992.yaml", "ralf_force_step.yaml", "ralf_force_step_chord.yaml"}) {
    const Scenario s = load_scenario(dir + file);
    const auto plant = make_plant(s.arm);
    const auto c = make_controller(s.controller, s.sensors, plant.get());
    ASSERT_TRUE(c) << file;
    EXPECT_EQ(allocations_in_updates(*c, *plant), 0) << file << " (" << c->name() << ")";
  }
  const long control = test::g_heap_allocations;
  std::vector<double> v(10);
  EXPECT_GT(test::g_heap_allocations, control) << "the counter misses allocations";
#endif
}

// The partitioned contact model's right-hand side (sim/contact_simulate.cpp's partitioned_rhs): Newton for q_r1,
// q̇ = Tż, z̈ and λ of (9)-(10) — no allocation after construction.
TEST(ControllerAllocations, ContactRightHandSideDoesNotAllocate) {
#if !FLEXLINK_COUNT_MALLOC
  GTEST_SKIP() << "allocations are not counted here (AddressSanitizer owns malloc)";
#else
  const Scenario s = load_scenario(test::source_dir() + "/data/scenarios/ralf_wall_contact.yaml");
  const MultilinkPlant plant(s.arm);
  const TipConstraint con(plant, {s.contact.surfaces[0].surface});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.dofs()), qd = q, qdd = q;
  q(0) = s.initial.theta[0], q(1) = s.initial.theta[1];
  const CoordinatePartition part(con, CoordinatePartition::choose_dependent(con, q));
  Eigen::VectorXd z(part.independent()), zd = Eigen::VectorXd::Constant(part.independent(), 0.01), zdd(part.independent()),
      lambda(1), u = Eigen::VectorXd::Constant(2, 100.0);
  part.reduce(q, z);
  part.solve_positions(z, q);
  const long before = test::g_heap_allocations;
  for (int k = 0; k < 100; ++k) {
    z(1) = 1e-4 * k;
    part.solve_positions(z, q);
    part.velocities(q, zd, qd);
    part.accelerations(q, qd, u, zdd, qdd, lambda);
  }
  EXPECT_EQ(test::g_heap_allocations - before, 0);
  EXPECT_TRUE(qdd.allFinite());
#endif
}

}  // namespace
}  // namespace flexlink
