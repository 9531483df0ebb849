// Sensors as real rigs have them (#14 item 3): the strain-gauge deflection sensor (Quanser FLEXGAGE style) and the
// readings' resolution.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/sim/sensors.hpp"
#include "support/arms.hpp"
#include "support/errors.hpp"

namespace flexlink {

// The default calibration ℓ/(3h) is exact for a static tip load: a clamped link of two cubic Hermite elements with all
// four of their modes spans the load's cubic shape w = F x²(3ℓ − x)/(6EI), and the sensor at the base reads w(ℓ)/ℓ
// (and w(ℓ) in metres) to 1e-12 relative. For the Quanser blade (ℓ = 0.202 m, h = 0.635 mm) that calibration is the
// FLEXGAGE's 106.04 rad/strain to 0.05 %.
TEST(RigSensors, StrainDeflectionIsTheTipAngleOfAStaticLoad) {
  ArmSpec arm = test::deluca_panzer(4, BasisKind::Fem);
  arm.links[0].elements = 2;
  const OneLinkPlant plant(arm);
  const ModalBasis& b = plant.basis(0);
  const double l = b.length();
  const Eigen::MatrixXd K = plant.stiffness_matrix().bottomRightCorner(4, 4);
  const Eigen::VectorXd delta = K.ldlt().solve(b.shape(l, 0) * 1.0);  // generalised forces of a 1 N tip load
  Eigen::VectorXd q = Eigen::VectorXd::Zero(5);
  q.tail(4) = delta;
  SensorSpec s;
  s.kind = SensorKind::Deflection;
  s.half_thickness = 0.001;
  const double tip = b.shape(l, 0).dot(delta);
  const double angle = strain_deflection(s, l, plant.curvature(0, 0.0, q));
  EXPECT_NEAR(angle, tip / l, 1e-12 * std::abs(tip / l));
  s.deflection_metres = true;
  EXPECT_NEAR(strain_deflection(s, l, plant.curvature(0, 0.0, q)), tip, 1e-12 * std::abs(tip));
  EXPECT_NEAR(0.202 / (3.0 * 0.635e-3), 106.04, 0.05e-2 * 106.04);
}

// The encoders a controller reads: joint 2's joint_angle sensor's calibration (gain 1.02, bias 0.01 rad) on angle and
// rate, joint 1 without one read as it is; a sensor beyond the arm is named.
TEST(RigSensors, EncoderCalibrationIsTheJointAngleSensors) {
  SensorSpec enc;
  enc.name = "enc2";
  enc.kind = SensorKind::JointAngle;
  enc.joint = 2;
  enc.gain = 1.02;
  enc.bias = 0.01;
  const EncoderCalibration c({enc}, 2);
  EXPECT_EQ(c.angle(1, 0.5), 1.02 * 0.5 + 0.01);
  EXPECT_EQ(c.rate(1, 0.5), 1.02 * 0.5);
  EXPECT_EQ(c.angle(0, 0.5), 0.5);
  EXPECT_EQ(c.rate(0, -0.25), -0.25);
  EXPECT_EQ(test::input_error_of([&] { EncoderCalibration({enc}, 1); }), "sensor 'enc2': joint/link 2 out of range");
}

// resolution: every reading a multiple of it (the SRV02 logs' 3 decimals), and the controller reads the rounded value.
TEST(RigSensors, ResolutionRoundsTheReadings) {
  const Scenario s = parse_scenario(R"(links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 2, damping_ratio: 0.02}}
input: {type: step, amplitude: [0.05]}
sensors:
  - {name: hub, type: joint_angle, resolution: 0.001}
  - {name: tip_defl, type: deflection, half_thickness: 0.0005, unit: m, resolution: 0.001}
simulate: {duration: 1.0, output_rate: 100}
)");
  const SimulationResult r = simulate(s);
  const Eigen::MatrixXd y = r.sensors();
  double off = 0.0;
  for (Eigen::Index k = 0; k < y.rows(); ++k)
    for (Eigen::Index c = 0; c < 2; ++c) off = std::max(off, std::abs(y(k, c) * 1000.0 - std::round(y(k, c) * 1000.0)));
  EXPECT_LT(off, 1e-9);
  EXPECT_GT(y.col(0).cwiseAbs().maxCoeff(), 0.01) << "the arm moved";
  EXPECT_GT(y.col(1).cwiseAbs().maxCoeff(), 0.001) << "the link bent";
}

TEST(RigSensors, ScenarioErrorsSayWhatAndWhere) {
  const std::string links = R"(links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3},
     modes: {basis: unconstrained, count: 2}}
)";
  const auto error = [&](const std::string& rest) {
    return test::input_error_of([&] { parse_scenario(links + rest, "t.yaml"); });
  };
  EXPECT_NE(error("sensors:\n  - {name: a, type: deflection}\n").find("sensors[0].half_thickness: missing required key"), std::string::npos);
  EXPECT_NE(error("sensors:\n  - {name: a, type: deflection, half_thickness: 0.001, unit: deg}\n").find("sensors[0].unit"), std::string::npos);
  EXPECT_NE(error("sensors:\n  - {name: a, type: joint_angle, resolution: 0}\n").find("sensors[0].resolution: must be > 0"), std::string::npos);
  EXPECT_NE(error("sensors:\n  - {name: a, type: deflection, half_thickness: 0.001, position: 0.7}\n").find("sensors[0].position: the gauge must lie on link 1"),
            std::string::npos);
}

}  // namespace flexlink
