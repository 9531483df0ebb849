// The two-link truth plant (truth/truth_two_link.hpp): its velocity-product and gravity forces against finite
// differences of its Lagrangian, its kinetic energy against an independent quadrature of the point velocities,
// energy conservation and balance, the rigid limit against the closed-form rigid two-link arm, its linear
// frequencies against the clamped-free beam and MultilinkPlant's linearisation, its sensors against flexsim's
// MultilinkPlant on the same scenario, a flexrecord-style recording with an effect, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "support/paths.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/error.hpp"
#include "flexlink/truth/truth_plant.hpp"
#include "flexlink/truth/truth_two_link.hpp"
#include "flexlink/modes/make_basis.hpp"
#include "flexlink/io/run.hpp"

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

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

// Two 0.5 m spring-steel strips (20 mm × 2 mm): ρA = 0.314 kg/m, EI = 2.6666 N m², an elbow motor of 0.3 kg
// (5e-4 kg m²) at the shoulder link's tip, hub 1 inertia 2e-3 kg m², a 0.1 kg payload (1e-5 kg m²).
ArmSpec steel_arm(int modes = 3) {
  ArmSpec arm;
  for (int i = 0; i < 2; ++i) {
    LinkSpec l;
    l.length = 0.5;
    l.linear_density = 7850.0 * 4.0e-5;
    l.flexural_rigidity = 200.0e9 * 1.3333e-11;
    l.modes.basis = i == 0 ? BasisKind::Constrained : BasisKind::Unconstrained;
    l.modes.count = modes;
    arm.links.push_back(l);
  }
  arm.links[0].hub.inertia = 2.0e-3;
  arm.links[1].hub = {0.3, 5.0e-4};
  arm.joints.resize(2);
  arm.payload = {0.1, 1.0e-5};
  return arm;
}

// The arm with every sensor kind on both links, no input, no controller, no noise.
Scenario steel_scenario(double duration, double rate = 500.0) {
  Scenario s;
  s.name = "two_link_truth_test";
  s.arm = steel_arm();
  auto sensor = [](const std::string& name, SensorKind kind, int index) {
    SensorSpec sen;
    sen.name = name;
    sen.kind = kind;
    sen.joint = sen.link = index;
    if (kind == SensorKind::Strain) {
      sen.position = 0.02;
      sen.half_thickness = 0.001;
    }
    return sen;
  };
  s.sensors = {sensor("shoulder", SensorKind::JointAngle, 1), sensor("elbow", SensorKind::JointAngle, 2),
               sensor("strain1", SensorKind::Strain, 1),      sensor("strain2", SensorKind::Strain, 2),
               sensor("acc1", SensorKind::TipAcceleration, 1), sensor("acc2", SensorKind::TipAcceleration, 2),
               sensor("tip1", SensorKind::TipPosition, 1),     sensor("tip2", SensorKind::TipPosition, 2)};
  s.simulate.duration = duration;
  s.simulate.output_rate = rate;
  return s;
}

TruthOptions options(int elements, double rtol) {
  TruthOptions o;
  o.elements = elements;
  o.rtol = rtol;
  o.atol = 1e-2 * rtol;
  o.atol_rate = rtol;
  return o;
}

// Raised-cosine torque pulses A_j sin²(π(t − t0_j)/D_j) on [t0_j, t0_j + D_j), held over each 1 ms sample (the truth
// samples its input at the output rate, 1 kHz here; flexsim restarts at the breakpoints): small steps only.
void smooth_pulses(Scenario& s, Eigen::Vector2d A, Eigen::Vector2d t0, Eigen::Vector2d D) {
  s.input = {};
  s.input.kind = InputKind::Function;
  s.input.function = [A, t0, D](double t, Eigen::Ref<Eigen::VectorXd> u) {
    const double tk = std::floor(t * 1000.0 + 1e-9) / 1000.0;
    for (int j = 0; j < 2; ++j) {
      const double z = (tk - t0(j)) / D(j);
      u(j) = (z >= 0.0 && z < 1.0) ? A(j) * std::sin(M_PI * z) * std::sin(M_PI * z) : 0.0;
    }
  };
  s.input.function_piecewise_constant = true;
  for (int k = 1; k < static_cast<int>(s.simulate.duration * 1000.0); ++k) s.input.function_breakpoints.push_back(k / 1000.0);
  s.simulate.output_rate = 1000.0;
}

