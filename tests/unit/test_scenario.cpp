// Scenario contract v1: good scenarios load with the right numbers; every malformed scenario under
// tests/scenarios/malformed/ fails with a one-line message naming the key path and the line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/paths.hpp"
#include "support/temp_dir.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using flexlink::InputError;

const fs::path kMalformedDir = fs::path(flexlink::test::test_data_dir()) / "scenarios" / "malformed";

using flexlink::test::TempDir;

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

//! The message of the InputError that parsing `text` throws ("" if it throws none).
std::string error_of(const std::string& text, const std::string& origin = "test.yaml",
                     const std::string& base_dir = ".") {
  try {
    flexlink::parse_scenario(text, origin, base_dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* const kDesignMinimal = R"(name: deluca_panzer_2008
gravity: [0.0, 0.0]            # m/s^2 in the plane of motion; [0, -9.81] for a vertical plane
links:
  - length: 0.7                # m
    linear_density: 2.975      # kg/m   (or density + area)
    flexural_rigidity: 2.4507  # N m^2  (or youngs_modulus + area_moment)
    hub: {mass: 0.0, inertia: 1.95e-3}
    modes: {basis: unconstrained, count: 3, damping_ratio: [0.0, 0.0, 0.0]}
payload: {mass: 0.117, inertia: 0.0}
joints:
  - {friction: {viscous: 0.0, coulomb: 0.0}}
)";

// ---- malformed files -----------------------------------------------------------------------------

struct Expectation {
  std::string key_path;
  int line = 0;
};

//! First line of a malformed file: "# expect: KEY.PATH LINE" (the key path may contain spaces).
Expectation read_expectation(const fs::path& file) {
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  const std::string tag = "# expect: ";
  Expectation e;
  if (first.rfind(tag, 0) != 0) return e;
  const std::string rest = first.substr(tag.size());
  const std::size_t space = rest.find_last_of(' ');
  if (space == std::string::npos) return e;
  e.key_path = rest.substr(0, space);
  e.line = std::atoi(rest.c_str() + space + 1);
  return e;
}

std::vector<std::string> malformed_files() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(kMalformedDir, ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class MalformedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(MalformedScenario, ThrowsOneLineMessageNamingKeyAndLine) {
  const fs::path file = kMalformedDir / GetParam();
  const Expectation expected = read_expectation(file);
  ASSERT_FALSE(expected.key_path.empty()) << file << ": first line must be '# expect: KEY.PATH LINE'";
  ASSERT_GT(expected.line, 0) << file;

  std::string message;
  try {
    flexlink::load_scenario(file.string());
    FAIL() << file << " was accepted";
  } catch (const InputError& e) {
    message = e.what();
  }
  SCOPED_TRACE(message);
  EXPECT_EQ(message.find('\n'), std::string::npos) << "message is not one line";
  EXPECT_NE(message.find(":" + std::to_string(expected.line) + ":"), std::string::npos);
  // Stricter than "contains": the message is FILE:LINE:COL: KEY.PATH: what, with these FILE, LINE, KEY.PATH.
  const std::string prefix = file.string() + ":" + std::to_string(expected.line) + ":";
  ASSERT_EQ(message.rfind(prefix, 0), 0u) << "expected to start with " << prefix;
  std::size_t i = prefix.size();
  const std::size_t column_start = i;
  while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i]))) ++i;
  EXPECT_GT(i, column_start) << "no column number";
  const std::string key = ": " + expected.key_path + ": ";
  EXPECT_EQ(message.compare(i, key.size(), key), 0)
      << "key path '" << expected.key_path << "' is not where the message names its key";
  EXPECT_GT(message.size(), i + key.size()) << "no explanation after the key path";
}

