#pragma once
/// \file nested_loop.hpp
/// Feliu, Rattan & Brown's nested-loop control of a lumped-mass arm, seed 002 sect. 4 and 6.3-6.4.
///
/// Inner loop (the motor, sampled at `rate`, 3 ms in the seed): a stiff position loop made to look like transfer 1
/// (sect. 4: θ_m = θ_mr) by compensating what the motor equation (14), K i = J θ̈_m + V θ̇_m + C_t + C_F, loads it with:
///   τ = J [ω_n² (θ_mr − θ_m) + 2ζω_n (θ̇_mr − θ̇_m)] + Ĉ_t + Ĉ_F tanh(θ̇_m/v̂),   Ĉ_t = H Θ + h_{n+1} θ_m   (15)
/// with Θ the measured mass angles (the camera) and H, h_{n+1} of (15)/(33) from the law's lumped model; the tip torque
/// term h_{n+2} T_n is zero (a free tip carries no torque). The seed gives no inner law — Fig. 4 and the design of its
/// reference [Rattan 1988c] are not in the text — so this PD-plus-compensation is derived from (14)-(15): "very high
/// gains" with both compensations, which is all the seed says. On an arm whose joint has a current-driven motor
/// (joints[0].motor, model/motor.hpp) the output is the current τ/(η N K_t) and the drive's current_limit (4.12 A in the
/// seed) clips it; on a torque-driven joint the output is τ (the limit is then simulate.torque_limit = K·4.12 A).
///
/// Outer loop (the tip, every `outer_every` inner samples, 6 ms in the seed): the motor reference
///   θ_mr = Ĝ_n P_p + Λ (x_r − x),   x = (θ_1 … θ_n, θ̇_1 … θ̇_n)                                   (38), (40)
/// with Ĝ_n P_p the Wiener feedforward (traj/wiener_feedforward.hpp), x_r the mass references θ_ir = G_i Ĝ_n P_p — the
/// tip's is θ_nr of (16); (39)'s T_1 = G_1/G_n applied to θ_nr, as printed garbled in the extraction (see
/// nested_loop_reference()) — and Λ the LQ gain on the mass angles with the inner loop taken as transfer 1: the
/// model ẋ = [0 I; M⁻¹EI·A 0] x + [0; M⁻¹EI·B] θ_m of (13), cost ∫ x̃ᵀ Q x̃ + r ũ² dt with Q = diag(1, …, 1, 2, 0, …)
/// (the tip weighted twice) and r = 1, which gives the seed's Λ = (0.4428, 0.5572, 0.0534, 0.1828) and poles
/// −3.79 ± 7.375j, −6.61 ± 40.506j (sect. 6.4). The mass rates are backward differences of the camera angles.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "flexlink/control/controller.hpp"

namespace flexlink {

//! The outer loop's references tabulated at the inner samples t_k = k/rate (nested_loop_reference(),
//! traj/wiener_feedforward.hpp): held at their last values after the table.
struct NestedLoopReference {
  double rate = 0.0;          //!< [Hz], the inner loop's
  Eigen::VectorXd motor;      //!< Ĝ_n P_p (38) [rad] (samples)
  Eigen::VectorXd motor_rate; //!< s Ĝ_n P_p, its regular part (the jumps of Ĝ_n P_p carry no rate) [rad/s]
  Eigen::MatrixXd angle;      //!< θ_ir = G_i Ĝ_n P_p (samples × masses, hub to tip) [rad]
  Eigen::MatrixXd angle_rate; //!< θ̇_ir [rad/s]
};

struct NestedLoopGains {
  std::shared_ptr<const NestedLoopReference> reference;  //!< required; its rate is the inner loop's
  int outer_every = 2;          //!< the outer loop's period in inner samples (6 ms / 3 ms)
  double bandwidth = 100.0;     //!< ω_n of the inner loop [rad/s]
  double damping = 0.8;         //!< ζ of the inner loop
  double coulomb = 0.0;         //!< Ĉ_F [N m] (the seed: C_F/K = 0.132 A)
  double coulomb_velocity = 0.01;  //!< v̂ of the compensation Ĉ_F tanh(θ̇_m/v̂) [rad/s]
  bool coupling = true;         //!< compensate C_t of (15)
  bool rate_from_encoder = true;  //!< θ̇_m by backward difference of the encoder (else the measured rate)
  bool outer_loop = true;       //!< false: θ_mr = the table's motor reference alone (the inner loop on its own)
  bool feedforward = true;      //!< false: θ_mr = Λ (x_r − x) only (seed Fig. 18)
  Eigen::VectorXd q_weight;     //!< diagonal of Q (2 × masses); empty: (1, …, 1, 2, 0, …, 0)
  double r_weight = 1.0;
  std::vector<std::string> masses;     //!< the sensor channels of the mass angles (point_angle), hub to tip
  std::shared_ptr<const Plant> model;  //!< the law's model (a lumped one-link arm); null: the plant it is reset on
};

class NestedLoop final : public Controller {
 public:
  explicit NestedLoop(NestedLoopGains gains);  //!< InputError "controller 'nested_loop': …"
  std::string name() const override { return "nested_loop"; }
  double rate() const override { return gains_.reference->rate; }
  ControllerReads reads() const override;
  //! Designs Λ on the model; InputError unless the model is one link with a lumped basis and one mass channel per mass.
  void reset(const Plant& plant) override;
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<NestedLoop>(*this); }
  std::string describe() const override;
  const Eigen::RowVectorXd& outer_gain() const { return lambda_; }  //!< Λ of the last reset()
  //! The outer design's closed-loop poles eig(A − BΛ) of the last reset().
  const Eigen::VectorXcd& outer_poles() const { return poles_; }
  //! (15)'s H and h_{n+1} of the last reset() [N m/rad].
  const Eigen::RowVectorXd& coupling_gain() const { return H_; }
  double coupling_motor_gain() const { return h_motor_; }

 private:
  NestedLoopGains gains_;
  double per_ampere_ = 0.0;  // η N K_t of a current-driven motor (0: the output is the joint torque)
  double J_ = 0.0, h_motor_ = 0.0, theta_mr_ = 0.0, rate_mr_ = 0.0, last_motor_ = 0.0;
  long k_ = 0;
  Eigen::RowVectorXd lambda_, H_;
  Eigen::VectorXcd poles_;
  Eigen::VectorXd x_, xr_, last_angle_;
};

}  // namespace flexlink
