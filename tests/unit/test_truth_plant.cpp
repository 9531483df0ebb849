// The truth plant (truth/truth_plant.hpp): its finite elements against the closed-form beam, energy
// conservation and balance, every effect in the direction (and by the amount) it should act, agreement
// with the linear modal model for small motions and with the geometrically nonlinear reference of
// test_geometric_stiffening for the fast De Luca-Panzer slew.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "support/paths.hpp"
#include "flexlink/error.hpp"
#include "flexlink/truth/truth_plant.hpp"
#include "flexlink/modes/make_basis.hpp"
#include "flexlink/io/run.hpp"
#include "support/arms.hpp"
#include "support/geometrically_exact.hpp"

using namespace flexlink;

namespace {

void figure(const std::string& name, double value) {
  std::printf("  [figure] %s = %.6g\n", name.c_str(), value);
  ::testing::Test::RecordProperty(name, std::to_string(value));
}

double peak_abs(const std::vector<double>& v) {
  double p = 0.0;
  for (double x : v) p = std::max(p, std::abs(x));
  return p;
}

// A De Luca-Panzer scenario with the four sensor kinds, a pulse input, no noise.
Scenario dp_scenario(double amplitude = 0.2, double start = 0.1, double pulse = 0.3, double duration = 1.5) {
  Scenario s;
  s.name = "truth_test";
  s.arm = test::deluca_panzer(3);
  s.input.kind = InputKind::Pulse;
  s.input.amplitude = {amplitude};
  s.input.start = start;
  s.input.duration = pulse;
  SensorSpec hub;
  hub.name = "hub_angle";
  hub.kind = SensorKind::JointAngle;
  SensorSpec strain;
  strain.name = "strain_base";
  strain.kind = SensorKind::Strain;
  strain.position = 0.02;
  strain.half_thickness = 0.0005;
  SensorSpec acc;
  acc.name = "tip_acc";
  acc.kind = SensorKind::TipAcceleration;
  SensorSpec tip;
  tip.name = "tip";
  tip.kind = SensorKind::TipPosition;
  s.sensors = {hub, strain, acc, tip};
  s.simulate.duration = duration;
  s.simulate.output_rate = 1000.0;
  return s;
}

// Options: `elements` Hermite elements (the joint, actuator and sensor effects do not depend on the mesh, so
// most tests use 8 to stay fast), CVODE tolerances scaled from rtol.
TruthOptions options(int elements = 8, double rtol = 1e-7) {
  TruthOptions o;
  o.elements = elements;
  o.rtol = rtol;
  o.atol = 1e-2 * rtol;
  o.atol_rate = rtol;
  return o;
}

// A raised-cosine torque pulse A sin²(π(t − t0)/D) on [t0, t0 + D), held over each 1 ms sample (so that the
// truth, which samples its command at the output rate, and flexsim see the same staircase).
void smooth_pulse(Scenario& s, double A, double t0, double D) {
  s.input = {};
  s.input.kind = InputKind::Function;
  s.input.function = [A, t0, D](double t, Eigen::Ref<Eigen::VectorXd> u) {
    const double tk = std::floor(t * 1000.0 + 1e-9) / 1000.0;
    const double z = (tk - t0) / D;
    u(0) = (z >= 0.0 && z < 1.0) ? A * std::sin(M_PI * z) * std::sin(M_PI * z) : 0.0;
  };
  for (int k = 1; k < static_cast<int>(s.simulate.duration * 1000.0); ++k) s.input.function_breakpoints.push_back(k / 1000.0);
}

const std::vector<double>& col(const TruthRecording& r, const std::string& name, bool truth = false) {
  return (truth ? r.truth : r.table).column(name);
}

}  // namespace

// ---- the finite elements -------------------------------------------------------------------------------------

// Clamped at the hub, no payload: β_jℓ = (ω_j²ρℓ⁴/EI)^¼ of the 24-element model equal the clamped-free roots
// 1.875104, 4.694091, 7.854757 to 1e-4 relative (measured ≲ 1e-6), and the error falls from 12 to 24 elements.
TEST(TruthPlant, ClampedFrequenciesConvergeToBetaL) {
  ArmSpec arm = test::deluca_panzer(3);
  arm.payload = {};
  const LinkSpec& L = arm.links[0];
  const double exact[3] = {1.87510406871196, 4.69409113297418, 7.85475743823761};
  auto beta_l = [&](int elements) {
    const TruthPlant p(arm, {}, options(elements));
    std::vector<double> b;
    for (double w : p.clamped_frequencies(3))
      b.push_back(std::pow(w * w * L.linear_density * std::pow(L.length, 4) / L.flexural_rigidity, 0.25));
    return b;
  };
  const auto b24 = beta_l(24), b12 = beta_l(12);
  for (int j = 0; j < 3; ++j) {
    const double e24 = std::abs(b24[j] / exact[j] - 1.0), e12 = std::abs(b12[j] / exact[j] - 1.0);
    EXPECT_LT(e24, 1e-4) << j;
    EXPECT_LT(e24, e12) << j;
    figure("beta_l_" + std::to_string(j + 1) + "_rel_error_24", e24);
    figure("beta_l_" + std::to_string(j + 1) + "_rel_error_12", e12);
  }
}

