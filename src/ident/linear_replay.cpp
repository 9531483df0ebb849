#include "ident/detail/linear_replay.hpp"

#include "flexlink/dynamics/discretize.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/sim/sensors.hpp"

#include <Eigen/QR>
#include <cmath>

namespace flexlink::detail {


std::unique_ptr<LinearReplay> LinearReplay::make(const Scenario& model, const Recording& rec) {
  const ArmSpec& arm = model.arm;
  if (arm.links.size() != 1 || arm.joints.size() != 1 || !rec.uniform) return nullptr;
  if (arm.geometric_stiffening || arm.inertia_approximation != InertiaApproximation::Exact) return nullptr;
  if (arm.gravity.norm() != 0.0) return nullptr;
  const ControllerSpec& pd = model.controller;
  const bool closed = pd.kind == ControllerKind::JointPd;
  if (closed && (pd.kp.empty() || pd.kd.empty())) return nullptr;
  // the PD's period an integer multiple of the sample period (a sample every m), or the sample period an integer
  // multiple of the PD's (p samples of the PD between two recording samples)
  const double per_sample = closed ? pd.rate * rec.sample_period : 1.0;
  const bool faster = per_sample >= 1.0 - 1e-9;
  const double ratio = faster ? per_sample : 1.0 / per_sample;  // ≥ 1: p, or m
  const long whole = std::isfinite(ratio) ? std::lround(ratio) : 0;
  const bool on_grid = whole >= 1 && std::abs(ratio - static_cast<double>(whole)) <= 1e-9 * ratio;
  const long p = faster ? whole : 1, m = faster ? 1 : whole;
  if (closed && (!on_grid || pd.reference || pd.gravity_compensation || model.input.kind != InputKind::None ||
                 model.trajectory.kind != TrajectoryKind::None || model.arm.joints[0].actuator.delay > 0.0))
    return nullptr;
  const JointSpec& j = arm.joints[0];
  if (j.friction.coulomb > 0.0 || j.friction.stiction > 0.0) return nullptr;
  if (j.actuator.joint_stiffness > 0.0 && !(j.actuator.motor_inertia > 0.0)) return nullptr;  // DriveChain would refuse it
  // a motor joint is replayed by simulate() (exactly where its drive is linear): this replay's PD and delay handling
  // are for a torque-driven joint
  if (j.motor.active()) return nullptr;

  std::unique_ptr<LinearReplay> r(new LinearReplay);
  r->model_ = model;
  r->closed_loop_ = closed;
  r->substeps_ = static_cast<int>(p);
  r->control_every_ = static_cast<int>(m);
  r->rec_ = std::make_shared<const Recording>(rec);
  r->plant_ = make_plant(arm);
  const Plant& P = *r->plant_;
  if (!dynamic_cast<const OneLinkPlant*>(&P)) return nullptr;  // the linear model (no gravity, friction gated above)
  r->nq_ = P.dofs();
  r->drive_ = std::make_unique<DriveChain>(P);
  if (!r->drive_->nonlinearity().empty()) return nullptr;  // dead zone, backlash
  r->nx_ = r->drive_->states();
  // ẋ = A x + B v for the command v: the plant's linear model with the drive's states
  const Linearization lin = linearize(P, Eigen::VectorXd::Zero(r->nq_));
  Eigen::MatrixXd A, B;
  r->drive_->linear_model(lin.A, lin.B, A, B);
  const double Ts = rec.sample_period;
  const double d = j.actuator.delay / Ts;
  r->delay_samples_ = static_cast<long>(std::floor(d + 1e-9));
  r->delay_fraction_ = d - static_cast<double>(r->delay_samples_);
  if (r->delay_fraction_ < 1e-9) r->delay_fraction_ = 0.0;
  if (r->delay_fraction_ > 0.0) zoh_discretisation(A, B, r->delay_fraction_ * Ts, r->phi_a_, r->gam_a_);
  zoh_discretisation(A, B, (1.0 - r->delay_fraction_) * Ts / r->substeps_, r->phi_b_, r->gam_b_);
  return r;
}

void LinearReplay::run(std::size_t first, std::size_t last, const std::vector<double>& theta0,
                       const std::vector<double>& theta_dot0, const std::vector<double>& delta0,
                       const std::vector<double>& delta_dot0, std::vector<std::vector<double>>& out,
                       std::vector<double>* delta_end, std::vector<double>* delta_dot_end) const {
  const Plant& P = *plant_;
  const auto ws = P.make_workspace();  // a replay's own: one LinearReplay may replay in several threads
  const int nq = nq_;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx_);
  x(0) = theta0.empty() ? 0.0 : theta0[0];
  x(nq) = theta_dot0.empty() ? 0.0 : theta_dot0[0];
  for (int i = 1; i < nq; ++i) {
    x(i) = delta0.size() == static_cast<std::size_t>(nq - 1) ? delta0[i - 1] : 0.0;
    x(nq + i) = delta_dot0.size() == static_cast<std::size_t>(nq - 1) ? delta_dot0[i - 1] : 0.0;
  }
  const DriveChain& drive = *drive_;
  drive.initial_state(x);  // the gearbox spring relaxed
  const std::vector<double>& u_rec = rec_->inputs[0];
  // closed loop: the PD's torques, computed sample by sample below
  std::vector<double> u_pd(closed_loop_ ? last : 0, 0.0);
  const std::vector<double>& u = closed_loop_ ? u_pd : u_rec;
  // the scenario's controller, its own copy for this run (the plant is not: one LinearReplay per thread)
  std::unique_ptr<Controller> controller;
  Measurement m;
  Eigen::VectorXd tau(1);
  if (closed_loop_) {
    controller = make_controller(model_.controller);
    controller->reset(P);
    size_measurement(*controller, P, m);
  }
  const EncoderCalibration calibration(model_.sensors, 1);
  // command applied on [t_k + a, ...) with the delay: sample k − m − 1 before t_k + f·Ts, k − m after
  auto command = [&](long k) { return k >= 0 && k < static_cast<long>(u.size()) ? u[static_cast<std::size_t>(k)] : 0.0; };
  Eigen::VectorXd qdd(nq), up(1), v(1), xn(nx_);
  const std::vector<SensorSpec>& sensors = model_.sensors;
  const bool accelerometer = reads_acceleration(sensors);
  Eigen::VectorXd encoder(1);
  std::vector<double> row(sensor_columns(sensors).size());
  // the controller's sample at time t (as simulate(): on the calibrated encoder reading): the held torque tau
  tau.setZero();
  auto sample = [&](double t) {
    m.t = t;
    m.joint_angle(0) = calibration.angle(0, drive.encoder_angle(0, x.data()));
    m.joint_rate(0) = calibration.rate(0, drive.encoder_rate(0, x.data()));
    controller->update(m, tau);
  };
  for (std::size_t k = first; k < last; ++k) {
    const long kk = static_cast<long>(k);
    const auto q = x.head(nq), qd = x.segment(nq, nq);
    // record row k (state at t_k; the acceleration with the torque in force just before t_k)
    encoder(0) = drive.encoder_angle(0, x.data());
    if (accelerometer) {  // the torque reaching the joint under the command's left limit (0 before the recording)
      v(0) = command(kk - 1 - delay_samples_);
      drive.joint_torques(x.data(), v, up);
      P.forward_dynamics(*ws, q, qd, up, qdd);
    }
    read_sensors(P, *ws, sensors, q, qd, encoder, qdd, row.data());
    std::size_t c = 0;
    for (; c < row.size(); ++c) out[c][k] = row[c];
    if (closed_loop_) {  // the controller's sample at t_k, if there is one; out: the torque held after it
      if ((k - first) % static_cast<std::size_t>(control_every_) == 0) sample(rec_->t[k]);
      out[c][k] = tau(0);
    }
    if (k + 1 == last) break;
    if (closed_loop_) {  // p sub-steps of the PD's period, its samples between them; u_pd[k]: held before t_k+1
      for (int j = 0; j < substeps_; ++j) {
        if (j > 0) sample(rec_->t[k] + j * rec_->sample_period / substeps_);
        xn.noalias() = phi_b_ * x + gam_b_ * tau;
        x = xn;
      }
      u_pd[k] = tau(0);
    } else if (delay_fraction_ > 0.0) {
      xn.noalias() = phi_a_ * x + gam_a_ * command(kk - delay_samples_ - 1);
      x.noalias() = phi_b_ * xn + gam_b_ * command(kk - delay_samples_);
    } else {
      xn.noalias() = phi_b_ * x + gam_b_ * command(kk - delay_samples_);
      x = xn;
    }
  }
  if (delta_end) delta_end->assign(x.data() + 1, x.data() + nq);
  if (delta_dot_end) delta_dot_end->assign(x.data() + nq + 1, x.data() + 2 * nq);
}