const std::vector<double>& col(const TruthRecording& r, const std::string& name, bool truth = false) {
  return (truth ? r.truth : r.table).column(name);
}

// A deformed, moving configuration: angles, nodal deflections w = A (x/ℓ)² with consistent slopes, rates.
void random_state(const TwoLinkTruthPlant& p, unsigned seed, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  q = Eigen::VectorXd::Zero(p.dofs());
  qd = q;
  for (int j = 0; j < 2; ++j) {
    q(p.theta_index(j)) = 1.2 * u(gen);
    qd(p.theta_index(j)) = 3.0 * u(gen);
  }
  for (int i = 0; i < 2; ++i) {
    const double l = p.length(i), A = 0.05 * l * u(gen), B = 0.02 * l * u(gen), Ad = 0.5 * u(gen), Bd = 0.3 * u(gen);
    for (std::size_t k = 1; k < p.nodes(i).size(); ++k) {
      const double z = p.nodes(i)[k] / l;
      const int w = p.theta_index(i) + 2 * static_cast<int>(k) - 1;
      q(w) = A * z * z + B * z * z * z;
      q(w + 1) = (2.0 * A * z + 3.0 * B * z * z) / l;
      qd(w) = Ad * z * z + Bd * std::sin(3.0 * z);
      qd(w + 1) = (2.0 * Ad * z + 3.0 * Bd * std::cos(3.0 * z)) / l;
    }
  }
}

// The rigid two-link arm in closed form: uniform rods (m_i, ℓ_i), hub 1 inertia J1, elbow motor mass m_h2 and
// inertia J2 (turning with α2 = θ1 + θ2), payload M_p, I_p at the tip; gravity (0, −g0). M(θ)θ̈ + h + G = 0.
struct RigidArm {
  double a = 0, b = 0, c = 0, k1 = 0, k2 = 0, g0 = 0;
  explicit RigidArm(const ArmSpec& arm) {
    const LinkSpec &L1 = arm.links[0], &L2 = arm.links[1];
    const double m1 = L1.linear_density * L1.length, m2 = L2.linear_density * L2.length, l1 = L1.length, l2 = L2.length;
    const double mh2 = L2.hub.mass, Mp = arm.payload.mass;
    a = L1.hub.inertia + m1 * l1 * l1 / 3.0 + (mh2 + m2 + Mp) * l1 * l1;
    b = L2.hub.inertia + m2 * l2 * l2 / 3.0 + Mp * l2 * l2 + arm.payload.inertia;
    c = (0.5 * m2 * l2 + Mp * l2) * l1;
    k1 = 0.5 * m1 * l1 + (mh2 + m2 + Mp) * l1;
    k2 = 0.5 * m2 * l2 + Mp * l2;
    g0 = -arm.gravity.y();
  }
  Eigen::Vector4d f(const Eigen::Vector4d& x) const {
    const double t1 = x(0), t2 = x(1), w1 = x(2), w2 = x(3), c2 = std::cos(t2), s2 = std::sin(t2);
    Eigen::Matrix2d M;
    M << a + b + 2 * c * c2, b + c * c2, b + c * c2, b;
    const Eigen::Vector2d h(-c * s2 * (2 * w1 * w2 + w2 * w2) + g0 * (k1 * std::cos(t1) + k2 * std::cos(t1 + t2)),
                            c * s2 * w1 * w1 + g0 * k2 * std::cos(t1 + t2));
    const Eigen::Vector2d acc = M.ldlt().solve(-h);
    return {w1, w2, acc(0), acc(1)};
  }
  // RK4 from x0 over [0, T] in steps of dt, sampled every `every` steps
  std::vector<Eigen::Vector4d> run(Eigen::Vector4d x, double dt, long steps, long every) const {
    std::vector<Eigen::Vector4d> out{x};
    for (long k = 1; k <= steps; ++k) {
      const Eigen::Vector4d k1v = f(x), k2v = f(x + 0.5 * dt * k1v), k3v = f(x + 0.5 * dt * k2v), k4v = f(x + dt * k3v);
      x += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      if (k % every == 0) out.push_back(x);
    }
    return out;
  }
};

}  // namespace