// Hub free (J_0 = 1.95e-3 kg m², M_p = 0.117 kg): the De Luca-Panzer frequencies 4.05, 12.34, 22.87 Hz within
// 0.5 % (the scenario file), and the library's closed-form unconstrained modes within 1e-5.
TEST(TruthPlant, FreeHubFrequenciesAreDeLucaPanzers) {
  const Scenario s = load_scenario(test::source_dir() + "/data/scenarios/deluca_panzer_2008.yaml");
  const TruthPlant p(s.arm);
  const auto w = p.free_frequencies(3);
  const double published[3] = {4.05, 12.34, 22.87};
  const auto basis = make_basis(s.arm.links[0], tip_load(s.arm, 0));
  for (int j = 0; j < 3; ++j) {
    const double f = w[j] / (2.0 * M_PI);
    EXPECT_NEAR(f, published[j], 0.005 * published[j]) << j;
    EXPECT_NEAR(w[j], basis->omega(j), 1e-5 * basis->omega(j)) << j;
    figure("free_hz_" + std::to_string(j + 1), f);
    figure("free_vs_closed_form_" + std::to_string(j + 1), w[j] / basis->omega(j) - 1.0);
  }
}

// The payload effect lowers the first free-hub frequency exactly as the frequency equation with the heavier
// payload predicts (closed-form unconstrained modes, 1e-5), and stiffness_error scales every frequency by
// √factor (1e-9).
TEST(TruthPlant, PayloadAndStiffnessErrorMoveTheFrequencies) {
  const ArmSpec arm = test::deluca_panzer(3);
  TruthEffects fx;
  fx.payload_mass.mass = 0.03;
  const TruthPlant nominal(arm), heavy(arm, fx);
  ArmSpec arm_heavy = arm;
  arm_heavy.payload.mass += 0.03;
  const auto basis = make_basis(arm_heavy.links[0], tip_load(arm_heavy, 0));
  const double w0 = nominal.free_frequencies(1)[0], w1 = heavy.free_frequencies(1)[0];
  EXPECT_LT(w1, w0);
  EXPECT_NEAR(w1, basis->omega(0), 1e-5 * basis->omega(0));
  figure("payload_first_frequency_ratio", w1 / w0);
  TruthEffects stiff;
  stiff.stiffness_error.factor = 1.1;
  const TruthPlant p(arm, stiff);
  const auto a = nominal.free_frequencies(4), b = p.free_frequencies(4);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(b[j] / a[j], std::sqrt(1.1), 1e-9) << j;
}

