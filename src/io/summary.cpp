#include <cmath>
#include <algorithm>
#include <sstream>

#include "flexlink/control/joint_pd.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {
// Contact: the method, each surface's start and reach, the makes and breaks, the force range.
std::string contact_summary(const Plant& plant, const Scenario& s, const SimulationResult& r) {
  std::ostringstream o;
  o.precision(4);
  o << "Contact (" << (s.contact.method == ContactMethod::Dae ? "index-2 DAE on IDA" : "partitioned ODE on CVODE") << "):";
  double reach = 0.0;
  for (int i = 0; i < plant.joints(); ++i) reach += plant.basis(i).length();
  const CsvTable& t = r.table;
  for (std::size_t k = 0; k < s.contact.surfaces.size(); ++k) {
    const ContactSurface& c = s.contact.surfaces[k];
    const Eigen::Vector2d nn = c.surface.normal.normalized();
    const double distance = std::abs(nn.dot(c.surface.point));  // of the joint-1 axis from the line
    o << (k ? ";" : "") << " surface " << k + 1 << " '" << c.surface.name << "'" << (c.in_contact ? " (start on it)" : "");
    if (distance > reach)
      o << " NOTE: it is " << distance << " m from joint 1, beyond the arm's reach of " << reach
        << " m (straight links): the tip can never touch it";
    const std::vector<double>& lam = t.column("lambda" + std::to_string(k + 1));
    if (!lam.empty()) {
      const auto [lo, hi] = std::minmax_element(lam.begin(), lam.end());
      o << ", normal force " << *lo << " to " << *hi << " N";
    }
  }
  if (r.contact_events.empty()) {
    o << "; no make or break";
  } else {
    o << "; events:";
    for (std::size_t i = 0; i < r.contact_events.size(); ++i) {
      const ContactEvent& e = r.contact_events[i];
      o << (i ? "," : "") << " " << (e.make ? "make" : "break") << " on '" << e.surface << "' at t = " << e.t << " s";
      if (e.make) o << " (" << e.normal_speed << " m/s" << (e.stayed ? "" : ", left at once") << ")";
      if (i == 9 && r.contact_events.size() > 10) {
        o << " and " << r.contact_events.size() - 10 << " more";
        break;
      }
    }
  }
  o << ".";
  return o.str();
}
}  // namespace

