// Rocco-Book's force/position control on RALF against the wall x = −3.6 m (seed 001 sect. 5, Figs. 4-8).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "flexlink/control/force_position.hpp"
#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/sim/simulate.hpp"
#include "support/errors.hpp"
#include "support/paths.hpp"
#include "support/ralf.hpp"

namespace flexlink {
namespace {

const Surface kWall = test::ralf_wall();
using test::ralf_ik;

MultilinkPlant ralf() { return MultilinkPlant(test::ralf_arm()); }

// The seed's gains: position loops at 30 rad/s, damping 0.6 (K_P = 900 M̄_ii, K_D = 36 M̄_ii at the contact
// configuration), K_I^F = 30, the fast poles at the open-loop frequencies with damping 0.6, designed on the wall.
ForcePositionGains seed_gains(double force, bool fast) {
  ForcePositionGains g;
  const Eigen::Vector2d th = ralf_ik(-3.6, 2.5);
  g.setpoint = {th(0), th(1)};
  g.surfaces = {kWall};
  g.force_setpoint = {force};
  g.fast = fast;
  g.rate = 5000.0;
  return g;
}

// The static equilibrium on the wall under u(q) = K_P(q^M − θ_e) + g_r(θ_e, 0), θ_e the encoder angles (the law at
// rest: η = 0, u^F = 0),
// by Newton on the reduced statics Tᵀf = 0 with a difference Jacobian.
Eigen::VectorXd wall_equilibrium(const MultilinkPlant& plant, const ForcePosition& law, const Eigen::Vector2d& qM,
                                 bool chord_angles = false) {
  const int nq = plant.dofs();
  const TipConstraint con(plant, {kWall});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nq);
  q.head(2) = qM;
  const CoordinatePartition part(con, CoordinatePartition::choose_dependent(con, q));
  const int nz = part.independent();
  Eigen::VectorXd z(nz), zero = Eigen::VectorXd::Zero(nq), g(nq);
  part.reduce(q, z);
  auto residual = [&](const Eigen::VectorXd& zz, Eigen::VectorXd& qq) {
    part.solve_positions(zz, qq);
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(nq);
    for (int j = 0; j < 2; ++j) q0(j) = chord_angles ? qq(j) : plant.joint_angle(j, qq);
    plant.gravity_vector(q0, g);
    const Eigen::VectorXd u = law.kp().cwiseProduct(qM - q0.head(2)) + g.head(2);
    Eigen::MatrixXd Mc(nz, nz);
    Eigen::VectorXd r(nz);
    part.reduced_model(qq, zero, u, Mc, r);
    return r;
  };
  for (int it = 0; it < 40; ++it) {
    Eigen::VectorXd r = residual(z, q);
    if (r.norm() < 1e-10) break;
    Eigen::MatrixXd J(nz, nz);
    for (int k = 0; k < nz; ++k) {
      Eigen::VectorXd a = z, b = z, qa = q, qb = q;
      a(k) += 1e-8, b(k) -= 1e-8;
      J.col(k) = (residual(a, qa) - residual(b, qb)) / 2e-8;
    }
    z -= J.fullPivLu().solve(r);
  }
  part.solve_positions(z, q);
  return q;
}

SimulationSetup wall_run(const Eigen::VectorXd& q0, double duration) {
  SimulationSetup s;
  const int n = 2;
  s.initial.theta = {q0(0), q0(1)};
  s.initial.delta.assign(q0.data() + n, q0.data() + q0.size());
  ContactSurface c;
  c.surface = kWall;
  c.in_contact = true;
  s.contact.surfaces = {c};
  s.options.duration = duration;
  s.options.rtol = 1e-8;
  s.options.atol = 1e-10;
  s.options.output_rate = 1000.0;
  return s;
}

// Fig. 4: the fast closed loop (14) with the gains designed on the wall, scanned over the workspace (free: θ1 in
// [0, π], θ2 in [0.3, 2.8] rad, 25 × 25) and along the wall (the independent joint over the same range).
TEST(ForcePosition, FastClosedLoopIsStableOverTheWorkspace) {
  const MultilinkPlant plant = ralf();
  ForcePosition law(seed_gains(50.0, true));
  law.reset(plant);
  const auto [free_max, wall_max] =
      fast_stability_scan(plant, law.fast_gain(), {kWall}, Eigen::Vector2d(0.0, 0.3), Eigen::Vector2d(M_PI, 2.8), 25);
  RecordProperty("free_max_re", test::sci(free_max));
  RecordProperty("wall_max_re", test::sci(wall_max));
  std::printf("fast closed loop: max Re free %.4g, on the wall %.4g (seed Fig. 4: < -0.15)\n", free_max, wall_max);
  EXPECT_LT(free_max, -0.15);
  EXPECT_LT(wall_max, -0.15);
  // and the whole linearised loop (the encoder PD with this fast law, closed_loop_poles()) over the same workspace
  const SlowLoop pd = law.slow_loop();
  const auto [whole_free, whole_wall] = fast_stability_scan(plant, law.fast_gain(), {kWall}, Eigen::Vector2d(0.0, 0.3),
                                                            Eigen::Vector2d(M_PI, 2.8), 25, &pd);
  std::printf("whole loop: max Re free %.4g, on the wall %.4g\n", whole_free, whole_wall);
  EXPECT_LT(whole_free, -0.15);  // measured −3.66
  EXPECT_LT(whole_wall, -0.15);  // measured −4.79
  // the design point itself: every placed pole at damping 0.6
  Eigen::MatrixXd A, B;
  fast_system(plant, Eigen::Vector2d(ralf_ik(-3.6, 2.5)), {kWall}, A, B);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A + B * law.fast_gain(), false).eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) EXPECT_NEAR(-ev(i).real() / std::abs(ev(i)), 0.6, 1e-6);
  EXPECT_NEAR(law.kp()(0) / law.kd()(0), 900.0 / 36.0, 1e-9);
}