// Damping of the linearised model, from the eigenvalues λ = −ζω ± iω√(1−ζ²) of its first-order form: the
// scenario's modal ratios (2 %, 3 %, 5 % on the three unconstrained modes) land on the first three free-hub
// modes (1e-6), the last one carries over to the unmodelled modes below the high-mode cutoff (mode 4, 1e-6),
// and above it ζ_j = 0.2 ω_j/ω_c (1e-4 relative: eigenvalues of a stiff 98 × 98 pencil); structural_damping ζ_1 = 1 % (high-mode damping off)
// gives clamped mode j the ratio ζ_1ω_j/ω_1 (1e-6).
TEST(TruthPlant, ModalAndStructuralDampingRatios) {
  auto ratios = [](const TruthPlant& p, bool clamped) {
    const int nq = p.dofs(), off = clamped ? 1 : 0, m = nq - off;
    const Eigen::MatrixXd M = p.mass_matrix(Eigen::VectorXd::Zero(nq)).bottomRightCorner(m, m);
    const Eigen::MatrixXd K = p.stiffness().bottomRightCorner(m, m), D = p.damping().bottomRightCorner(m, m);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * m, 2 * m);
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    A.topRightCorner(m, m).setIdentity();
    A.bottomLeftCorner(m, m) = -llt.solve(K);
    A.bottomRightCorner(m, m) = -llt.solve(D);
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    std::vector<std::pair<double, double>> wz;  // (|λ|, ζ) of the oscillatory pairs with Im > 0
    for (int i = 0; i < 2 * m; ++i) {
      const std::complex<double> l = es.eigenvalues()(i);
      if (l.imag() > 1e-6) wz.push_back({std::abs(l), -l.real() / std::abs(l)});
    }
    std::sort(wz.begin(), wz.end());
    return wz;
  };
  ArmSpec arm = test::deluca_panzer(3);
  arm.links[0].modes.damping_ratio = {0.02, 0.03, 0.05};
  const TruthPlant p(arm);
  const auto wz = ratios(p, false);
  const double zeta[4] = {0.02, 0.03, 0.05, 0.05};
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(wz[j].second, zeta[j], 1e-6) << j;
  const double wc = p.high_mode_cutoff();
  EXPECT_NEAR(wc, 50.0 * p.free_frequencies(1)[0], 1e-9 * wc);
  int checked = 0;
  for (const auto& [w, z] : wz)
    if (w > 1.2 * wc && 0.2 * w / wc < 0.9) {  // underdamped modes above the cutoff
      EXPECT_NEAR(z, 0.2 * w / wc, 1e-4 * z) << w;
      ++checked;
    }
  EXPECT_GT(checked, 0);
  figure("high_mode_cutoff_hz", wc / (2.0 * M_PI));
  TruthEffects fx;
  fx.structural_damping.ratio = 0.01;
  TruthOptions no_high;
  no_high.high_mode_damping = 0.0;
  const TruthPlant kv(test::deluca_panzer(3), fx, no_high);
  const auto cz = ratios(kv, true);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(cz[j].second, 0.01 * cz[j].first / cz[0].first, 1e-6 * (j + 1)) << j;
  figure("kelvin_voigt_zeta_mode3", cz[2].second);
}

// ---- energy ------------------------------------------------------------------------------------------------

// Free motion, no damping, friction or input, for 2 s: the De Luca-Panzer arm (8 elements, no high-mode
// damping, rtol 1e-7) spinning at 2 rad/s in a plane tilted by 0.4 rad (gravity bends it), and the same with
// a compliant joint (k = 20 N m/rad, J_m = J_h): T + U constant to 1e-6 of the largest kinetic energy.
TEST(TruthPlant, EnergyConservedInFreeMotion) {
  for (bool compliant : {false, true}) {
    Scenario s = dp_scenario();
    s.input = {};
    s.initial.theta_dot = {2.0};
    s.simulate.duration = 2.0;
    s.simulate.output_rate = 200.0;
    TruthEffects fx;
    fx.gravity.tilt = 0.4;
    if (compliant) fx.joint_compliance.stiffness = 20.0;
    TruthOptions o = options(8, 1e-7);
    o.high_mode_damping = 0.0;
    const TruthRecording r = record_truth(s, fx, o);
    const auto& T = col(r, "kinetic_energy", true);
    const auto& U = col(r, "potential_energy", true);
    const double t_max = peak_abs(T);
    double drift = 0.0;
    for (std::size_t k = 0; k < T.size(); ++k) drift = std::max(drift, std::abs(T[k] + U[k] - T[0] - U[0]) / t_max);
    EXPECT_LT(drift, 1e-6) << compliant;
    EXPECT_GT(peak_abs(col(r, "tip_deflection", true)), 1e-3);  // the link really bends
    figure(compliant ? "energy_drift_compliant" : "energy_drift", drift);
  }
}