std::string simulation_summary(const Plant& plant, const Scenario& s, const SimulationResult& r,
                               const std::string& out) {
  std::ostringstream o;
  o.precision(4);
  const int n = plant.joints();
  o << "Simulated '" << s.name << "': " << n << (n == 1 ? " flexible link" : " flexible links");
  for (int i = 0; i < n; ++i) {
    const ModalBasis& b = plant.basis(i);
    o << (i ? "; link " : " (link ") << i + 1 << ": " << b.length() << " m, "
      << to_string(s.arm.links[i].modes.basis) << " basis, " << b.size() << (b.size() == 1 ? " mode" : " modes") << " at";
    for (int j = 0; j < b.size(); ++j) o << (j ? ", " : " ") << b.omega(j) / (2.0 * M_PI);
    o << " Hz";
  }
  o << ")";
  if (s.arm.payload.mass > 0.0) o << " with a " << s.arm.payload.mass << " kg payload";
  if (s.arm.gravity.norm() > 0.0) o << " under gravity (" << s.arm.gravity.x() << ", " << s.arm.gravity.y() << ") m/s^2";
  o << ", for " << s.simulate.duration << " s. Input: ";
  if (s.trajectory.kind != TrajectoryKind::None) {
    const TrajectoryKind k = s.trajectory.kind;
    o << (k == TrajectoryKind::SmoothBangBang ? "smooth bang-bang"
          : k == TrajectoryKind::InputShaped  ? "input-shaped"
          : k == TrajectoryKind::FrequencyInversion ? "frequency-inversion (non-causal, tip)"
          : k == TrajectoryKind::Optimal              ? "optimal"
          : k == TrajectoryKind::WienerFeedforward    ? "Wiener-feedforward (motor angle, tracked by the PD)"
                                                    : "polynomial")
      << " rest-to-rest plan of " << s.trajectory.displacement.at(0) << " rad"
      << (k == TrajectoryKind::WienerFeedforward ? "" : " (feedforward)");
  } else switch (s.input.kind) {
    case InputKind::None: o << "none"; break;
    case InputKind::Function: o << "a torque function set in code"; break;
    case InputKind::Step: o << "torque step of " << s.input.amplitude.at(0) << " N m at " << s.input.start << " s"; break;
    case InputKind::Pulse:
      o << "torque pulse of " << s.input.amplitude.at(0) << " N m from " << s.input.start << " s for " << s.input.duration << " s";
      break;
    case InputKind::File: o << "torque replayed from " << s.input.file << (s.input.interpolation == Interpolation::Zoh ? " (zoh)" : " (linear)"); break;
  }
  o << "; controller: ";
  if (!r.controller.empty()) o << r.controller;
  else if (const auto controller = make_controller(s.controller, s.sensors, &plant)) o << controller->describe();
  else o << "none";
  if (s.controller.kind == ControllerKind::JointPd && s.controller.gravity_compensation && s.arm.gravity.norm() > 0.0) {
    const PdStability c = pd_stability(plant, s.controller.kp);  // Theorem 6.1's sufficient condition (6.87)
    if (c.holds())
      o << " (6.87 holds: lambda_min(K_P) " << c.kp_min << " and lambda_min(K) " << c.k_min << " > alpha " << c.alpha << ")";
    else
      o << " (WARNING: 6.87 fails, " << (c.kp_min <= c.alpha ? "lambda_min(K_P) " + format_number(c.kp_min, 4) : "lambda_min(K) " + format_number(c.k_min, 4))
        << " <= alpha " << c.alpha << " of (6.83): global convergence to the set point is not guaranteed)";
  }
  // a motor's drive limit (current or voltage, the unit of its command)
  for (std::size_t j = 0; j < s.arm.joints.size(); ++j) {
    const MotorSpec& m = s.arm.joints[j].motor;
    if (!m.active()) continue;
    const bool current = m.command == MotorCommand::Current;
    const double lim = current ? m.current_limit : m.voltage_limit;
    const char* unit = current ? " A" : " V";
    o << "; joint " << j + 1 << " driven by a DC motor (" << (current ? "current" : "voltage") << " command";
    if (m.back_emf_damping() > 0.0 && m.inductance == 0.0) o << ", back-EMF damping " << m.back_emf_damping() << " N m s/rad";
    o << ")";
    if (lim > 0.0) {
      o << ", " << (current ? "current" : "voltage") << " limit " << lim << unit;
      if (r.stats.saturated_rows > 0) o << " HIT on " << r.stats.saturated_rows << " of " << r.table.rows() << " rows (peak demand " << r.stats.peak_demand << unit << ")";
      else o << " not reached (peak " << r.stats.peak_demand << unit << ")";
    }
  }
  if (!s.simulate.torque_limit.empty()) {
    o << "; torque limit " << s.simulate.torque_limit[0] << (s.simulate.torque_limit.size() > 1 ? " N m (joint 1)" : " N m");
    if (r.stats.saturated_rows > 0)
      o << " HIT on " << r.stats.saturated_rows << " of " << r.table.rows() << " rows (peak demand " << r.stats.peak_demand << " N m)";
    else
      o << " not reached (peak " << r.stats.peak_demand << " N m)";
  }
  if (r.stats.noisy_samples > 0) o << "; measurement noise on " << r.stats.noisy_samples << " controller samples";
  const CsvTable& t = r.table;
  if (r.stats.exact)
    o << ". Advanced exactly (linear plant, held command: the matrix exponential of each interval) over " << r.stats.steps
      << " intervals. ";
  else
    o << ". Integrated with " << to_string(s.simulate.integrator) << " (rtol " << s.simulate.rtol << ", atol "
      << s.simulate.atol << "): " << r.stats.steps << " steps, " << r.stats.rhs_evaluations << " right-hand sides, "
      << r.stats.restarts << " restarts"
      << (s.simulate.method == SimulationMethod::Auto ? " (not exactly: " + r.stats.exact_blocker + ")" : std::string()) << ". ";
  if (t.rows() > 0) {
    o << "Final theta1 = " << t.column("theta1").back() << " rad";
    // Peak tip deflection from the tip position relative to the rigid line of joint 1 (one link).
    if (n == 1) {
      const auto& th = t.column("theta1");
      const auto& x = t.column("tip_x");
      const auto& y = t.column("tip_y");
      double peak = 0.0;
      for (std::size_t k = 0; k < t.rows(); ++k)
        peak = std::max(peak, std::abs(-x[k] * std::sin(th[k]) + y[k] * std::cos(th[k])));
      o << ", peak tip deflection " << peak * 1000.0 << " mm";
    }
    o << "; " << t.rows() << " rows at " << s.simulate.output_rate << " Hz";
    if (!out.empty()) o << " written to " << out;
  }
  o << ".";
  if (s.contact.active()) o << " " << contact_summary(plant, s, r);
  return o.str();
}

}  // namespace flexlink
