// Controller::update() must not allocate (controller.hpp): every built-in law, after reset(), through 100 updates —
// counted at malloc for the whole process (support/count_malloc.hpp; not under AddressSanitizer).
#include <gtest/gtest.h>

#include "flexlink/control/inversion.hpp"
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
                           "feliu_nested_loop_1992.yaml"}) {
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

}  // namespace
}  // namespace flexlink
