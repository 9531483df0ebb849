// Joint tracking by inversion (seed 000 sect. 6.4.1): the full-state law (6.104)-(6.110), its zero dynamics
// (Lemma 6.1; the tip output's unstable zeros) and the joint-based feedforward form (6.117)-(6.122).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "flexlink/control/inversion.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/sim/nominal.hpp"
#include "support/arms.hpp"
#include "support/paths.hpp"

namespace flexlink {
namespace {

std::string scenario_path(const std::string& name) { return test::source_dir() + "/data/scenarios/" + name; }

// max_t |θ_j(t) − θ_d,j(t)| over the rows and joints, θ_d the quintic of the scenario's controller.
double tracking_error(const Scenario& s, const SimulationResult& r) {
  const ControllerSpec& c = s.controller;
  const auto vec = [](const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())); };
  const JointReference ref = quintic_reference(vec(c.reference_from), vec(c.reference_to), c.reference_start, c.reference_duration);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  const Eigen::Index n = static_cast<Eigen::Index>(c.reference_to.size());
  Eigen::VectorXd th(n), thd(n), thdd(n);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    ref(t(k), th, thd, thdd);
    worst = std::max(worst, (q.row(k).head(n).transpose() - th).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(Inversion, TracksTheJointsExactlyWithTheDeflectionBounded) {
  // two_link_inversion.yaml (no gravity) and the vertical two-link arm under gravity with the same kind of move:
  // the joint error stays below 1e-6 rad (it is the integrator's, rtol 1e-10), the deflection stays bounded.
  Scenario flat = load_scenario(scenario_path("two_link_inversion.yaml"));
  Scenario vertical = load_scenario(scenario_path("vertical_two_link.yaml"));
  vertical.controller = flat.controller;
  vertical.controller.reference_to = {0.8, -0.4};
  vertical.controller.reference_from = {0.0, 0.0};
  vertical.simulate = flat.simulate;
  for (Scenario* s : {&flat, &vertical}) {
    const SimulationResult r = simulate(*s);
    const double e = tracking_error(*s, r);
    RecordProperty(s->name + "_joint_error_rad", std::to_string(e));
    EXPECT_LT(e, 1e-6) << s->name;
    const Eigen::MatrixXd q = r.q();
    const double delta_peak = q.rightCols(q.cols() - 2).cwiseAbs().maxCoeff();
    EXPECT_TRUE(std::isfinite(delta_peak));
    EXPECT_LT(delta_peak, 0.5) << s->name << ": the deflection (mass-normalised modal amplitudes) stays bounded";
    EXPECT_LT(q.bottomRows(1).rightCols(q.cols() - 2).cwiseAbs().maxCoeff(), 0.5 * delta_peak) << s->name << ": and decays";
  }
}

TEST(Inversion, Lemma61TheHeldJointsLeaveTheLinksAtTheirStaticDeflection) {
  // Vertical two-link arm, joints held at θ_d = (0.8, −0.4) by the inversion law from the undeformed arm: the zero
  // dynamics (6.111) takes δ to δ_d = −K⁻¹g_δ(θ_d) (static_equilibrium); after 60 s (3 % modal damping, slowest
  // decay 0.3/s) within 1e-6 relative.
  Scenario s = load_scenario(scenario_path("vertical_two_link.yaml"));
  s.controller = ControllerSpec{};
  s.controller.kind = ControllerKind::Inversion;
  s.controller.kp = {100.0};
  s.controller.kd = {20.0};
  s.controller.setpoint = {0.8, -0.4};
  s.initial.theta = {0.8, -0.4};
  s.simulate.duration = 60.0;
  s.simulate.output_rate = 10.0;
  const auto plant = make_plant(s.arm);
  const SimulationResult r = simulate(*plant, s);
  Eigen::VectorXd theta(2);
  theta << 0.8, -0.4;
  const Eigen::VectorXd q_d = static_equilibrium(*plant, theta);
  const Eigen::VectorXd end = r.q().bottomRows(1).transpose();
  const Eigen::Index ne = q_d.size() - 2;
  EXPECT_GT(q_d.tail(ne).norm(), 1e-3);
  EXPECT_LT((end.tail(ne) - q_d.tail(ne)).norm(), 1e-6 * q_d.tail(ne).norm());
  EXPECT_LT((end.head(2) - theta).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Inversion, TheTipOutputOfTheDeLucaPanzerArmHasItsUnstableZerosAsZeroDynamics) {
  // Inverting the tip angle θ + w(ℓ)/ℓ: the closed loop linearised at rest (central differences of the vector field)
  // has the eigenvalues of (6.110)'s s² + k_D s + k_P and the tip transfer function's zeros (transfer.hpp), so the
  // zero dynamics is unstable: +20.2007 rad/s (and, with 3 modes, 75.29 ± 53.22j, a pair that moves with the mode
  // count while the real zero converges: 17.3, 23.2, 20.20, 20.85, 20.73 for 1, 2, 3, 4, 6 modes). Started on the
  // +20.20 eigenvector the simulated deflection grows at that rate (fitted within 1 %).
  const ArmSpec arm = test::deluca_panzer(3);
  const auto plant = make_plant(arm);
  InversionGains g;
  g.kp = {100.0};
  g.kd = {20.0};
  g.output = InversionOutput::Tip;
  Inversion law(g);
  law.reset(*plant);
  const int nq = plant->dofs(), nx = 2 * nq;
  Measurement m;
  size_measurement(law, *plant, m);
  Eigen::VectorXd tau(1), qdd(nq);
  auto field = [&](const Eigen::VectorXd& x) {
    m.q = x.head(nq);
    m.qd = x.tail(nq);
    law.update(m, tau);
    plant->forward_dynamics(m.q, m.qd, tau, qdd);
    Eigen::VectorXd f(nx);
    f << m.qd, qdd;
    return f;
  };
  Eigen::MatrixXd J(nx, nx);
  for (int i = 0; i < nx; ++i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
    e(i) = 1e-6;
    J.col(i) = (field(e) - field(-e)) / 2e-6;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(J);
  const auto& one = dynamic_cast<const OneLinkPlant&>(*plant);
  const TransferFunction tf = transfer_function(torque_system(one, parse_transfer_output("tip", 0.7)));
  std::vector<std::complex<double>> expected = tf.zeros;
  expected.emplace_back(-10.0, 0.0);  // s² + 20 s + 100 = (s + 10)²
  expected.emplace_back(-10.0, 0.0);
  ASSERT_EQ(static_cast<int>(expected.size()), nx);
  for (const auto& z : expected) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < nx; ++i) best = std::min(best, std::abs(es.eigenvalues()(i) - z));
    EXPECT_LT(best, (z.real() == -10.0 ? 1e-3 : 1e-5) * std::abs(z)) << "zero " << z;  // the double pole splits ~√ε
  }
  Eigen::Index unstable = -1;
  for (Eigen::Index i = 0; i < nx; ++i)
    if (std::abs(es.eigenvalues()(i) - std::complex<double>(20.2007, 0.0)) < 1e-3) unstable = i;
  ASSERT_GE(unstable, 0);
  EXPECT_NEAR(es.eigenvalues()(unstable).real(), 20.2007, 1e-4);
  // the simulated growth along that eigenvector
  Eigen::VectorXd x0 = es.eigenvectors().col(unstable).real();
  x0 *= 1e-9 / x0.head(nq).tail(nq - 1).cwiseAbs().maxCoeff();
  SimulationSetup setup;
  setup.initial.theta = {x0(0)};
  setup.initial.theta_dot = {x0(nq)};
  setup.initial.delta.assign(x0.data() + 1, x0.data() + nq);
  setup.initial.delta_dot.assign(x0.data() + nq + 1, x0.data() + nx);
  setup.options.duration = 0.3;  // the integrator's 1e-10 errors seed the faster 75/s pair: it would dominate by 0.6 s
  setup.options.output_rate = 100.0;
  setup.options.rtol = 1e-10;
  setup.options.atol = 1e-20;
  const SimulationResult r = simulate(*plant, setup, &law);
  const Eigen::VectorXd t = r.t();
  const Eigen::MatrixXd q = r.q();
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
  for (Eigen::Index k = 0; k < t.size(); ++k)
    if (t(k) >= 0.05) {
      const double l = std::log(std::abs(q(k, 1)));
      sx += t(k), sy += l, sxx += t(k) * t(k), sxy += t(k) * l, n += 1;
    }
  const double growth = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  RecordProperty("tip_inversion_growth_per_s", std::to_string(growth));
  EXPECT_NEAR(growth, 20.2007, 0.01 * 20.2007);
  EXPECT_GT(std::abs(q(t.size() - 1, 1)), 100.0 * std::abs(q(0, 1))) << "it diverges";
}

TEST(Inversion, TheJointBasedFeedforwardTracksAsTheFullStateLaw) {
  // two_link_inversion_feedforward.yaml (scheduled gains (6.120)-(6.121), encoders only, 1 kHz) and its constant-gain
  // form (6.122) against the full-state law (6.107) sampled at the same 1 kHz: the constant-gain form's joint error
  // is within 10 % of the full-state law's, or below it — on the exact model and with the arm's payload 20 % heavier
  // than the laws' model. (On the exact model the nominal is the full-state motion itself, and the feedforward's
  // torque is the hold interval's mean, so it tracks better than the sampled full-state law.) Measured: exact model
  // 3.1e-3 rad (full state, 1 kHz) against 1e-6 (both feedforward forms); payload +20 %: 0.12 rad (full state, 1 kHz;
  // 0.68 continuous — the model's δ̈ in the nonlinear part drives it off; +1 % gives 8.4e-4) against 4.2e-3 rad.
  Scenario inv = load_scenario(scenario_path("two_link_inversion.yaml"));
  inv.controller.rate = 1000.0;
  const Scenario ff = load_scenario(scenario_path("two_link_inversion_feedforward.yaml"));
  Scenario cst = ff;
  cst.controller.scheduled_gains = false;
  const auto model = make_plant(inv.arm);
  ArmSpec heavier = inv.arm;
  heavier.payload.mass *= 1.2;
  const auto arm = make_plant(heavier);
  for (const Plant* plant : {model.get(), arm.get()}) {
    const std::string which = plant == model.get() ? "exact" : "payload_plus_20pct";
    // every law designed on `model`, run on `plant`
    InversionGains g;
    g.kp = inv.controller.kp;
    g.kd = inv.controller.kd;
    const auto vec = [](const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())); };
    g.reference = quintic_reference(vec(inv.controller.reference_from), vec(inv.controller.reference_to), 0.0, 1.5);
    g.rate = 1000.0;
    g.model = std::shared_ptr<const Plant>(make_plant(inv.arm));
    Inversion full(g);
    const SimulationSetup setup = simulation_setup(inv);
    const double e_full = tracking_error(inv, simulate(*plant, setup, &full));
    double e[2];
    for (int scheduled = 0; scheduled < 2; ++scheduled) {
      const Scenario& s = scheduled ? ff : cst;
      const auto law = make_controller(s.controller, s.sensors, model.get());
      e[scheduled] = tracking_error(s, simulate(*plant, simulation_setup(s), law.get()));
    }
    g.rate = 0.0;
    Inversion continuous(g);
    RecordProperty(which + "_joint_error_full_state_continuous_rad",
                   std::to_string(tracking_error(inv, simulate(*plant, setup, &continuous))));
    RecordProperty(which + "_joint_error_full_state_1kHz_rad", std::to_string(e_full));
    RecordProperty(which + "_joint_error_feedforward_scheduled_rad", std::to_string(e[1]));
    RecordProperty(which + "_joint_error_feedforward_constant_rad", std::to_string(e[0]));
    EXPECT_LE(e[0], 1.1 * e_full) << which;
    EXPECT_LE(e[1], 1.1 * e_full) << which;
    EXPECT_GT(e[0], 0.0);
  }
}

