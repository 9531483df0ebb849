// Feliu's nested loop (seed 002 sect. 4, 6.3-6.4): the compensated inner motor loop and the LQ tip loop on the masses.
#include "flexlink/control/nested_loop.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "flexlink/control/lqr.hpp"
#include "flexlink/error.hpp"
#include "flexlink/modes/lumped_modes.hpp"
#include "control/detail/gains.hpp"

namespace flexlink {
namespace {
const char* kNestedWho = "controller 'nested_loop': ";
}  // namespace

NestedLoop::NestedLoop(NestedLoopGains gains) : gains_(std::move(gains)) {
  const std::string who = kNestedWho;
  const NestedLoopReference* r = gains_.reference.get();
  if (!r || r->motor.size() == 0) throw InputError(who + "needs its references (nested_loop_reference())");
  if (!(r->rate > 0.0) || !std::isfinite(r->rate)) throw InputError(who + "the inner loop's rate must be > 0 Hz");
  if (r->motor_rate.size() != r->motor.size() || r->angle.rows() != r->motor.size() || r->angle_rate.rows() != r->motor.size() ||
      r->angle_rate.cols() != r->angle.cols())
    throw InputError(who + "its reference tables have different lengths");
  if (gains_.outer_every < 1) throw InputError(who + "the outer loop's period must be at least one inner sample");
  if (!(gains_.bandwidth > 0.0) || !(gains_.damping > 0.0)) throw InputError(who + "the inner loop's bandwidth and damping must be > 0");
  if (!(gains_.coulomb >= 0.0)) throw InputError(who + "the Coulomb compensation must be >= 0 N m");
  if (!(gains_.coulomb_velocity > 0.0)) throw InputError(who + "the Coulomb compensation's velocity must be > 0 rad/s");
  if (!(gains_.r_weight > 0.0)) throw InputError(who + "the LQ input weight r must be > 0");
  if (gains_.masses.empty() && gains_.outer_loop) throw InputError(who + "needs the mass-angle channels (point_angle sensors)");
}

ControllerReads NestedLoop::reads() const {
  ControllerReads r;
  r.joint_angles = true;
  r.joint_rates = !gains_.rate_from_encoder;
  r.sensors = gains_.masses;
  return r;
}

void NestedLoop::reset(const Plant& plant) {
  const std::string who = kNestedWho;
  const Plant& model = gains_.model ? *gains_.model : plant;
  if (model.joints() != 1 || plant.joints() != 1) throw InputError(who + "is a one-link law (seed 002's arm)");
  const auto* lumped = dynamic_cast<const LumpedModes*>(&model.basis(0));
  if (!lumped) throw InputError(who + "needs a lumped-mass model (modes: {basis: lumped}): (13)-(15) are written on the masses");
  const int n = lumped->size();
  if (static_cast<int>(gains_.masses.size()) != n && (gains_.outer_loop || gains_.coupling))
    throw InputError(who + "reads " + std::to_string(gains_.masses.size()) + " mass channels for " + std::to_string(n) + " masses");
  if (gains_.reference->angle.cols() != n) throw InputError(who + "its references are for " +
                                                            std::to_string(gains_.reference->angle.cols()) + " masses, the model has " + std::to_string(n));
  const FeliuMatrices f = lumped->feliu_matrices();
  J_ = model.arm().links[0].hub.inertia;
  if (!(J_ > 0.0)) throw InputError(who + "the motor inertia (hub.inertia) must be > 0: the inner loop's gains are J ω_n², 2 J ζ ω_n");
  H_ = f.H;
  h_motor_ = f.h_motor;
  // on a current-driven motor the law's output is the current K i of (14): τ/(η N K_t)
  const MotorSpec& motor = plant.arm().joints.empty() ? MotorSpec{} : plant.arm().joints[0].motor;
  if (motor.active() && motor.command == MotorCommand::Voltage)
    throw InputError(who + "drives its motor by current (seed 002's amplifier); the arm's motor takes a voltage");
  per_ampere_ = motor.active() ? motor.joint_torque_per_ampere() : 0.0;
  // outer design on (13) with θ_m as the input: Θ̈ = M⁻¹EI (AΘ + Bθ_m)
  const double EI = lumped->flexural_rigidity();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n), B = Eigen::MatrixXd::Zero(2 * n, 1);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = EI * f.M.inverse() * f.A;
  B.bottomRows(n) = EI * f.M.inverse() * f.B;
  Eigen::VectorXd q = gains_.q_weight;
  if (q.size() == 0) {
    q = Eigen::VectorXd::Zero(2 * n);
    q.head(n).setOnes();
    q(n - 1) = 2.0;
  }
  if (q.size() != 2 * n || (q.array() < 0.0).any())
    throw InputError(who + "the LQ weights q need " + std::to_string(2 * n) + " values >= 0 (the mass angles, then their rates)");
  const Eigen::MatrixXd F = lqr(A, B, q.asDiagonal().toDenseMatrix(), Eigen::MatrixXd::Constant(1, 1, gains_.r_weight));
  lambda_ = -F.row(0);
  poles_ = Eigen::EigenSolver<Eigen::MatrixXd>(A + B * F).eigenvalues();
  x_ = xr_ = Eigen::VectorXd::Zero(2 * n);
  last_angle_ = Eigen::VectorXd::Zero(n);
  k_ = 0;
  theta_mr_ = rate_mr_ = last_motor_ = 0.0;
}

