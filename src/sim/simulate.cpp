#include "flexlink/sim/simulate.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <exception>
#include <memory>
#include <random>

#include "flexlink/dynamics/discretize.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/sim/drive_chain.hpp"
#include "flexlink/sim/input_signal.hpp"
#include "sim/detail/contact_simulate.hpp"
#include "sim/detail/event_grid.hpp"
#include "sim/detail/sundials.hpp"

namespace flexlink {
namespace {

using detail::ContextPtr;
using detail::CvodePtr;
using detail::LinSolPtr;
using detail::MatrixPtr;
using detail::NonlinSolPtr;
using detail::VectorPtr;

// Everything the right-hand side needs; no allocation inside rhs().
struct Integration {
  const Plant* plant = nullptr;
  std::unique_ptr<PlantWorkspace> ws;  // this run's own: runs on one plant in several threads do not share it
  const InputSignal* input = nullptr;
  const std::vector<SensorSpec>* sensors = nullptr;
  Controller* controller = nullptr;  // nullptr: open loop
  bool continuous = false;           // the controller is evaluated in the right-hand side
  int n = 0, nq = 0;
  double segment_mid = 0.0;        // a time inside the current segment (piecewise-constant inputs)
  Eigen::VectorXd u, u_ff, u_hold, u_ctrl, qdd;
  const DriveChain* drive = nullptr;  // command → joint torque, its states after q, q̇
  int nx = 0;                       // full state size
  Eigen::VectorXd u_plant;          // the torque that reaches the joints
  // u_plant from the state and the command `u`.
  void joint_torques(const double* x) { drive->joint_torques(x, u, u_plant); }
  std::string last_error;           // CVODE's own message, captured instead of printed
  std::exception_ptr failure;       // an exception thrown inside rhs(), rethrown after CVODE returns

  // Commanded joint torque at t for state x: open-loop input (delayed by the drive) + controller.
  void torque(double t, const double* x, Eigen::VectorXd& out) {
    input->evaluate((input->piecewise_constant() ? segment_mid : t) - drive->delay(), u_ff);
    out = u_ff;
    if (controller) {
      if (continuous) {
        measure(t, x, nullptr);
        controller->update(m, u_ctrl);
        out += u_ctrl;
      } else {
        out += u_hold;
      }
    }
    if (limit.size()) {
      demand = out;
      out = out.cwiseMax(-limit).cwiseMin(limit);
    }
  }
  Eigen::VectorXd limit, demand;  // SimulationOptions::torque_limit (empty: none); the command before it

  // ---- measurement noise (sampled controllers) ---------------------------------------------------------------
  std::mt19937_64 noise_rng;
  std::normal_distribution<double> unit_normal{0.0, 1.0};
  double sigma_angle = 0.0, sigma_rate = 0.0;
  Eigen::VectorXd sigma_sensor;  // per channel the controller reads
  bool noisy = false;
  void add_noise() {
    if (reads.joint_angles && sigma_angle > 0.0)
      for (Eigen::Index j = 0; j < m.joint_angle.size(); ++j) m.joint_angle(j) += sigma_angle * unit_normal(noise_rng);
    if (reads.joint_rates && sigma_rate > 0.0)
      for (Eigen::Index j = 0; j < m.joint_rate.size(); ++j) m.joint_rate(j) += sigma_rate * unit_normal(noise_rng);
    for (Eigen::Index i = 0; i < sigma_sensor.size(); ++i)
      if (sigma_sensor(i) > 0.0) m.sensors(i) += sigma_sensor(i) * unit_normal(noise_rng);
  }