INSTANTIATE_TEST_SUITE_P(Files, MalformedScenario, ::testing::ValuesIn(malformed_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = fs::path(info.param).stem().string();
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

TEST(MalformedScenarioFolder, HoldsAtLeast25Files) { EXPECT_GE(malformed_files().size(), 25u) << kMalformedDir; }

// ---- good scenarios ------------------------------------------------------------------------------

TEST(Scenario, DesignMinimalLoadsWithTheRightNumbers) {
  const flexlink::Scenario s = flexlink::parse_scenario(kDesignMinimal);
  EXPECT_EQ(s.name, "deluca_panzer_2008");
  EXPECT_EQ(s.path, "");
  EXPECT_EQ(s.arm.gravity.x(), 0.0);
  EXPECT_EQ(s.arm.gravity.y(), 0.0);
  ASSERT_EQ(s.arm.links.size(), 1u);
  const flexlink::LinkSpec& link = s.arm.links[0];
  EXPECT_DOUBLE_EQ(link.length, 0.7);
  EXPECT_DOUBLE_EQ(link.linear_density, 2.975);
  EXPECT_DOUBLE_EQ(link.flexural_rigidity, 2.4507);
  EXPECT_DOUBLE_EQ(link.hub.mass, 0.0);
  EXPECT_DOUBLE_EQ(link.hub.inertia, 1.95e-3);
  EXPECT_EQ(link.modes.basis, flexlink::BasisKind::Unconstrained);
  EXPECT_EQ(link.modes.count, 3);
  EXPECT_EQ(link.modes.damping_ratio, std::vector<double>(3, 0.0));
  EXPECT_DOUBLE_EQ(s.arm.payload.mass, 0.117);
  EXPECT_DOUBLE_EQ(s.arm.payload.inertia, 0.0);
  ASSERT_EQ(s.arm.joints.size(), 1u);
  EXPECT_EQ(s.arm.joints[0].friction.viscous, 0.0);
  EXPECT_EQ(s.arm.joints[0].friction.coulomb, 0.0);
  EXPECT_EQ(s.arm.joints[0].friction.coulomb_velocity, flexlink::JointFrictionSpec{}.coulomb_velocity);
  // Optional sections absent: zeros of the right size and nothing active.
  EXPECT_EQ(s.initial.theta, std::vector<double>(1, 0.0));
  EXPECT_EQ(s.initial.theta_dot, std::vector<double>(1, 0.0));
  EXPECT_EQ(s.initial.delta, std::vector<double>(3, 0.0));
  EXPECT_EQ(s.initial.delta_dot, std::vector<double>(3, 0.0));
  EXPECT_EQ(s.input.kind, flexlink::InputKind::None);
  EXPECT_EQ(s.controller.kind, flexlink::ControllerKind::None);
  EXPECT_TRUE(s.sensors.empty());
  EXPECT_TRUE(s.output.file.empty());
  EXPECT_FALSE(s.output.energy);
}

TEST(Scenario, DensityTimesAreaAndYoungsModulusTimesAreaMoment) {
  const flexlink::Scenario s = flexlink::parse_scenario(R"(links:
  - length: 0.5
    density: 2700.0
    area: 1.0e-4
    youngs_modulus: 7.0e10
    area_moment: 8.33e-12
    modes: {basis: constrained, count: 2}
)");
  ASSERT_EQ(s.arm.links.size(), 1u);
  EXPECT_DOUBLE_EQ(s.arm.links[0].linear_density, 2700.0 * 1.0e-4);
  EXPECT_DOUBLE_EQ(s.arm.links[0].flexural_rigidity, 7.0e10 * 8.33e-12);
  EXPECT_EQ(s.arm.links[0].modes.basis, flexlink::BasisKind::Constrained);
}

TEST(Scenario, ScalarDampingRatioAppliesToEveryMode) {
  const flexlink::Scenario s = flexlink::parse_scenario(R"(links:
  - {length: 1.0, linear_density: 1.0, flexural_rigidity: 1.0, modes: {basis: unconstrained, count: 4, damping_ratio: 0.02}}
)");
  EXPECT_EQ(s.arm.links[0].modes.damping_ratio, std::vector<double>(4, 0.02));
}

TEST(Scenario, DefaultsWhenSectionsAreAbsent) {
  const flexlink::Scenario s = flexlink::parse_scenario(R"(links:
  - {length: 1.0, linear_density: 1.0, flexural_rigidity: 1.0, modes: {basis: unconstrained, count: 1}}
  - {length: 0.5, linear_density: 0.5, flexural_rigidity: 0.5, modes: {basis: constrained, count: 2}}
)",
                                                        "configs/my_arm.yaml", "configs");
  EXPECT_EQ(s.name, "my_arm");  // the file stem
  EXPECT_EQ(s.arm.gravity, Eigen::Vector2d::Zero());
  ASSERT_EQ(s.arm.joints.size(), 2u);  // one frictionless joint per link
  for (const auto& joint : s.arm.joints) {
    EXPECT_EQ(joint.friction.viscous, 0.0);
    EXPECT_EQ(joint.friction.coulomb, 0.0);
  }
  EXPECT_EQ(s.arm.links[0].hub.mass, 0.0);
  EXPECT_EQ(s.arm.links[0].hub.inertia, 0.0);
  EXPECT_EQ(s.arm.links[1].modes.damping_ratio, std::vector<double>(2, 0.0));
  EXPECT_EQ(s.arm.payload.mass, 0.0);
  EXPECT_EQ(s.initial.theta.size(), 2u);
  EXPECT_EQ(s.initial.delta, std::vector<double>(3, 0.0));  // 1 + 2 modes
  const flexlink::SimulationOptions defaults;
  EXPECT_EQ(s.simulate.duration, defaults.duration);
  EXPECT_EQ(s.simulate.integrator, defaults.integrator);
  EXPECT_EQ(s.simulate.rtol, defaults.rtol);
  EXPECT_EQ(s.simulate.atol, defaults.atol);
  EXPECT_EQ(s.simulate.output_rate, defaults.output_rate);
  EXPECT_EQ(s.simulate.max_step, defaults.max_step);
  EXPECT_EQ(s.simulate.max_steps, defaults.max_steps);
  EXPECT_EQ(flexlink::parse_scenario(R"(links: [{length: 1, linear_density: 1, flexural_rigidity: 1,
                                                  modes: {basis: constrained, count: 1}}])")
                .name,
            "scenario");  // no file to take a stem from
}