// The fast design is exact where (14) is: on the full linearised arm with free joints and no gravity, u_f alone puts
// the closed-loop poles where they were placed (1e-6 relative; the two rigid-body zeros stay).
TEST(ForcePosition, FastGainPlacesThePolesOfTheFullFreeArm) {
  const MultilinkPlant plant = ralf();
  ForcePositionGains g = seed_gains(50.0, true);
  g.surfaces.clear(), g.force_setpoint.clear();
  g.design_in_contact = false;
  ForcePosition law(g);
  law.reset(plant);
  ArmSpec arm = plant.arm();
  arm.gravity.setZero();
  const MultilinkPlant flat(arm);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q.head(2) = ralf_ik(-3.6, 2.5);
  const Linearization lin = linearize(flat, q);
  const Eigen::MatrixXd K = plant.stiffness_matrix().bottomRightCorner(4, 4);
  Eigen::MatrixXd Kx = Eigen::MatrixXd::Zero(2, 12);
  Kx.block(0, 2, 2, 4) = law.fast_gain().leftCols(4) * K;  // u_f = F₁ K δ + F₂ K δ̇ (ζ̄ = 0)
  Kx.block(0, 8, 2, 4) = law.fast_gain().rightCols(4) * K;
  const Eigen::VectorXcd full = Eigen::EigenSolver<Eigen::MatrixXd>(lin.A + lin.B * Kx, false).eigenvalues();
  Eigen::MatrixXd A, B;
  fast_system(plant, q.head(2), {}, A, B);
  const Eigen::VectorXcd placed = Eigen::EigenSolver<Eigen::MatrixXd>(A + B * law.fast_gain(), false).eigenvalues();
  for (Eigen::Index i = 0; i < placed.size(); ++i) {
    double best = 1e300;
    for (Eigen::Index j = 0; j < full.size(); ++j) best = std::min(best, std::abs(full(j) - placed(i)));
    EXPECT_LT(best, 1e-6 * std::abs(placed(i))) << placed(i);
    EXPECT_NEAR(-placed(i).real() / std::abs(placed(i)), 0.6, 1e-9);
  }
}

// (21) with (A.2)'s sign, and the force loop's disconnection: u^F = K_I^F h Σ(λ − λ_d) while the force sensor reads
// a force, reset to 0 when it reads none.
TEST(ForcePosition, ForceIntegralSignAndDisconnection) {
  const MultilinkPlant plant = ralf();
  ForcePosition law(seed_gains(50.0, false));
  law.reset(plant);
  Measurement m;
  size_measurement(law, plant, m);
  m.contact_force = Eigen::VectorXd::Constant(1, 40.0);
  m.joint_angle = ralf_ik(-3.6, 2.5);
  m.q.head(2) = m.joint_angle;
  Eigen::VectorXd tau(2);
  law.update(m, tau);
  EXPECT_NEAR(law.force_command()(0), 30.0 * (40.0 - 50.0) / 5000.0, 1e-15);  // −0.06: push harder (v^F along −n)
  law.update(m, tau);
  EXPECT_NEAR(law.force_command()(0), 2 * 30.0 * (40.0 - 50.0) / 5000.0, 1e-15);
  m.contact_force(0) = 0.0;  // off the surface
  law.update(m, tau);
  EXPECT_EQ(law.force_command()(0), 0.0);
  const std::string e = test::input_error_of([] {
    ForcePositionGains g = seed_gains(50.0, true);
    g.rate = 0.0;
    ForcePosition bad(g);
  });
  EXPECT_NE(e.find("controller 'force_position': needs a rate"), std::string::npos) << e;
  const std::string e2 = test::input_error_of([] {
    ForcePositionGains g = seed_gains(50.0, true);
    g.force_setpoint = {50.0, 10.0};
    ForcePosition bad(g);
  });
  EXPECT_NE(e2.find("2 force set points for 1 surfaces"), std::string::npos) << e2;
}