  // ---- sensors: each channel (sensor_columns order) as the scenario's sensors read the state ----------------
  // What the controller reads from joint j's encoder: its joint_angle sensor's calibration applied.
  const EncoderCalibration* calibration = nullptr;
  Eigen::VectorXd u_saved, qdd_left;
  std::vector<double> channel_value;  // every sensor channel, in sensor_columns() order
  // The channels at state x; tip accelerations with the command `u_left` in force (the left limit at a sample),
  // computed only `with_acceleration` (else the accelerometer channels are left stale).
  Eigen::VectorXd encoder;  // per joint, what its encoder reads
  bool has_accelerometer = false;
  void read_sensors(const double* x, const Eigen::VectorXd& u_left, bool with_acceleration) {
    Eigen::Map<const Eigen::VectorXd> q(x, nq), qd(x + nq, nq);
    for (int j = 0; j < n; ++j) encoder(j) = drive->encoder_angle(j, x);
    if (with_acceleration) {  // with the command in force just before t
      u_saved = u;
      u = u_left;
      joint_torques(x);
      u = u_saved;
      plant->forward_dynamics(*ws, q, qd, u_plant, qdd_left);
    }
    flexlink::read_sensors(*plant, *ws, *sensors, q, qd, encoder, qdd_left, channel_value.data());
  }

  // ---- the controller's measurement ------------------------------------------------------------------------
  Measurement m;
  ControllerReads reads;
  std::vector<std::size_t> read_channel;  // index into channel_value of each channel the controller reads
  bool reads_accelerometer = false;       // one of them is a tip acceleration (sampled controllers only)
  // `u_left`: the command in force just before t (for a tip acceleration; nullptr inside the right-hand side,
  // where the controller reads no acceleration).
  void measure(double t, const double* x, const Eigen::VectorXd* u_left) {
    m.t = t;
    for (int j = 0; j < n; ++j) {
      m.joint_angle(j) = calibration->angle(j, drive->encoder_angle(j, x));
      m.joint_rate(j) = calibration->rate(j, drive->encoder_rate(j, x));
    }
    if (reads.full_state) {
      m.q = Eigen::Map<const Eigen::VectorXd>(x, nq);
      m.qd = Eigen::Map<const Eigen::VectorXd>(x + nq, nq);
    }
    if (!read_channel.empty()) {
      read_sensors(x, u_left ? *u_left : u, reads_accelerometer);
      for (std::size_t i = 0; i < read_channel.size(); ++i) m.sensors(static_cast<Eigen::Index>(i)) = channel_value[read_channel[i]];
    }
  }
};

int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto& in = *static_cast<Integration*>(data);
  const double* xp = N_VGetArrayPointer(y);
  Eigen::Map<const Eigen::VectorXd> x(xp, in.nx);
  Eigen::Map<Eigen::VectorXd> xd(N_VGetArrayPointer(ydot), in.nx);
  const auto q = x.head(in.nq), qd = x.segment(in.nq, in.nq);
  try {  // no exception may cross CVODE's C frames
    in.torque(t, xp, in.u);
    in.joint_torques(xp);
    in.plant->forward_dynamics(*in.ws, q, qd, in.u_plant, in.qdd);
  } catch (...) {
    in.failure = std::current_exception();
    return -1;  // unrecoverable: CVode returns, simulate() rethrows
  }
  xd.head(in.nq) = qd;
  xd.segment(in.nq, in.nq) = in.qdd;
  in.drive->drive_rates(xp, in.u, xd.data());
  return xd.allFinite() ? 0 : 1;  // recoverable: CVODE retries with a smaller step
}

void error_handler(int, const char* module, const char* function, char* msg, void* data) {
  static_cast<Integration*>(data)->last_error = std::string(module) + " " + function + ": " + msg;
}

void check(int flag, const char* call, const Integration& in, double t, void* cvode_mem = nullptr) {
  if (flag >= 0) return;
  if (in.failure) std::rethrow_exception(in.failure);
  if (cvode_mem) CVodeGetCurrentTime(cvode_mem, &t);  // where the integrator actually stopped
  std::string msg = std::string(call) + " failed (" + CVodeGetReturnFlagName(flag) + ")";
  if (!in.last_error.empty()) msg += ": " + in.last_error;
  throw SolverError(msg, t);
}

// Why the exact discretisation does not apply ("" when it does): it needs the one-link linear model without
// gravity, Coulomb friction or stiction, linear drives, held inputs and a sampled (or no) controller.
std::string exact_discretisation_blocker(const Plant& plant, const DriveChain& drive, const SimulationSetup& s,
                                         const Controller* controller) {
  if (!dynamic_cast<const OneLinkPlant*>(&plant)) return "the plant is not the one-link linear model";
  const ArmSpec& arm = plant.arm();
  if (arm.gravity.norm() != 0.0) return "gravity makes the model nonlinear in theta";
  for (const JointSpec& j : arm.joints) {
    if (j.friction.coulomb != 0.0 || j.friction.stiction != 0.0) return "Coulomb friction or stiction is nonlinear";
  }
  if (!drive.nonlinearity().empty()) return drive.nonlinearity();
  const InputSpec& in = s.input;
  if (in.kind == InputKind::File && in.interpolation != Interpolation::Zoh) return "a linearly interpolated input is not held";
  if (in.kind == InputKind::Function && !in.function_piecewise_constant) return "the input function is not piecewise constant";
  if (controller && !(controller->rate() > 0.0)) return "a continuous controller acts inside the right-hand side";
  return "";
}

std::vector<double> sized(const std::vector<double>& v, std::size_t n, const char* what) {
  if (v.empty()) return std::vector<double>(n, 0.0);
  if (v.size() == 1 && n > 1) return std::vector<double>(n, v[0]);
  if (v.size() != n)
    throw InputError(std::string(what) + ": " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
  return v;
}

}  // namespace

std::vector<std::string> output_columns(const Plant& plant, const std::vector<SensorSpec>& sensors, bool energy) {
  const int n = plant.joints();
  std::vector<std::string> c{"t"};
  for (int j = 1; j <= n; ++j) c.push_back("theta" + std::to_string(j));
  for (int j = 1; j <= n; ++j) c.push_back("dtheta" + std::to_string(j));
  for (const char* prefix : {"delta", "ddelta"})
    for (int i = 0; i < n; ++i)
      for (int k = 1; k <= plant.basis(i).size(); ++k)
        c.push_back(prefix + std::to_string(i + 1) + "_" + std::to_string(k));
  for (int j = 1; j <= n; ++j) c.push_back("tau" + std::to_string(j));
  c.push_back("tip_x");
  c.push_back("tip_y");
  for (std::string& name : sensor_columns(sensors)) c.push_back(std::move(name));
  if (energy) {
    c.push_back("kinetic_energy");
    c.push_back("potential_energy");
  }
  return c;
}

// ---- typed views of the table (columns: t, θ…, θ̇…, δ…, δ̇…, τ…, tip_x, tip_y, sensors, energies) ----------
namespace {
Eigen::MatrixXd columns_of(const CsvTable& table, const std::vector<std::size_t>& cols) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(table.rows()), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c)
    for (std::size_t r = 0; r < table.rows(); ++r) m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = table.columns[cols[c]][r];
  return m;
}
// Column of q_i (qd: of q̇_i) for n joints and nq coordinates.
std::size_t q_column(int i, int n, int nq, bool rate) {
  const int ne = nq - n;
  return static_cast<std::size_t>(i < n ? 1 + (rate ? n : 0) + i : 1 + 2 * n + (rate ? ne : 0) + (i - n));
}
}  // namespace

