// Free and constrained motion of the tip against straight surfaces (sim/simulate.hpp, "Contact"): Rocco-Book
// (3)-(10) through TipConstraint and CoordinatePartition, on CVODE (free, partitioned) and IDA (the DAE).
#include "sim/detail/contact_simulate.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>

#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/error.hpp"
#include "flexlink/sim/input_signal.hpp"
#include "flexlink/format.hpp"
#include "sim/detail/event_grid.hpp"
#include "sim/detail/sundials.hpp"

namespace flexlink::detail {

std::vector<std::string> contact_columns(std::size_t surfaces) {
  std::vector<std::string> c{"contact"};
  for (std::size_t k = 1; k <= surfaces; ++k) c.push_back("lambda" + std::to_string(k));
  for (std::size_t k = 1; k <= surfaces; ++k) c.push_back("gap" + std::to_string(k));
  return c;
}

namespace {

enum class Mode { Free, Partitioned, Dae };

constexpr double kBounceSpeed = 1e-4;  // [m/s] a restitution impact slower than this is plastic (no Zeno chatter)
// [m/s] a make this slow whose multiplier would pull at once is a graze, not an impact: right after a break the
// gap starts within rounding of 0 with a normal speed of ~1e-11 m/s and may dip below 0 before it opens
constexpr double kGrazeSpeed = 1e-7;

// The run's state and everything the right-hand sides need.
struct ContactRun {
  const MultilinkPlant* plant = nullptr;
  std::unique_ptr<PlantWorkspace> ws;  // this run's own
  const SimulationSetup* setup = nullptr;
  const InputSignal* input = nullptr;
  Controller* controller = nullptr;
  bool continuous = false;
  int n = 0, nq = 0, ns = 0;
  std::vector<Surface> surf;  // normals unit
  std::vector<int> dependent_of;  // per surface, 0-based joint or −1 (best conditioned)
  std::vector<char> on;           // per surface: the tip is on it
  std::vector<char> bilateral;    // per surface: it never lets go
  std::vector<int> active;        // the surfaces on, in index order
  std::unique_ptr<TipConstraint> con;
  std::unique_ptr<CoordinatePartition> part;
  Mode constrained_mode = Mode::Partitioned;

  Eigen::VectorXd q, qd, qdd, lam;  // the full state, its accelerations and the active multipliers
  Eigen::VectorXd qwork, qdwork, z, zd, zdd;
  Eigen::VectorXd u, u_ff, u_hold, u_ctrl, limit, demand;
  double segment_mid = 0.0;
  Measurement m;
  ControllerReads reads;
  std::vector<std::size_t> read_channel;
  std::vector<double> channel_value;
  Eigen::VectorXd encoder;
  const EncoderCalibration* calibration = nullptr;
  // DAE workspace
  Eigen::MatrixXd H, A;
  Eigen::VectorXd phi, qdd_free;
  std::string last_error;
  std::exception_ptr failure;

  Mode mode() const { return active.empty() ? Mode::Free : constrained_mode; }

  double gap(int k, const Eigen::Vector2d& tip) const { return surf[k].normal.dot(tip - surf[k].point); }

