#include "flexlink/io/planner.hpp"

#include <cmath>
#include <sstream>

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/error.hpp"
#include "flexlink/modes/make_basis.hpp"
#include "flexlink/io/run.hpp"

namespace flexlink {

FlatOutputModel planning_model(const Scenario& s) {
  if (s.arm.links.size() != 1) throw InputError("trajectory: planning is for one-link arms");
  const LinkSpec& l = s.arm.links[0];
  if (!l.sections.empty() || !l.point_masses.empty() || !(l.linear_density > 0.0))
    throw InputError("trajectory: the flat-output planner needs a uniform link (no sections or point masses)");
  const int n = s.trajectory.modes > 0 ? s.trajectory.modes : l.modes.count;
  if (n > l.modes.count)
    throw InputError("trajectory.modes: " + std::to_string(n) + " is more than the link's " + std::to_string(l.modes.count));
  BeamParameters p;
  p.length = l.length;
  p.linear_density = l.linear_density;
  p.flexural_rigidity = l.flexural_rigidity;
  p.hub_inertia = l.hub.inertia;
  p.tip_mass = s.arm.payload.mass;
  p.tip_inertia = s.arm.payload.inertia;
  p.base = BeamBase::Hub;
  if (!(p.hub_inertia > 0.0)) throw InputError("trajectory: the planner's unconstrained modes need a hub inertia > 0");
  // the damped extension: the link's ζ of its first n modes (taken on the planner's unconstrained modes) and b
  std::vector<double> zeta;
  if (!l.modes.damping_ratio.empty()) zeta.assign(l.modes.damping_ratio.begin(), l.modes.damping_ratio.begin() + n);
  const double b = s.arm.joints.empty() ? 0.0 : s.arm.joints[0].friction.viscous;
  return flat_output_model(BeamModes(p, n), std::move(zeta), b);
}

FlatOutputPlan plan_trajectory(const Scenario& s) {
  const TrajectorySpec& t = s.trajectory;
  if (t.kind == TrajectoryKind::InputShaped || t.kind == TrajectoryKind::FrequencyInversion ||
      t.kind == TrajectoryKind::Optimal || t.kind == TrajectoryKind::WienerFeedforward)
    throw InputError(std::string("trajectory.type: ") +
                     (t.kind == TrajectoryKind::InputShaped         ? "input_shaped"
                      : t.kind == TrajectoryKind::FrequencyInversion ? "frequency_inversion"
                      : t.kind == TrajectoryKind::Optimal            ? "optimal"
                                                                     : "wiener_feedforward") +
                     " is not a flat-output plan (this planner does polynomial and smooth_bang_bang); flexsim applies "
                     "it, C++ callers use plan_torque()");
  const FlatOutputModel m = planning_model(s);
  if (t.displacement.size() != 1) throw InputError("trajectory.displacement: one value for the one joint");
  const double d = t.displacement[0];
  const SmoothBangBangFractions f{t.start_fraction, t.mid_fraction};
  switch (t.kind) {
    case TrajectoryKind::None: throw InputError("scenario has no trajectory section");
    case TrajectoryKind::Polynomial: return polynomial_plan(m, d, t.duration);
    case TrajectoryKind::SmoothBangBang:
      return t.duration > 0.0 ? smooth_bang_bang_for_duration(m, d, t.duration, f)
                              : smooth_bang_bang_for_torque(m, d, t.tau_max, f);
    default: break;
  }
  throw InputError("trajectory: unknown type");
}

namespace {
double one_displacement(const Scenario& s) {
  if (s.arm.links.size() != 1) throw InputError("trajectory: planning is for one-link arms");
  if (s.trajectory.displacement.size() != 1) throw InputError("trajectory.displacement: one value for the one joint");
  return s.trajectory.displacement[0];
}
}  // namespace

InputShapedPlan input_shaped_plan(const Scenario& s) {
  const TrajectorySpec& t = s.trajectory;
  if (t.kind != TrajectoryKind::InputShaped) throw InputError("trajectory.type: not input_shaped");
  const double d = one_displacement(s);
  const OneLinkPlant plant(s.arm);
  const ModalModel mm = modal_model(plant);
  const int available = static_cast<int>(mm.modes.size());
  const int n = t.modes > 0 ? t.modes : available;
  if (n > available)
    throw InputError("trajectory.modes: " + std::to_string(n) + " is more than the link's " + std::to_string(available));
  const std::vector<DampedMode> modes(mm.modes.begin(), mm.modes.begin() + n);
  return InputShapedPlan(RigidCommand(t.command, mm.inertia, d, t.duration), multi_mode_shaper(t.shaper, modes, t.tolerance));
}

FrequencyInversionPlan frequency_inversion_plan(const Scenario& s) {
  const TrajectorySpec& t = s.trajectory;
  if (t.kind != TrajectoryKind::FrequencyInversion) throw InputError("trajectory.type: not frequency_inversion");
  const double d = one_displacement(s);
  const OneLinkPlant plant(s.arm);
  return FrequencyInversionPlan(tip_inversion_model(plant), smooth_rest_to_rest(d, t.duration, 3), 1e-12);
}

OptimalPlan optimal_trajectory_plan(const Scenario& s) {
  const TrajectorySpec& t = s.trajectory;
  if (t.kind != TrajectoryKind::Optimal) throw InputError("trajectory.type: not optimal");
  OptimalOptions o;
  o.objective = t.objective;
  o.displacement = one_displacement(s);
  o.duration = t.objective == OptimalObjective::MinimumTime ? 0.0 : t.duration;
  o.tau_max = t.tau_max;
  o.intervals = t.intervals;
  o.solver = t.solver;
  o.hessian = t.hessian;
  return optimal_plan(OneLinkPlant(s.arm), o);
}

WienerMotorPlan wiener_feedforward_plan(const Scenario& s) {
  const TrajectorySpec& t = s.trajectory;
  if (t.kind != TrajectoryKind::WienerFeedforward) throw InputError("trajectory.type: not wiener_feedforward");
  if (s.controller.kind != ControllerKind::JointPd)
    throw InputError("trajectory: wiener_feedforward commands the motor angle; it needs a joint_pd controller");
  const double d = one_displacement(s);
  const OneLinkPlant plant(s.arm);
  const WienerDesign design = wiener_design(motor_angle_transfer(plant, plant.basis(0).length()));
  return WienerMotorPlan(design, quasi_parabolic_profile(d, t.acceleration, t.snap));
}

std::shared_ptr<const TorquePlan> plan_torque(const Scenario& s) {
  switch (s.trajectory.kind) {
    case TrajectoryKind::WienerFeedforward:
      return std::make_shared<const WienerMotorPlan>(wiener_feedforward_plan(s));
    case TrajectoryKind::Optimal: return std::make_shared<const OptimalPlan>(optimal_trajectory_plan(s));
    case TrajectoryKind::InputShaped: return std::make_shared<const InputShapedPlan>(input_shaped_plan(s));
    case TrajectoryKind::FrequencyInversion:
      return std::make_shared<const FrequencyInversionPlan>(frequency_inversion_plan(s));
    default: return std::make_shared<const FlatOutputPlan>(plan_trajectory(s));
  }
}

void apply_plan(const std::shared_ptr<const TorquePlan>& plan, Scenario& s) {
  const double theta0 = s.initial.theta.empty() ? 0.0 : s.initial.theta[0];
  s.input = InputSpec{};
  s.input.kind = InputKind::Function;
  const double T = plan->duration();
  s.input.function = [plan, T](double t, Eigen::Ref<Eigen::VectorXd> u) { u(0) = t <= T ? plan->torque(t) : 0.0; };
  s.input.function_breakpoints = plan->breakpoints();
  if (plan->has_initial_state()) {
    // non-causal plans start deformed: the state the plan needs at t = 0, in the plant's coordinates
    const Eigen::VectorXd q = plan->initial_q(), qd = plan->initial_qd();
    s.initial.theta = {theta0 + q(0)};
    s.initial.theta_dot = {qd(0)};
    s.initial.delta.assign(q.data() + 1, q.data() + q.size());
    s.initial.delta_dot.assign(qd.data() + 1, qd.data() + qd.size());
  }
  if (s.controller.kind == ControllerKind::JointPd) {
    // the plan's hub angle θ + Σ φ'(0) δ, shifted to the initial angle
    s.controller.reference = [plan, theta0](double t, Eigen::Ref<Eigen::VectorXd> th, Eigen::Ref<Eigen::VectorXd> thd) {
      th(0) = theta0 + plan->hub_angle(t);
      thd(0) = t <= plan->duration() ? plan->hub_rate(t) : 0.0;
    };
  }
}

double rigid_minimum_time(double J, double displacement, double tau_max) {
  return 2.0 * std::sqrt(J * std::abs(displacement) / tau_max);
}

}  // namespace flexlink

