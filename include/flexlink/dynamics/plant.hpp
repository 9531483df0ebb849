#pragma once
/// \file plant.hpp
/// What a simulator, controller or fitting routine needs from an arm model: forward dynamics, energies
/// and the kinematics behind the sensors. Configuration q = (θ_1…θ_n, δ_11…δ_nm) as in (6.75).
///
/// Model and data apart (pinocchio's Model and Data): a Plant holds only what does not depend on q and is
/// immutable after construction; what an evaluation writes lives in a PlantWorkspace (make_workspace()).
/// Evaluation with a workspace writes only into it and does not allocate, so one Plant serves several threads
/// at once, each with a workspace of its own. The overloads without a workspace use the plant's own one: they
/// are for one thread at a time. The library's own callers (simulate(), the sensors, the controllers,
/// linearize()) always pass one.

#include <Eigen/Core>
#include <memory>

#include "flexlink/model/arm.hpp"
#include "flexlink/modes/modal_basis.hpp"

namespace flexlink {

using VecRef = Eigen::Ref<const Eigen::VectorXd>;
using VecOut = Eigen::Ref<Eigen::VectorXd>;

class Plant;

//! One thread's evaluation buffers of a Plant, sized by the plant that made it; usable only with that plant
//! (InputError otherwise). Carries nothing from one evaluation to the next that a result depends on.
class PlantWorkspace {
 public:
  virtual ~PlantWorkspace() = default;
  PlantWorkspace(const PlantWorkspace&) = delete;
  PlantWorkspace& operator=(const PlantWorkspace&) = delete;
  //! The plant that made it.
  const Plant& plant() const { return *plant_; }

 protected:
  explicit PlantWorkspace(const Plant& plant) : plant_(&plant) {}

 private:
  const Plant* plant_;
};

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
  //! A new workspace for evaluating this plant (allocates; one per thread).
  virtual std::unique_ptr<PlantWorkspace> make_workspace() const = 0;

  //! q̈ = H⁻¹(Bᵀu − c − g − [0; Dδ̇ + Kδ] − friction) for applied joint torques u (6.77).
  virtual void forward_dynamics(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const = 0;
  //! Kinetic energy T(q, q̇) (6.62).
  virtual double kinetic_energy(PlantWorkspace& ws, const VecRef& q, const VecRef& qd) const = 0;
  //! Potential energy U(q) = elastic (6.76) + gravitational (6.70)-(6.72).
  virtual double potential_energy(PlantWorkspace& ws, const VecRef& q) const = 0;

  //! H(q) (6.75), symmetric positive definite (dofs × dofs).
  virtual void inertia_matrix(PlantWorkspace& ws, const VecRef& q, Eigen::Ref<Eigen::MatrixXd> H) const = 0;
  //! g(q) = ∂U_g/∂q (6.70)-(6.72).
  virtual void gravity_vector(PlantWorkspace& ws, const VecRef& q, VecOut g) const = 0;
  //! K of (6.76) (dofs × dofs, zero on the joint rows).
  virtual const Eigen::MatrixXd& stiffness_matrix() const = 0;

  //! Hub angle of joint j relative to the previous link's tip frame (what a joint encoder reads); linear in q,
  //! needs no workspace.
  virtual double joint_angle(int joint, const VecRef& q) const = 0;
  //! Its rate (what a tachometer reads; joint friction acts on it).
  virtual double joint_rate(int joint, const VecRef& q, const VecRef& qd) const = 0;
  //! Absolute position of the point at x along link `link` (6.56).
  virtual Eigen::Vector2d point_position(PlantWorkspace& ws, int link, double x, const VecRef& q) const = 0;
  //! Curvature w''(x) of link `link` (bending strain on the +y surface is −h w'').
  virtual double curvature(PlantWorkspace& ws, int link, double x, const VecRef& q) const = 0;
  //! Absolute acceleration of the tip of `link` along the link normal at the tip (kinematic only).
  virtual double tip_normal_acceleration(PlantWorkspace& ws, int link, const VecRef& q, const VecRef& qd,
                                         const VecRef& qdd) const = 0;

  // ---- the same on the plant's own workspace (one thread at a time) ------------------------------------
  void forward_dynamics(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const {
    forward_dynamics(own_workspace(), q, qd, u, qdd);
  }
  double kinetic_energy(const VecRef& q, const VecRef& qd) const { return kinetic_energy(own_workspace(), q, qd); }
  double potential_energy(const VecRef& q) const { return potential_energy(own_workspace(), q); }
  void inertia_matrix(const VecRef& q, Eigen::Ref<Eigen::MatrixXd> H) const { inertia_matrix(own_workspace(), q, H); }
  void gravity_vector(const VecRef& q, VecOut g) const { gravity_vector(own_workspace(), q, g); }
  Eigen::Vector2d point_position(int link, double x, const VecRef& q) const { return point_position(own_workspace(), link, x, q); }
  double curvature(int link, double x, const VecRef& q) const { return curvature(own_workspace(), link, x, q); }
  double tip_normal_acceleration(int link, const VecRef& q, const VecRef& qd, const VecRef& qdd) const {
    return tip_normal_acceleration(own_workspace(), link, q, qd, qdd);
  }

 protected:
  //! The plant's own workspace, behind the overloads without one; a derived constructor sets it last
  //! (adopt_own_workspace(make_workspace())).
  PlantWorkspace& own_workspace() const { return *own_; }
  void adopt_own_workspace(std::unique_ptr<PlantWorkspace> ws) { own_ = std::move(ws); }
  //! `ws` as the workspace type T of this plant; InputError when another plant made it.
  template <class T>
  T& workspace_of(PlantWorkspace& ws) const {
    if (&ws.plant() != this) throw_foreign_workspace();
    return static_cast<T&>(ws);
  }

 private:
  [[noreturn]] void throw_foreign_workspace() const;
  std::unique_ptr<PlantWorkspace> own_;
};

//! A workspace held by a copyable object (a controller, a constraint): a copy gets a fresh workspace of the same
//! plant, since a workspace carries nothing from one evaluation to the next.
class WorkspaceHandle {
 public:
  WorkspaceHandle() = default;
  explicit WorkspaceHandle(const Plant& plant) : ws_(plant.make_workspace()) {}
  WorkspaceHandle(const WorkspaceHandle& o) : ws_(o.ws_ ? o.ws_->plant().make_workspace() : nullptr) {}
  WorkspaceHandle& operator=(const WorkspaceHandle& o) {
    if (this != &o) ws_ = o.ws_ ? o.ws_->plant().make_workspace() : nullptr;
    return *this;
  }
  WorkspaceHandle(WorkspaceHandle&&) noexcept = default;
  WorkspaceHandle& operator=(WorkspaceHandle&&) noexcept = default;
  PlantWorkspace& operator*() const { return *ws_; }

 private:
  std::unique_ptr<PlantWorkspace> ws_;
};

//! Builds the plant for an arm (validates the spec; throws InputError naming what is wrong).
std::unique_ptr<Plant> make_plant(const ArmSpec& arm);

}  // namespace flexlink