TEST(Scenario, FullScenarioWithEveryOptionalSection) {
  const flexlink::Scenario s = flexlink::parse_scenario(R"(name: two_link_vertical
gravity: [0.0, -9.81]
links:
  - length: 0.5
    linear_density: 0.27
    flexural_rigidity: 0.583
    hub: {mass: 1.0, inertia: 0.01}
    modes: {basis: constrained, count: 2, damping_ratio: [0.01, 0.02]}
  - length: 0.4
    linear_density: 0.2
    flexural_rigidity: 0.4
    hub: {mass: 0.5, inertia: 0.002}
    modes: {basis: unconstrained, count: 1}
payload: {mass: 0.1, inertia: 1.0e-4}
joints:
  - {friction: {viscous: 0.05, coulomb: 0.02, coulomb_velocity: 0.01}}
  - {}
initial: {theta: [0.3, -0.5], theta_dot: [0.1, 0.0], delta: [0.001, 0.0, -0.002], delta_dot: [0, 0, 1]}
input: {type: pulse, amplitude: [1.2, -0.4], start: 0.1, duration: 0.25}
controller: {type: joint_pd, kp: [40.0, 20.0], kd: [4.0, 2.0], setpoint: [1.0, 0.5], rate: 1000}
sensors:
  - {name: theta, type: joint_angle, joint: 2}
  - {name: strain, type: strain, link: 1, position: 0.05, half_thickness: 0.0005}
  - {name: tip_acc, type: tip_acceleration, link: 2}
  - {name: end, type: tip_position}
simulate: {duration: 5.0, integrator: cvode_adams, rtol: 1.0e-6, atol: 1.0e-9, output_rate: 500,
           max_step: 1.0e-3, max_steps: 5000}
output: {file: results/out.csv, energy: true}
)",
                                                        "full.yaml", "/data/runs");
  EXPECT_EQ(s.name, "two_link_vertical");
  EXPECT_EQ(s.arm.gravity, Eigen::Vector2d(0.0, -9.81));
  ASSERT_EQ(s.arm.links.size(), 2u);
  EXPECT_EQ(s.arm.links[0].modes.damping_ratio, (std::vector<double>{0.01, 0.02}));
  EXPECT_EQ(s.arm.links[1].modes.basis, flexlink::BasisKind::Unconstrained);
  EXPECT_EQ(s.arm.links[1].hub.inertia, 0.002);
  EXPECT_EQ(s.arm.payload.inertia, 1.0e-4);
  ASSERT_EQ(s.arm.joints.size(), 2u);
  EXPECT_EQ(s.arm.joints[0].friction.coulomb_velocity, 0.01);
  EXPECT_EQ(s.arm.joints[1].friction.coulomb_velocity, flexlink::JointFrictionSpec{}.coulomb_velocity);
  EXPECT_EQ(s.initial.theta, (std::vector<double>{0.3, -0.5}));
  EXPECT_EQ(s.initial.theta_dot, (std::vector<double>{0.1, 0.0}));
  EXPECT_EQ(s.initial.delta, (std::vector<double>{0.001, 0.0, -0.002}));
  EXPECT_EQ(s.initial.delta_dot, (std::vector<double>{0.0, 0.0, 1.0}));
  EXPECT_EQ(s.input.kind, flexlink::InputKind::Pulse);
  EXPECT_EQ(s.input.amplitude, (std::vector<double>{1.2, -0.4}));
  EXPECT_EQ(s.input.start, 0.1);
  EXPECT_EQ(s.input.duration, 0.25);
  EXPECT_EQ(s.controller.kind, flexlink::ControllerKind::JointPd);
  EXPECT_EQ(s.controller.kp, (std::vector<double>{40.0, 20.0}));
  EXPECT_EQ(s.controller.kd, (std::vector<double>{4.0, 2.0}));
  EXPECT_EQ(s.controller.setpoint, (std::vector<double>{1.0, 0.5}));
  EXPECT_EQ(s.controller.rate, 1000.0);
  ASSERT_EQ(s.sensors.size(), 4u);
  EXPECT_EQ(s.sensors[0].kind, flexlink::SensorKind::JointAngle);
  EXPECT_EQ(s.sensors[0].joint, 2);
  EXPECT_EQ(s.sensors[1].kind, flexlink::SensorKind::Strain);
  EXPECT_EQ(s.sensors[1].link, 1);
  EXPECT_EQ(s.sensors[1].position, 0.05);
  EXPECT_EQ(s.sensors[1].half_thickness, 0.0005);
  EXPECT_EQ(s.sensors[2].kind, flexlink::SensorKind::TipAcceleration);
  EXPECT_EQ(s.sensors[2].link, 2);
  EXPECT_EQ(s.sensors[3].kind, flexlink::SensorKind::TipPosition);
  EXPECT_EQ(s.sensors[3].name, "end");
  EXPECT_EQ(s.sensors[3].link, 1);
  EXPECT_EQ(s.simulate.duration, 5.0);
  EXPECT_EQ(s.simulate.integrator, flexlink::Integrator::CvodeAdams);
  EXPECT_EQ(s.simulate.rtol, 1.0e-6);
  EXPECT_EQ(s.simulate.atol, 1.0e-9);
  EXPECT_EQ(s.simulate.output_rate, 500.0);
  EXPECT_EQ(s.simulate.max_step, 1.0e-3);
  EXPECT_EQ(s.simulate.max_steps, 5000);
  EXPECT_EQ(fs::path(s.output.file), fs::path("/data/runs/results/out.csv"));
  EXPECT_TRUE(s.output.energy);
}

