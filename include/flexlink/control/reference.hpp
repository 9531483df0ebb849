#pragma once
/// \file reference.hpp
/// Smooth joint references for the tracking laws: θ_d(t), θ̇_d(t), θ̈_d(t) (the inversion law (6.110) needs the
/// acceleration too).

#include <Eigen/Core>
#include <functional>

namespace flexlink {

//! Writes θ_d(t), θ̇_d(t), θ̈_d(t) (one entry per joint each).
using JointReference = std::function<void(double t, Eigen::Ref<Eigen::VectorXd> theta, Eigen::Ref<Eigen::VectorXd> rate,
                                          Eigen::Ref<Eigen::VectorXd> acceleration)>;

//! The quintic rest-to-rest motion θ_d = θ₀ + (θ₁ − θ₀)(10τ³ − 15τ⁴ + 6τ⁵), τ = (t − start)/duration in [0, 1]
//! (held at θ₀ before, θ₁ after): zero rate and acceleration at both ends. InputError for a duration ≤ 0 or sizes
//! that differ.
JointReference quintic_reference(const Eigen::VectorXd& from, const Eigen::VectorXd& to, double start, double duration);

}  // namespace flexlink