Eigen::VectorXd SimulationResult::t() const { return columns_of(table, {0}).col(0); }
Eigen::MatrixXd SimulationResult::q() const {
  std::vector<std::size_t> c;
  for (int i = 0; i < dofs; ++i) c.push_back(q_column(i, joints, dofs, false));
  return columns_of(table, c);
}
Eigen::MatrixXd SimulationResult::qd() const {
  std::vector<std::size_t> c;
  for (int i = 0; i < dofs; ++i) c.push_back(q_column(i, joints, dofs, true));
  return columns_of(table, c);
}
Eigen::MatrixXd SimulationResult::u() const {
  std::vector<std::size_t> c;
  for (int j = 0; j < joints; ++j) c.push_back(static_cast<std::size_t>(1 + 2 * dofs + j));
  return columns_of(table, c);
}
Eigen::MatrixXd SimulationResult::contact_forces() const {
  std::vector<std::size_t> c;
  const std::size_t first = table.names.size() - 2 * contact_surfaces;  // lambda1 (lambda1…, then gap1…, end the table)
  for (std::size_t k = 0; k < contact_surfaces; ++k) c.push_back(first + k);
  return columns_of(table, c);
}
Eigen::MatrixXd SimulationResult::sensors() const {
  std::vector<std::size_t> c;
  for (std::size_t k = 0; k < sensor_channels; ++k) c.push_back(static_cast<std::size_t>(1 + 2 * dofs + joints + 2) + k);
  return columns_of(table, c);
}

