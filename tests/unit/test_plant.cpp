// Model and data apart (plant.hpp): a plant's evaluation buffers are a PlantWorkspace, so one plant serves several
// threads. Checked where it matters to a user: simulate() on one shared plant from four threads at once gives, bit for
// bit, what four serial runs give — with every sensor kind read, and a controller that evaluates the model in
// update(). Before the split the plant's scratch was shared, and the same runs in threads differed (session 14's note).
#include <gtest/gtest.h>

#include <thread>

#include "flexlink/control/inversion.hpp"
#include "flexlink/control/joint_pd.hpp"
#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/sim/simulate.hpp"
#include "support/arms.hpp"

namespace flexlink {
namespace {

constexpr int kRuns = 4;

SensorSpec sensor(const std::string& name, SensorKind kind, int link, double x) {
  SensorSpec s;
  s.name = name;
  s.kind = kind;
  s.link = link;
  s.joint = link;
  s.position = x;
  s.half_thickness = 1e-3;
  return s;
}

// Run k: its own set point and its own gauge positions (OneLinkPlant's workspace caches the shapes at the last x).
SimulationSetup setup_for(int k, int links) {
  SimulationSetup s;
  s.options.duration = 0.4;
  s.options.output_rate = 500.0;
  s.options.rtol = 1e-8;
  s.options.atol = 1e-10;
  s.energy = true;
  s.sensors = {sensor("hub", SensorKind::JointAngle, 1, 0.0), sensor("strain", SensorKind::Strain, links, 0.02 + 0.03 * k),
               sensor("camera", SensorKind::PointAngle, links, 0.2 + 0.05 * k), sensor("tip", SensorKind::TipPosition, links, 0.0),
               sensor("acc", SensorKind::TipAcceleration, links, 0.0)};
  return s;
}

// Four runs on `plant` under `make_controller(k)`, serially and then from four threads at once: the same bits.
template <class MakeController>
void expect_threads_as_serial(const Plant& plant, MakeController make_controller) {
  std::vector<CsvTable> serial(kRuns), threaded(kRuns);
  for (int k = 0; k < kRuns; ++k) {
    auto c = make_controller(k);
    serial[static_cast<std::size_t>(k)] = simulate(plant, setup_for(k, plant.joints()), c.get()).table;
  }
  std::vector<std::string> failed(kRuns);  // what a run threw (a shared scratch made H indefinite before the split)
  std::vector<std::thread> pool;
  for (int k = 0; k < kRuns; ++k)
    pool.emplace_back([&, k] {
      try {
        auto c = make_controller(k);
        threaded[static_cast<std::size_t>(k)] = simulate(plant, setup_for(k, plant.joints()), c.get()).table;
      } catch (const std::exception& e) {
        failed[static_cast<std::size_t>(k)] = e.what();
      }
    });
  for (std::thread& t : pool) t.join();
  for (int k = 0; k < kRuns; ++k) ASSERT_EQ(failed[static_cast<std::size_t>(k)], "") << "run " << k;
  for (int k = 0; k < kRuns; ++k) {
    const CsvTable &a = serial[static_cast<std::size_t>(k)], &b = threaded[static_cast<std::size_t>(k)];
    ASSERT_EQ(a.names, b.names);
    ASSERT_GT(a.columns.front().size(), 100u);
    for (std::size_t c = 0; c < a.columns.size(); ++c) EXPECT_EQ(a.columns[c], b.columns[c]) << "run " << k << ", " << a.names[c];
  }
  // the runs differ from each other, so a run that read another's buffers would show
  EXPECT_NE(serial[0].columns[1], serial[1].columns[1]);
}

TEST(Plant, OneMultilinkPlantServesFourThreadsAsFourSerialRunsDo) {
  const MultilinkPlant plant(test::two_link());
  // the inversion law evaluates forward_dynamics of its model in every update (sampled at 500 Hz)
  expect_threads_as_serial(plant, [](int k) {
    InversionGains g;
    g.kp = {400.0};
    g.kd = {40.0};
    g.setpoint = {0.2 + 0.1 * k, -0.1 * k};
    g.rate = 500.0;
    return std::make_unique<Inversion>(g);
  });
}

TEST(Plant, OneOneLinkPlantServesFourThreadsAsFourSerialRunsDo) {
  ArmSpec arm = test::deluca_panzer(3);
  arm.joints[0].friction.coulomb = 0.005;  // tanh Coulomb friction: the run goes through CVODE's right-hand side
  const OneLinkPlant plant(arm);
  expect_threads_as_serial(plant, [](int k) {
    JointPdGains g;
    g.kp = {2.0};
    g.kd = {0.3};
    g.setpoint = {0.3 + 0.2 * k};
    g.rate = 1000.0;
    return std::make_unique<JointPd>(g);
  });
}

// A workspace's own evaluation is the plant's own workspace's, bit for bit; another plant's workspace is refused.
TEST(Plant, AWorkspaceEvaluatesAsThePlantsOwnAndOnlyForItsPlant) {
  const MultilinkPlant plant(test::three_link()), other(test::two_link());
  const auto ws = plant.make_workspace();
  EXPECT_EQ(&ws->plant(), &plant);
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(plant.dofs(), -0.3, 0.4), qd = Eigen::VectorXd::LinSpaced(plant.dofs(), 0.5, -0.2);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(plant.joints(), 0.1);
  Eigen::VectorXd a(plant.dofs()), b(plant.dofs());
  plant.forward_dynamics(*ws, q, qd, u, a);
  plant.forward_dynamics(q, qd, u, b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(plant.kinetic_energy(*ws, q, qd), plant.kinetic_energy(q, qd));
  EXPECT_EQ(plant.curvature(*ws, 1, 0.2, q), plant.curvature(1, 0.2, q));
  const auto foreign = other.make_workspace();
  try {
    plant.forward_dynamics(*foreign, q, qd, u, a);
    FAIL() << "another plant's workspace was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("made by another plant"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flexlink
