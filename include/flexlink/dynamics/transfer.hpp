#pragma once
/// \file transfer.hpp
/// Transfer functions of a single link from the joint torque to an output: the hub angle, the tip
/// angle y = θ + φ(ℓ)ᵀδ/ℓ (6.136) or the angle θ + w(x)/x of the point at x, seen from the joint.
/// Finite-dimensional: from the state space of the one-link model, poles = eig(A) and zeros = the finite
/// generalised eigenvalues of the Rosenbrock pencil ([A b; c 0], [I 0; 0 0]) (QZ, no polynomial roots).
/// Distributed: the exact Euler-Bernoulli response (6.35)-(6.39), generalised to the tip payload, by solving
/// the forced boundary-value problem at s = jω.

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "flexlink/dynamics/linear_system.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/modes/beam_modes.hpp"

namespace flexlink {

//! G(s) = gain · Π(s − z_i) / Π(s − p_i).
struct TransferFunction {
  std::vector<std::complex<double>> poles;
  std::vector<std::complex<double>> zeros;
  double gain = 0.0;  //!< first non-zero Markov parameter c A^{r−1} b (r = relative degree)
  std::complex<double> operator()(std::complex<double> s) const;
};

//! Poles, zeros and gain of a SISO system. Zeros whose pencil eigenvalue is infinite (|β| ≤ tol·|α|) or
//! larger than `max_zero` are dropped.
TransferFunction transfer_function(const LinearSystem& sys, double max_zero = 1e8);

//! What a transfer function measures, seen from the joint.
struct TransferOutput {
  enum class Kind { Hub, Tip, Point } kind = Kind::Hub;
  double x = 0.0;  //!< point position [m] for Kind::Point, in (0, ℓ]
};

//! Parses "hub", "tip" or "point:X" (InputError otherwise, or when X is not in (0, ℓ]).
TransferOutput parse_transfer_output(const std::string& text, double length);

//! Torque-to-output state space of a one-link plant, x = (q, q̇) (6.48)-(6.50) in the plant's
//! coordinates (gravity and Coulomb friction left out: they are not linear).
LinearSystem torque_system(const OneLinkPlant& plant, const TransferOutput& output);

//! Motor-angle-to-output transfer of a link whose base angle θ_m is imposed (Feliu sect. 3: θ_i/θ_m):
//! M_δδ δ̈ + D δ̇ + K δ = −M_δθ θ̈_m, output θ_m + φ(x)ᵀδ/x. Poles are the clamped frequencies.
TransferFunction motor_angle_transfer(const OneLinkPlant& plant, double x);

//! Exact (distributed) torque-to-output response of an undamped uniform link at s = jω, ω > 0:
//! hub Θ/U or tip Y(ℓ)/(ℓ U). For no payload the hub response equals (6.39) with W_2 of (6.38) halved
//! (the printed (6.38) carries a factor 2 too many: with it the poles of (6.39) are not the roots of (6.33)).
double distributed_response(const BeamParameters& p, const TransferOutput& output, double omega);

}  // namespace flexlink