// With every dissipation on (scenario Coulomb + viscous + modal damping, and the coulomb_friction,
// viscous_friction, stiction and structural_damping effects) under a torque pulse: E(t) + W_diss(t) − W_in(t)
// = E(0) to 1e-6 of the input work, W_diss = ∫(−τ_f θ̇ + ȧᵀDȧ) grows monotonically and takes a visible part
// of the work. Also through a compliant joint with backlash and an actuator lag.
TEST(TruthPlant, EnergyBalanceWithFrictionAndDamping) {
  for (int variant = 0; variant < 2; ++variant) {
    Scenario s = dp_scenario(0.5, 0.05, 0.4, 1.0);
    s.arm.joints[0].friction = {0.002, 0.005, 1e-3};
    s.arm.links[0].modes.damping_ratio = {0.01, 0.01, 0.01};
    TruthEffects fx;
    fx.coulomb_friction.torque = 0.01;
    fx.viscous_friction.coefficient = 0.003;
    fx.stiction.torque = 0.01;
    fx.structural_damping.ratio = 0.005;
    if (variant == 1) {
      fx.joint_compliance.stiffness = 30.0;
      fx.backlash.gap = 0.002;
      fx.actuator_lag.time_constant = 0.01;
    }
    const TruthRecording r = record_truth(s, fx, options(12, 1e-10));
    const auto& T = col(r, "kinetic_energy", true);
    const auto& U = col(r, "potential_energy", true);
    const auto& Wd = col(r, "dissipated_energy", true);
    const auto& Wi = col(r, "input_work", true);
    double worst = 0.0;
    bool monotone = true;
    for (std::size_t k = 0; k < T.size(); ++k) {
      worst = std::max(worst, std::abs(T[k] + U[k] + Wd[k] - Wi[k] - T[0] - U[0]));
      if (k > 0 && Wd[k] < Wd[k - 1] - 1e-15) monotone = false;
    }
    const double work = peak_abs(Wi);
    EXPECT_LT(worst / work, 1e-6) << variant;
    EXPECT_TRUE(monotone) << variant;
    EXPECT_GT(Wd.back() / work, 0.05) << variant;
    figure("energy_balance_error_" + std::to_string(variant), worst / work);
    figure("dissipated_fraction_" + std::to_string(variant), Wd.back() / work);
  }
}

// ---- effects -------------------------------------------------------------------------------------------------

// time_delay d = 12 ms shifts the whole recording by exactly d: every channel at t equals the undelayed one
// at t − d (1e-6 of its peak: the integrator, rtol 1e-9), the applied torque sample for sample, the recorded
// command (the input column) not at all.
TEST(TruthPlant, TimeDelayShiftsTheResponseExactly) {
  const Scenario s = dp_scenario(0.2, 0.1, 0.3, 0.8);
  TruthEffects fx;
  fx.time_delay.delay = 0.012;
  const TruthRecording a = record_truth(s, {}, options(8, 1e-9)), b = record_truth(s, fx, options(8, 1e-9));
  const std::size_t shift = 12;
  for (const std::string c : {"hub_angle", "strain_base", "tip_acc", "tip_y"}) {
    const auto& ya = col(a, c);
    const auto& yb = col(b, c);
    double worst = 0.0;
    for (std::size_t k = shift; k < ya.size(); ++k) worst = std::max(worst, std::abs(yb[k] - ya[k - shift]));
    for (std::size_t k = 0; k < shift; ++k) EXPECT_EQ(yb[k], ya[0]) << c;
    EXPECT_LT(worst, 1e-6 * peak_abs(ya)) << c;
    figure("delay_shift_error_" + c, worst / peak_abs(ya));
  }
  EXPECT_EQ(col(a, "tau1"), col(b, "tau1"));
  const auto& ta = col(a, "tau_applied", true);
  const auto& tb = col(b, "tau_applied", true);
  for (std::size_t k = shift; k < ta.size(); ++k) EXPECT_EQ(tb[k], ta[k - shift]);
}