// ---- the equations -----------------------------------------------------------------------------------------

// At random deformed, moving configurations (angles to ±1.2 rad, tip deflections to 5 % of ℓ, 24 elements per
// link, in a vertical plane): the analytic point velocities equal central differences of the point positions
// (1e-7 relative), the velocity-product forces c(q, q̇) = Σ m JᵀJ̇q̇ equal the Lagrangian Ṁq̇ − ∂T/∂q by central
// differences of M and T = ½q̇ᵀMq̇ (1e-6 of |c|), g(q) = ∂U_g/∂q by differences (1e-7 of |g|), M is
// symmetric (1e-14) and ½q̇ᵀMq̇ equals an independent quadrature of ½∫ρ|ṗ|² + the point masses and rotations
// (1e-10), the accelerations solve M q̈ = τ − c − g − Kq − Dq̇ (1e-9 relative: M's condition number is ~1e10), and the tip accelerations equal
// d/dt of the tip velocities along the deformed tip normals (1e-6).
TEST(TwoLinkTruth, VelocityProductsAndGravityMatchTheLagrangian) {
  ArmSpec arm = steel_arm();
  arm.gravity = {0.0, -9.81};
  const TwoLinkTruthPlant p(arm, {}, options(24, 1e-8));
  const int nq = p.dofs();
  EXPECT_EQ(nq, 2 + 4 * 24);
  double worst_v = 0.0, worst_c = 0.0, worst_g = 0.0, worst_T = 0.0, worst_sym = 0.0, worst_a = 0.0, worst_solve = 0.0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    Eigen::VectorXd q, qd;
    random_state(p, seed, q, qd);
    const Eigen::MatrixXd M = p.mass_matrix(q);
    worst_sym = std::max(worst_sym, (M - M.transpose()).cwiseAbs().maxCoeff() / M.cwiseAbs().maxCoeff());
    // point velocities
    const double e = 1e-6;
    for (int link = 0; link < 2; ++link)
      for (double x : {0.13, 0.31, 0.5}) {
        const Eigen::Vector2d v = p.point_velocity(link, x, q, qd);
        const Eigen::Vector2d fd =
            (p.point_position(link, x, q + e * qd) - p.point_position(link, x, q - e * qd)) / (2.0 * e);
        worst_v = std::max(worst_v, (v - fd).norm() / v.norm());
      }
    // c = Ṁq̇ − ∂T/∂q
    const Eigen::VectorXd c = p.velocity_forces(q, qd);
    const double h = 1e-6;
    Eigen::VectorXd c_fd = (p.mass_matrix(q + h * qd) - p.mass_matrix(q - h * qd)) * qd / (2.0 * h);
    Eigen::VectorXd g_fd(nq);
    for (int k = 0; k < nq; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      c_fd(k) -= 0.5 * (qd.dot(p.mass_matrix(qp) * qd) - qd.dot(p.mass_matrix(qm) * qd)) / (2.0 * h);
      // U − ½qᵀKq = U_g + U_4 by fourth-order differences at a wider step (U_4 is large on these random states)
      auto U = [&](double step) {
        Eigen::VectorXd a = q;
        a(k) += step;
        return p.potential_energy(a) - 0.5 * a.dot(p.stiffness() * a);
      };
      const double hu = 1e-4;
      g_fd(k) = (8.0 * (U(hu) - U(-hu)) - (U(2 * hu) - U(-2 * hu))) / (12.0 * hu);
    }
    worst_c = std::max(worst_c, (c - c_fd).norm() / c.norm());
    const Eigen::VectorXd f4 = p.curvature_forces(q);  // U = ½qᵀKq + U_4 + U_g
    const Eigen::VectorXd g = p.gravity_forces(q) + f4;
    worst_g = std::max(worst_g, (g - g_fd).norm() / g.norm());
    // T by quadrature of the point velocities (6-point Gauss per element), hubs, elbow motor, payload
    const double gx[6] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                          0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
    const double gw[6] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                          0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
    double T = 0.0;
    for (int link = 0; link < 2; ++link) {
      const std::vector<double>& nd = p.nodes(link);
      for (std::size_t el = 0; el + 1 < nd.size(); ++el)
        for (int k = 0; k < 6; ++k) {
          const double x = nd[el] + 0.5 * (1.0 + gx[k]) * (nd[el + 1] - nd[el]);
          T += 0.5 * arm.links[link].linear_density * 0.5 * gw[k] * (nd[el + 1] - nd[el]) *
               p.point_velocity(link, x, q, qd).squaredNorm();
        }
    }
    const double a1 = qd(0), a2 = qd(0) + qd(p.theta_index(1)) + qd(p.tip_index(0) + 1);
    const double a3 = a2 + qd(p.tip_index(1) + 1);
    T += 0.5 * arm.links[0].hub.inertia * a1 * a1 + 0.5 * arm.links[1].hub.inertia * a2 * a2 +
         0.5 * arm.payload.inertia * a3 * a3;
    T += 0.5 * arm.links[1].hub.mass * p.point_velocity(0, 0.5, q, qd).squaredNorm();
    T += 0.5 * arm.payload.mass * p.point_velocity(1, 0.5, q, qd).squaredNorm();
    worst_T = std::max(worst_T, std::abs(p.kinetic_energy(q, qd) / T - 1.0));
    // the accelerations (block elimination in the plant) solve M q̈ = τ − c − g − ∂U_4/∂q − K q − D q̇ (g holds U_4's)
    {
      Eigen::VectorXd acc(nq), f = -c - g - p.stiffness() * q - p.damping() * qd;
      f(0) += 0.3;
      f(p.theta_index(1)) -= 0.2;
      p.accelerations(q, qd, Eigen::Vector2d(0.3, -0.2), acc);
      worst_solve = std::max(worst_solve, (M * acc - f).norm() / f.norm());
    }
    // tip accelerations: d/dt ṗ along q(t) = q + tq̇ + ½t²q̈, q̇(t) = q̇ + tq̈
    Eigen::VectorXd qdd = Eigen::VectorXd::Zero(nq);
    std::mt19937 gen(seed + 10);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < nq; ++k) qdd(k) = u(gen) * (k == 0 || k == p.theta_index(1) ? 5.0 : 0.5);
    const double s = 1e-5;
    for (int link = 0; link < 2; ++link) {
      const double l = p.length(link);
      const Eigen::Vector2d acc_fd = (p.point_velocity(link, l, q + s * qd + 0.5 * s * s * qdd, qd + s * qdd) -
                                      p.point_velocity(link, l, q - s * qd + 0.5 * s * s * qdd, qd - s * qdd)) /
                                     (2.0 * s);
      // the deformed tip normal R(α)(−w', 1 + u')/|·|, α from the rotation of the tip tangent
      const double slope = q(p.tip_index(link) + 1);
      const double alpha = p.frame_angle(link, q);
      const Eigen::Vector2d n_loc(-slope, 1.0 - 0.5 * slope * slope);
      const Eigen::Vector2d n = Eigen::Rotation2Dd(alpha).toRotationMatrix() * n_loc.normalized();
      const double a = p.tip_normal_acceleration(link, q, qd, qdd);
      worst_a = std::max(worst_a, std::abs(a - n.dot(acc_fd)) / acc_fd.norm());
    }
  }
  EXPECT_LT(worst_v, 1e-7);
  EXPECT_LT(worst_c, 1e-6);
  EXPECT_LT(worst_g, 1e-7);
  EXPECT_LT(worst_sym, 1e-14);
  EXPECT_LT(worst_T, 1e-10);
  EXPECT_LT(worst_a, 1e-6);
  EXPECT_LT(worst_solve, 1e-9);
  figure("accelerations_residual", worst_solve);
  figure("point_velocity_vs_differences", worst_v);
  figure("velocity_forces_vs_lagrangian", worst_c);
  figure("gravity_vs_differences", worst_g);
  figure("kinetic_vs_quadrature", worst_T);
  figure("tip_acceleration_vs_differences", worst_a);
}

