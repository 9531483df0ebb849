// One-link simulation with CVODE: energy, closed-form modal response, PD regulation, sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"
#include "support/tables.hpp"

using namespace flexlink;

namespace {
Scenario pulse_scenario(int modes = 3) {
  Scenario s;
  s.name = "pulse";
  s.arm = test::deluca_panzer(modes);
  s.input.kind = InputKind::Pulse;
  s.input.amplitude = {0.2};
  s.input.start = 0.0;
  s.input.duration = 0.05;
  s.simulate.duration = 10.0;
  s.simulate.rtol = 1e-11;
  s.simulate.atol = 1e-13;
  s.simulate.output_rate = 200.0;
  s.output.energy = true;
  return s;
}
}  // namespace

// Undamped arm after a torque pulse: total energy constant to 1e-7 relative over 10 s, with Adams at
// rtol 1e-11 and with BDF at rtol 1e-12 (BDF's numerical damping of the 23 Hz mode drifts 2.5e-7 at 1e-11).
TEST(Simulate, EnergyConservedAfterPulse) {
  for (Integrator integ : {Integrator::CvodeAdams, Integrator::CvodeBdf}) {
    Scenario s = pulse_scenario();
    s.simulate.integrator = integ;
    s.simulate.rtol = integ == Integrator::CvodeAdams ? 1e-11 : 1e-12;
    s.simulate.atol = 1e-2 * s.simulate.rtol;
    const SimulationResult r = simulate(s);
    const auto& t = r.table.column("t");
    const auto& T = r.table.column("kinetic_energy");
    const auto& U = r.table.column("potential_energy");
    double e_ref = -1.0, worst = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < 0.05 + 1e-9) continue;
      const double e = T[k] + U[k];
      if (e_ref < 0) e_ref = e;
      worst = std::max(worst, std::abs(e - e_ref) / e_ref);
    }
    EXPECT_GT(e_ref, 0.0);
    EXPECT_LT(worst, 1e-7) << to_string(integ);
  }
}

// Hub angle equals the closed-form modal solution of (6.44)-(6.45) with θ = α + Σ k_i v_i (6.43), to 1e-6
// relative to the peak angle.
TEST(Simulate, HubAngleMatchesClosedFormModalSolution) {
  const Scenario s = pulse_scenario(4);
  const OneLinkPlant plant(s.arm);
  const SimulationResult r = simulate(plant, s);
  BeamParameters p;  // the same modes, built directly for the closed form
  p.length = 0.7;
  p.linear_density = 2.975;
  p.flexural_rigidity = 2.4507;
  p.hub_inertia = 1.95e-3;
  p.tip_mass = 0.117;
  const BeamModes modes(p, 4);
  const auto& t = r.table.column("t");
  const auto& th = r.table.column("theta1");
  const double A = 0.2, Tp = 0.05, J = plant.linear_model().J;
  double peak = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double tk = t[k];
    double alpha = tk <= Tp ? A / J * tk * tk / 2 : A / J * (Tp * Tp / 2 + Tp * (tk - Tp));
    double theta = alpha;
    for (int i = 0; i < 4; ++i) {
      const double w = modes.omega(i), ki = modes.hub_slope(i);
      double v;
      if (tk <= Tp) {
        v = ki * A / (w * w) * (1 - std::cos(w * tk));
      } else {
        const double v0 = ki * A / (w * w) * (1 - std::cos(w * Tp)), vd0 = ki * A / w * std::sin(w * Tp);
        v = v0 * std::cos(w * (tk - Tp)) + vd0 / w * std::sin(w * (tk - Tp));
      }
      theta += ki * v;
    }
    peak = std::max(peak, std::abs(theta));
    worst = std::max(worst, std::abs(th[k] - theta));
  }
  EXPECT_LT(worst, 1e-6 * peak);
}