TEST(Scenario, StepInputWithScalarAmplitudeForOneJoint) {
  const flexlink::Scenario s = flexlink::parse_scenario(std::string(kDesignMinimal) +
                                                        "input: {type: step, amplitude: 1.2}\n");
  EXPECT_EQ(s.input.kind, flexlink::InputKind::Step);
  EXPECT_EQ(s.input.amplitude, std::vector<double>{1.2});
  EXPECT_EQ(s.input.start, 0.0);
}

TEST(Scenario, EveryBasisName) {
  const std::pair<const char*, flexlink::BasisKind> names[] = {
      {"constrained", flexlink::BasisKind::Constrained}, {"unconstrained", flexlink::BasisKind::Unconstrained},
      {"pinned_pinned", flexlink::BasisKind::PinnedPinned}, {"pinned_free", flexlink::BasisKind::PinnedFree},
      {"polynomial", flexlink::BasisKind::Polynomial},     {"fem", flexlink::BasisKind::Fem}};
  for (const auto& [name, kind] : names) {
    const flexlink::Scenario s = flexlink::parse_scenario(
        std::string("links: [{length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, modes: {basis: ") + name +
        ", count: 3}}]\n");
    EXPECT_EQ(s.arm.links[0].modes.basis, kind) << name;
    EXPECT_EQ(std::string(flexlink::to_string(kind)), name);
    // Sizes are filled for the basis that uses them and stay 0 otherwise.
    EXPECT_EQ(s.arm.links[0].elements, kind == flexlink::BasisKind::Fem ? 24 : 0) << name;
    EXPECT_EQ(s.arm.links[0].functions, kind == flexlink::BasisKind::Polynomial ? 7 : 0) << name;  // count + 4
  }
}

TEST(Scenario, FemElementsAndPolynomialFunctions) {
  const flexlink::Scenario s = flexlink::parse_scenario(R"(links:
  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, modes: {basis: fem, count: 5, elements: 3}}
  - {length: 0.5, linear_density: 1.0, flexural_rigidity: 1.0, modes: {basis: polynomial, count: 4, functions: 12}}
)");
  EXPECT_EQ(s.arm.links[0].elements, 3);
  EXPECT_EQ(s.arm.links[0].functions, 0);
  EXPECT_EQ(s.arm.links[1].functions, 12);
  EXPECT_EQ(s.arm.links[1].elements, 0);
  EXPECT_EQ(s.initial.delta.size(), 9u);
}