// ---- energy ------------------------------------------------------------------------------------------------

// No damping, friction or input: the arm (8 elements per link, no high-mode damping, rtol 1e-9) released from
// (0.4, 0.6) rad in a vertical plane swings for 2 s: T + U constant to 1e-6 of the largest kinetic energy. And in
// a horizontal plane under raised-cosine torque pulses on both joints (0.3 and −0.1 N m peak, sampled at 1 kHz):
// T + U equals the input work to 1e-6 of it throughout and stays constant after the pulses.
TEST(TwoLinkTruth, EnergyConserved) {
  for (int variant = 0; variant < 2; ++variant) {
    Scenario s = steel_scenario(variant == 0 ? 2.0 : 1.0, 200.0);
    if (variant == 0) {
      s.arm.gravity = {0.0, -9.81};
      s.initial.theta = {0.4, 0.6};
    } else {
      smooth_pulses(s, {0.3, -0.1}, {0.05, 0.1}, {0.3, 0.3});
    }
    TruthOptions o = options(8, 1e-9);
    o.high_mode_damping = 0.0;
    const TruthRecording r = record_truth(s, {}, o);
    const auto& T = col(r, "kinetic_energy", true);
    const auto& U = col(r, "potential_energy", true);
    const auto& W = col(r, "input_work", true);
    const auto& t = col(r, "t", true);
    const double scale = variant == 0 ? peak_abs(T) : peak_abs(W);
    double drift = 0.0, after = 0.0;
    for (std::size_t k = 0; k < T.size(); ++k) {
      drift = std::max(drift, std::abs(T[k] + U[k] - W[k] - T[0] - U[0]) / scale);
      if (variant == 1 && t[k] > 0.45) after = std::max(after, std::abs(T[k] + U[k] - T.back() - U.back()) / scale);
    }
    EXPECT_LT(drift, 1e-6) << variant;
    EXPECT_GT(peak_abs(col(r, "tip_deflection2", true)), 1e-3) << variant;  // the forearm really bends
    figure(variant == 0 ? "energy_drift_gravity_swing" : "energy_balance_pulses", drift);
    if (variant == 1) {
      EXPECT_LT(after, 1e-6);
      EXPECT_GT(W.back(), 1e-3);
      figure("energy_drift_after_pulses", after);
    }
  }
}