// actuator_lag T_a = 8 ms: the applied torque is the first-order response u(1 − e^{−(t − t_0)/T_a}) to a
// pulse's front (1e-6 of u); and the lag shifts the centroid of any torque by exactly T_a, so after a smooth
// pulse (0.2 sin² N m over 0.3 s, little vibration) the hub angle is the unlagged one delayed by T_a: the
// drifts fitted to both over [0.6, 1.2] s (a line plus the first four modes) have the same slope (1e-3) and
// are T_a apart (1 %).
TEST(TruthPlant, ActuatorLagIsAFirstOrderLag) {
  TruthEffects fx;
  fx.actuator_lag.time_constant = 0.008;
  const TruthRecording front = record_truth(dp_scenario(0.2, 0.1, 0.3, 0.4), fx, options());
  const auto& tf = col(front, "t");
  const auto& tau = col(front, "tau_applied", true);
  double worst_tau = 0.0;
  for (std::size_t k = 0; k < tf.size(); ++k) {
    if (tf[k] < 0.1 || tf[k] >= 0.4) continue;
    worst_tau = std::max(worst_tau, std::abs(tau[k] - 0.2 * (1.0 - std::exp(-(tf[k] - 0.1) / 0.008))));
  }
  EXPECT_LT(worst_tau, 1e-6 * 0.2);
  Scenario s = dp_scenario(0.0, 0.0, 0.0, 1.2);
  smooth_pulse(s, 0.2, 0.1, 0.3);
  const TruthRecording a = record_truth(s, {}, options()), b = record_truth(s, fx, options());
  const auto& t = col(b, "t");
  // least squares on [0.6, 1.2] s (free motion): θ ≈ α + βt + Σ_j (a_j cos ω_jt + b_j sin ω_jt) over the
  // first four free-hub modes, which separates the rigid drift from the vibration
  const auto w = TruthPlant(s.arm, {}, options()).free_frequencies(4);
  auto fit = [&](const std::vector<double>& y) {
    std::vector<std::size_t> rows;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= 0.6) rows.push_back(k);
    Eigen::MatrixXd X(rows.size(), 10);
    Eigen::VectorXd Y(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double tk = t[rows[i]];
      X(i, 0) = 1.0;
      X(i, 1) = tk;
      for (int j = 0; j < 4; ++j) X(i, 2 + 2 * j) = std::cos(w[j] * tk), X(i, 3 + 2 * j) = std::sin(w[j] * tk);
      Y(i) = y[rows[i]];
    }
    const Eigen::VectorXd c = X.colPivHouseholderQr().solve(Y);
    return std::make_pair(c(0), c(1));
  };
  const auto [alpha0, beta0] = fit(col(a, "hub_angle"));
  const auto [alpha1, beta1] = fit(col(b, "hub_angle"));
  const double shift = (alpha0 - alpha1) / beta0;
  EXPECT_NEAR(beta1, beta0, 1e-3 * beta0);
  EXPECT_NEAR(shift, 0.008, 0.01 * 0.008);
  figure("lag_slope_ratio_minus_1", beta1 / beta0 - 1.0);
  figure("lag_torque_error", worst_tau);
  figure("lag_time_shift_s", shift);
}

// Sensor effects without noise: gain multiplies and bias offsets the clean channel exactly (1e-15), the clean
// channel is that of the plain run, and a quantised encoder reads integer multiples of its step. Noise: the
// measured − clean residual has the requested std (within 6 %, 1001 samples) and mean ≈ 0; the default noise
// of each kind is default_noise_std; the same seed repeats the recording bit for bit, another changes it.
TEST(TruthPlant, SensorGainBiasQuantisationAndNoise) {
  const Scenario s = dp_scenario(0.2, 0.1, 0.3, 1.0);
  TruthEffects fx;
  fx.sensor_gain["strain_base"] = 1.05;
  fx.sensor_bias["tip_acc"] = 0.3;
  const double step = 2.0 * M_PI / 4096.0;
  fx.quantisation["hub_angle"] = step;
  const TruthRecording plain = record_truth(s, {}, options()), r = record_truth(s, fx, options());
  const auto& sm = col(r, "strain_base");
  const auto& sc = col(r, "strain_base", true);
  const auto& am = col(r, "tip_acc");
  const auto& ac = col(r, "tip_acc", true);
  const auto& hm = col(r, "hub_angle");
  for (std::size_t k = 0; k < sm.size(); ++k) {
    EXPECT_NEAR(sm[k], 1.05 * sc[k], 1e-15);
    EXPECT_NEAR(am[k], ac[k] + 0.3, 1e-15);
    EXPECT_NEAR(hm[k] / step, std::round(hm[k] / step), 1e-9);
    EXPECT_LE(std::abs(hm[k] - col(r, "hub_angle", true)[k]), 0.5 * step + 1e-15);
  }
  EXPECT_EQ(col(plain, "strain_base"), sc);
  // noise
  TruthEffects nz;
  nz.noise["strain_base"] = 2e-6;
  nz.default_noise = true;
  const TruthRecording n1 = record_truth(s, nz, options()), n2 = record_truth(s, nz, options());
  TruthOptions other = options();
  other.seed = 7;
  const TruthRecording n3 = record_truth(s, nz, other);
  auto stats = [&](const TruthRecording& rec, const std::string& c) {
    const auto& m = col(rec, c);
    const auto& cl = col(rec, c, true);
    double mean = 0.0, sq = 0.0;
    for (std::size_t k = 0; k < m.size(); ++k) mean += m[k] - cl[k];
    mean /= m.size();
    for (std::size_t k = 0; k < m.size(); ++k) sq += (m[k] - cl[k] - mean) * (m[k] - cl[k] - mean);
    return std::make_pair(mean, std::sqrt(sq / (m.size() - 1)));
  };
  const auto [mean_s, std_s] = stats(n1, "strain_base");
  EXPECT_NEAR(std_s, 2e-6, 0.06 * 2e-6);
  EXPECT_LT(std::abs(mean_s), 4.0 * 2e-6 / std::sqrt(1001.0));
  const auto [mean_a, std_a] = stats(n1, "tip_acc");
  EXPECT_NEAR(std_a, default_noise_std(SensorKind::TipAcceleration), 0.06 * default_noise_std(SensorKind::TipAcceleration));
  const auto [mean_h, std_h] = stats(n1, "hub_angle");
  EXPECT_NEAR(std_h, default_noise_std(SensorKind::JointAngle), 0.06 * default_noise_std(SensorKind::JointAngle));
  figure("noise_std_strain_over_requested", std_s / 2e-6);
  EXPECT_EQ(col(n1, "tip_x"), col(n2, "tip_x"));
  EXPECT_NE(col(n1, "tip_x"), col(n3, "tip_x"));
  (void)mean_a;
  (void)mean_h;
}