// Joint PD (6.85) on the De Luca-Panzer arm with 1 % modal damping: θ → θ_d (to 1e-4 rad after 20 s)
// and the vibration decays (tip deflection amplitude in the last 2 s below 5 % of the first 2 s).
TEST(Simulate, JointPdSettlesWithDecayingVibration) {
  Scenario s;
  s.name = "pd";
  s.arm = test::deluca_panzer(3, BasisKind::Unconstrained, 0.01);
  s.controller.kind = ControllerKind::JointPd;
  s.controller.kp = {4.0};
  s.controller.kd = {0.8};
  s.controller.setpoint = {1.0};
  s.simulate.duration = 20.0;
  s.simulate.output_rate = 500.0;
  const SimulationResult r = simulate(s);
  const auto& t = r.table.column("t");
  const auto& th = r.table.column("theta1");
  const auto& d1 = r.table.column("delta1_1");
  EXPECT_NEAR(th.back(), 1.0, 1e-4);
  double early = 0.0, late = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < 2.0) early = std::max(early, std::abs(d1[k]));
    if (t[k] > 18.0) late = std::max(late, std::abs(d1[k]));
  }
  EXPECT_GT(early, 0.0);
  EXPECT_LT(late, 0.05 * early);
}

// A sampled PD holds its output between samples: tau1 changes only at multiples of 1/rate.
TEST(Simulate, SampledControllerIsZeroOrderHold) {
  Scenario s;
  s.name = "zoh";
  s.arm = test::deluca_panzer(2);
  s.controller.kind = ControllerKind::JointPd;
  s.controller.kp = {4.0};
  s.controller.kd = {0.8};
  s.controller.setpoint = {0.5};
  s.controller.rate = 50.0;
  s.simulate.duration = 1.0;
  s.simulate.output_rate = 1000.0;
  const SimulationResult r = simulate(s);
  const auto& t = r.table.column("t");
  const auto& tau = r.table.column("tau1");
  for (std::size_t k = 1; k < t.size(); ++k) {
    const bool sample = std::abs(t[k] * 50.0 - std::round(t[k] * 50.0)) < 1e-9;
    if (!sample) {
      EXPECT_EQ(tau[k], tau[k - 1]) << "t = " << t[k];
    }
  }
  EXPECT_NEAR(tau[0], 4.0 * 0.5, 1e-12);  // first sample at t = 0 from the initial state
}

// BDF and Adams agree (1e-6 rad) and both match the closed form; the constrained basis gives a close,
// but not identical, answer (within 2 % of the peak).
TEST(Simulate, IntegratorsAndBasesAgree) {
  Scenario s = pulse_scenario(3);
  s.simulate.duration = 2.0;
  s.simulate.rtol = 1e-10;
  s.simulate.atol = 1e-12;
  const SimulationResult bdf = simulate(s);
  s.simulate.integrator = Integrator::CvodeAdams;
  const SimulationResult adams = simulate(s);
  s.arm.links[0].modes.basis = BasisKind::Constrained;
  s.arm.links[0].modes.count = 6;
  s.arm.links[0].modes.damping_ratio.assign(6, 0.0);
  const SimulationResult clamped = simulate(s);
  const auto& a = bdf.table.column("theta1");
  const auto& b = adams.table.column("theta1");
  const auto& c = clamped.table.column("theta1");
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(a[k], b[k], 1e-6);
    EXPECT_NEAR(a[k], c[k], 0.02 * std::abs(a.back()));
  }
}