// Every dissipation on (joint friction of the scenario on both joints, the coulomb_friction, viscous_friction
// and stiction effects on joint 1, modal damping on both links, structural_damping) through a compliant joint 1
// with backlash and an actuator lag, under a pulse on both joints in a vertical plane: T + U + W_diss − W_in =
// E(0) to 1e-6 of the input work, W_diss grows monotonically and takes a visible part of the work.
TEST(TwoLinkTruth, EnergyBalanceWithFrictionDampingAndDrive) {
  Scenario s = steel_scenario(1.0, 500.0);
  s.arm.gravity = {0.0, -9.81};
  s.arm.joints[0].friction = {0.002, 0.005, 1e-3};
  s.arm.joints[1].friction = {0.001, 0.002, 1e-3};
  s.arm.links[0].modes.damping_ratio = {0.01, 0.01, 0.01};
  s.arm.links[1].modes.damping_ratio = {0.02, 0.02, 0.02};
  s.input.kind = InputKind::Pulse;
  s.input.amplitude = {1.0, 0.3};
  s.input.start = 0.05;
  s.input.duration = 0.3;
  TruthEffects fx;
  fx.coulomb_friction.torque = 0.01;
  fx.viscous_friction.coefficient = 0.003;
  fx.stiction.torque = 0.01;
  fx.structural_damping.ratio = 0.005;
  fx.joint_compliance.stiffness = 50.0;
  fx.backlash.gap = 0.002;
  fx.actuator_lag.time_constant = 0.01;
  const TruthRecording r = record_truth(s, fx, options(10, 1e-10));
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
  EXPECT_LT(worst / work, 1e-6);
  EXPECT_TRUE(monotone);
  EXPECT_GT(Wd.back() / work, 0.05);
  figure("energy_balance_error", worst / work);
  figure("dissipated_fraction", Wd.back() / work);
  // the encoder of joint 1 reads the motor, which leads the link under the pulse
  EXPECT_GT(peak_abs(col(r, "theta_motor", true)), 0.0);
}

