// flexsim's exact discretisation (sim/simulate.hpp, issue #16 item 1): where the plant between events is linear
// time-invariant under a held torque, x ← Φ(h)x + Γ(h)u replaces CVODE. Checked against CVODE run tight on every
// shipped scenario it applies to, and the reasons it does not apply elsewhere.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "flexlink/error.hpp"
#include "flexlink/io/run.hpp"
#include "support/paths.hpp"

namespace flexlink {
namespace {

std::string scenario_path(const std::string& name) { return test::source_dir() + "/data/scenarios/" + name; }

// The largest difference of any channel, relative to that channel's range in `b`.
double worst_channel_difference(const CsvTable& a, const CsvTable& b, std::string* which) {
  double worst = 0.0;
  for (std::size_t c = 1; c < a.columns.size(); ++c) {
    double range = 0.0, diff = 0.0;
    for (std::size_t r = 0; r < b.rows(); ++r) range = std::max(range, std::abs(b.columns[c][r]));
    for (std::size_t r = 0; r < b.rows(); ++r) diff = std::max(diff, std::abs(a.columns[c][r] - b.columns[c][r]));
    if (range > 0.0 && diff / range > worst) worst = diff / range, *which = a.names[c];
  }
  return worst;
}

TEST(ExactDiscretisation, EqualsCvodeOnEveryShippedLinearScenario) {
  // The first second of each (1000 or 500 rows): exact against CVODE BDF at rtol 1e-13, atol 1e-18 — within 1e-8 of
  // each channel's range. The difference is CVODE's: 1.2e-8, 1.7e-9, 2.1e-10 of the fastest rate's range at rtol 1e-12,
  // 1e-13 (atol 1e-16) and 1e-13 (atol 1e-18) on aluminium_clamped.yaml; at the scenarios' rtol 1e-8 it is
  // ~1e-4 on the fastest mode's rate).
  for (const char* file : {"aluminium_clamped.yaml", "deluca_panzer_state_feedback.yaml", "deluca_panzer_observer.yaml"}) {
    Scenario s = load_scenario(scenario_path(file));
    s.simulate.duration = 1.0;
    const SimulationResult exact = simulate(s);
    EXPECT_TRUE(exact.stats.exact) << file << ": " << exact.stats.exact_blocker;
    Scenario tight = s;
    tight.simulate.method = SimulationMethod::Cvode;
    tight.simulate.rtol = 1e-13;
    tight.simulate.atol = 1e-18;
    const SimulationResult cvode = simulate(tight);
    EXPECT_FALSE(cvode.stats.exact);
    ASSERT_EQ(exact.table.rows(), cvode.table.rows());
    std::string which;
    const double d = worst_channel_difference(exact.table, cvode.table, &which);
    char shown[64];
    std::snprintf(shown, sizeof shown, "%.3g (%s)", d, which.c_str());
    RecordProperty(std::string(file) + "_worst_relative_difference", shown);
    EXPECT_LT(d, 1e-8) << file << ": " << which;
    const auto plant = make_plant(s.arm);
    EXPECT_NE(simulation_summary(*plant, s, exact, "").find("Advanced exactly"), std::string::npos);
  }
}

TEST(ExactDiscretisation, SaysWhyItDoesNotApply) {
  // default.yaml has Coulomb friction; vertical_two_link.yaml gravity and two links; method: exact is then an error.
  Scenario d = load_scenario(scenario_path("default.yaml"));
  d.simulate.duration = 0.05;
  const SimulationResult r = simulate(d);
  EXPECT_FALSE(r.stats.exact);
  EXPECT_EQ(r.stats.exact_blocker, "Coulomb friction or stiction is nonlinear");
  const auto plant = make_plant(d.arm);
  EXPECT_NE(simulation_summary(*plant, d, r, "").find("(not exactly: Coulomb friction or stiction is nonlinear)"), std::string::npos);
  d.simulate.method = SimulationMethod::Exact;
  try {
    simulate(d);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "simulate.method: exact does not apply here: Coulomb friction or stiction is nonlinear");
  }
  Scenario v = load_scenario(scenario_path("vertical_two_link.yaml"));
  v.simulate.duration = 0.05;
  EXPECT_EQ(simulate(v).stats.exact_blocker, "the plant is not the one-link linear model");
  Scenario c = load_scenario(scenario_path("aluminium_clamped.yaml"));
  c.simulate.duration = 0.05;
  c.controller.rate = 0.0;
  EXPECT_EQ(simulate(c).stats.exact_blocker, "a continuous controller acts inside the right-hand side");
}

}  // namespace
}  // namespace flexlink