// Figs. 5-6: from rest on the wall with the force loop open (the rest force is the equilibrium's), the force set
// point 50 N at t = 0. With the fast control λ settles at 50 N after an initial move the wrong way (non-minimum
// phase, as in Fig. 5). With the PD on the encoders the slow loop alone settles too (Fig. 6 not reproduced there);
// Fig. 6 is the PD on the chord angles, below.
TEST(ForcePosition, FiftyNewtonStepFromRestOnTheWall) {
  const MultilinkPlant plant = ralf();
  const Eigen::Vector2d qM = ralf_ik(-3.6, 2.5);
  for (int v = 0; v < 2; ++v) {  // 0: the seed's controller, 1: slow only
    ForcePosition law(seed_gains(50.0, v == 0));
    law.reset(plant);
    const Eigen::VectorXd q0 = wall_equilibrium(plant, law, qM);
    const SimulationResult r = simulate(plant, wall_run(q0, 1.5), &law);
    const auto& lam = r.table.column("lambda1");
    const double lam0 = lam.front();
    EXPECT_NEAR(lam0, 36.55, 0.05);  // the rest force on the wall (Φ(q^M, 0) = 0, (18))
    EXPECT_NEAR(lam.back(), 50.0, 0.1);
    for (double l : lam) EXPECT_GT(l, 0.0);
    EXPECT_TRUE(r.contact_events.empty());
    const double first_move = lam[5] - lam0;  // 5 ms in
    if (v == 0) {
      EXPECT_LT(first_move, -0.2) << "no inverse response";  // measured −0.26 N
      RecordProperty("rest_force_N", test::sci(lam0));
      RecordProperty("inverse_response_N", test::sci(first_move));
    } else {
      EXPECT_GT(first_move, 0.0);  // the slow loop alone starts the right way
    }
  }
}