SimulationResult simulate(const Plant& plant, const SimulationSetup& s, Controller* controller) {
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  const SimulationOptions& opt = s.options;
  if (!(opt.duration > 0.0) || !(opt.output_rate > 0.0) || !(opt.rtol > 0.0) || !(opt.atol > 0.0))
    throw InputError("simulate: duration, output_rate, rtol and atol must be > 0");
  if (s.contact.active()) return detail::simulate_contact(plant, s, controller);

  // ---- the drive chains (their states after q, q̇), then the initial state ---------------------------
  const DriveChain drive(plant);
  Integration in;
  in.n = n;
  in.nq = nq;
  in.drive = &drive;
  in.nx = drive.states();
  if (drive.delay() > 0.0 && controller)
    throw InputError("joints[0].actuator.delay: a delay acts on the open-loop input only; remove the controller or the delay");
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(in.nx);
  const auto th = sized(s.initial.theta, n, "initial.theta"), thd = sized(s.initial.theta_dot, n, "initial.theta_dot");
  const auto de = sized(s.initial.delta, ne, "initial.delta"), ded = sized(s.initial.delta_dot, ne, "initial.delta_dot");
  for (int j = 0; j < n; ++j) x0(j) = th[j], x0(nq + j) = thd[j];
  for (int k = 0; k < ne; ++k) x0(n + k) = de[k], x0(nq + n + k) = ded[k];
  drive.initial_state(x0);  // the gearbox springs relaxed, the motors turning with the hubs

  // ---- input, sensors, controller -----------------------------------------------------------------
  const InputSignal input(s.input, n);
  const EncoderCalibration calibration(s.sensors, n);
  in.calibration = &calibration;
  in.plant = &plant;
  in.ws = plant.make_workspace();
  in.input = &input;
  in.sensors = &s.sensors;
  const std::vector<std::string> channels = sensor_columns(s.sensors);
  in.channel_value.assign(channels.size(), 0.0);
  in.qdd_left = Eigen::VectorXd::Zero(nq);
  in.encoder = Eigen::VectorXd::Zero(n);
  in.has_accelerometer = reads_acceleration(s.sensors);
  in.u = in.u_ff = in.u_hold = in.u_ctrl = in.u_plant = Eigen::VectorXd::Zero(n);
  double ctrl_rate = 0.0;
  if (controller) {
    check_controller(*controller, channels);
    in.controller = controller;
    in.reads = controller->reads();
    ctrl_rate = controller->rate();
    in.continuous = !(ctrl_rate > 0.0);
    for (const std::string& name : in.reads.sensors) {
      const std::size_t c = static_cast<std::size_t>(std::find(channels.begin(), channels.end(), name) - channels.begin());
      for (const SensorSpec& sen : s.sensors)
        if (sen.kind == SensorKind::TipAcceleration && sen.name == name) {
          if (in.continuous)
            throw InputError("controller '" + controller->name() + "': a continuous law cannot read the tip acceleration '" +
                             name + "' (it depends on the torque the law makes); sample it (rate > 0)");
          in.reads_accelerometer = true;
        }
      in.read_channel.push_back(c);
    }
    controller->reset(plant);
    size_measurement(*controller, plant, in.m);
    // measurement noise on what the controller reads
    in.sigma_angle = opt.noise_joint_angle;
    in.sigma_rate = opt.noise_joint_rate;
    in.sigma_sensor = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(in.reads.sensors.size()));
    for (const auto& [name, sigma] : opt.noise_sensors) {
      if (std::find(channels.begin(), channels.end(), name) == channels.end())
        throw InputError("simulate.measurement_noise: '" + name + "' is not a sensor channel");
      for (std::size_t i = 0; i < in.reads.sensors.size(); ++i)
        if (in.reads.sensors[i] == name) in.sigma_sensor(static_cast<Eigen::Index>(i)) = sigma;
    }
    in.noisy = (in.reads.joint_angles && in.sigma_angle > 0.0) || (in.reads.joint_rates && in.sigma_rate > 0.0) ||
               (in.sigma_sensor.array() > 0.0).any();
    if (in.noisy && in.continuous)
      throw InputError("simulate.measurement_noise: controller '" + controller->name() +
                       "' is continuous; noise is drawn per sample, so give it a rate > 0");
    in.noise_rng.seed(opt.noise_seed);
  }
  // the command's limit per joint: simulate.torque_limit on a torque-driven joint, the drive's current or voltage
  // limit on a motor's
  bool any_motor_limit = false;
  for (int j = 0; j < n; ++j)
    any_motor_limit |= drive.motor(j).active() && (drive.motor(j).command == MotorCommand::Current ? drive.motor(j).current_limit : drive.motor(j).voltage_limit) > 0.0;
  if (!opt.torque_limit.empty() || any_motor_limit) {
    const std::vector<double> lim = opt.torque_limit.empty() ? std::vector<double>(n, std::numeric_limits<double>::infinity())
                                                             : sized(opt.torque_limit, n, "simulate.torque_limit");
    in.limit = Eigen::Map<const Eigen::VectorXd>(lim.data(), n);
    if (!(in.limit.array() > 0.0).all()) throw InputError("simulate.torque_limit: every limit must be > 0 N m");
    for (int j = 0; j < n; ++j)
      if (const MotorSpec& mo = drive.motor(j); mo.active()) {
        const double m = mo.command == MotorCommand::Current ? mo.current_limit : mo.voltage_limit;
        in.limit(j) = m > 0.0 ? m : std::numeric_limits<double>::infinity();
      }
    in.demand = Eigen::VectorXd::Zero(n);
  }
  in.qdd = Eigen::VectorXd::Zero(nq);

  // ---- event grid: output times, controller samples, input breakpoints ----------------------------
  const double T = opt.duration;
  const long n_out = static_cast<long>(std::floor(T * opt.output_rate * (1.0 + 1e-12)));
  std::vector<double> ev = detail::event_grid(input, drive.delay(), controller ? ctrl_rate : 0.0, T);

  // ---- the path: exact discretisation where the plant between events is linear time-invariant under a held
  // torque, else CVODE ------------------------------------------------------------------------------------
  const std::string why_not = exact_discretisation_blocker(plant, drive, s, controller);
  if (opt.method == SimulationMethod::Exact && !why_not.empty())
    throw InputError("simulate.method: exact does not apply here: " + why_not);
  const bool exact = opt.method != SimulationMethod::Cvode && why_not.empty();
  // A breakpoint at which a held input keeps its value is no discontinuity: CVODE steps over it instead of stopping
  // and restarting there (a zoh file's repeated samples, a recording's rests). The exact path keeps every event (its
  // (Φ, Γ) are cached per interval length).
  if (!exact && input.piecewise_constant()) ev = detail::without_unchanged_breakpoints(ev, input, n, drive.delay(), controller ? ctrl_rate : 0.0);
  Eigen::MatrixXd A_lin, B_lin;
  if (exact) {
    const Linearization lin = linearize(plant, Eigen::VectorXd::Zero(nq));  // exact: the plant is linear
    drive.linear_model(lin.A, lin.B, A_lin, B_lin);
  }
  // (Φ, Γ) per interval length (a handful: the sample period, the output period and their remainders)
  std::vector<std::pair<double, std::pair<Eigen::MatrixXd, Eigen::MatrixXd>>> flows;
  Eigen::VectorXd x_next(in.nx);
  auto flow_of = [&](double h) -> const std::pair<Eigen::MatrixXd, Eigen::MatrixXd>& {
    for (const auto& f : flows)
      if (std::abs(f.first - h) <= 1e-13 * std::max(1.0, h)) return f.second;
    flows.emplace_back(h, std::pair<Eigen::MatrixXd, Eigen::MatrixXd>{});
    zoh_discretisation(A_lin, B_lin, h, flows.back().second.first, flows.back().second.second);
    return flows.back().second;
  };

  // ---- CVODE --------------------------------------------------------------------------------------
  SUNContext raw_ctx = nullptr;
  if (SUNContext_Create(nullptr, &raw_ctx) != 0) throw SolverError("SUNContext_Create failed", 0.0);
  ContextPtr ctx(raw_ctx);
  VectorPtr y(N_VNew_Serial(in.nx, ctx.get()));
  Eigen::Map<Eigen::VectorXd> x(N_VGetArrayPointer(y.get()), in.nx);
  x = x0;
  const bool bdf = opt.integrator == Integrator::CvodeBdf;
  CvodePtr mem(CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx.get()));
  if (!mem) throw SolverError("CVodeCreate failed", 0.0);
  CVodeSetErrHandlerFn(mem.get(), error_handler, &in);
  check(CVodeInit(mem.get(), rhs, 0.0, y.get()), "CVodeInit", in, 0.0);
  check(CVodeSetUserData(mem.get(), &in), "CVodeSetUserData", in, 0.0);
  check(CVodeSStolerances(mem.get(), opt.rtol, opt.atol), "CVodeSStolerances", in, 0.0);
  check(CVodeSetMaxNumSteps(mem.get(), opt.max_steps), "CVodeSetMaxNumSteps", in, 0.0);
  if (opt.max_step > 0.0) check(CVodeSetMaxStep(mem.get(), opt.max_step), "CVodeSetMaxStep", in, 0.0);
  MatrixPtr A;
  LinSolPtr LS;
  NonlinSolPtr NLS;
  if (bdf) {
    A.reset(SUNDenseMatrix(in.nx, in.nx, ctx.get()));
    LS.reset(SUNLinSol_Dense(y.get(), A.get(), ctx.get()));
    check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver", in, 0.0);
  } else {
    NLS.reset(SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get()));
    check(CVodeSetNonlinearSolver(mem.get(), NLS.get()), "CVodeSetNonlinearSolver", in, 0.0);
  }

  // ---- output table -------------------------------------------------------------------------------
  SimulationResult result;
  CsvTable& table = result.table;
  table.names = output_columns(plant, s.sensors, s.energy);
  table.columns.assign(table.names.size(), {});
  for (auto& col : table.columns) col.reserve(static_cast<std::size_t>(n_out) + 1);
  result.joints = n;
  result.dofs = nq;
  result.sensor_channels = channels.size();
  const double tip_l = plant.basis(n - 1).length();

  // Row at t: `u_left` is the torque in force just before t (for the acceleration sensor), `in.u`
  // after the sample at t has been applied.
  Eigen::VectorXd u_left(n);
  auto exact_step = [&](double h, const Eigen::VectorXd& u) {
    if (!(h > 0.0)) return;
    const auto& f = flow_of(h);
    x_next.noalias() = f.first * x;
    x_next.noalias() += f.second * u;
    x = x_next;
    ++result.stats.steps;
  };
  auto record = [&](double t) {
    const auto q = x.head(nq), qd = x.segment(nq, nq);
    const double* xp = x.data();
    in.torque(t, xp, in.u);  // right limit (segment_mid is already the next segment's)
    if (in.limit.size()) {
      result.stats.peak_demand = std::max(result.stats.peak_demand, in.demand.cwiseAbs().maxCoeff());
      if ((in.demand.array().abs() > in.limit.array()).any()) ++result.stats.saturated_rows;
    }
    std::size_t c = 0;
    table.columns[c++].push_back(t);
    for (int j = 0; j < n; ++j) table.columns[c++].push_back(q(j));
    for (int j = 0; j < n; ++j) table.columns[c++].push_back(qd(j));
    for (int k = 0; k < ne; ++k) table.columns[c++].push_back(q(n + k));
    for (int k = 0; k < ne; ++k) table.columns[c++].push_back(qd(n + k));
    for (int j = 0; j < n; ++j) table.columns[c++].push_back(in.u(j));
    const Eigen::Vector2d tip = plant.point_position(*in.ws, n - 1, tip_l, q);
    table.columns[c++].push_back(tip.x());
    table.columns[c++].push_back(tip.y());
    in.read_sensors(xp, u_left, in.has_accelerometer);
    for (double v : in.channel_value) table.columns[c++].push_back(v);
    if (s.energy) {
      table.columns[c++].push_back(plant.kinetic_energy(*in.ws, q, qd));
      table.columns[c++].push_back(plant.potential_energy(*in.ws, q));
    }
  };
  // A controller sample at t: the held torque for the next period (the left limit `u_left` is in force).
  auto sample_controller = [&](double t) {
    in.measure(t, x.data(), &u_left);
    if (in.noisy) in.add_noise(), ++result.stats.noisy_samples;
    in.controller->update(in.m, in.u_hold);
  };

  // t = 0: nothing applied before (a continuous-time law is its own left limit).
  double t = 0.0;
  in.segment_mid = 0.5 * ev.front();
  u_left.setZero();
  if (controller) {
    if (in.continuous) {
      in.measure(0.0, x.data(), &u_left);
      controller->update(in.m, u_left);
    } else {
      sample_controller(0.0);
    }
  }
  long next_out = 0;
  auto out_time = [&](long k) { return static_cast<double>(k) / opt.output_rate; };
  record(0.0);
  ++next_out;

  auto accumulate_stats = [&]() {
    long v = 0;
    CVodeGetNumSteps(mem.get(), &v);
    result.stats.steps += v;
    CVodeGetNumRhsEvals(mem.get(), &v);
    result.stats.rhs_evaluations += v;
  };

  // From t to `tout` inside one segment: CVODE (interpolating inside the segment, no restart), or the exact
  // discretisation of the linear plant under the segment's held torque.
  auto integrate_to = [&](double tout) {
    if (exact) {
      in.torque(t, x.data(), in.u);  // constant on the segment
      exact_step(tout - t, in.u);
      t = tout;
      return;
    }
    sunrealtype tret = t;
    check(CVode(mem.get(), tout, y.get(), &tret, CV_NORMAL), "CVode", in, tret, mem.get());
    t = tret;
  };
  for (std::size_t e = 0; e < ev.size(); ++e) {
    const double t_seg_end = ev[e];
    if (!exact) check(CVodeSetStopTime(mem.get(), t_seg_end), "CVodeSetStopTime", in, t);
    while (next_out <= n_out && out_time(next_out) < t_seg_end - 1e-12 * std::max(1.0, T)) {
      const double tout = out_time(next_out);
      integrate_to(tout);
      in.torque(t, x.data(), u_left);
      record(tout);
      ++next_out;
    }
    integrate_to(t_seg_end);
    t = t_seg_end;
    in.torque(t, x.data(), u_left);  // left limit: still the old segment
    // Apply the sample at t_seg_end: controller update and the next segment's input value.
    const bool ctrl_sample = controller && ctrl_rate > 0.0 && std::abs(t * ctrl_rate - std::round(t * ctrl_rate)) < 1e-9;
    if (ctrl_sample) sample_controller(t);
    const double next_end = e + 1 < ev.size() ? ev[e + 1] : T;
    in.segment_mid = 0.5 * (t + next_end);
    if (next_out <= n_out && std::abs(out_time(next_out) - t) <= 1e-12 * std::max(1.0, T)) {
      record(out_time(next_out));
      ++next_out;
    }
    if (e + 1 < ev.size() && !exact) {
      accumulate_stats();
      check(CVodeReInit(mem.get(), t, y.get()), "CVodeReInit", in, t);
      ++result.stats.restarts;
    }
  }
  if (!exact) accumulate_stats();
  result.stats.final_time = t;
  result.stats.exact = exact;
  result.stats.exact_blocker = why_not;
  if (controller) result.controller = controller->describe();
  return result;
}

}  // namespace flexlink
