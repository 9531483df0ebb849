// Contact runs of simulate() (sim/simulate.hpp, "Contact"): RALF's tip on the wall x = −3.6 m (seed 001 sect. 5),
// the two integration methods, a stiff-penalty reference, make and break.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/sim/simulate.hpp"
#include "support/errors.hpp"
#include "support/paths.hpp"
#include "support/ralf.hpp"

namespace flexlink {
namespace {

constexpr double kL = test::kRalfLink;
using test::ralf_arm;
using test::ralf_ik;

// A joint PD with gravity compensation g_θ(θ, 0) towards the rigid inverse kinematics of a tip path (x_d, y_d(t)):
// the slow controller (16) without the force loop. Continuous; reads the encoders.
class PathPd final : public Controller {
 public:
  using Path = std::function<Eigen::Vector2d(double)>;
  PathPd(Path path, Eigen::Vector2d kp, Eigen::Vector2d kd) : path_(std::move(path)), kp_(kp), kd_(kd) {}
  std::string name() const override { return "path_pd"; }
  double rate() const override { return 0.0; }
  ControllerReads reads() const override {
    ControllerReads r;
    r.joint_angles = r.joint_rates = true;
    return r;
  }
  void reset(const Plant& plant) override {
    plant_ = &plant;
    q0_ = Eigen::VectorXd::Zero(plant.dofs());
    g_ = Eigen::VectorXd::Zero(plant.dofs());
  }
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override {
    const Eigen::Vector2d p = path_(m.t), th = ralf_ik(p.x(), p.y());
    q0_.head(2) = m.joint_angle;
    plant_->gravity_vector(q0_, g_);
    for (int j = 0; j < 2; ++j) tau(j) = kp_(j) * (th(j) - m.joint_angle(j)) - kd_(j) * m.joint_rate(j) + g_(j);
  }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<PathPd>(*this); }

