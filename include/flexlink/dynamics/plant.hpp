#pragma once
/// \file plant.hpp
/// What a simulator, controller or fitting routine needs from an arm model: forward dynamics, energies
/// and the kinematics behind the sensors. Configuration q = (θ_1…θ_n, δ_11…δ_nm) as in (6.75).
/// A Plant is immutable after construction except for internal scratch buffers: evaluation does not
/// allocate, and one Plant must not be evaluated from two threads at once (build one per thread).

#include <Eigen/Core>
#include <memory>

#include "flexlink/model/arm.hpp"
#include "flexlink/modes/modal_basis.hpp"

namespace flexlink {

using VecRef = Eigen::Ref<const Eigen::VectorXd>;
using VecOut = Eigen::Ref<Eigen::VectorXd>;

class Plant {
 public:
  virtual ~Plant() = default;
  //! Number of joints n (= links).
  virtual int joints() const = 0;
  //! Number of generalised coordinates n + Σ n_ei.
  virtual int dofs() const = 0;
  //! The arm this plant was built from, the motor rotors folded into the hubs (with_rotor_inertia()).
  virtual const ArmSpec& arm() const = 0;
  //! Shape functions of link `link` (0-based).
  virtual const ModalBasis& basis(int link) const = 0;

  //! q̈ = H⁻¹(Bᵀu − c − g − [0; Dδ̇ + Kδ] − friction) for applied joint torques u (6.77).
  virtual void forward_dynamics(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const = 0;
  //! Kinetic energy T(q, q̇) (6.62).
  virtual double kinetic_energy(const VecRef& q, const VecRef& qd) const = 0;
  //! Potential energy U(q) = elastic (6.76) + gravitational (6.70)-(6.72).
  virtual double potential_energy(const VecRef& q) const = 0;

  //! H(q) (6.75), symmetric positive definite (dofs × dofs).
  virtual void inertia_matrix(const VecRef& q, Eigen::Ref<Eigen::MatrixXd> H) const = 0;
  //! g(q) = ∂U_g/∂q (6.70)-(6.72).
  virtual void gravity_vector(const VecRef& q, VecOut g) const = 0;
  //! K of (6.76) (dofs × dofs, zero on the joint rows).
  virtual const Eigen::MatrixXd& stiffness_matrix() const = 0;

  //! Hub angle of joint j relative to the previous link's tip frame (what a joint encoder reads).
  virtual double joint_angle(int joint, const VecRef& q) const = 0;
  //! Its rate (what a tachometer reads; joint friction acts on it).
  virtual double joint_rate(int joint, const VecRef& q, const VecRef& qd) const = 0;
  //! Absolute position of the point at x along link `link` (6.56).
  virtual Eigen::Vector2d point_position(int link, double x, const VecRef& q) const = 0;
  //! Curvature w''(x) of link `link` (bending strain on the +y surface is −h w'').
  virtual double curvature(int link, double x, const VecRef& q) const = 0;
  //! Absolute acceleration of the tip of `link` along the link normal at the tip (kinematic only).
  virtual double tip_normal_acceleration(int link, const VecRef& q, const VecRef& qd, const VecRef& qdd) const = 0;
};

//! Builds the plant for an arm (validates the spec; throws InputError naming what is wrong).
std::unique_ptr<Plant> make_plant(const ArmSpec& arm);

}  // namespace flexlink
