#pragma once
/// \file wiener_feedforward.hpp
/// Feliu-Rattan-Brown's feedforward for the outer (tip) loop of the nested-loop design, seed 002 sect. 4.1
/// and 6.4: the motor angle θ_m is the command (an inner motor position loop of transfer 1), the tip angle
/// θ_n = G_n(s) θ_m is non-minimum phase, so the desired quasi-parabolic profile P_p cannot be inverted; it is
/// passed through the optimal realisable filter G_n Ĝ_n (16)-(18) and Ĝ_n P_p is the motor reference.
///
/// With G_n = K Π(s − a_i) Π(s − b_j)/D(s), Re a_i < 0 < Re b_j, and the all-pass B(s) = Π(b_j − s)/(s + b̄_j),
/// the cost (17) J = ‖(1 − G_n Ĝ_n)·2/s³‖² is minimised over stable Ĝ_n by G_n Ĝ_n = Q(s) B(s) with
/// Q(s) = 1 + q_1 s + q_2 s² the Taylor polynomial of degree 2 of 1/B(s) at s = 0 (derived: ‖(1/B − Q)·2/s³‖
/// splits into an anti-causal part and the causal part Q − [1/B]_{≤2}, which must vanish). For one real
/// zero b: q_1 = 2/b, q_2 = 2/b². The printed recipe for the α's of (18) ("α_0, α_1, α_2 the coefficients of
/// the terms with denominators s, s², s³" of the expansion of Π(s + b_j)/(s³ Π(s − b_j))) gives the published
/// (36) only with the association reversed: α_2 s² + α_1 s + α_0 = −Q(s) needs α_0 ↔ 1/s³, α_2 ↔ 1/s.
/// Then Ĝ_n = (−1)^{n_2} Q(s) D(s) / (K Π(s − a_i) Π(s + b̄_j)) (18), which for the two-mass arm is (38).

#include <complex>
#include <vector>

#include "flexlink/control/nested_loop.hpp"
#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/traj/frequency_inversion.hpp"
#include "flexlink/traj/torque_plan.hpp"

namespace flexlink {

//! Feliu's quasi-parabolic tip profile (sect. 4.1, Fig. 6; 6.4.1): ÿ = ±A most of the time, with every
//! change of acceleration (0 → A at the start, A → −A at the middle, −A → 0 at the end) made with a constant
//! fourth derivative ±C in two halves, so y is a fourth-order parabola there and y⁗ is bounded.
//! 0 → A takes 2√(A/C), A → −A takes 2√(2A/C); the two coasts at ±A last t_c, from the displacement
//! (InputError naming `acceleration` when the displacement is too small for A, or any value ≤ 0).
OutputTrajectory quasi_parabolic_profile(double displacement, double acceleration, double snap, double y_start = 0.0);

//! Polynomial with real coefficients, ascending powers: p(s) = Σ c_k s^k.
using RealPolynomial = std::vector<double>;

//! The design (16)-(18) for a plant G_n (motor angle → tip angle).
struct WienerDesign {
  double gain = 0.0;                              //!< K of G_n
  std::vector<std::complex<double>> stable_zeros;   //!< a_i
  std::vector<std::complex<double>> unstable_zeros; //!< b_j
  RealPolynomial poles;        //!< D(s), monic, from the poles of G_n
  RealPolynomial realisable;   //!< Q(s) = 1 + q_1 s + q_2 s²
  RealPolynomial filter_num, filter_den;              //!< G_n Ĝ_n = Q(s)Π(b_j − s) / Π(s + b̄_j)  (16), (36)
  RealPolynomial feedforward_num, feedforward_den;    //!< Ĝ_n = Q D / (κ Π(s − a_i) Π(s + b̄_j))  (18), (38)
  double feedforward_gain = 0.0;                      //!< κ = (−1)^{n_2} K (45.5 in (38))
  std::complex<double> filter(std::complex<double> s) const;
  std::complex<double> feedforward(std::complex<double> s) const;
};

//! (16)-(18) for G_n; InputError when G_n has a zero on the imaginary axis (Ĝ_n would be unbounded) or
//! no gain. `profile_order` is the power of s in the profile (3: the parabola 2/s³ of (17)).
WienerDesign wiener_design(const TransferFunction& Gn, int profile_order = 3);

//! p(s) for a real polynomial.
std::complex<double> evaluate(const RealPolynomial& p, std::complex<double> s);

//! A causal rational filter num(s)/den(s) (den's roots in the open left half-plane, num of any degree)
//! applied to a piecewise-polynomial signal that is constant before its start: the polynomial part acts
//! by derivatives, the strictly proper part is propagated exactly (matrix exponential per piece plus the
//! polynomial particular solution −Σ_j A^{−j−1} b u^{(j)}).
class RationalFilterResponse {
 public:
  RationalFilterResponse(RealPolynomial num, RealPolynomial den, OutputTrajectory input);
  //! (num/den · input)(t), the input held at its start value for t < start.
  double operator()(double t) const;
  const OutputTrajectory& input() const { return input_; }