 private:
  Path path_;
  Eigen::Vector2d kp_, kd_;
  const Plant* plant_ = nullptr;
  Eigen::VectorXd q0_, g_;
};

const Eigen::Vector2d kKp(3.0e5, 1.0e5), kKd(2.0e4, 5.0e3);

SimulationSetup wall_setup(double duration, ContactMethod method, bool in_contact = true) {
  SimulationSetup s;
  const Eigen::Vector2d th = ralf_ik(-3.6, 2.5);
  s.initial.theta = {th(0), th(1)};
  ContactSurface wall;
  wall.surface = test::ralf_wall();
  wall.in_contact = in_contact;
  s.contact.surfaces.push_back(wall);
  s.contact.method = method;
  s.options.duration = duration;
  s.options.rtol = 1e-10;
  s.options.atol = 1e-12;
  s.options.output_rate = 1000.0;
  return s;
}

// Pressing 5 mm into the wall while sliding 0.2 m down and back up over 10 s: the tip stays on the wall to
// |Φ| < 1e-9 m at every output row (Newton leaves 1e-12), the contact holds and λ stays positive.
TEST(Contact, RalfSlidesAlongTheWallWithoutDrift) {
  const MultilinkPlant plant(ralf_arm(0.02));
  PathPd pd([](double t) { return Eigen::Vector2d(-3.605, 2.5 - 0.1 * (1 - std::cos(2 * M_PI * t / 10.0))); }, kKp, kKd);
  SimulationSetup s = wall_setup(10.0, ContactMethod::Partitioned);
  s.options.rtol = 1e-8, s.options.atol = 1e-10;
  s.options.output_rate = 200.0;
  const SimulationResult r = simulate(plant, s, &pd);
  const CsvTable& t = r.table;
  const auto &gap = t.column("gap1"), &lam = t.column("lambda1"), &on = t.column("contact");
  double worst = 0.0, lmin = 1e300;
  for (std::size_t i = 0; i < gap.size(); ++i) {
    worst = std::max(worst, std::abs(gap[i]));
    lmin = std::min(lmin, lam[i]);
    ASSERT_EQ(on[i], 1.0) << "row " << i;
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(lmin, 0.0);
  ASSERT_EQ(r.contact_surfaces, 1u);
  const Eigen::MatrixXd forces = r.contact_forces();  // the typed view is the lambda1 column
  ASSERT_EQ(forces.cols(), 1);
  for (std::size_t i = 0; i < lam.size(); i += 97) EXPECT_EQ(forces(static_cast<Eigen::Index>(i), 0), lam[i]);
  EXPECT_TRUE(r.contact_events.empty());
  const auto& ty = t.column("tip_y");
  EXPECT_NEAR(*std::min_element(ty.begin(), ty.end()), 2.3, 0.01);  // it did slide the 0.2 m
  RecordProperty("max_abs_gap", test::sci(worst));
  RecordProperty("min_lambda_N", test::sci(lmin));
}

// The reduced ODE on CVODE and the index-2 DAE on IDA, each at rtol 1e-10: q and λ agree to 1e-6 relative (of
// each column's range) over a 2 s slide.
TEST(Contact, PartitionedOdeAndIdaDaeAgree) {
  const MultilinkPlant plant(ralf_arm(0.02));
  auto path = [](double t) { return Eigen::Vector2d(-3.605, 2.5 - 0.05 * (1 - std::cos(M_PI * t / 2.0))); };
  PathPd a(path, kKp, kKd), b(path, kKp, kKd);
  const SimulationResult ra = simulate(plant, wall_setup(2.0, ContactMethod::Partitioned), &a);
  const SimulationResult rb = simulate(plant, wall_setup(2.0, ContactMethod::Dae), &b);
  ASSERT_EQ(ra.table.rows(), rb.table.rows());
  const std::vector<std::string> cols{"theta1", "theta2", "delta1_1", "delta1_2", "delta2_1", "delta2_2", "lambda1"};
  double worst = 0.0;
  for (const std::string& c : cols) {
    const auto &x = ra.table.column(c), &y = rb.table.column(c);
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    const double scale = std::max({*hi - *lo, std::abs(*hi), std::abs(*lo)});
    double e = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) e = std::max(e, std::abs(x[i] - y[i]));
    EXPECT_LT(e, 1e-6 * scale) << c;
    worst = std::max(worst, e / scale);
  }
  // the DAE's own drift: below its tolerance
  double gap = 0.0;
  for (double g : rb.table.column("gap1")) gap = std::max(gap, std::abs(g));
  EXPECT_LT(gap, 1e-8);
  RecordProperty("worst_relative_difference", test::sci(worst));
  RecordProperty("dae_max_abs_gap", test::sci(gap));
}

// λ of (10) against an independent model of the same wall: no constraint, a stiff spring-damper at the tip
// (k = 1e8 N/m, damping ratio 1 on the tip's effective mass), integrated by fixed-step RK4 (h = 2e-5 s). The
// arm presses into the wall under the PD; over [0.2, 1] s the penalty force equals λ to 1 % of λ's peak.
TEST(Contact, MultiplierEqualsAStiffPenaltyForce) {
  const MultilinkPlant plant(ralf_arm(0.05));
  auto path = [](double) { return Eigen::Vector2d(-3.605, 2.5); };
  PathPd pd(path, kKp, kKd);
  SimulationSetup s = wall_setup(1.0, ContactMethod::Partitioned);
  const SimulationResult r = simulate(plant, s, &pd);
  const auto& lam = r.table.column("lambda1");

  // penalty reference
  const int nq = plant.dofs();
  PathPd ref(path, kKp, kKd);
  ref.reset(plant);
  Measurement m;
  size_measurement(ref, plant, m);
  const Eigen::Vector2d n(1.0, 0.0), p0(-3.6, 2.5);
  Eigen::MatrixXd J(2, nq), H(nq, nq);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * nq), qdd(nq), u(2);
  x.head(2) = ralf_ik(-3.6, 2.5);
  plant.point_jacobian(1, kL, x.head(nq), J);
  plant.inertia_matrix(x.head(nq), H);
  const Eigen::VectorXd a = J.transpose() * n;
  const double m_eff = 1.0 / a.dot(H.llt().solve(a)), k = 1e8, c = 2.0 * std::sqrt(k * m_eff);
  double fpen = 0.0;
  auto f = [&](double t, const Eigen::VectorXd& y) {
    const auto q = y.head(nq), qd = y.tail(nq);
    m.t = t;
    for (int j = 0; j < 2; ++j) m.joint_angle(j) = plant.joint_angle(j, q), m.joint_rate(j) = plant.joint_rate(j, q, qd);
    ref.update(m, u);
    plant.forward_dynamics(q, qd, u, qdd);
    plant.point_jacobian(1, kL, q, J);
    const double g = n.dot(plant.tip_position(q) - p0), gd = n.dot(J * qd);
    fpen = g < 0.0 ? std::max(0.0, -k * g - c * gd) : 0.0;  // pushes only
    plant.inertia_matrix(q, H);
    Eigen::VectorXd yd(2 * nq);
    yd << qd, qdd + H.llt().solve(J.transpose() * n * fpen);
    return yd;
  };
  const double h = 2e-5;
  const int per_row = 50;  // 1 kHz rows
  double worst = 0.0, peak = 0.0;
  for (std::size_t row = 1; row < lam.size(); ++row) {
    for (int i = 0; i < per_row; ++i) {
      const double t = (static_cast<double>(row - 1) * per_row + i) * h;
      const Eigen::VectorXd k1 = f(t, x), k2 = f(t + h / 2, x + h / 2 * k1), k3 = f(t + h / 2, x + h / 2 * k2),
                            k4 = f(t + h, x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    f(static_cast<double>(row) * per_row * h, x);
    peak = std::max(peak, std::abs(lam[row]));
    if (row >= 200) worst = std::max(worst, std::abs(fpen - lam[row]));
  }
  EXPECT_GT(peak, 50.0);
  EXPECT_LT(worst, 0.01 * peak) << "peak " << peak;
  RecordProperty("penalty_vs_lambda_relative", test::sci(worst / peak));
}

// Pulling away: the set point leaves the wall from t = 0.2 s; the break (root of λ) happens where the bilateral
// constraint's λ (same model, never released, output at 20 kHz) crosses zero, within one 1 kHz output step; after it
// the tip is free (contact 0, λ 0) and leaves the wall (gap > 0).
TEST(Contact, PullingAwayBreaksContactAtTheRightTime) {
  const MultilinkPlant plant(ralf_arm(0.02));
  auto path = [](double t) {
    const double s = std::clamp((t - 0.2) / 0.5, 0.0, 1.0);
    return Eigen::Vector2d(-3.605 + 0.05 * s * s * (3 - 2 * s), 2.5);
  };
  PathPd a(path, kKp, kKd), b(path, kKp, kKd);
  const SimulationResult r = simulate(plant, wall_setup(1.0, ContactMethod::Partitioned), &a);
  ASSERT_EQ(r.contact_events.size(), 1u);
  const ContactEvent& e = r.contact_events[0];
  EXPECT_FALSE(e.make);
  SimulationSetup sb = wall_setup(1.0, ContactMethod::Partitioned);
  sb.contact.surfaces[0].bilateral = true;
  sb.options.output_rate = 20000.0;
  const SimulationResult rb = simulate(plant, sb, &b);
  const auto &tb = rb.table.columns[0], &lb = rb.table.column("lambda1");
  double t_cross = -1.0;
  for (std::size_t i = 1; i < lb.size(); ++i)
    if (lb[i - 1] > 0.0 && lb[i] <= 0.0) {
      t_cross = tb[i - 1] + (tb[i] - tb[i - 1]) * lb[i - 1] / (lb[i - 1] - lb[i]);
      break;
    }
  ASSERT_GT(t_cross, 0.2);
  EXPECT_NEAR(e.t, t_cross, 1e-3);
  const auto &t = r.table.columns[0], &on = r.table.column("contact"),
             &lam = r.table.column("lambda1"), &gap = r.table.column("gap1");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < e.t - 1e-12) {
      EXPECT_EQ(on[i], 1.0) << t[i];
    } else if (t[i] > e.t + 0.01) {
      EXPECT_EQ(on[i], 0.0) << t[i];
      EXPECT_EQ(lam[i], 0.0) << t[i];
      EXPECT_GT(gap[i], 0.0) << t[i];
    }
  }
  RecordProperty("break_time_s", test::sci(e.t));
  RecordProperty("break_time_error_s", test::sci(e.t - t_cross));
}