// time_delay d = 5 ms delays the commands of both joints: every channel at t equals the undelayed one at t − d
// (1e-6 of its peak; 8 elements per link, rtol 1e-9), while the recorded commands (tau1, tau2) do not move.
TEST(TwoLinkTruth, TimeDelayShiftsBothJoints) {
  Scenario s = steel_scenario(0.4);
  smooth_pulses(s, {0.3, -0.1}, {0.02, 0.05}, {0.2, 0.2});
  TruthEffects fx;
  fx.time_delay.delay = 0.005;
  const TruthRecording a = record_truth(s, {}, options(8, 1e-9)), b = record_truth(s, fx, options(8, 1e-9));
  const std::size_t shift = 5;
  double worst = 0.0;
  for (const std::string c : {"shoulder", "elbow", "strain1", "strain2", "acc2", "tip2_y"}) {
    const auto &x = a.table.column(c), &y = b.table.column(c);
    for (std::size_t k = shift; k < x.size(); ++k) worst = std::max(worst, std::abs(y[k] - x[k - shift]) / peak_abs(x));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(a.table.column("tau1"), b.table.column("tau1"));
  EXPECT_EQ(a.table.column("tau2"), b.table.column("tau2"));
  figure("delay_shift_error", worst);
}

// ---- limits ------------------------------------------------------------------------------------------------

// Forearm rigid (EI × 1e6) and shoulder link very stiff (EI × 1e5), 5 % modal damping on both (20 elements per
// link, rtol 1e-10): released from (−1.1, 0.6) rad in a vertical plane, the joint angles follow the closed-form
// rigid two-link arm (RK4, 0.1 ms) within 1e-6 rad over 2 s (the swing spans more than 1 rad; from the
// horizontal the double pendulum swings chaotically and any integrator's error grows by orders of magnitude).
TEST(TwoLinkTruth, RigidLimitIsTheRigidTwoLinkArm) {
  Scenario s = steel_scenario(2.0, 100.0);
  s.arm.gravity = {0.0, -9.81};
  s.arm.links[0].flexural_rigidity *= 1e5;
  s.arm.links[1].flexural_rigidity *= 1e6;
  for (LinkSpec& l : s.arm.links) l.modes.damping_ratio = {0.05};
  s.initial.theta = {-1.1, 0.6};
  const TruthRecording r = record_truth(s, {}, options(20, 1e-10));
  const RigidArm rigid(s.arm);
  const auto ref = rigid.run(Eigen::Vector4d(-1.1, 0.6, 0.0, 0.0), 1e-4, 20000, 100);
  const auto& th1 = col(r, "theta1", true);
  const auto& th2 = col(r, "theta2", true);
  ASSERT_EQ(th1.size(), ref.size());
  double worst = 0.0, span = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    worst = std::max({worst, std::abs(th1[k] - ref[k](0)), std::abs(th2[k] - ref[k](1))});
    span = std::max(span, std::abs(th1[k] - th1[0]));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(span, 1.0);
  figure("rigid_limit_max_angle_error_rad", worst);
  figure("rigid_limit_swing_rad", span);
}

// Arm straight, joints clamped, 24 elements per link: with a rigid shoulder link (EI × 1e6) the lowest three
// frequencies are the forearm's clamped-free β_jℓ = 1.875104, 4.694091, 7.854757 (no payload: 1e-4 relative);
// with a rigid forearm (EI × 1e6) they are the shoulder link's clamped frequencies carrying the forearm, elbow
// motor and payload as a rigid tip body (the library's exact constrained modes with tip_load(): 1e-4).
TEST(TwoLinkTruth, ClampedFrequenciesAreTheClampedFreeBeams) {
  const double exact[3] = {1.87510406871196, 4.69409113297418, 7.85475743823761};
  {
    ArmSpec arm = steel_arm();
    arm.payload = {};
    arm.links[0].flexural_rigidity *= 1e6;
    const TwoLinkTruthPlant p(arm, {}, options(24, 1e-8));
    const LinkSpec& L = arm.links[1];
    const auto w = p.clamped_frequencies(3);
    for (int j = 0; j < 3; ++j) {
      const double bl = std::pow(w[j] * w[j] * L.linear_density * std::pow(L.length, 4) / L.flexural_rigidity, 0.25);
      EXPECT_NEAR(bl / exact[j], 1.0, 1e-4) << j;
      figure("forearm_beta_l_" + std::to_string(j + 1) + "_rel_error", bl / exact[j] - 1.0);
    }
  }
  {
    ArmSpec arm = steel_arm();
    arm.links[1].flexural_rigidity *= 1e6;
    const TwoLinkTruthPlant p(arm, {}, options(24, 1e-8));
    LinkSpec L = arm.links[0];
    L.modes.basis = BasisKind::Constrained;
    const auto basis = make_basis(L, tip_load(arm, 0));
    const auto w = p.clamped_frequencies(3);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(w[j] / basis->omega(j), 1.0, 1e-4) << j;
      figure("shoulder_with_tip_body_" + std::to_string(j + 1) + "_rel_error", w[j] / basis->omega(j) - 1.0);
    }
  }
}