  // The channels at (q, q̇) with accelerations `a` (for a tip accelerometer).
  void read_channels(const VecRef& qq, const VecRef& qqd, const VecRef& a) {
    for (int j = 0; j < n; ++j) encoder(j) = plant->joint_angle(j, qq);
    read_sensors(*plant, *ws, setup->sensors, qq, qqd, encoder, a, channel_value.data());
  }
  void measure(double t, const VecRef& qq, const VecRef& qqd) {
    m.t = t;
    for (int j = 0; j < n; ++j) {
      m.joint_angle(j) = calibration->angle(j, plant->joint_angle(j, qq));
      m.joint_rate(j) = calibration->rate(j, plant->joint_rate(j, qq, qqd));
    }
    if (reads.full_state) m.q = qq, m.qd = qqd;
    if (reads.contact_forces) {  // the multipliers of the last accelerations() (the torque in force before t)
      m.contact_force.setZero();
      for (std::size_t a = 0; a < active.size(); ++a) m.contact_force(active[a]) = lam(static_cast<Eigen::Index>(a));
    }
    if (!read_channel.empty()) {
      read_channels(qq, qqd, qdd);
      for (std::size_t i = 0; i < read_channel.size(); ++i) m.sensors(static_cast<Eigen::Index>(i)) = channel_value[read_channel[i]];
    }
  }
  // Commanded joint torque at t and state (q, q̇): input + controller, through the limit.
  void torque(double t, const VecRef& qq, const VecRef& qqd, Eigen::VectorXd& out) {
    input->evaluate(input->piecewise_constant() ? segment_mid : t, u_ff);
    out = u_ff;
    if (controller) {
      if (continuous) {
        measure(t, qq, qqd);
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

  // The partition for the surfaces on (nullptr when free); InputError from its construction at q.
  void set_active() {
    active.clear();
    for (int k = 0; k < ns; ++k)
      if (on[k]) active.push_back(k);
    part.reset();
    con.reset();
    if (active.empty()) return;
    std::vector<Surface> s;
    for (int k : active) s.push_back(surf[k]);
    con = std::make_unique<TipConstraint>(*plant, s);
    std::vector<int> dep;  // the surfaces' own dependent joints, or all best-conditioned when one is not given
    bool automatic = false;
    for (int k : active) {
      if (dependent_of[k] < 0) automatic = true;
      dep.push_back(dependent_of[k]);
    }
    if (automatic) dep = CoordinatePartition::choose_dependent(*con, q);
    part = std::make_unique<CoordinatePartition>(*con, dep);
    lam = phi = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(active.size()));
    A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(active.size()), nq);
    z = zd = zdd = Eigen::VectorXd::Zero(part->independent());
  }

  // Puts (q, q̇) on the active constraints: q_r1 by Newton, q̇ = T ż (the independent rates kept).
  void project() {
    if (!part) return;
    part->reduce(q, z);
    part->solve_positions(z, q);
    part->reduce(qd, zd);
    part->velocities(q, zd, qd);
  }

  // q̈ (and λ when constrained) at (q, q̇) under the torque `uu`.
  void accelerations(const Eigen::VectorXd& uu) {
    if (!part) {
      plant->forward_dynamics(*ws, q, qd, uu, qdd);
      return;
    }
    part->accelerations(q, qd, uu, zdd, qdd, lam);
  }
};

// ---- right-hand sides -----------------------------------------------------------------------------------------
int free_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto& r = *static_cast<ContactRun*>(data);
  Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), 2 * r.nq);
  Eigen::Map<Eigen::VectorXd> xd(N_VGetArrayPointer(ydot), 2 * r.nq);
  try {
    r.torque(t, x.head(r.nq), x.tail(r.nq), r.u);
    r.plant->forward_dynamics(*r.ws, x.head(r.nq), x.tail(r.nq), r.u, r.qdd);
  } catch (...) {
    r.failure = std::current_exception();
    return -1;
  }
  xd.head(r.nq) = x.tail(r.nq);
  xd.tail(r.nq) = r.qdd;
  return xd.allFinite() ? 0 : 1;
}

int partitioned_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto& r = *static_cast<ContactRun*>(data);
  const int nz = r.part->independent();
  Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), 2 * nz);
  Eigen::Map<Eigen::VectorXd> xd(N_VGetArrayPointer(ydot), 2 * nz);
  try {
    r.part->solve_positions(x.head(nz), r.qwork);  // q_r1 = Ω(z) (6), warm-started from the last call
    r.part->velocities(r.qwork, x.tail(nz), r.qdwork);
    r.torque(t, r.qwork, r.qdwork, r.u);
    r.part->accelerations(r.qwork, r.qdwork, r.u, r.zdd, r.qdd, r.lam);
  } catch (...) {
    r.failure = std::current_exception();
    return -1;
  }
  xd.head(nz) = x.tail(nz);
  xd.tail(nz) = r.zdd;
  return xd.allFinite() ? 0 : 1;
}

// The stabilised index-2 form (Gear-Gupta-Leimkuhler) of (4): y = (q, v, λ, μ),
//   q̇ − v + Aᵀμ = 0,   H v̇ − f(q, v, u) − Aᵀλ = 0,   Φ(q) = 0,   A(q) v = 0,
// μ = 0 on the exact solution; it keeps both Φ and its derivative on the constraint without drift.
int dae_residual(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* data) {
  auto& r = *static_cast<ContactRun*>(data);
  const int nq = r.nq, m = r.con->size();
  Eigen::Map<const Eigen::VectorXd> y(N_VGetArrayPointer(yy), 2 * nq + 2 * m), p(N_VGetArrayPointer(yp), 2 * nq + 2 * m);
  Eigen::Map<Eigen::VectorXd> res(N_VGetArrayPointer(rr), 2 * nq + 2 * m);
  const auto q = y.head(nq), v = y.segment(nq, nq), lam = y.segment(2 * nq, m), mu = y.segment(2 * nq + m, m);
  try {
    r.torque(t, q, v, r.u);
    r.plant->inertia_matrix(*r.ws, q, r.H);
    r.plant->forward_dynamics(*r.ws, q, v, r.u, r.qdd_free);
    r.con->jacobian(q, r.A);
    r.con->gap(q, r.phi);
  } catch (...) {
    r.failure = std::current_exception();
    return -1;
  }
  res.head(nq) = p.head(nq) - v;
  res.head(nq).noalias() += r.A.transpose() * mu;
  r.qwork = p.segment(nq, nq) - r.qdd_free;  // H(v̇ − q̈_free) = H v̇ − f
  res.segment(nq, nq).noalias() = r.H * r.qwork;
  res.segment(nq, nq).noalias() -= r.A.transpose() * lam;
  res.segment(2 * nq, m) = r.phi;
  res.segment(2 * nq + m, m).noalias() = r.A * v;
  return res.allFinite() ? 0 : 1;
}