namespace flexlink {

CsvTable plan_table(const TorquePlan& plan, double rate) {
  // Flat-output plans also give y and the planner's deformations, optimal plans the deformations of their model.
  const auto* flat = dynamic_cast<const FlatOutputPlan*>(&plan);
  const auto* optimal = dynamic_cast<const OptimalPlan*>(&plan);
  const auto* wiener = dynamic_cast<const WienerMotorPlan*>(&plan);
  const int ne = flat      ? static_cast<int>(flat->model().omega.size())
                 : optimal ? static_cast<int>(optimal->model().hub.size()) - 1
                           : 0;
  CsvTable t;
  t.names = {"t", "tau1", "theta1"};
  if (flat) t.names.push_back("y");
  if (wiener) t.names.insert(t.names.end(), {"tip_reference", "profile"});
  for (int i = 1; i <= ne; ++i) t.names.push_back("delta1_" + std::to_string(i));
  t.columns.assign(t.names.size(), {});
  const long n = static_cast<long>(std::floor(plan.duration() * rate * (1.0 + 1e-12)));
  for (long k = 0; k <= n; ++k) {
    const double time = k / rate;
    t.columns[0].push_back(time);
    t.columns[1].push_back(plan.torque(time));
    t.columns[2].push_back(plan.hub_angle(time));
    if (optimal)
      for (int i = 0; i < ne; ++i) t.columns[3 + i].push_back(optimal->coordinate(time, 1 + i) + 0.0);
    if (wiener) {
      t.columns[3].push_back(wiener->tip_reference(time));
      t.columns[4].push_back(wiener->profile(time));
    }
    if (!flat) continue;
    t.columns[3].push_back(flat->y(time));
    for (int i = 0; i < ne; ++i) t.columns[4 + i].push_back(flat->delta(time, i) + 0.0);  // no −0
  }
  return t;
}

namespace {
const char* kind_name(TrajectoryKind k) {
  switch (k) {
    case TrajectoryKind::Polynomial: return "polynomial";
    case TrajectoryKind::SmoothBangBang: return "smooth bang-bang";
    case TrajectoryKind::InputShaped: return "input-shaped";
    case TrajectoryKind::FrequencyInversion: return "frequency-inversion";
    case TrajectoryKind::Optimal: return "optimal";
    case TrajectoryKind::WienerFeedforward: return "Wiener-feedforward";
    case TrajectoryKind::None: break;
  }
  return "planned";
}
}  // namespace

PlanReport report_plan(const TorquePlan& plan, const Scenario& scenario) {
  PlanReport r;
  r.duration = plan.duration();
  const auto* flat = dynamic_cast<const FlatOutputPlan*>(&plan);
  if (flat) {
    r.peak_torque = flat->peak_torque();
  } else {  // sample densely, breakpoints included
    std::vector<double> times = plan.breakpoints();
    for (int k = 0; k <= 8000; ++k) times.push_back(r.duration * k / 8000.0);
    for (double t : times) r.peak_torque = std::max(r.peak_torque, std::abs(plan.torque(t)));
  }
  const bool bang_bang = flat && flat->pieces().size() == 5;
  r.level = bang_bang ? bang_bang_level(*flat) : r.peak_torque;
  const double disp = plan.hub_angle(r.duration) - plan.hub_angle(0.0);

  // Open loop on the full model: the plan's torque, no controller, no sensors (a motor-angle plan keeps the
  // scenario's joint PD, the inner loop it is made for).
  const auto* wiener = dynamic_cast<const WienerMotorPlan*>(&plan);
  Scenario s = scenario;
  if (!wiener) s.controller = ControllerSpec{};
  s.sensors.clear();
  s.output.energy = false;
  s.trajectory = TrajectorySpec{};
  const auto plant = make_plant(s.arm);
  Eigen::MatrixXd H(plant->dofs(), plant->dofs());
  plant->inertia_matrix(Eigen::VectorXd::Zero(plant->dofs()), H);
  r.rigid_minimum = rigid_minimum_time(H(0, 0), disp, r.peak_torque);
  // a non-owning shared_ptr: the plan outlives this call's simulation
  apply_plan(std::shared_ptr<const TorquePlan>(std::shared_ptr<const TorquePlan>{}, &plan), s);
  const double settle = std::max(1.0, 3.0 * 2.0 * M_PI / plant->basis(0).omega(0));
  s.simulate.duration = r.duration + settle;
  // max |w(ℓ)| (the tip normal to the hub frame) during the plan and after it
  auto deflections = [&](const Plant& model, double& peak, double& residual) {
    const SimulationResult run = simulate(model, s);
    const auto& t = run.table.column("t");
    const auto& th = run.table.column("theta1");
    const auto& x = run.table.column("tip_x");
    const auto& y = run.table.column("tip_y");
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double w = std::abs(-x[k] * std::sin(th[k]) + y[k] * std::cos(th[k]));
      double& slot = t[k] <= r.duration ? peak : residual;
      slot = std::max(slot, w);
    }
    return run;
  };
  const SimulationResult sim = deflections(*plant, r.peak_deflection, r.residual);
  const auto& t = sim.table.column("t");
  const auto& th = sim.table.column("theta1");
  const auto& x = sim.table.column("tip_x");
  const auto& y = sim.table.column("tip_y");
  const bool large_motion = !wiener && !s.arm.geometric_stiffening;
  if (large_motion) {
    ArmSpec arm = s.arm;
    arm.geometric_stiffening = true;
    deflections(MultilinkPlant(arm), r.large_motion_peak, r.large_motion_residual);
  }
  std::ostringstream o;
  o.precision(5);
  if (wiener) {  // closed loop: the torque is the PD's, the tip is compared with θ_nr (16) and with P_p
    const auto& tau = sim.table.column("tau1");
    const double theta0 = scenario.initial.theta.empty() ? 0.0 : scenario.initial.theta[0];
    double profile_error = 0.0;
    r.peak_torque = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      r.peak_torque = std::max(r.peak_torque, std::abs(tau[k]));
      // the linear model's tip angle θ + w(ℓ)/ℓ, as in G_n (not atan2: w/ℓ reaches 0.3 here)
      const double w = -x[k] * std::sin(th[k]) + y[k] * std::cos(th[k]);
      const double tip = th[k] + w / scenario.arm.links[0].length - theta0;
      r.tip_error = std::max(r.tip_error, std::abs(tip - wiener->tip_reference(t[k])));
      profile_error = std::max(profile_error, std::abs(tip - wiener->profile(t[k])));
    }
    r.level = r.peak_torque;
    r.rigid_minimum = rigid_minimum_time(H(0, 0), disp, r.peak_torque);
    o << "Planned a Wiener-feedforward motion of " << disp << " rad for '" << scenario.name
      << "' (seed 002 (16)-(18)): the quasi-parabolic tip profile ends at " << wiener->profile_end()
      << " s, the motor reference settles (1e-9) by " << r.duration << " s. Tracked by the scenario's joint PD on its full model ("
      << plant->basis(0).size() << " " << to_string(scenario.arm.links[0].modes.basis) << " modes) the motor needs at most "
      << r.peak_torque << " N m; the tip follows the realisable reference within " << r.tip_error * 1e3
      << " mrad and the profile within " << profile_error * 1e3 << " mrad (its non-minimum-phase price); the tip deflects at most "
      << r.peak_deflection * 1e3 << " mm during the motion and " << r.residual * 1e3 << " mm in the " << settle
      << " s after it.";
    r.summary = o.str();
    return r;
  }
  const std::string kind = kind_name(scenario.trajectory.kind);
  o << "Planned " << (std::string("aeio").find(kind[0]) != std::string::npos ? "an " : "a ") << kind
    << " rest-to-rest motion of " << disp << " rad for '" << scenario.name << "'";
  if (flat) {
    const FlatOutputModel& m = flat->model();
    o << " on " << m.omega.size() << " modes";
    if (m.damped() || m.viscous > 0.0)
      o << " (planned with " << (m.damped() ? "their damping ratios" : "") << (m.damped() && m.viscous > 0.0 ? " and " : "")
        << (m.viscous > 0.0 ? "the joint's viscous friction" : "") << ")";
  }
  o << ": duration " << r.duration << " s, peak torque " << r.peak_torque << " N m";
  if (bang_bang) o << " (bang-bang level " << r.level << " N m)";
  o << "; the rigid-body bound (13) for that torque is T_min = " << r.rigid_minimum << " s (T/T_min = "
    << r.duration / r.rigid_minimum << "). On the scenario's full model (" << plant->basis(0).size() << " "
    << to_string(scenario.arm.links[0].modes.basis) << " modes) the tip deflects at most " << r.peak_deflection * 1e3
    << " mm during the motion and " << r.residual * 1e3 << " mm in the " << settle << " s after it (residual/peak = "
    << (r.peak_deflection > 0 ? r.residual / r.peak_deflection : 0.0) << ").";
  if (large_motion)
    o << " On the large-motion model (the same modes with geometric stiffening) it deflects at most "
      << r.large_motion_peak * 1e3 << " mm and " << r.large_motion_residual * 1e3 << " mm after it (residual/peak = "
      << (r.large_motion_peak > 0 ? r.large_motion_residual / r.large_motion_peak : 0.0) << ").";
  if (const auto* optimal = dynamic_cast<const OptimalPlan*>(&plan)) {
    const OptimalSolveInfo& i = optimal->info();
    const OptimalObjective obj = optimal->options().objective;
    const char* unit = obj == OptimalObjective::MinimumTime ? " s" : obj == OptimalObjective::MinimumPeak ? " N m" : " N^2 m^2 s";
    o << " Solved (" << to_string(obj) << ", " << optimal->node_torques().size() - 1 << " intervals) by " << i.solver
      << ": " << i.status << " after " << i.iterations
      << (optimal->options().solver == OptimalSolver::Ipopt ? " iterations" : " evaluations") << " in " << i.seconds
      << " s; objective " << i.objective << unit << ", the smooth bang-bang warm start's " << i.warm_start_objective
      << unit << ".";
  }
  r.summary = o.str();
  return r;
}

}  // namespace flexlink