// Friction slows the hub: the mean hub rate over [1, 1.5] s after the same pulse falls in the order none >
// viscous (0.02 N m s/rad) > Coulomb (0.05 N m, which all but stops the hub: below half the viscous one; the
// link's vibration keeps reversing the hub rate, so it does not stick at once); a held torque between Coulomb
// (0.02) and breakaway (0.05 N m) accelerates a Coulomb-only joint but with stiction the hub only creeps
// (< 20 % of the rate); gravity in a plane tilted by 0.2 rad: the potential of the straight arm at θ is
// 9.81 sin(tilt) sin θ (ρℓ²/2 + M_pℓ) (1e-12) and the released arm falls towards −y; a dead zone of
// 0.25 N m swallows a 0.2 N m pulse whole and leaves u − w of a 0.4 N m one.
TEST(TruthPlant, FrictionGravityAndDeadZoneActAsExpected) {
  const Scenario s = dp_scenario(0.2, 0.1, 0.3, 1.5);
  auto mean_rate = [](const TruthRecording& r, double from) {
    const auto& t = r.truth.column("t");
    const auto& th = r.truth.column("theta");
    const std::size_t k = static_cast<std::size_t>(std::lround(from * 1000.0));
    return (th.back() - th[k]) / (t.back() - t[k]);
  };
  TruthEffects visc, coul;
  visc.viscous_friction.coefficient = 0.02;
  coul.coulomb_friction.torque = 0.05;
  const TruthRecording none = record_truth(s, {}, options()), v = record_truth(s, visc, options()),
                       c = record_truth(s, coul, options());
  const double r0 = mean_rate(none, 1.0), rv = mean_rate(v, 1.0), rc = mean_rate(c, 1.0);
  EXPECT_GT(r0, rv);
  EXPECT_GT(rv, 0.0);
  EXPECT_LT(std::abs(rc), 0.5 * rv);
  figure("final_rate_none", r0);
  figure("final_rate_viscous", rv);
  figure("final_rate_coulomb", rc);
  // stiction: F_c = 0.02 (v_c = 2 mrad/s), F_s − F_c = 0.03, torque 0.035 held for 1.5 s
  const Scenario hold = dp_scenario(0.035, 0.0, 10.0, 1.5);
  TruthEffects cf;
  cf.coulomb_friction.torque = 0.02;
  cf.coulomb_friction.velocity = 0.002;
  TruthEffects st = cf;
  st.stiction.torque = 0.03;
  const double rate_moves = mean_rate(record_truth(hold, cf, options()), 1.0);
  const double rate_sticks = mean_rate(record_truth(hold, st, options()), 1.0);
  EXPECT_GT(rate_moves, 0.03);
  EXPECT_LT(rate_sticks, 0.2 * rate_moves);
  figure("stiction_rate_ratio", rate_sticks / rate_moves);
  // gravity
  TruthEffects g;
  g.gravity.tilt = 0.2;
  const TruthPlant p(s.arm, g);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(p.dofs());
  q(0) = 0.7;
  const double U = 9.81 * std::sin(0.2) * std::sin(0.7) * (2.975 * 0.7 * 0.7 / 2.0 + 0.117 * 0.7);
  EXPECT_NEAR(p.potential_energy(q), U, 1e-12 * U);
  Scenario fall = dp_scenario(0.0, 0.0, 0.0, 0.3);
  fall.input = {};
  const TruthRecording fr = record_truth(fall, g, options());
  EXPECT_LT(col(fr, "theta", true).back(), -1e-3);
  EXPECT_LT(col(fr, "tip_y").back(), -1e-3);
  // dead zone
  TruthEffects dz;
  dz.dead_zone.width = 0.25;
  const TruthRecording swallowed = record_truth(dp_scenario(0.2, 0.1, 0.3, 0.5), dz, options());
  EXPECT_EQ(peak_abs(col(swallowed, "theta", true)), 0.0);
  const TruthRecording passed = record_truth(dp_scenario(0.4, 0.1, 0.3, 0.5), dz, options());
  EXPECT_NEAR(peak_abs(col(passed, "tau_applied", true)), 0.15, 1e-15);
  EXPECT_NEAR(peak_abs(col(passed, "tau1")), 0.4, 1e-15);
}