// Root functions: the gaps of the surfaces off (make, crossing downwards) and the multipliers of those on (break).
int cvode_roots(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
  auto& r = *static_cast<ContactRun*>(data);
  try {
    if (r.mode() == Mode::Free) {
      Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), 2 * r.nq);
      const Eigen::Vector2d tip = r.plant->tip_position(*r.ws, x.head(r.nq));
      for (int k = 0; k < r.ns; ++k) g[k] = r.gap(k, tip);
      return 0;
    }
    // partitioned: q from z, λ from the last right-hand side is not at this y — evaluate afresh
    const int nz = r.part->independent();
    Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), 2 * nz);
    r.part->solve_positions(x.head(nz), r.qwork);
    r.part->velocities(r.qwork, x.tail(nz), r.qdwork);
    r.torque(t, r.qwork, r.qdwork, r.u);
    r.part->multipliers(r.qwork, r.qdwork, r.u, r.lam);
    const Eigen::Vector2d tip = r.plant->tip_position(*r.ws, r.qwork);
    std::size_t a = 0;
    for (int k = 0; k < r.ns; ++k) {
      g[k] = r.on[k] ? r.lam(static_cast<Eigen::Index>(a++)) : r.gap(k, tip);
      if (r.on[k] && r.bilateral[k]) g[k] = 1.0;  // no break
    }
  } catch (...) {
    r.failure = std::current_exception();
    return -1;
  }
  return 0;
}

int ida_roots(sunrealtype, N_Vector yy, N_Vector, sunrealtype* g, void* data) {
  auto& r = *static_cast<ContactRun*>(data);
  const int nq = r.nq;
  Eigen::Map<const Eigen::VectorXd> y(N_VGetArrayPointer(yy), 2 * nq + 2 * r.con->size());
  try {
    const Eigen::Vector2d tip = r.plant->tip_position(*r.ws, y.head(nq));
    std::size_t a = 0;
    for (int k = 0; k < r.ns; ++k) {
      g[k] = r.on[k] ? y(2 * nq + static_cast<Eigen::Index>(a++)) : r.gap(k, tip);
      if (r.on[k] && r.bilateral[k]) g[k] = 1.0;  // no break
    }
  } catch (...) {
    r.failure = std::current_exception();
    return -1;
  }
  return 0;
}

void error_handler(int, const char* module, const char* function, char* msg, void* data) {
  static_cast<ContactRun*>(data)->last_error = std::string(module) + " " + function + ": " + msg;
}

