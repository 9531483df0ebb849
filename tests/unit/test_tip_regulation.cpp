// End-effector regulation under gravity (seed 000 (6.98)): the hub angles of the deflected arm whose tip is at p_d,
// held by the joint PD with gravity compensation.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/control/tip_regulation.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "support/paths.hpp"

namespace flexlink {
namespace {

TEST(TipRegulation, SettlesTheTipAtItsTargetUnderGravity) {
  // vertical_tip_regulation.yaml: after 40 s the tip is at p_d = (0.55, 0.6) m to 1e-6 m (measured 1e-14); the
  // rigid arm's inverse kinematics (the Newton start) would leave the deflected tip more than 1 mm away.
  const Scenario s = load_scenario(test::source_dir() + "/data/scenarios/vertical_tip_regulation.yaml");
  const auto plant = make_plant(s.arm);
  const SimulationResult r = simulate(*plant, s);
  const double x = r.table.column("tip_x").back(), y = r.table.column("tip_y").back();
  EXPECT_NEAR(x, 0.55, 1e-6);
  EXPECT_NEAR(y, 0.6, 1e-6);
  // the rigid solution (elbow negative) on the deflected arm
  const double l = 0.5, c2 = (0.55 * 0.55 + 0.6 * 0.6 - 2 * l * l) / (2 * l * l), th2 = -std::acos(c2);
  const double th1 = std::atan2(0.6, 0.55) - std::atan2(l * std::sin(th2), l + l * std::cos(th2));
  Eigen::VectorXd q;
  equilibrium_gravity_torque(*plant, {th1, th2}, &q);
  EXPECT_GT((plant->point_position(1, l, q) - Eigen::Vector2d(0.55, 0.6)).norm(), 1e-3) << "gravity sags the rigid solution";
  EXPECT_NE(r.controller.find("tip regulation to (0.55, 0.6) m"), std::string::npos) << r.controller;
}

TEST(TipRegulation, OutOfReachIsAnErrorNamingTheLaw) {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/vertical_tip_regulation.yaml");
  s.controller.tip = {1.5, 0.0};
  const auto plant = make_plant(s.arm);
  const auto c = make_controller(s.controller, s.sensors, plant.get());
  try {
    c->reset(*plant);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("controller 'tip_regulation': the tip position is out of the arm's reach", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace flexlink