// joint_compliance (k = 50 N m/rad, J_m = 0.01 kg m²): the encoder reads the motor angle; under a torque raised
// smoothly to 0.1 N m in 0.5 s and then held, the mean twist θ_m − θ over [0.6, 1] s is u J_L/((J_L + J_m)k)
// (J_L = J_h + link inertia: the spring accelerates the arm side), within 3 %. backlash (gap 0.01 rad, default
// stiff spring): the hub does not move (|θ| < 1e-7 rad) until the motor has crossed 90 % of half the gap.
TEST(TruthPlant, JointComplianceAndBacklash) {
  Scenario s = dp_scenario(0.1, 0.0, 10.0, 1.0);
  s.input = {};
  s.input.kind = InputKind::Function;
  s.input.function = [](double t, Eigen::Ref<Eigen::VectorXd> u) {
    u(0) = t < 0.5 ? 0.05 * (1.0 - std::cos(M_PI * t / 0.5)) : 0.1;
  };
  TruthEffects fx;
  fx.joint_compliance.stiffness = 50.0;
  fx.joint_compliance.motor_inertia = 0.01;
  const TruthRecording r = record_truth(s, fx, options());
  const auto& tm = col(r, "theta_motor", true);
  const auto& th = col(r, "theta", true);
  EXPECT_EQ(col(r, "hub_angle"), tm);
  const TruthPlant p(s.arm);
  const double JL = p.link_inertia() + p.hub_inertia();
  const double expect = 0.1 * JL / ((JL + 0.01) * 50.0);
  double twist = 0.0;
  int count = 0;
  for (std::size_t k = 600; k < tm.size(); ++k, ++count) twist += tm[k] - th[k];
  twist /= count;
  EXPECT_NEAR(twist, expect, 0.03 * expect);
  figure("compliance_mean_twist_ratio", twist / expect);
  TruthEffects bl;
  bl.backlash.gap = 0.01;
  const TruthRecording b = record_truth(dp_scenario(0.02, 0.0, 10.0, 0.3), bl, options());
  const auto& bm = col(b, "theta_motor", true);
  const auto& bh = col(b, "theta", true);
  std::size_t first_contact = bm.size();
  double worst_before = 0.0;
  for (std::size_t k = 0; k < bm.size() && first_contact == bm.size(); ++k) {
    if (bm[k] - bh[k] >= 0.9 * 0.005) first_contact = k;
    else worst_before = std::max(worst_before, std::abs(bh[k]));
  }
  EXPECT_LT(first_contact, bm.size());
  EXPECT_GT(first_contact, 3u);
  EXPECT_LT(worst_before, 1e-7);
  EXPECT_GT(bh.back(), 1e-4);
  figure("backlash_hub_before_contact", worst_before);
  figure("backlash_contact_s", first_contact * 1e-3);
}

// ---- cross-checks ----------------------------------------------------------------------------------------------