// Sensor conventions (DESIGN.md): strain on the +y surface is positive at the base when a positive
// torque starts the arm from rest; the tip acceleration sensor equals θ̈ℓ + ẅ(ℓ) at rest, i.e. the
// second derivative of the tip's lateral position (checked by finite differences of tip_y, 1e-3 rel).
TEST(Simulate, SensorConventions) {
  Scenario s;
  s.name = "sensors";
  s.arm = test::deluca_panzer(3);
  s.input.kind = InputKind::Step;
  s.input.amplitude = {0.1};
  s.sensors = {{"eps", SensorKind::Strain, 1, 1, 0.02, 0.001}, {"acc", SensorKind::TipAcceleration, 1, 1, 0, 0},
               {"enc", SensorKind::JointAngle, 1, 1, 0, 0}, {"endpoint", SensorKind::TipPosition, 1, 1, 0, 0}};
  s.simulate.duration = 0.01;
  s.simulate.output_rate = 1e5;
  s.simulate.rtol = 1e-12;
  s.simulate.atol = 1e-14;
  const SimulationResult r = simulate(s);
  const auto& eps = r.table.column("eps");
  const auto& acc = r.table.column("acc");
  const auto& y = r.table.column("tip_y");
  EXPECT_GT(eps[100], 0.0);
  EXPECT_EQ(acc[0], 0.0);  // read just before the first input sample is applied
  const double h = 1e-5;
  for (std::size_t k : {200u, 500u, 900u}) {
    const double fd = (y[k + 1] - 2 * y[k] + y[k - 1]) / (h * h);
    EXPECT_NEAR(acc[k] / fd, 1.0, 1e-3) << k;
  }
  EXPECT_EQ(r.table.column("enc"), r.table.column("theta1"));
  EXPECT_EQ(r.table.column("endpoint_x"), r.table.column("tip_x"));
  EXPECT_EQ(r.table.column("endpoint_y"), r.table.column("tip_y"));
}

// A held input that keeps its value at a breakpoint is no discontinuity: CVODE steps over it. A zoh torque sampled at
// 1 kHz for 1 s that changes three times (0.2 N m to 0.05 s, −0.2 N m on [0.3, 0.35) s, else 0) on a plant CVODE has
// to integrate (Coulomb friction) restarts 3 times, not at its 999 inner samples, and takes 6409 steps instead of
// 33046; at rtol 1e-9 it is no further from a tight reference (rtol 1e-13) than the run that restarts at every sample
// (the same function, not declared piecewise constant): 1.8e-6 against 2.6e-6 of a channel's range (checked: not
// more, and < 1e-5).
TEST(Simulate, HeldInputsThatDoNotChangeAreNoRestart) {
  Scenario s = pulse_scenario();
  s.arm.joints[0].friction.coulomb = 0.002;
  s.simulate.duration = 1.0;
  s.simulate.rtol = 1e-9;
  s.simulate.atol = 1e-12;
  s.output.energy = false;
  s.input.kind = InputKind::Function;
  s.input.function = [](double t, Eigen::Ref<Eigen::VectorXd> u) {
    const double k = std::floor(t * 1000.0 + 1e-9) / 1000.0;  // the sample held on [k, k + 1 ms)
    u(0) = k < 0.05 - 1e-12 ? 0.2 : (k >= 0.3 - 1e-12 && k < 0.35 - 1e-12 ? -0.2 : 0.0);
  };
  for (int k = 1; k < 1000; ++k) s.input.function_breakpoints.push_back(k / 1000.0);
  s.input.function_piecewise_constant = true;
  const SimulationResult held = simulate(s);
  EXPECT_FALSE(held.stats.exact);
  EXPECT_EQ(held.stats.restarts, 3);
  Scenario every = s;
  every.input.function_piecewise_constant = false;
  const SimulationResult all = simulate(every);
  EXPECT_EQ(all.stats.restarts, 999);
  EXPECT_LT(held.stats.steps, all.stats.steps);
  Scenario tight = every;
  tight.simulate.rtol = 1e-13;
  tight.simulate.atol = 1e-16;
  const SimulationResult ref = simulate(tight);
  ASSERT_EQ(held.table.rows(), ref.table.rows());
  ASSERT_EQ(all.table.rows(), ref.table.rows());
  const double e_held = test::worst_channel_difference(held.table, ref.table),
               e_all = test::worst_channel_difference(all.table, ref.table);
  std::printf("  [figure] held: %zu steps, %.3g off; restarted at every sample: %zu steps, %.3g off\n",
              static_cast<std::size_t>(held.stats.steps), e_held, static_cast<std::size_t>(all.stats.steps), e_all);
  RecordProperty("held_error", std::to_string(e_held));
  RecordProperty("every_sample_error", std::to_string(e_all));
  EXPECT_LE(e_held, e_all);
  EXPECT_LT(e_held, 1e-5);
}