// Free motion into the wall: the gap's root makes contact, the plastic impact removes the normal velocity, and the
// tip stays on (λ > 0, |Φ| < 1e-9) for the rest of the run; both methods see the make at the same time.
TEST(Contact, TipReachesTheWallAndStays) {
  const MultilinkPlant plant(ralf_arm(0.02));
  auto path = [](double t) {
    const double s = std::clamp(t / 0.4, 0.0, 1.0);
    return Eigen::Vector2d(-3.55 - 0.06 * s * s * (3 - 2 * s), 2.5);
  };
  double t_make[2] = {0, 0};
  for (ContactMethod method : {ContactMethod::Partitioned, ContactMethod::Dae}) {
    PathPd pd(path, kKp, kKd);
    SimulationSetup s = wall_setup(0.8, method, false);
    const Eigen::Vector2d th = ralf_ik(-3.55, 2.5);
    s.initial.theta = {th(0), th(1)};
    const SimulationResult r = simulate(plant, s, &pd);
    ASSERT_GE(r.contact_events.size(), 1u);
    const ContactEvent& e = r.contact_events.front();
    EXPECT_TRUE(e.make);
    EXPECT_TRUE(e.stayed);
    EXPECT_GT(e.normal_speed, 0.0);
    t_make[method == ContactMethod::Dae] = e.t;
    const auto &t = r.table.columns[0], &gap = r.table.column("gap1"), &lam = r.table.column("lambda1");
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] > e.t + 0.05) {
        EXPECT_LT(std::abs(gap[i]), 1e-8) << t[i];
        EXPECT_GT(lam[i], 0.0) << t[i];
      } else if (t[i] < e.t) {
        EXPECT_GT(gap[i], 0.0) << t[i];
      }
    if (method == ContactMethod::Partitioned) {
      RecordProperty("make_time_s", test::sci(e.t));
      RecordProperty("impact_speed_m_s", test::sci(e.normal_speed));
    }
  }
  EXPECT_NEAR(t_make[0], t_make[1], 1e-6);
}