Eigen::VectorXd LinearReplay::estimate_start(std::size_t first, std::size_t last,
                                             const std::vector<std::vector<double>>& measured,
                                             const std::vector<double>& weights, const std::vector<char>& use,
                                             StartCorrector* corrector) const {
  const int nq = nq_, n = 2 * nq;
  const std::size_t channels = measured.size();
  std::vector<std::size_t> rows;
  for (std::size_t k = first; k < last; ++k)
    if (use[k]) rows.push_back(k);
  if (rows.empty()) return {};
  last = rows.back() + 1;  // the runs need to reach the last used sample only
  std::vector<std::vector<double>> y0(channels, std::vector<double>(last, 0.0));
  auto run_state = [&](const Eigen::VectorXd& x, std::vector<std::vector<double>>& out) {
    const std::vector<double> th{x(0)}, thd{x(nq)};
    const std::vector<double> d(x.data() + 1, x.data() + nq), dd(x.data() + nq + 1, x.data() + n);
    run(first, last, th, thd, d, dd, out);
  };
  // Gauss-Newton from rest, two steps, with central-difference columns: the accelerometer row has velocity
  // products (θ̇², θ̇δ̇), so the replay is quadratic, not affine, in x0 — central differences are exact for a
  // quadratic at any step, and two steps leave the products' effect on the estimate negligible
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<std::vector<double>> yp = y0, ym = y0;
  for (int iteration = 0; iteration < 2; ++iteration) {
    run_state(x, y0);
    std::vector<std::pair<std::size_t, std::size_t>> used;  // (channel, sample) with a finite measurement
    for (std::size_t c = 0; c < channels; ++c)
      for (std::size_t k : rows)
        if (std::isfinite(measured[c][k]) && std::isfinite(y0[c][k])) used.emplace_back(c, k);
    if (used.size() < static_cast<std::size_t>(2 * n)) return {};
    Eigen::MatrixXd A(used.size(), n);
    Eigen::VectorXd b(used.size());
    for (std::size_t r = 0; r < used.size(); ++r) {
      const auto [c, k] = used[r];
      b(static_cast<Eigen::Index>(r)) = std::sqrt(weights[c]) * (measured[c][k] - y0[c][k]);
    }
    for (int j = 0; j < n; ++j) {
      const double h = 1e-4;
      run_state(x + h * Eigen::VectorXd::Unit(n, j), yp);
      run_state(x - h * Eigen::VectorXd::Unit(n, j), ym);
      for (std::size_t r = 0; r < used.size(); ++r) {
        const auto [c, k] = used[r];
        A(static_cast<Eigen::Index>(r), j) = std::sqrt(weights[c]) * (yp[c][k] - ym[c][k]) / (2.0 * h);
      }
    }
    // column-scaled (a unit δ̇ moves the accelerometer 1e8 times more than a unit θ moves the encoder) and
    // solved by an orthogonal decomposition, not the normal equations: the rigid rate and the slow modes'
    // rates are nearly collinear over a segment, and squaring that condition number loses the state
    const Eigen::VectorXd scale = A.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
    const Eigen::MatrixXd As = A * scale.asDiagonal();
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> qr(As);
    qr.setThreshold(1e-12);
    x += scale.asDiagonal() * qr.solve(b);
    if (corrector && iteration == 1) {
      corrector->rows = used;
      corrector->sqrt_weight.clear();
      for (const auto& [c, k] : used) corrector->sqrt_weight.push_back(std::sqrt(weights[c]));
      corrector->step = scale.asDiagonal() * qr.pseudoInverse();
      corrector->window_end = used.empty() ? first : 0;
      for (const auto& ck : used) corrector->window_end = std::max(corrector->window_end, ck.second + 1);
    }
  }
  return x;
}

}  // namespace flexlink::detail