// The nominal arm straight at rest, 24 elements per link: the truth's free-joint and clamped-joint frequencies
// equal MultilinkPlant's linearisation (linearize.hpp) of the same arm with 8 modes per link within 0.5 %
// (the lowest four).
TEST(TwoLinkTruth, FrequenciesMatchMultilinkLinearisation) {
  const ArmSpec arm = steel_arm(8);
  const TwoLinkTruthPlant p(arm, {}, options(24, 1e-8));
  const MultilinkPlant m(arm);
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(m.dofs());
  const Eigen::VectorXd w2_free = natural_frequencies_squared(m, q0, false);
  const Eigen::VectorXd w2_clamped = natural_frequencies_squared(m, q0, true);
  const auto wf = p.free_frequencies(4), wc = p.clamped_frequencies(4);
  for (int j = 0; j < 4; ++j) {
    const double mf = std::sqrt(w2_free(2 + j)), mc = std::sqrt(w2_clamped(j));
    EXPECT_NEAR(wf[j] / mf, 1.0, 5e-3) << j;
    EXPECT_NEAR(wc[j] / mc, 1.0, 5e-3) << j;
    figure("free_vs_multilink_" + std::to_string(j + 1), wf[j] / mf - 1.0);
    figure("clamped_vs_multilink_" + std::to_string(j + 1), wc[j] / mc - 1.0);
    figure("free_hz_" + std::to_string(j + 1), wf[j] / (2.0 * M_PI));
  }
}

// ---- conventions -------------------------------------------------------------------------------------------

// The arm of data/scenarios/two_link_steel_strip.yaml under raised-cosine torque pulses on both joints (0.4 and
// −0.15 N m peak, 1 kHz samples), open loop, 1.5 s, 1 % modal damping: every sensor of the truth (24 elements
// per link) agrees with flexsim's MultilinkPlant on 6 + 6 modes — joint angles and the tip positions of both links
// within 2e-4 of each channel's range, strains and tip accelerations of both links within 2 % — so θ2 (measured from link
// 1's deformed tip), the elbow motor, the payload and the sensors (strain sign, the deformed tip normal, the
// tip of each link) mean the same in both models.
TEST(TwoLinkTruth, SensorsAgreeWithMultilinkModel) {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/two_link_steel_strip.yaml");
  s.controller = {};
  s.initial = {};
  s.simulate.duration = 1.5;
  for (LinkSpec& l : s.arm.links) {
    l.modes.count = 6;
    l.modes.damping_ratio = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
  }
  smooth_pulses(s, {0.4, -0.15}, {0.0, 0.05}, {0.3, 0.3});
  s.sensors.push_back(s.sensors.back());
  s.sensors.back().name = "acc1";
  s.sensors.back().link = 1;
  SensorSpec tip;
  tip.name = "tip";
  tip.kind = SensorKind::TipPosition;
  tip.link = 2;
  s.sensors.push_back(tip);
  tip.name = "elbow_pos";
  tip.link = 1;
  s.sensors.push_back(tip);
  const TruthRecording r = record_truth(s, {}, options(24, 1e-8));
  s.simulate.rtol = 1e-9;
  s.simulate.atol = 1e-11;
  const SimulationResult m = simulate(s);
  const CsvTable& t = m.table;
  ASSERT_EQ(t.rows(), r.table.rows());
  auto compare = [&](const std::string& name, double tolerance) {
    const auto& a = r.table.column(name);
    const auto& b = t.column(name);
    const auto [lo, hi] = std::minmax_element(b.begin(), b.end());
    const double range = *hi - *lo;
    double worst = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
    EXPECT_LT(worst / range, tolerance) << name;
    figure("vs_multilink_" + name, worst / range);
  };
  for (const char* c : {"shoulder", "elbow", "tip_x", "tip_y", "elbow_pos_x", "elbow_pos_y"}) compare(c, 2e-4);
  for (const char* c : {"strain1", "strain2", "tip_acc", "acc1"}) compare(c, 0.02);
}