// Figs. 5-6 with the seed's q_r, the pinned-pinned chord angles. On them the PD alone is unstable (a fast mode at
// 377 rad/s with Re +21 s⁻¹ on the wall, linearised: Fig. 6), and so it stays with the fast law placed on (14) as
// printed (+54 s⁻¹: (14) freezes the PD, whose derivative on the chord angles drives that mode); placed on the fast
// subsystem under the PD (FastModel::SlowLoopClosed) it is stable and the 50 N step settles with the inverse start
// of Fig. 5. q^M 1.4 mm into the wall: on the chord angles Φ(q^M, 0) = 0 would leave no rest force (the pinned-pinned
// tip is the chord's end), and a slightly pressed rest is what the step starts from.
TEST(ForcePosition, FigsFiveAndSixOnTheChordAngles) {
  const MultilinkPlant plant = ralf();
  const Eigen::Vector2d qM = ralf_ik(-3.6 - 1.4e-3, 2.5);
  auto chord_gains = [&](bool fast, ForcePositionGains::FastModel model) {
    ForcePositionGains g = seed_gains(50.0, fast);
    g.setpoint = {qM(0), qM(1)};
    g.chord_angles = true;
    g.fast_model = model;
    return g;
  };
  using FM = ForcePositionGains::FastModel;
  ForcePosition slow_only(chord_gains(false, FM::BoundaryLayer)), printed(chord_gains(true, FM::BoundaryLayer)),
      closed(chord_gains(true, FM::SlowLoopClosed));
  slow_only.reset(plant), printed.reset(plant), closed.reset(plant);
  const SlowLoop pd = closed.slow_loop();
  auto max_re = [&](const Eigen::MatrixXd& F, const std::vector<Surface>& on) {
    return closed_loop_poles(plant, qM, on, pd, F).real().maxCoeff();
  };
  const double none = max_re(Eigen::MatrixXd(), {kWall}), with_14 = max_re(printed.fast_gain(), {kWall}),
               with_closed = max_re(closed.fast_gain(), {kWall});
  std::printf("on the wall, chord-angle PD: max Re %.4g alone, %.4g with (14)'s fast law, %.4g placed under the PD\n",
              none, with_14, with_closed);
  EXPECT_NEAR(none, 21.25, 0.5);
  EXPECT_GT(with_14, 10.0);            // measured +54.0
  EXPECT_LT(with_closed, -1.0);        // measured −2.30 (the slow pair −2.30 ± 11.9j)
  EXPECT_LT(max_re(closed.fast_gain(), {}), -1.0);  // free at the same angles: −14.5
  // Fig. 4 for this design, on the whole linearised loop: stable wherever the elbow is bent by 0.95 rad or more (the
  // design has 1.54); the nearly straight arm is not (+57 s⁻¹ free, +64 on the wall at θ2 = 0.3): gains designed at
  // one configuration, as the seed's.
  const auto [bent_free, bent_wall] = fast_stability_scan(plant, closed.fast_gain(), {kWall}, Eigen::Vector2d(0.0, 0.95),
                                                          Eigen::Vector2d(M_PI, 2.8), 25, &pd);
  const auto [all_free, all_wall] = fast_stability_scan(plant, closed.fast_gain(), {kWall}, Eigen::Vector2d(0.0, 0.3),
                                                        Eigen::Vector2d(M_PI, 2.8), 25, &pd);
  std::printf("whole loop, theta2 >= 0.95: max Re free %.4g, wall %.4g; theta2 >= 0.3: %.4g, %.4g\n", bent_free, bent_wall,
              all_free, all_wall);
  EXPECT_LT(bent_free, -0.15);  // measured −9.04
  EXPECT_LT(bent_wall, -0.15);  // measured −0.194
  EXPECT_GT(all_free, 0.0);     // measured +57.1
  // the encoder PD alone, for contrast: stable on the wall
  SlowLoop encoders = pd;
  encoders.chord_angles = false;
  EXPECT_LT(closed_loop_poles(plant, qM, {kWall}, encoders, Eigen::MatrixXd()).real().maxCoeff(), 0.0);
  // the placed poles are where asked on the fast subsystem under the PD (damping 0.6)
  Eigen::MatrixXd A, B;
  fast_system(plant, qM, {kWall}, A, B, &pd);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(A + B * closed.fast_gain(), false).eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) EXPECT_NEAR(-ev(i).real() / std::abs(ev(i)), 0.6, 1e-6);
  // the nonlinear runs: slow only diverges, the fast law under the PD settles at 50 N with the inverse start
  for (ForcePosition* law : {&slow_only, &closed}) {
    const Eigen::VectorXd q0 = wall_equilibrium(plant, *law, qM, true);
    if (law == &slow_only) {
      bool diverged = false;
      try {
        const SimulationResult r = simulate(plant, wall_run(q0, 1.0), law);
        const auto& lam = r.table.column("lambda1");
        diverged = !r.contact_events.empty() || std::abs(lam.back() - 50.0) > 50.0;
        EXPECT_GT(r.contact_events.empty() ? 1.0 : r.contact_events.front().t, 0.01);  // not a rest without force
      } catch (const Error&) {
        diverged = true;  // the deflection grows until the model fails (H not positive definite, Newton)
      }
      EXPECT_TRUE(diverged);
      continue;
    }
    const SimulationResult r = simulate(plant, wall_run(q0, 1.5), law);
    const auto& lam = r.table.column("lambda1");
    EXPECT_NEAR(lam.front(), 31.8, 0.5);  // the rest force 1.4 mm in
    EXPECT_NEAR(lam.back(), 50.0, 0.1);
    for (double l : lam) EXPECT_GT(l, 0.0);
    EXPECT_TRUE(r.contact_events.empty());
    EXPECT_LT(lam[5] - lam.front(), -1.0) << "no inverse response";  // measured −1.42 N
    RecordProperty("chord_inverse_response_N", test::sci(lam[5] - lam.front()));
  }
}