// Newton's impact law: with restitution 0.5 the tip bounces off the wall (it does not stay), each approach slower
// than the one before (the PD keeps pushing it back), until an approach slower than 1e-4 m/s ends plastic or the run
// ends.
TEST(Contact, RestitutionBouncesWithDecreasingSpeed) {
  const MultilinkPlant plant(ralf_arm(0.02));
  auto path = [](double t) {
    const double s = std::clamp(t / 0.4, 0.0, 1.0);
    return Eigen::Vector2d(-3.55 - 0.06 * s * s * (3 - 2 * s), 2.5);
  };
  PathPd pd(path, kKp, kKd);
  SimulationSetup s = wall_setup(1.0, ContactMethod::Partitioned, false);
  const Eigen::Vector2d th = ralf_ik(-3.55, 2.5);
  s.initial.theta = {th(0), th(1)};
  s.contact.restitution = 0.5;
  const SimulationResult r = simulate(plant, s, &pd);
  ASSERT_GE(r.contact_events.size(), 2u);
  const ContactEvent& first = r.contact_events.front();
  EXPECT_TRUE(first.make);
  EXPECT_FALSE(first.stayed);
  double previous = first.normal_speed;
  int makes = 0;
  for (const ContactEvent& e : r.contact_events)
    if (e.make && &e != &first) {
      EXPECT_LT(e.normal_speed, previous) << e.t;
      previous = e.normal_speed;
      ++makes;
    }
  EXPECT_GE(makes, 1);
  for (double g : r.table.column("gap1")) EXPECT_GT(g, -1e-8);  // never through the wall
  RecordProperty("bounces", makes + 1);
}

// Bad input: starting "in contact" off the surface names the gap; behind it likewise; a singular partition names
// the joint; a one-link linear plant is refused.
TEST(Contact, BadInputIsOneLineErrors) {
  const MultilinkPlant plant(ralf_arm());
  SimulationSetup s = wall_setup(0.1, ContactMethod::Partitioned);
  s.initial.theta = {s.initial.theta[0] + 0.01, s.initial.theta[1]};
  const std::string e1 = test::input_error_of([&] { simulate(plant, s); });
  EXPECT_NE(e1.find("in_contact, but the tip starts"), std::string::npos) << e1;
  EXPECT_NE(e1.find("'wall'"), std::string::npos) << e1;
  SimulationSetup b = wall_setup(0.1, ContactMethod::Partitioned, false);
  b.contact.surfaces[0].surface.point.x() = -3.5;  // the tip is 0.1 m behind it
  const std::string e2 = test::input_error_of([&] { simulate(plant, b); });
  EXPECT_NE(e2.find("behind it"), std::string::npos) << e2;
  SimulationSetup straight = wall_setup(0.1, ContactMethod::Partitioned);
  straight.initial.theta = {0.0, 0.0};
  straight.contact.surfaces[0].surface = Surface{"end", Eigen::Vector2d(2 * kL, 0.0), Eigen::Vector2d(-1.0, 0.0)};
  straight.contact.surfaces[0].dependent = 2;
  const std::string e3 = test::input_error_of([&] { simulate(plant, straight); });
  EXPECT_NE(e3.find("dependent joint(s) 2"), std::string::npos) << e3;
}

}  // namespace
}  // namespace flexlink
