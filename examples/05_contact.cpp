// 05 — contact: RALF (Rocco-Book, seed 001) held on the wall x = −3.6 m by a joint PD that aims 5 mm behind it;
// the partitioned ODE on CVODE and the index-2 DAE on IDA give the same normal force; prints it and the tip's gap.
#include <cmath>
#include <cstdio>
#include <flexlink/flexlink.hpp>

int main(int argc, char** argv) {
  const flexlink::Scenario s =
      flexlink::load_scenario(argc > 1 ? argv[1] : FLEXLINK_EXAMPLE_DATA "/scenarios/ralf_wall_contact.yaml");
  const flexlink::MultilinkPlant plant(s.arm);  // contact needs the multilink kinematics (tip on the surface)
  flexlink::SimulationSetup setup = flexlink::simulation_setup(s);  // initial state, options and the contact section
  setup.options.duration = 0.5;
  double force[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k) {
    setup.contact.method = k == 0 ? flexlink::ContactMethod::Partitioned : flexlink::ContactMethod::Dae;
    const auto pd = flexlink::make_controller(s.controller, s.sensors, &plant);
    const flexlink::SimulationResult r = flexlink::simulate(plant, setup, pd.get());
    const Eigen::MatrixXd lambda = r.contact_forces();  // rows × surfaces [N]
    force[k] = lambda(lambda.rows() - 1, 0);
    std::printf("%s: normal force %.4f N at %.2f s, gap %.2e m, %zu makes/breaks\n", k == 0 ? "partitioned" : "dae",
                force[k], r.t()(r.t().size() - 1), r.table.column("gap1").back(), r.contact_events.size());
  }
  return std::abs(force[0] - force[1]) < 1e-4 * std::abs(force[0]) && force[0] > 0.0 ? 0 : 1;
}