// ---- recordings ----------------------------------------------------------------------------------------------

// A flexrecord-style recording of data/scenarios/two_link_steel_strip.yaml (its digital PD on both encoders, 1.2 s,
// default noise, seed 1, 24 elements per link): the columns t, tau1, tau2 and every sensor; the encoders follow
// flexsim's MultilinkPlant closed loop (1 % of their range: the same PD on the same conventions); payload_mass
// 0.05 kg (half the payload again) slows the motion: the RMS tip acceleration falls by 10 % to 30 % (measured in
// the figure) and the truth's first free-joint frequency drops.
TEST(TwoLinkTruth, RecordingWithPayloadEffect) {
  Scenario s = load_scenario(test::source_dir() + "/data/scenarios/two_link_steel_strip.yaml");
  s.simulate.duration = 1.2;
  TruthEffects nominal, heavy;
  nominal.default_noise = heavy.default_noise = true;
  parse_truth_effect("payload_mass:mass=0.05", s, heavy);
  const TruthRecording a = record_truth(s, nominal), b = record_truth(s, heavy);
  const std::vector<std::string> names = {"t", "tau1", "tau2", "shoulder", "elbow", "strain1", "strain2", "tip_acc"};
  EXPECT_EQ(a.table.names, names);
  EXPECT_EQ(a.input_columns, (std::vector<std::string>{"tau1", "tau2"}));
  EXPECT_EQ(a.table.rows(), 601u);
  const double ra = rms(a.table.column("tip_acc")), rb = rms(b.table.column("tip_acc"));
  const double change = rb / ra - 1.0;
  EXPECT_LT(change, -0.10);
  EXPECT_GT(change, -0.30);
  figure("tip_acc_rms_nominal", ra);
  figure("tip_acc_rms_change_payload", change);
  const TwoLinkTruthPlant p0(s.arm), p1(s.arm, heavy);
  EXPECT_LT(p1.free_frequencies(1)[0], p0.free_frequencies(1)[0]);
  figure("first_free_hz_nominal", p0.free_frequencies(1)[0] / (2.0 * M_PI));
  figure("first_free_hz_payload", p1.free_frequencies(1)[0] / (2.0 * M_PI));
  const SimulationResult m = simulate(s);
  for (const char* c : {"shoulder", "elbow"}) {
    const auto& x = a.table.column(c);
    const auto& y = m.table.column(c);
    const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
    double worst = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) worst = std::max(worst, std::abs(x[k] - y[k]));
    EXPECT_LT(worst / (*hi - *lo), 0.01) << c;
    figure(std::string("closed_loop_vs_multilink_") + c, worst / (*hi - *lo));
  }
}

// ---- bad input -------------------------------------------------------------------------------------------------

// Three links, a sensor on a third link, an unknown effect and a sensor effect on a channel the scenario does
// not have: InputError naming what is wrong.
TEST(TwoLinkTruth, BadInput) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Scenario s = steel_scenario(0.1);
  Scenario three = s;
  three.arm.links.push_back(three.arm.links[1]);
  three.arm.joints.resize(3);
  EXPECT_NE(message([&] { record_truth(three); }).find("one or two links (the scenario has 3 links)"), std::string::npos);
  EXPECT_NE(message([&] { TwoLinkTruthPlant p(three.arm); }).find("two links only (the arm has 3)"), std::string::npos);
  Scenario bad_sensor = s;
  bad_sensor.sensors[2].link = 3;
  EXPECT_NE(message([&] { record_truth(bad_sensor); }).find("sensor 'strain1': joint/link 3 out of range (two links)"),
            std::string::npos);
  TruthEffects fx;
  EXPECT_NE(message([&] { parse_truth_effect("friction:torque=1", s, fx); }).find("unknown effect 'friction'"),
            std::string::npos);
  EXPECT_NE(message([&] { parse_truth_effect("sensor_gain:sensor=tip3,gain=1.1", s, fx); }).find("no sensor 'tip3'"),
            std::string::npos);
  Scenario massless = s;
  massless.arm.links[1].linear_density = 0.0;
  EXPECT_NE(message([&] { record_truth(massless); }).find("links[1]: linear density must be > 0"), std::string::npos);
}