// A gentle, smooth torque pulse (0.02 sin²(πt/0.3) N m, held over each 1 ms sample): the truth (24
// nonlinear elements) and the linear modal model OneLinkPlant (10 unconstrained modes, through
// flexlink::simulate) agree on the hub angle, the tip position and the tip accelerometer to 1e-3 of each
// channel's peak, on the strain 2 cm from the root to 2e-3 (the modal curvature converges slowly at the
// root: 1.1e-2 with 6 modes).
TEST(TruthPlant, SmallMotionAgreesWithLinearModalModel) {
  Scenario s = dp_scenario(0.0, 0.0, 0.0, 1.0);
  s.arm = test::deluca_panzer(10);
  smooth_pulse(s, 0.02, 0.1, 0.3);
  s.simulate.rtol = 1e-10;
  s.simulate.atol = 1e-12;
  const TruthRecording truth = record_truth(s, {}, options(24, 1e-9));
  const SimulationResult modal = simulate(s);
  for (const std::string c : {"hub_angle", "tip_y", "tip_acc", "strain_base"}) {
    const auto& a = col(truth, c);
    const auto& b = modal.table.column(c);
    ASSERT_EQ(a.size(), b.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
    const double rel = worst / peak_abs(b);
    EXPECT_LT(rel, c == "strain_base" ? 2e-3 : 1e-3) << c;
    figure("small_motion_vs_modal_" + c, rel);
  }
}

// The fast slew of test_geometric_stiffening (±0.6274 N m bang-bang switching at 1 s and 2 s, 3 s, the De
// Luca-Panzer arm, 24 elements) against the geometrically exact beam (tests/reference/geometrically-exact):
// max |w_tip − w_ref| over 3 s within 0.5 % of its peak (issue #15's check for the truth plant; without the
// exact curvature's U_4 the truth was 10 % off, like the library), and the small-deflection truth (foreshortening
// off) clearly worse.
TEST(TruthPlant, FastSlewMatchesTheGeometricallyExactBeam) {
  const std::vector<double> ref = test::exact_beam_tip("bang_bang_full.csv");
  ASSERT_EQ(ref.size(), 3001u);
  Scenario s = dp_scenario();
  s.input = {};
  s.input.kind = InputKind::Function;
  s.input.function = [](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = t < 1.0 ? 0.6274 : (t < 2.0 ? -0.6274 : 0.0); };
  s.simulate.duration = 3.0;
  auto history_error = [&](const std::vector<double>& w) {
    double e = 0.0, peak = 0.0;
    for (std::size_t i = 0; i < ref.size() && i < w.size(); ++i) e = std::max(e, std::abs(w[i] - ref[i]));
    for (double r : ref) peak = std::max(peak, std::abs(r));
    return e / peak;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const TruthRecording r = record_truth(s, {}, options(24, 1e-8));
  figure("slew_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const double err = history_error(col(r, "tip_deflection", true));
  TruthOptions lin = options(12, 1e-6);  // the several-% difference does not need the fine mesh
  lin.foreshortening = false;
  const double err_lin = history_error(col(record_truth(s, {}, lin), "tip_deflection", true));
  figure("slew_vs_exact_beam", err);
  figure("slew_small_deflection_vs_exact_beam", err_lin);
  EXPECT_LT(err, 0.005);
  EXPECT_GT(err_lin, 0.02);
}

// ---- the command line -------------------------------------------------------------------------------------

// parse_truth_effect: every name and parameter, and errors that list the valid ones.
TEST(TruthPlant, EffectSpecifications) {
  const Scenario s = dp_scenario();
  TruthEffects fx;
  parse_truth_effect("coulomb_friction:torque=0.02", s, fx);
  parse_truth_effect("joint_compliance:stiffness=40,motor_inertia=0.002", s, fx);
  parse_truth_effect("quantisation:sensor=hub_angle,counts=4096", s, fx);
  parse_truth_effect("sensor_gain:sensor=tip,gain=1.05", s, fx);
  EXPECT_EQ(fx.coulomb_friction.torque, 0.02);
  EXPECT_EQ(fx.coulomb_friction.velocity, 0.01);
  EXPECT_EQ(fx.joint_compliance.motor_inertia, 0.002);
  EXPECT_NEAR(fx.quantisation.at("hub_angle"), 2 * M_PI / 4096, 1e-18);
  EXPECT_EQ(fx.sensor_gain.at("tip_x"), 1.05);
  EXPECT_EQ(fx.sensor_gain.at("tip_y"), 1.05);
  const std::vector<std::string> expect_active = {"coulomb_friction", "joint_compliance", "sensor_gain", "quantisation"};
  EXPECT_EQ(fx.active(), expect_active);
  auto message = [&](const std::string& spec) {
    try {
      TruthEffects e;
      parse_truth_effect(spec, s, e);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("friction:torque=1").find("valid: coulomb_friction, viscous_friction"), std::string::npos);
  EXPECT_NE(message("coulomb_friction:force=1").find("valid: torque, velocity"), std::string::npos);
  EXPECT_NE(message("coulomb_friction").find("needs torque=VALUE"), std::string::npos);
  EXPECT_NE(message("sensor_bias:sensor=nope,bias=1").find("sensors: hub_angle, strain_base, tip_acc, tip_x, tip_y"),
            std::string::npos);
  EXPECT_NE(message("actuator_lag:time_constant=abc").find("not a number"), std::string::npos);
  EXPECT_NE(message("stiffness_error:factor=-1").find("must be > 0"), std::string::npos);
}