void NestedLoop::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  const NestedLoopReference& r = *gains_.reference;
  const Eigen::Index n = last_angle_.size(), row = std::min<Eigen::Index>(k_, r.motor.size() - 1);
  const double theta_m = m.joint_angle(0);
  const double rate_m = gains_.rate_from_encoder ? (k_ == 0 ? 0.0 : (theta_m - last_motor_) * r.rate) : m.joint_rate(0);
  last_motor_ = theta_m;
  if (k_ % gains_.outer_every == 0) {  // the outer loop: θ_mr = Ĝ_n P_p + Λ (x_r − x)   (38), (40)
    theta_mr_ = gains_.feedforward || !gains_.outer_loop ? r.motor(row) : 0.0;
    rate_mr_ = gains_.feedforward || !gains_.outer_loop ? r.motor_rate(row) : 0.0;
    if (gains_.outer_loop) {
      const double per_outer = r.rate / gains_.outer_every;
      for (Eigen::Index i = 0; i < n; ++i) {
        x_(i) = m.sensors(i);
        x_(n + i) = k_ == 0 ? 0.0 : (m.sensors(i) - last_angle_(i)) * per_outer;
        last_angle_(i) = m.sensors(i);
      }
      xr_.head(n) = r.angle.row(row).transpose();
      xr_.tail(n) = r.angle_rate.row(row).transpose();
      theta_mr_ += lambda_.dot(xr_ - x_);
    }
  }
  // the inner loop: PD on the motor plus the compensation of (14)-(15)
  const double w = gains_.bandwidth, z = gains_.damping;
  const double pd = J_ * (w * w * (theta_mr_ - theta_m) + 2.0 * z * w * (rate_mr_ - rate_m));
  double u = pd;
  if (gains_.coupling) u += H_.dot(m.sensors.head(n)) + h_motor_ * theta_m;  // Ĉ_t = HΘ + h_{n+1}θ_m (15)
  // Ĉ_F sgn θ̇_m, smoothed over the Coulomb velocity: a hard sign at rest would push the motor off every stop
  if (gains_.coulomb > 0.0) u += gains_.coulomb * std::tanh(rate_m / gains_.coulomb_velocity);
  tau(0) = per_ampere_ > 0.0 ? u / per_ampere_ : u;
  ++k_;
}

std::string NestedLoop::describe() const {
  std::ostringstream o;
  o.precision(4);
  o << "nested loop (seed 002: inner motor loop at " << gains_.reference->rate << " Hz, ω_n " << gains_.bandwidth << " rad/s, ζ "
    << gains_.damping << (gains_.coupling ? ", coupling compensation (15)" : "")
    << (gains_.coulomb > 0.0 ? ", Coulomb compensation " + std::to_string(gains_.coulomb) + " N m" : std::string());
  if (gains_.outer_loop) {
    o << "; outer tip loop every " << gains_.outer_every << " samples, Λ = (";
    for (Eigen::Index i = 0; i < lambda_.size(); ++i) o << (i ? ", " : "") << lambda_(i);
    o << ")" << (gains_.feedforward ? " + Wiener feedforward (38)" : ", no feedforward");
  } else {
    o << "; motor reference only";
  }
  if (gains_.model) o << ", on its own model";
  if (per_ampere_ > 0.0) o << ", output the motor current";
  o << ")";
  return o.str();
}

}  // namespace flexlink