TEST(Inversion, BadInputIsOneLineNamingTheLaw) {
  const auto two = make_plant(load_scenario(scenario_path("two_link_inversion.yaml")).arm);
  InversionGains g;
  g.kp = {1.0, 2.0, 3.0};
  g.kd = {1.0};
  Inversion wrong(g);
  try {
    wrong.reset(*two);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "controller 'inversion': kp has 3 values for 2 joints");
  }
  g.kp = {1.0};
  g.output = InversionOutput::Tip;
  Inversion tip(g);
  EXPECT_THROW(tip.reset(*two), InputError);
  InversionFeedforwardGains f;
  EXPECT_THROW(InversionFeedforward{f}, InputError);  // no nominal
  const std::string base = "links:\n  - {length: 0.7, linear_density: 2.975, flexural_rigidity: 2.4507, hub: {inertia: 1.95e-3}, "
                           "modes: {basis: unconstrained, count: 2}}\n";
  auto error_of = [&](const std::string& c) -> std::string {
    try {
      parse_scenario(base + c, "i.yaml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("controller: {type: inversion_feedforward, kp: 1, kd: 1, rate: 100}\n").find("i.yaml:3:13: controller.reference: missing required key"),
            std::string::npos) << error_of("controller: {type: inversion_feedforward, kp: 1, kd: 1, rate: 100}\n");
  EXPECT_NE(error_of("controller: {type: inversion_feedforward, kp: 1, kd: 1, reference: {type: quintic, to: 1, duration: 1}}\n")
                .find("give a rate > 0"),
            std::string::npos);
  EXPECT_NE(error_of("controller: {type: inversion, kp: 1, kd: 1, gains: constant}\n").find("controller.gains"), std::string::npos);
  EXPECT_NE(error_of("controller: {type: inversion, kp: 1, kd: 1, reference: {type: quintic, to: 1, duration: 0}}\n")
                .find("controller.reference.duration"),
            std::string::npos);
}

}  // namespace
}  // namespace flexlink