TEST(Scenario, SectionsInBothSpellings) {
  const flexlink::Scenario s = flexlink::parse_scenario(R"(links:
  - length: 0.7
    hub: {inertia: 1.95e-3}
    sections:
      - {start: 0.0, end: 0.2, linear_density: 3.5, flexural_rigidity: 3.0}
      - start: 0.2
        end: 0.7
        density: 2700.0
        area: 1.0e-3
        youngs_modulus: 7.0e10
        area_moment: 3.0e-11
    modes: {basis: fem, count: 3, elements: 12}
  - length: 0.4
    sections: [{start: 0, end: 0.4, linear_density: 1.0, flexural_rigidity: 2.0}]
    modes: {basis: polynomial, count: 2}
)");
  const flexlink::LinkSpec& a = s.arm.links[0];
  ASSERT_EQ(a.sections.size(), 2u);
  EXPECT_EQ(a.sections[0].start, 0.0);
  EXPECT_EQ(a.sections[0].end, 0.2);
  EXPECT_EQ(a.sections[0].linear_density, 3.5);
  EXPECT_EQ(a.sections[0].flexural_rigidity, 3.0);
  EXPECT_EQ(a.sections[1].start, 0.2);
  EXPECT_EQ(a.sections[1].end, 0.7);
  EXPECT_DOUBLE_EQ(a.sections[1].linear_density, 2700.0 * 1.0e-3);
  EXPECT_DOUBLE_EQ(a.sections[1].flexural_rigidity, 7.0e10 * 3.0e-11);
  EXPECT_EQ(a.linear_density, 0.0);  // not given: the sections carry the properties
  EXPECT_EQ(a.flexural_rigidity, 0.0);
  EXPECT_EQ(a.elements, 12);
  EXPECT_EQ(a.hub.inertia, 1.95e-3);
  ASSERT_EQ(s.arm.links[1].sections.size(), 1u);
  EXPECT_EQ(s.arm.links[1].sections[0].end, 0.4);
  EXPECT_EQ(s.arm.links[1].modes.basis, flexlink::BasisKind::Polynomial);
  EXPECT_EQ(s.arm.links[1].functions, 6);
}

TEST(Scenario, LumpedLinkWithPointMasses) {
  const flexlink::Scenario s = flexlink::parse_scenario(R"(links:
  - length: 0.3
    flexural_rigidity: 0.3
    point_masses:
      - {position: 0.1, mass: 0.02}
      - {position: 0.2, mass: 0.02}
      - {position: 0.3, mass: 0.05}
    modes: {basis: lumped, count: 3, damping_ratio: 0.01}
  - length: 0.3
    linear_density: 0
    flexural_rigidity: 0.3
    point_masses: [{position: 0.3, mass: 0.05}]
    modes: {basis: lumped, count: 1}
)");
  const flexlink::LinkSpec& l = s.arm.links[0];
  EXPECT_EQ(l.modes.basis, flexlink::BasisKind::Lumped);
  EXPECT_EQ(l.linear_density, 0.0);  // massless beam
  EXPECT_EQ(l.flexural_rigidity, 0.3);
  ASSERT_EQ(l.point_masses.size(), 3u);
  EXPECT_EQ(l.point_masses[0].position, 0.1);
  EXPECT_EQ(l.point_masses[0].mass, 0.02);
  EXPECT_EQ(l.point_masses[2].position, 0.3);
  EXPECT_EQ(l.point_masses[2].mass, 0.05);
  EXPECT_EQ(l.modes.damping_ratio, std::vector<double>(3, 0.01));
  EXPECT_EQ(s.arm.links[1].linear_density, 0.0);
  ASSERT_EQ(s.arm.links[1].point_masses.size(), 1u);
  EXPECT_EQ(s.initial.delta.size(), 4u);
}