// One integrator for one phase (mode and active set), built from the run's consistent (q, q̇) at t.
class Phase {
 public:
  Phase(ContactRun& run, SUNContext ctx, double t) : r_(run), mode_(run.mode()) {
    const SimulationOptions& o = r_.setup->options;
    std::vector<int> dirs(static_cast<std::size_t>(r_.ns), -1);  // gaps falling through 0, multipliers too
    if (mode_ == Mode::Dae) {
      const int nq = r_.nq, m = r_.con->size(), ny = 2 * nq + 2 * m;
      y_.reset(N_VNew_Serial(ny, ctx));
      yp_.reset(N_VNew_Serial(ny, ctx));
      VectorPtr id(N_VNew_Serial(ny, ctx));
      Eigen::Map<Eigen::VectorXd> y(N_VGetArrayPointer(y_.get()), ny), p(N_VGetArrayPointer(yp_.get()), ny),
          idv(N_VGetArrayPointer(id.get()), ny);
      // consistent initial values: (q, v) on the constraint, λ of (10), μ = 0, q̇ = v, v̇ = q̈ of (9)
      r_.torque(t, r_.q, r_.qd, r_.u);
      r_.accelerations(r_.u);
      y << r_.q, r_.qd, r_.lam, Eigen::VectorXd::Zero(m);
      p << r_.qd, r_.qdd, Eigen::VectorXd::Zero(2 * m);
      idv << Eigen::VectorXd::Ones(2 * nq), Eigen::VectorXd::Zero(2 * m);
      mem_ = IDACreate(ctx);
      if (!mem_) throw SolverError("IDACreate failed", t);
      IDASetErrHandlerFn(mem_, error_handler, &r_);
      check(IDAInit(mem_, dae_residual, t, y_.get(), yp_.get()), "IDAInit", t);
      check(IDASetUserData(mem_, &r_), "IDASetUserData", t);
      // λ and μ are out of the error test, but the corrector's convergence test weighs every component: a
      // multiplier in newtons needs an absolute tolerance of its own (1e-6 N; μ, zero on the solution, likewise)
      VectorPtr atol(N_VNew_Serial(ny, ctx));
      Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(atol.get()), ny)
          << Eigen::VectorXd::Constant(2 * nq, o.atol), Eigen::VectorXd::Constant(2 * m, std::max(o.atol, 1e-6));
      check(IDASVtolerances(mem_, o.rtol, atol.get()), "IDASVtolerances", t);
      check(IDASetId(mem_, id.get()), "IDASetId", t);
      check(IDASetSuppressAlg(mem_, SUNTRUE), "IDASetSuppressAlg", t);  // λ, μ out of the error test (index 2)
      check(IDASetMaxNumSteps(mem_, o.max_steps), "IDASetMaxNumSteps", t);
      // IDA's own first step, from ‖h ẏ‖, is ~1e-16 s here, where the index-2 iteration matrix (condition ~ h⁻²) is
      // too ill-conditioned for its corrector to converge: start at 1 µs (or a tenth of an output interval)
      check(IDASetInitStep(mem_, std::min(1e-6, 0.1 / o.output_rate)), "IDASetInitStep", t);
      if (o.max_step > 0.0) check(IDASetMaxStep(mem_, o.max_step), "IDASetMaxStep", t);
      A_.reset(SUNDenseMatrix(ny, ny, ctx));
      LS_.reset(SUNLinSol_Dense(y_.get(), A_.get(), ctx));
      check(IDASetLinearSolver(mem_, LS_.get(), A_.get()), "IDASetLinearSolver", t);
      check(IDARootInit(mem_, r_.ns, ida_roots), "IDARootInit", t);
      check(IDASetRootDirection(mem_, dirs.data()), "IDASetRootDirection", t);
      return;
    }
    const bool part = mode_ == Mode::Partitioned;
    const int nx = part ? 2 * r_.part->independent() : 2 * r_.nq;
    y_.reset(N_VNew_Serial(nx, ctx));
    Eigen::Map<Eigen::VectorXd> x(N_VGetArrayPointer(y_.get()), nx);
    if (part) {
      r_.part->reduce(r_.q, r_.z);
      r_.part->reduce(r_.qd, r_.zd);
      x << r_.z, r_.zd;
      r_.qwork = r_.q;  // Newton's warm start
    } else {
      x << r_.q, r_.qd;
    }
    const bool bdf = o.integrator == Integrator::CvodeBdf;
    mem_ = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx);
    if (!mem_) throw SolverError("CVodeCreate failed", t);
    CVodeSetErrHandlerFn(mem_, error_handler, &r_);
    check(CVodeInit(mem_, part ? partitioned_rhs : free_rhs, t, y_.get()), "CVodeInit", t);
    check(CVodeSetUserData(mem_, &r_), "CVodeSetUserData", t);
    check(CVodeSStolerances(mem_, o.rtol, o.atol), "CVodeSStolerances", t);
    check(CVodeSetMaxNumSteps(mem_, o.max_steps), "CVodeSetMaxNumSteps", t);
    if (o.max_step > 0.0) check(CVodeSetMaxStep(mem_, o.max_step), "CVodeSetMaxStep", t);
    if (bdf) {
      A_.reset(SUNDenseMatrix(nx, nx, ctx));
      LS_.reset(SUNLinSol_Dense(y_.get(), A_.get(), ctx));
      check(CVodeSetLinearSolver(mem_, LS_.get(), A_.get()), "CVodeSetLinearSolver", t);
    } else {
      NLS_.reset(SUNNonlinSol_FixedPoint(y_.get(), 0, ctx));
      check(CVodeSetNonlinearSolver(mem_, NLS_.get()), "CVodeSetNonlinearSolver", t);
    }
    check(CVodeRootInit(mem_, r_.ns, cvode_roots), "CVodeRootInit", t);
    check(CVodeSetRootDirection(mem_, dirs.data()), "CVodeSetRootDirection", t);
  }

  ~Phase() {
    if (!mem_) return;
    if (mode_ == Mode::Dae) IDAFree(&mem_);
    else CVodeFree(&mem_);
  }
  Phase(const Phase&) = delete;
  Phase& operator=(const Phase&) = delete;

  //! Integrates towards `tout` (not past `stop`); returns the surface whose root stopped it, or −1.
  int advance(double tout, double stop, double& t) {
    sunrealtype tret = t;
    int flag = 0;
    if (mode_ == Mode::Dae) {
      check(IDASetStopTime(mem_, stop), "IDASetStopTime", t);
      flag = IDASolve(mem_, tout, &tret, y_.get(), yp_.get(), IDA_NORMAL);
      check(flag, "IDASolve", tret);
    } else {
      check(CVodeSetStopTime(mem_, stop), "CVodeSetStopTime", t);
      flag = CVode(mem_, tout, y_.get(), &tret, CV_NORMAL);
      check(flag, "CVode", tret);
    }
    t = tret;
    unpack();
    if (flag != CV_ROOT_RETURN && flag != IDA_ROOT_RETURN) return -1;
    std::vector<int> info(static_cast<std::size_t>(r_.ns), 0);
    if (mode_ == Mode::Dae) IDAGetRootInfo(mem_, info.data());
    else CVodeGetRootInfo(mem_, info.data());
    for (int k = 0; k < r_.ns; ++k)
      if (info[static_cast<std::size_t>(k)] != 0) return k;
    return -1;
  }

  long steps() const {
    long v = 0;
    if (mode_ == Mode::Dae) IDAGetNumSteps(mem_, &v);
    else CVodeGetNumSteps(mem_, &v);
    return v;
  }
  //! Right-hand side (CVODE) or residual (IDA) evaluations, difference-quotient Jacobians included.
  long evaluations() const {
    long v = 0;
    if (mode_ == Mode::Dae) IDAGetNumResEvals(mem_, &v);
    else CVodeGetNumRhsEvals(mem_, &v);
    long jac = 0;
    if (mode_ == Mode::Dae) IDAGetNumLinResEvals(mem_, &jac);
    else if (A_) CVodeGetNumLinRhsEvals(mem_, &jac);
    return v + jac;
  }

 private:
  ContactRun& r_;
  Mode mode_;
  VectorPtr y_, yp_;
  void* mem_ = nullptr;  // CVODE's or IDA's, freed in ~Phase() before the vectors and solvers it uses
  MatrixPtr A_;
  LinSolPtr LS_;
  NonlinSolPtr NLS_;

  void check(int flag, const char* call, double t) const {
    if (flag >= 0) return;
    if (r_.failure) std::rethrow_exception(r_.failure);
    std::string msg = std::string(call) + " failed (" +
                      (mode_ == Mode::Dae ? IDAGetReturnFlagName(flag) : CVodeGetReturnFlagName(flag)) + ")";
    if (!r_.last_error.empty()) msg += ": " + r_.last_error;
    throw SolverError(msg, t);
  }
  // The integrator's y into the run's q, q̇ (and λ).
  void unpack() {
    if (mode_ == Mode::Dae) {
      const int nq = r_.nq, m = r_.con->size();
      Eigen::Map<const Eigen::VectorXd> y(N_VGetArrayPointer(y_.get()), 2 * nq + 2 * m);
      r_.q = y.head(nq), r_.qd = y.segment(nq, nq), r_.lam = y.segment(2 * nq, m);
      return;
    }
    if (mode_ == Mode::Free) {
      Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y_.get()), 2 * r_.nq);
      r_.q = x.head(r_.nq), r_.qd = x.tail(r_.nq);
      return;
    }
    const int nz = r_.part->independent();
    Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y_.get()), 2 * nz);
    r_.part->solve_positions(x.head(nz), r_.q);
    r_.part->velocities(r_.q, x.tail(nz), r_.qd);
  }
};

}  // namespace

