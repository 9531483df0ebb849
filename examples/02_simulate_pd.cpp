// 02 — simulate with a PD: the De Luca-Panzer arm moved to 0.5 rad by the built-in joint PD (6.85), sampled
// at 1 kHz, with a strain gauge near the hub; prints the final hub angle and writes the CSV.
#include <cmath>
#include <cstdio>
#include <flexlink/flexlink.hpp>

int main(int argc, char** argv) {
  // a scenario file gives the same: flexlink::load_scenario("data/scenarios/default.yaml")
  flexlink::Scenario s = flexlink::load_scenario(argc > 1 ? argv[1] : FLEXLINK_EXAMPLE_DATA "/scenarios/default.yaml");
  const auto plant = flexlink::make_plant(s.arm);
  flexlink::JointPdGains gains;
  gains.kp = {1.0};          // N m/rad
  gains.kd = {0.5};          // N m s/rad
  gains.setpoint = {0.5};    // rad
  gains.rate = 1000.0;       // Hz, zero-order hold
  flexlink::JointPd pd(gains);
  const flexlink::SimulationSetup setup = flexlink::simulation_setup(s);  // 6 s, the scenario's sensors
  const flexlink::SimulationResult r = flexlink::simulate(*plant, setup, &pd);
  const Eigen::MatrixXd q = r.q();
  std::printf("%ld rows; final hub angle %.4f rad, final strain %.3g\n", static_cast<long>(q.rows()), q(q.rows() - 1, 0),
              r.sensors()(q.rows() - 1, 1));
  flexlink::write_csv(r.table, "pd.csv");
  return std::abs(q(q.rows() - 1, 0) - 0.5) < 0.01 ? 0 : 1;  // Coulomb friction leaves a few mrad
}