TEST(Scenario, InputFileResolvedRelativeToTheScenarioFolder) {
  TempDir tmp;
  const fs::path folder = tmp.path() / "runs";
  write_text(folder / "data" / "torque.csv", "t,tau\n0.0,0.0\n0.001,1.2\n");
  const fs::path scenario = folder / "replay_arm.yaml";
  write_text(scenario, std::string(kDesignMinimal) +
                           "input: {file: data/torque.csv, column: tau, interpolation: linear}\n"
                           "output: {file: out/sim.csv}\n");

  const flexlink::Scenario s = flexlink::load_scenario(scenario.string());
  EXPECT_EQ(s.path, scenario.string());
  EXPECT_EQ(s.input.kind, flexlink::InputKind::File);  // implied by `file`
  EXPECT_EQ(fs::path(s.input.file), (folder / "data" / "torque.csv").lexically_normal());
  EXPECT_TRUE(fs::exists(s.input.file));
  EXPECT_EQ(s.input.columns, std::vector<std::string>{"tau"});
  EXPECT_EQ(s.input.interpolation, flexlink::Interpolation::Linear);
  EXPECT_EQ(fs::path(s.output.file), (folder / "out" / "sim.csv").lexically_normal());

  // Same text parsed elsewhere: the file is looked for in base_dir, not in the working directory.
  const std::string text = "links: [{length: 1, linear_density: 1, flexural_rigidity: 1,"
                           " modes: {basis: constrained, count: 1}},"
                           " {length: 1, linear_density: 1, flexural_rigidity: 1,"
                           " modes: {basis: constrained, count: 1}}]\n"
                           "input: {type: file, file: torque.csv, column: [tau, tau]}\n";
  const flexlink::Scenario two = flexlink::parse_scenario(text, "inline", (folder / "data").string());
  EXPECT_EQ(fs::path(two.input.file), (folder / "data" / "torque.csv").lexically_normal());
  EXPECT_EQ(two.input.columns, (std::vector<std::string>{"tau", "tau"}));
  EXPECT_EQ(two.input.interpolation, flexlink::Interpolation::Zoh);
  EXPECT_NE(error_of(text, "inline", folder.string()).find("input.file: no such file"), std::string::npos);
}

// ---- errors that the malformed folder does not spell out -----------------------------------------

TEST(ScenarioErrors, MissingOrUnreadableFileNamesIt) {
  TempDir tmp;
  const std::string missing = (tmp.path() / "nope.yaml").string();
  try {
    flexlink::load_scenario(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing + ":", 0), 0u) << e.what();
  }
  EXPECT_THROW(flexlink::load_scenario(tmp.path().string()), InputError);  // a folder
}