SimulationResult simulate_contact(const Plant& base_plant, const SimulationSetup& s, Controller* controller) {
  const auto* plant = dynamic_cast<const MultilinkPlant*>(&base_plant);
  if (!plant)
    throw InputError("contact: needs the multilink model (MultilinkPlant); a one-link arm gets it with model options "
                     "or, from a scenario, automatically");
  const SimulationOptions& opt = s.options;
  if (opt.method == SimulationMethod::Exact) throw InputError("simulate.method: exact does not apply to contact");
  if (opt.noise_joint_angle > 0.0 || opt.noise_joint_rate > 0.0 || !opt.noise_sensors.empty())
    throw InputError("simulate.measurement_noise: not modelled with contact");
  for (std::size_t j = 0; j < plant->arm().joints.size(); ++j) {
    const JointSpec& js = plant->arm().joints[j];
    if (js.actuator.active() || js.motor.active())
      throw InputError("joints[" + std::to_string(j) + "]: contact runs model torque-driven joints only (no actuator or motor)");
  }
  if (!(opt.duration > 0.0) || !(opt.output_rate > 0.0)) throw InputError("simulate: duration and output_rate must be > 0");

  ContactRun r;
  r.plant = plant;
  r.ws = plant->make_workspace();
  r.setup = &s;
  r.n = plant->joints();
  r.nq = plant->dofs();
  r.ns = static_cast<int>(s.contact.surfaces.size());
  r.constrained_mode = s.contact.method == ContactMethod::Dae ? Mode::Dae : Mode::Partitioned;
  for (int k = 0; k < r.ns; ++k) {
    const ContactSurface& cs = s.contact.surfaces[static_cast<std::size_t>(k)];
    Surface sf = cs.surface;
    const std::string who = "contact.surfaces[" + std::to_string(k) + "] '" + sf.name + "': ";
    const double len = sf.normal.norm();
    if (!(len > 0.0) || !std::isfinite(len)) throw InputError(who + "the normal must be a nonzero vector");
    sf.normal /= len;
    if (cs.dependent < 0 || cs.dependent > r.n)
      throw InputError(who + "dependent joint " + std::to_string(cs.dependent) + " out of range 1.." + std::to_string(r.n));
    r.surf.push_back(sf);
    r.dependent_of.push_back(cs.dependent - 1);
    r.bilateral.push_back(cs.bilateral ? 1 : 0);
  }
  if (!(s.contact.restitution >= 0.0) || s.contact.restitution > 1.0) throw InputError("contact.restitution must be in [0, 1]");
  if (!(s.contact.tolerance > 0.0)) throw InputError("contact.tolerance must be > 0 m");

  // ---- initial state ------------------------------------------------------------------------------------------
  auto sized = [](const std::vector<double>& v, int size, const char* what) {
    if (v.empty()) return std::vector<double>(static_cast<std::size_t>(size), 0.0);
    if (static_cast<int>(v.size()) != size)
      throw InputError(std::string(what) + ": " + std::to_string(v.size()) + " values, expected " + std::to_string(size));
    return v;
  };
  const int n = r.n, nq = r.nq, ne = nq - n;
  r.q = r.qd = r.qdd = r.qwork = r.qdwork = Eigen::VectorXd::Zero(nq);
  {
    const auto th = sized(s.initial.theta, n, "initial.theta"), thd = sized(s.initial.theta_dot, n, "initial.theta_dot");
    const auto de = sized(s.initial.delta, ne, "initial.delta"), ded = sized(s.initial.delta_dot, ne, "initial.delta_dot");
    for (int j = 0; j < n; ++j) r.q(j) = th[j], r.qd(j) = thd[j];
    for (int k = 0; k < ne; ++k) r.q(n + k) = de[k], r.qd(n + k) = ded[k];
  }
  r.on.assign(static_cast<std::size_t>(r.ns), 0);
  {
    const Eigen::Vector2d tip = plant->tip_position(*r.ws, r.q);
    for (int k = 0; k < r.ns; ++k) {
      const double g = r.gap(k, tip);
      const std::string who = "contact.surfaces[" + std::to_string(k) + "] '" + r.surf[k].name + "': ";
      if (s.contact.surfaces[static_cast<std::size_t>(k)].in_contact) {
        if (std::abs(g) > s.contact.tolerance)
          throw InputError(who + "in_contact, but the tip starts " + format_number(std::abs(g)) + " m " +
                           (g > 0.0 ? "in front of" : "behind") + " it (gap " + format_number(g) + " m, tolerance " +
                           format_number(s.contact.tolerance) + " m)");
        r.on[k] = 1;
      } else if (g < 0.0) {  // root finding sees the gap fall through 0, not a tip already past it
        throw InputError(who + "the tip starts " + format_number(-g) + " m behind it (gap " + format_number(g) +
                         " m); move it off, or say in_contact: true");
      }
    }
  }
  r.set_active();
  r.project();

  // ---- input, sensors, controller -------------------------------------------------------------------------------
  const InputSignal input(s.input, n);
  r.input = &input;
  const EncoderCalibration calibration(s.sensors, n);
  r.calibration = &calibration;
  const std::vector<std::string> channels = sensor_columns(s.sensors);
  r.channel_value.assign(channels.size(), 0.0);
  r.encoder = Eigen::VectorXd::Zero(n);
  r.u = r.u_ff = r.u_hold = r.u_ctrl = Eigen::VectorXd::Zero(n);
  r.H = Eigen::MatrixXd::Zero(nq, nq);
  r.qdd_free = Eigen::VectorXd::Zero(nq);
  double ctrl_rate = 0.0;
  if (controller) {
    check_controller(*controller, channels, true, r.ns);
    r.controller = controller;
    r.reads = controller->reads();
    ctrl_rate = controller->rate();
    r.continuous = !(ctrl_rate > 0.0);
    for (const std::string& name : r.reads.sensors) {
      for (const SensorSpec& sen : s.sensors)
        if (sen.kind == SensorKind::TipAcceleration && sen.name == name)
          throw InputError("controller '" + controller->name() + "': reading the tip acceleration '" + name +
                           "' is not modelled with contact");
      r.read_channel.push_back(static_cast<std::size_t>(std::find(channels.begin(), channels.end(), name) - channels.begin()));
    }
    if (r.continuous && r.reads.contact_forces)
      throw InputError("controller '" + controller->name() + "': a continuous law cannot read the contact force (it "
                       "depends on the torque the law makes); sample it (rate > 0)");
    controller->reset(*plant);
    size_measurement(*controller, *plant, r.m);
    r.m.contact_force = Eigen::VectorXd::Zero(r.ns);
  }
  if (!opt.torque_limit.empty()) {
    std::vector<double> lim = opt.torque_limit;
    if (lim.size() == 1) lim.assign(static_cast<std::size_t>(n), lim[0]);
    if (static_cast<int>(lim.size()) != n) throw InputError("simulate.torque_limit: " + std::to_string(lim.size()) + " values, expected " + std::to_string(n));
    r.limit = Eigen::Map<const Eigen::VectorXd>(lim.data(), n);
    if (!(r.limit.array() > 0.0).all()) throw InputError("simulate.torque_limit: every limit must be > 0 N m");
    r.demand = Eigen::VectorXd::Zero(n);
  }

  // ---- events ----------------------------------------------------------------------------------------------------
  const double T = opt.duration;
  const long n_out = static_cast<long>(std::floor(T * opt.output_rate * (1.0 + 1e-12)));
  const std::vector<double> ev = event_grid(input, 0.0, controller ? ctrl_rate : 0.0, T);

  SUNContext raw_ctx = nullptr;
  if (SUNContext_Create(nullptr, &raw_ctx) != 0) throw SolverError("SUNContext_Create failed", 0.0);
  ContextPtr ctx(raw_ctx);

  // ---- table -----------------------------------------------------------------------------------------------------
  SimulationResult result;
  CsvTable& table = result.table;
  table.names = output_columns(*plant, s.sensors, s.energy);
  for (std::string& c : contact_columns(static_cast<std::size_t>(r.ns))) table.names.push_back(std::move(c));
  table.columns.assign(table.names.size(), {});
  result.joints = n;
  result.dofs = nq;
  result.sensor_channels = channels.size();
  result.contact_surfaces = static_cast<std::size_t>(r.ns);
  Eigen::VectorXd u_left = Eigen::VectorXd::Zero(n), lam_all = Eigen::VectorXd::Zero(r.ns);
  const bool has_accelerometer = reads_acceleration(s.sensors);
  // A row at t: the state, the torque from t on and the multipliers under it; sensors with the accelerations under
  // the torque in force before t.
  auto record = [&](double t) {
    r.torque(t, r.q, r.qd, r.u);
    if (r.limit.size()) {
      result.stats.peak_demand = std::max(result.stats.peak_demand, r.demand.cwiseAbs().maxCoeff());
      if ((r.demand.array().abs() > r.limit.array()).any()) ++result.stats.saturated_rows;
    }
    const Eigen::VectorXd u_now = r.u;
    if (has_accelerometer) r.accelerations(u_left);  // q̈ under the torque before t, for the tip accelerometers only
    const Eigen::VectorXd qdd_left = r.qdd;
    lam_all.setZero();
    if (r.part) {
      r.accelerations(u_now);
      for (std::size_t a = 0; a < r.active.size(); ++a) lam_all(r.active[a]) = r.lam(static_cast<Eigen::Index>(a));
    }
    std::size_t c = 0;
    table.columns[c++].push_back(t);
    for (int j = 0; j < n; ++j) table.columns[c++].push_back(r.q(j));
    for (int j = 0; j < n; ++j) table.columns[c++].push_back(r.qd(j));
    for (int k = 0; k < ne; ++k) table.columns[c++].push_back(r.q(n + k));
    for (int k = 0; k < ne; ++k) table.columns[c++].push_back(r.qd(n + k));
    for (int j = 0; j < n; ++j) table.columns[c++].push_back(u_now(j));
    const Eigen::Vector2d tip = plant->tip_position(*r.ws, r.q);
    table.columns[c++].push_back(tip.x());
    table.columns[c++].push_back(tip.y());
    r.read_channels(r.q, r.qd, qdd_left);
    for (double v : r.channel_value) table.columns[c++].push_back(v);
    if (s.energy) {
      table.columns[c++].push_back(plant->kinetic_energy(*r.ws, r.q, r.qd));
      table.columns[c++].push_back(plant->potential_energy(*r.ws, r.q));
    }
    table.columns[c++].push_back(static_cast<double>(r.active.size()));
    for (int k = 0; k < r.ns; ++k) table.columns[c++].push_back(lam_all(k));
    for (int k = 0; k < r.ns; ++k) table.columns[c++].push_back(r.gap(k, tip));
  };
  auto sample_controller = [&](double t) {
    r.accelerations(u_left);
    r.measure(t, r.q, r.qd);
    r.controller->update(r.m, r.u_hold);
  };

  // ---- make and break ------------------------------------------------------------------------------------------
  // At a root of surface k at t: a make applies the impact law and puts the tip on (unless it bounces or the
  // multiplier would pull at once); a break takes it off.
  auto switch_contact = [&](int k, double t) {
    ContactEvent e;
    e.t = t;
    e.surface = r.surf[k].name;
    if (r.on[k]) {
      e.make = false;
      r.on[k] = 0;
      r.set_active();
      result.contact_events.push_back(e);
      return;
    }
    // impact: the normal velocity of the tip on k
    Eigen::MatrixXd J(2, nq), H(nq, nq);
    plant->point_jacobian(*r.ws, n - 1, plant->basis(n - 1).length(), r.q, J);
    const Eigen::RowVectorXd Ak = r.surf[k].normal.transpose() * J;
    const double vn = Ak.dot(r.qd);  // < 0 approaching
    e.normal_speed = -vn;
    plant->inertia_matrix(*r.ws, r.q, H);
    const Eigen::LLT<Eigen::MatrixXd> llt(H);
    const Eigen::VectorXd HiA = llt.solve(Ak.transpose());
    const double e_r = s.contact.restitution;
    if (e_r > 0.0 && -vn * e_r > kBounceSpeed) {  // Newton's law on k alone: it bounces and stays free
      r.qd -= (1.0 + e_r) * vn / Ak.dot(HiA) * HiA;
      e.stayed = false;
      result.contact_events.push_back(e);
      return;
    }
    r.on[k] = 1;
    r.set_active();
    // plastic: the impulse that zeroes the normal velocities on every surface on, q̇⁺ = q̇ − H⁻¹Aᵀ(AH⁻¹Aᵀ)⁻¹A q̇
    Eigen::MatrixXd A(r.con->size(), nq);
    r.con->jacobian(r.q, A);
    const Eigen::MatrixXd HiAt = llt.solve(A.transpose());
    r.qd -= HiAt * (A * HiAt).llt().solve(A * r.qd);
    r.project();
    r.torque(t, r.q, r.qd, r.u);
    r.accelerations(r.u);
    const auto it = std::find(r.active.begin(), r.active.end(), k);
    if (!r.bilateral[k] && r.lam(static_cast<Eigen::Index>(it - r.active.begin())) < 0.0) {  // it would pull: off at once
      r.on[k] = 0;
      r.set_active();
      e.stayed = false;
      if (-vn < kGrazeSpeed) return;  // a graze (e.g. the gap's rounding just after a break): no event
    }
    result.contact_events.push_back(e);
  };

  // ---- the loop ------------------------------------------------------------------------------------------------
  double t = 0.0;
  r.segment_mid = 0.5 * ev.front();
  if (controller) {
    if (r.continuous) {
      r.measure(0.0, r.q, r.qd);
      controller->update(r.m, u_left);
    } else {
      sample_controller(0.0);
    }
  }
  auto out_time = [&](long k) { return static_cast<double>(k) / opt.output_rate; };
  long next_out = 0;
  // A unilateral surface whose multiplier is negative under the torque now in force lets go at once (the root
  // finding only sees λ crossing zero inside a phase, not a phase that starts pulling).
  auto release = [&](double at) {
    for (bool again = true; again && r.part;) {
      again = false;
      r.torque(at, r.q, r.qd, r.u);
      r.accelerations(r.u);
      for (std::size_t a = 0; a < r.active.size(); ++a) {
        const int k = r.active[a];
        if (!r.bilateral[k] && r.lam(static_cast<Eigen::Index>(a)) < 0.0) {
          ContactEvent e;
          e.t = at;
          e.surface = r.surf[k].name;
          e.make = false;
          result.contact_events.push_back(e);
          r.on[k] = 0;
          r.set_active();
          again = true;
          break;
        }
      }
    }
  };
  release(0.0);
  record(0.0);
  ++next_out;
  auto phase = std::make_unique<Phase>(r, ctx.get(), 0.0);
  auto rebuild = [&](double at) {
    result.stats.steps += phase->steps();
    result.stats.rhs_evaluations += phase->evaluations();
    release(at);
    phase = std::make_unique<Phase>(r, ctx.get(), at);
    ++result.stats.restarts;
  };
  const double eps = 1e-12 * std::max(1.0, T);
  for (std::size_t e = 0; e < ev.size(); ++e) {
    const double t_end = ev[e];
    while (t < t_end - eps) {
      const bool to_output = next_out <= n_out && out_time(next_out) < t_end - eps;
      const double tout = to_output ? out_time(next_out) : t_end;
      const int root = phase->advance(tout, t_end, t);
      if (root >= 0 && t < tout - eps) {
        switch_contact(root, t);
        rebuild(t);
        continue;
      }
      t = tout;
      if (root >= 0) switch_contact(root, t);
      if (to_output) {
        r.torque(t, r.q, r.qd, u_left);
        record(tout);
        ++next_out;
      }
      if (root >= 0) rebuild(t);
    }
    t = t_end;
    r.torque(t, r.q, r.qd, u_left);  // left limit
    const bool ctrl_sample = controller && ctrl_rate > 0.0 && std::abs(t * ctrl_rate - std::round(t * ctrl_rate)) < 1e-9;
    if (ctrl_sample) sample_controller(t);
    const double next_end = e + 1 < ev.size() ? ev[e + 1] : T;
    r.segment_mid = 0.5 * (t + next_end);
    if (next_out <= n_out && std::abs(out_time(next_out) - t) <= eps) {
      record(out_time(next_out));
      ++next_out;
    }
    if (e + 1 < ev.size()) rebuild(t);  // the held torque jumps: a consistent restart (λ, q̈ of the new torque)
  }
  result.stats.steps += phase->steps();
  result.stats.rhs_evaluations += phase->evaluations();
  result.stats.final_time = t;
  result.stats.exact = false;
  result.stats.exact_blocker = "contact is integrated by CVODE/IDA";
  if (controller) result.controller = controller->describe();
  return result;
}

}  // namespace flexlink::detail
