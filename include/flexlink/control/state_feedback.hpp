#pragma once
/// \file state_feedback.hpp
/// Vibration damping about the final configuration by linear state feedback, seed 000 sect. 6.3.2:
/// u = u_d + F Δx, Δx = (q − q_d, q̇) (6.103) on the linearisation (6.99)-(6.102) of linearize() about the static
/// equilibrium q_d with the hub angles at θ_d, u_d = g_θ(q_d) (6.86). F is designed by LQR (control/lqr.hpp) or by
/// pole placement (control/pole_placement.hpp), or given. Two structural options of the seed: pure damping
/// (K_Pδ = 0, so an error in δ_d only shifts the equilibrium) and a decentralised gain (joint i reads only its own
/// θ_i, θ̇_i and link i's δ_i, δ̇_i), both by zeroing entries of the designed F — the closed loop is then no
/// longer the designed one, and reset() refuses it when it is unstable.
///
/// Without an observer the law reads the model's full state (a simulation has it). With one it reads named
/// sensor channels y (strain gauges, a tip accelerometer, encoders) and estimates Δx with a sampled current
/// observer on the zero-order-hold discretisation (Φ, Γ) of (A, B) at the controller's period T:
///   x̄_k = Φ x̂_{k−1} + Γ Δu_{k−1},   x̂_k = x̄_k + L (Δy_k − C x̄_k − D Δu_{k−1}),   Δu_k = F x̂_k,
/// C, D the outputs' linearisation (central differences of `output_map` about q_d, step 1e-6), L placed so that
/// eig(Φ − L C Φ) = e^{p T} for the observer poles p (by default each closed-loop pole's frequency with the decay
/// rate observer_speed × the closed loop's fastest). The first
/// estimate is the least-squares state of the first reading (x̄_0 = C⁺Δy_0, rates zero; on a moving arm a warm-up,
/// observer_warmup, keeps the feedback off while the estimate converges). The observer assumes the
/// torque it commands (plus u_d) is what reaches the joints.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "flexlink/control/controller.hpp"

namespace flexlink {

enum class FeedbackDesign { Lqr, Poles, Gain };

//! y = h(q, q̇, q̈) for the observer's channels: fills `y` (one entry per StateFeedbackDesign::outputs), evaluating the
//! plant in the workspace it is given.
using OutputMap = std::function<void(const Plant&, PlantWorkspace&, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                     const Eigen::VectorXd& qdd, Eigen::Ref<Eigen::VectorXd> y)>;

struct StateFeedbackDesign {
  std::vector<double> setpoint;  //!< θ_d, the hub angles of q_d [rad]: one per joint, one for all, or none (zeros)
  FeedbackDesign method = FeedbackDesign::Lqr;
  Eigen::VectorXd q_weight;  //!< LQR: the diagonal of Q (2 × dofs: Δq then Δq̇), ≥ 0
  Eigen::VectorXd r_weight;  //!< LQR: the diagonal of R (one per joint, or one for all), > 0
  Eigen::VectorXcd poles;    //!< Poles: the 2 × dofs closed-loop poles [1/s], closed under conjugation
  Eigen::MatrixXd gain;      //!< Gain: F itself (joints × 2 dofs)
  bool pure_damping = false;   //!< K_Pδ = 0: F's columns of the deflections δ zeroed
  bool decentralised = false;  //!< joint i's row keeps only θ_i, θ̇_i, δ_i, δ̇_i (link i's coordinates)
  double rate = 0.0;           //!< sampling rate [Hz]; 0 = continuous (full state only)
  std::vector<std::string> outputs;  //!< the observer's sensor channels; empty: full-state feedback
  OutputMap output_map;              //!< their values (required with outputs)
  Eigen::VectorXcd observer_poles;   //!< continuous-time observer poles (2 × dofs); empty: see observer_speed
  //! Without observer_poles: each observer pole has a closed-loop pole's imaginary part and the real part
  //! −speed × (the closed loop's fastest decay rate).
  double observer_speed = 3.0;
  //! [s]: for this long after t = 0 the observer runs but the feedback is off (u = u_d), so a law started on a moving
  //! arm does not act on its first, rate-less estimate (0: close the loop at once)
  double observer_warmup = 0.0;
};

class StateFeedback final : public Controller {
 public:
  //! InputError "controller 'state_feedback': …" for a bad rate, an observer without a rate or output map, or a
  //! speed ≤ 0.
  explicit StateFeedback(StateFeedbackDesign design);
  std::string name() const override { return "state_feedback"; }
  double rate() const override { return design_.rate; }
  ControllerReads reads() const override;
  //! Finds q_d, u_d, linearises, designs F (and L); InputError naming the controller for weights or gains of the
  //! wrong size, an uncontrollable pair, unobservable outputs or an unstable masked closed loop.
  void reset(const Plant& plant) override;
  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<StateFeedback>(*this); }
  std::string describe() const override;

  const Eigen::MatrixXd& gain() const { return F_; }                     //!< F of the last reset()
  const Eigen::VectorXcd& closed_loop_poles() const { return poles_; }  //!< eig(A + BF), continuous time
  const Eigen::MatrixXd& observer_gain() const { return L_; }            //!< L (empty without an observer)
  const Eigen::VectorXd& equilibrium() const { return q_d_; }            //!< q_d
  const Eigen::VectorXd& holding_torque() const { return u_d_; }         //!< u_d

 private:
  StateFeedbackDesign design_;
  Eigen::MatrixXd F_, L_, Phi_, Gamma_, C_, D_, C_pinv_;
  Eigen::VectorXcd poles_;
  Eigen::VectorXd q_d_, u_d_, y_d_, dx_, xbar_, xhat_, du_, dy_;
  bool first_sample_ = true;
  long sample_ = 0;
};

}  // namespace flexlink