// The same law in free motion and on the wall (sect. 4.2's remark): started 2 cm off the wall with q^M on it, the tip
// moves to the wall with the force loop idle (no force measured) and hits it at 0.35 m/s. The undamped links ring
// and the tip chatters on the wall for a few tens of milliseconds (plastic impacts, breaks when λ turns negative);
// then it stays, and the force loop — now fed by the force sensor — takes λ to its 50 N set point.
TEST(ForcePosition, FromFreeMotionOntoTheWall) {
  const MultilinkPlant plant = ralf();
  ForcePosition law(seed_gains(50.0, true));
  SimulationSetup s = wall_run(Eigen::VectorXd::Zero(6), 2.0);
  const Eigen::Vector2d start = ralf_ik(-3.58, 2.5);
  s.initial.theta = {start(0), start(1)};
  s.initial.delta.clear();
  s.contact.surfaces[0].in_contact = false;
  const SimulationResult r = simulate(plant, s, &law);
  ASSERT_GE(r.contact_events.size(), 1u);
  const ContactEvent& first = r.contact_events.front();
  EXPECT_TRUE(first.make);
  EXPECT_GT(first.normal_speed, 0.2);
  const ContactEvent& last = r.contact_events.back();
  EXPECT_TRUE(last.make && last.stayed) << "it ends on the wall";
  EXPECT_LT(last.t, 0.2);  // the chatter is over within 0.2 s (measured: 24 events, the last at 0.083 s)
  const auto &t = r.table.column("t"), &on = r.table.column("contact"), &lam = r.table.column("lambda1");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > last.t + 1e-9) {
      EXPECT_EQ(on[i], 1.0) << t[i];
    }
  }
  EXPECT_NEAR(lam.back(), 50.0, 0.5);
  RecordProperty("first_make_s", test::sci(first.t));
  RecordProperty("impact_speed_m_s", test::sci(first.normal_speed));
  RecordProperty("events", static_cast<int>(r.contact_events.size()));
  RecordProperty("settled_on_wall_s", test::sci(last.t));
}

// Figs. 7-8: a 0.2 m move down the wall (trapezoid, 0.15 m/s, 0.2 m/s²) at the rest force. Measured (the seed: force
// within ±0.5 N, position within 0.4 mm): force error 1.83 N with the fast control (0.85 N without), tip 7.40 mm
// below the rigid set point at rest (the links' gravity sag, which ḡ_r(q_r, 0) does not compensate) and 1.04 mm of
// tracking deviation on top of it during the move.
double trapezoid(double t) {
  const double a = 0.2, vm = 0.15, D = 0.2, t1 = vm / a, d1 = 0.5 * a * t1 * t1, tc = (D - 2 * d1) / vm, T = 2 * t1 + tc;
  if (t <= 0) return 0.0;
  if (t < t1) return 0.5 * a * t * t;
  if (t < t1 + tc) return d1 + vm * (t - t1);
  if (t < T) return D - 0.5 * a * (T - t) * (T - t);
  return D;
}

TEST(ForcePosition, MoveDownTheWallAtConstantForce) {
  const MultilinkPlant plant = ralf();
  const Eigen::Vector2d qM = ralf_ik(-3.6, 2.5);
  ForcePositionGains g = seed_gains(36.55, true);
  ForcePosition probe(g);
  probe.reset(plant);
  const Eigen::VectorXd q0 = wall_equilibrium(plant, probe, qM);
  g.motion = [](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
    q = ralf_ik(-3.6, 2.5 - trapezoid(t));
    const double h = 1e-6;
    qd = (ralf_ik(-3.6, 2.5 - trapezoid(t + h)) - ralf_ik(-3.6, 2.5 - trapezoid(t - h))) / (2 * h);
  };
  ForcePosition law(g);
  const SimulationResult r = simulate(plant, wall_run(q0, 3.0), &law);
  const auto &t = r.table.columns[0], &lam = r.table.column("lambda1"),
             &ty = r.table.column("tip_y");
  const double sag = 2.5 - ty[0];
  double force_error = 0.0, deviation = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    force_error = std::max(force_error, std::abs(lam[i] - 36.55));
    deviation = std::max(deviation, std::abs(2.5 - trapezoid(t[i]) - ty[i] - sag));
  }
  EXPECT_TRUE(r.contact_events.empty());
  EXPECT_NEAR(ty.back(), 2.3 - sag, 1e-3);
  EXPECT_NEAR(sag, 7.40e-3, 0.05e-3);
  EXPECT_LT(force_error, 2.0);    // measured 1.83 N
  EXPECT_LT(deviation, 1.1e-3);   // measured 1.04 mm
  RecordProperty("force_error_N", test::sci(force_error));
  RecordProperty("gravity_sag_mm", test::sci(sag * 1e3));
  RecordProperty("tracking_deviation_mm", test::sci(deviation * 1e3));
}

}  // namespace

}  // namespace flexlink