 private:
  RealPolynomial quotient_;  // num = quotient·den + rem
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
  Eigen::RowVectorXd C_;
  double dc_ = 0.0;          // num(0)/den(0): the response to the constant before the start
  OutputTrajectory input_;
  std::vector<Eigen::VectorXd> x0_;  // state at each piece start (and the end)
  Eigen::VectorXd particular(int piece, double s) const;  // −Σ_j A^{−j−1} b u^{(j)}; piece = P: after the end
  std::vector<Eigen::MatrixXd> Ainv_pow_;
};

//! The reference of the tip θ_nr = G_n Ĝ_n P_p (16) and the motor reference θ_mr = Ĝ_n P_p for a profile.
class WienerFeedforward {
 public:
  WienerFeedforward(const WienerDesign& design, const OutputTrajectory& profile);
  double tip_reference(double t) const { return tip_(t); }
  double motor_reference(double t) const { return motor_(t); }
  double profile(double t, int k = 0) const { return tip_.input().value(t, k); }
  const WienerDesign& design() const { return design_; }

 private:
  WienerDesign design_;
  RationalFilterResponse tip_, motor_;
};

//! The motor reference as a plan for the scenario's joint PD — the inner motor position loop, "transfer 1"
//! in seed 002 when it is stiff: hub_angle = θ_mr(t) − P_p(0), no feedforward torque (the PD drives). θ_mr
//! jumps where the profile's fourth derivative does (Ĝ_n is improper); the plan lasts until θ_mr and θ_nr
//! are within 1e-9 of their end value (the profile's end plus 27.6/σ, e^{−σt} < 1e-12, σ the slowest filter pole).
class WienerMotorPlan : public TorquePlan {
 public:
  WienerMotorPlan(const WienerDesign& design, const OutputTrajectory& profile);
  double torque(double) const override { return 0.0; }
  double duration() const override { return duration_; }
  std::vector<double> breakpoints() const override;
  double hub_angle(double t) const override;
  double hub_rate(double t) const override;
  //! θ_nr(t) − P_p(0), the realisable tip reference (16) the tip follows when the motor follows θ_mr.
  double tip_reference(double t) const;
  //! P_p(t) − P_p(0), the desired (not realisable) profile.
  double profile(double t) const;
  //! The end of the profile P_p [s] (the plan lasts the filters' tail longer).
  double profile_end() const { return motor_rate_.input().end(); }
  const WienerFeedforward& feedforward() const { return ff_; }

 private:
  WienerFeedforward ff_;
  RationalFilterResponse motor_rate_;  // s Ĝ_n P_p
  double duration_ = 0.0;
};

//! The references of Feliu's nested loop (control/nested_loop.hpp), tabulated at t_k = k/rate for k·(1/rate) ≤
//! `duration`: the motor feedforward Ĝ_n P_p (38) and its rate, and each mass's θ_ir = G_i Ĝ_n P_p with
//! G_i = motor_angle_transfer() to the mass at x_i. The tip's is θ_nr = G_n Ĝ_n P_p (16). For the middle mass the
//! printed (39) reads T_1 = (−98.88 m_2 s² + 1273.3)/(s² − 1273.3), which has the wrong sign in the numerator and
//! a pole at +35.68 rad/s applied on its own; derived: T_1 = G_1/G_n = (98.88 m_2 s² + 1273.3)/(1273.3 − s²) (DC gain
//! 1), used as G_1 Ĝ_n = K_1 N_1 Q/(κ Π(s − a_i)Π(s + b̄_j)) — every G_i has the clamped poles D, which cancel.
//! The model is the feedforward's: a lumped one-link arm whose tip mass is the payload it is tuned for — Ĝ_n of
//! (37) depends on that mass m_2 alone through its numerator det(M s² − EI A) (Fig. 13), so building the model with
//! the payload is (37). InputError for another basis.
NestedLoopReference nested_loop_reference(const OneLinkPlant& model, const OutputTrajectory& profile, double rate,
                                          double duration);

}  // namespace flexlink