TEST(ScenarioErrors, TypedValuesAreNotCoerced) {
  const std::string base = kDesignMinimal;
  // A quoted number is a string, yes/on is not a bool, a list is not a scalar.
  EXPECT_NE(error_of(base + "simulate: {duration: \"5\"}\n").find("simulate.duration: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of(base + "output: {energy: on}\n").find("output.energy: expected true or false"),
            std::string::npos);
  const std::string unnamed = base.substr(base.find('\n') + 1);
  EXPECT_NE(error_of("name: [a, b]\n" + unnamed).find("test.yaml:1:7: name: expected a string"), std::string::npos);
  EXPECT_NE(error_of(base + "simulate: {max_steps: 1e5}\n").find("simulate.max_steps: must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of(base + "simulate: {duration: 1e999}\n").find("simulate.duration: must be a finite"),
            std::string::npos);
  EXPECT_NE(error_of(base + "sensors: {name: theta, type: joint_angle}\n").find("sensors: expected a list"),
            std::string::npos);
}

TEST(ScenarioErrors, MessagesAreOneLineAndPointAtTheValue) {
  const std::string message = error_of(std::string(kDesignMinimal) + "simulate:\n  duration: 2\n  rtol: -1\n");
  EXPECT_EQ(message, "test.yaml:14:9: simulate.rtol: must be > 0, got -1");
  const std::string bad = error_of(std::string(kDesignMinimal) + "sensors:\n  - {name: \"a\\nb\", type: joint_angle}\n");
  EXPECT_NE(bad.find("sensors[0].name"), std::string::npos);
  EXPECT_EQ(bad.find('\n'), std::string::npos) << bad;  // the newline in the value is not in the message
}

TEST(ScenarioErrors, KeysThatBelongToAnotherVariant) {
  const std::string base = kDesignMinimal;
  EXPECT_NE(error_of(base + "input: {type: step, amplitude: 1.0, duration: 0.5}\n")
                .find("input.duration: does not apply to a step input"),
            std::string::npos);
  EXPECT_NE(error_of(base + "sensors: [{name: q, type: joint_angle, link: 1}]\n")
                .find("sensors[0].link: does not apply to a joint_angle sensor"),
            std::string::npos);
  EXPECT_NE(error_of(base + "input: {amplitude: 1.0}\n").find("input.type: missing"), std::string::npos);
}

TEST(ScenarioErrors, LumpedAndSectionErrorsNameTheKeyAndTheNumbers) {
  const std::string lumped = "links:\n  - length: 0.3\n    flexural_rigidity: 0.3\n";
  EXPECT_EQ(error_of(lumped + "    point_masses: [{position: 0.15, mass: 0.02}, {position: 0.3, mass: 0.05}]\n"
                              "    modes: {basis: lumped, count: 3}\n"),
            "test.yaml:5:35: links[0].modes.count: must equal the number of point masses for a lumped link (one mode "
            "per mass): 2 point masses, got 3");
  EXPECT_NE(error_of(lumped + "    point_masses: [{position: 0, mass: 0.02}]\n    modes: {basis: lumped, count: 1}\n")
                .find("links[0].point_masses[0].position: must lie on the link, 0 < x <= 0.3 m, got 0"),
            std::string::npos);
  EXPECT_NE(error_of(lumped + "    density: 2700\n    point_masses: [{position: 0.3, mass: 0.05}]\n"
                              "    modes: {basis: lumped, count: 1}\n")
                .find("links[0].density: does not apply to a lumped link"),
            std::string::npos);
  EXPECT_NE(error_of(lumped + "    point_masses: []\n    modes: {basis: lumped, count: 1}\n")
                .find("links[0].point_masses: expected at least one point mass"),
            std::string::npos);
  // Lumped needs EI (the beam's stiffness) even though its mass is in the point masses.
  EXPECT_NE(error_of("links: [{length: 0.3, point_masses: [{position: 0.3, mass: 0.05}], modes: {basis: lumped, count: 1}}]\n")
                .find("links[0].flexural_rigidity: missing required key"),
            std::string::npos);

  const std::string fem = "links:\n  - length: 0.7\n    sections:\n";
  EXPECT_EQ(error_of(fem + "      - {start: 0.0, end: 0.3, linear_density: 1, flexural_rigidity: 1}\n"
                           "      - {start: 0.35, end: 0.7, linear_density: 1, flexural_rigidity: 1}\n"
                           "    modes: {basis: fem, count: 2}\n"),
            "test.yaml:5:17: links[0].sections[1].start: gap of 0.05 m between sections[0] (ends at 0.3) and this "
            "section (starts at 0.35); sections must cover the link [0, 0.7] contiguously, in order");
  EXPECT_NE(error_of(fem + "      - {start: 0.0, end: 0.4, linear_density: 1, flexural_rigidity: 1}\n"
                           "      - {start: 0.3, end: 0.7, linear_density: 1, flexural_rigidity: 1}\n"
                           "    modes: {basis: fem, count: 2}\n")
                .find("links[0].sections[1].start: overlaps sections[0] (ends at 0.4) by 0.1 m"),
            std::string::npos);
  EXPECT_NE(error_of(fem + "      - {start: 0.1, end: 0.7, linear_density: 1, flexural_rigidity: 1}\n"
                           "    modes: {basis: fem, count: 2}\n")
                .find("links[0].sections[0].start: gap of 0.1 m between the joint (x = 0) and this section"),
            std::string::npos);
  EXPECT_NE(error_of(fem + "      - {start: 0.0, end: 0.8, linear_density: 1, flexural_rigidity: 1}\n"
                           "    modes: {basis: fem, count: 2}\n")
                .find("links[0].sections[0].end: lies 0.1 m beyond the end of the link"),
            std::string::npos);
  EXPECT_NE(error_of(fem + "      - {start: 0.0, end: 0.0, linear_density: 1, flexural_rigidity: 1}\n"
                           "    modes: {basis: fem, count: 2}\n")
                .find("links[0].sections[0].end: must be > start (0.0), got 0.0"),
            std::string::npos);
  EXPECT_NE(error_of(fem + "      - {start: 0.0, end: 0.7, linear_density: 1, flexural_rigidity: 1}\n"
                           "    flexural_rigidity: 2\n    modes: {basis: fem, count: 2}\n")
                .find("links[0].flexural_rigidity: not used when sections are given"),
            std::string::npos);
  EXPECT_NE(error_of(fem + "      - {start: 0.0, end: 0.7, linear_density: 1, flexural_rigidity: 1}\n"
                           "    modes: {basis: pinned_free, count: 2}\n")
                .find("links[0].sections: sections (a non-uniform link) need basis fem or polynomial; this link "
                      "has basis pinned_free"),
            std::string::npos);
}

TEST(ScenarioErrors, BasisSizesAndWhatEachBasisCarries) {
  auto with_modes = [](const std::string& modes) {
    return error_of("links: [{length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, modes: " + modes + "}]\n");
  };
  EXPECT_EQ(with_modes("{basis: fem, count: 7, elements: 4}"), "");
  EXPECT_NE(with_modes("{basis: fem, count: 8, elements: 4}")
                .find("links[0].modes.count: must be <= 2*elements - 1 = 7 for a fem basis with 4 elements, got 8"),
            std::string::npos);
  EXPECT_EQ(with_modes("{basis: fem, count: 47}"), "");  // 24 elements by default
  EXPECT_NE(with_modes("{basis: fem, count: 48}").find("with 24 (default) elements, got 48; raise modes.elements"),
            std::string::npos);
  EXPECT_NE(with_modes("{basis: fem, count: 2, elements: 1001}").find("links[0].modes.elements: must be between 1 and 1000"),
            std::string::npos);
  EXPECT_NE(with_modes("{basis: fem, count: 2, elements: 2.5}").find("links[0].modes.elements: must be an integer"),
            std::string::npos);
  EXPECT_EQ(with_modes("{basis: polynomial, count: 5, functions: 5}"), "");
  EXPECT_NE(with_modes("{basis: polynomial, count: 6, functions: 5}")
                .find("links[0].modes.count: must be <= functions = 5 for a polynomial basis, got 6"),
            std::string::npos);
  EXPECT_NE(with_modes("{basis: polynomial, count: 2, functions: 0}").find("links[0].modes.functions: must be between 1"),
            std::string::npos);
  EXPECT_NE(with_modes("{basis: constrained, count: 2, functions: 6}")
                .find("links[0].modes.functions: only applies to basis polynomial; this link has basis constrained"),
            std::string::npos);
  EXPECT_NE(with_modes("{basis: polynomial, count: 2, elements: 6}")
                .find("links[0].modes.elements: only applies to basis fem; this link has basis polynomial"),
            std::string::npos);
  EXPECT_NE(with_modes("{basis: lumped_mass, count: 2}")
                .find("expected one of constrained | unconstrained | pinned_pinned | pinned_free | polynomial | fem | lumped"),
            std::string::npos);
}

TEST(ScenarioErrors, SensorColumnsMustBeFreeAndDistinct) {
  const std::string base = kDesignMinimal;
  for (const char* name : {"t", "theta12", "dtheta1", "delta1_2", "ddelta2_1", "tau1", "tip_y",
                           "kinetic_energy", "potential_energy"}) {
    const std::string message =
        error_of(base + "sensors: [{name: " + name + ", type: joint_angle}]\n");
    EXPECT_NE(message.find("sensors[0].name: sensor column '" + std::string(name) + "' collides"),
              std::string::npos)
        << name << ": " << message;
  }
  EXPECT_EQ(error_of(base + "sensors: [{name: theta, type: joint_angle}, {name: delta, type: tip_acceleration}]\n"),
            "");
  // tip_position adds NAME_x and NAME_y, which may clash with another sensor.
  EXPECT_NE(error_of(base + "sensors: [{name: p_x, type: tip_acceleration}, {name: p, type: tip_position}]\n")
                .find("sensors[1].name: duplicate sensor column 'p_x'"),
            std::string::npos);
  EXPECT_NE(error_of(base + "sensors: [{name: 'a,b', type: joint_angle}]\n").find("not a usable column name"),
            std::string::npos);
}

TEST(ScenarioErrors, UnknownKeySuggestsTheNearestSpelling) {
  const std::string message = error_of(std::string(kDesignMinimal) + "simulate: {durration: 2.0}\n");
  EXPECT_NE(message.find("simulate.durration: unknown key; did you mean 'duration'?"), std::string::npos)
      << message;
}

TEST(ScenarioErrors, OutputMustNotOverwriteTheInputRecording) {
  TempDir tmp;
  write_text(tmp.path() / "rec.csv", "t,tau\n0,0\n");
  const std::string message = error_of(std::string(kDesignMinimal) + "input: {file: rec.csv, column: tau}\n"
                                       "output: {file: ./rec.csv}\n",
                                       "arm.yaml", tmp.path().string());
  EXPECT_NE(message.find("output.file: is the input file"), std::string::npos) << message;
}

TEST(ScenarioErrors, EmptyAndNonMapDocuments) {
  EXPECT_NE(error_of("").find("test.yaml:1:1: (document): the scenario is empty"), std::string::npos);
  EXPECT_NE(error_of("# nothing but a comment\n").find("the scenario is empty"), std::string::npos);
  EXPECT_NE(error_of("- a\n- b\n").find("(document): expected a map"), std::string::npos);
}

}  // namespace
