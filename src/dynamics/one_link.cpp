#include "flexlink/dynamics/one_link.hpp"

#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/modes/make_basis.hpp"

namespace flexlink {

OneLinkPlant::OneLinkPlant(const ArmSpec& spec) : arm_(with_rotor_inertia(spec)) {
  const ArmSpec& arm = arm_;  // the motor rotors in the hub inertia
  if (arm.links.size() != 1) throw InputError("OneLinkPlant: needs exactly one link");
  const LinkSpec& link = arm.links[0];
  basis_ = make_basis(link, tip_load(arm, 0));
  const int n = basis_->size();
  if (!link.modes.damping_ratio.empty() && static_cast<int>(link.modes.damping_ratio.size()) != n)
    throw InputError("links[0].modes.damping_ratio: " + std::to_string(link.modes.damping_ratio.size()) +
                     " values for " + std::to_string(n) + " modes");
  mi_ = modal_integrals(*basis_, link);
  s0_ = mi_.phi_base_slope;
  const double l = link.length, J0 = link.hub.inertia, Mp = arm.payload.mass, Jp = arm.payload.inertia;
  lin_.J = J0 + mi_.I_o + Mp * l * l + Jp;
  lin_.M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  lin_.M(0, 0) = lin_.J;
  const Eigen::VectorXd h = J0 * s0_ + mi_.nu + Mp * l * mi_.phi_tip + Jp * mi_.phi_tip_slope;
  lin_.M.block(0, 1, 1, n) = h.transpose();
  lin_.M.block(1, 0, n, 1) = h;
  lin_.M.block(1, 1, n, n) = J0 * s0_ * s0_.transpose() + mi_.rho + Mp * mi_.phi_tip * mi_.phi_tip.transpose() +
                             Jp * mi_.phi_tip_slope * mi_.phi_tip_slope.transpose();
  lin_.K = Eigen::MatrixXd::Zero(n + 1, n + 1);
  lin_.K.block(1, 1, n, n) = mi_.k;
  lin_.B = Eigen::VectorXd::Zero(n + 1);
  lin_.B(0) = 1.0;
  lin_.B.tail(n) = s0_;
  const double b = arm.joints.empty() ? 0.0 : arm.joints[0].friction.viscous;
  lin_.D = b * lin_.B * lin_.B.transpose();  // −b θ̇_hub acts through B
  for (int j = 0; j < n; ++j) {
    const double zeta = link.modes.damping_ratio.empty() ? 0.0 : link.modes.damping_ratio[j];
    lin_.D(1 + j, 1 + j) += 2.0 * zeta * basis_->omega(j);  // unit-mass modes of the basis's own problem
  }
  llt_.compute(lin_.M);
  if (llt_.info() != Eigen::Success || !(lin_.M.diagonal().minCoeff() > 0.0))
    throw InputError("one-link model: the inertia matrix is not positive definite (no mass or inertia to move?)");
  first_moment_ = mi_.m * mi_.r + Mp * l;
  gravity_modal_ = mi_.mu + Mp * mi_.phi_tip;
  tip_phi_.resize(n, 4);
  basis_->evaluate(basis_->length(), tip_phi_);
  adopt_own_workspace(make_workspace());
}

std::unique_ptr<PlantWorkspace> OneLinkPlant::make_workspace() const {
  auto w = std::unique_ptr<Workspace>(new Workspace(*this));
  w->rhs.resize(dofs());
  w->phi.resize(basis_->size(), 4);
  return w;
}

double OneLinkPlant::coulomb_torque(double hub_rate) const {
  if (arm_.joints.empty()) return 0.0;
  const JointFrictionSpec& f = arm_.joints[0].friction;
  return nonlinear_friction_torque(f, hub_rate);
}

void OneLinkPlant::gravity_vector(PlantWorkspace&, const VecRef& q, VecOut g) const {
  // U_g = −g_0ᵀ R(θ) (A, Bδ)ᵀ with A = ∫ρx + M_p ℓ and Bδ = Σ (μ_j + M_p φ_j(ℓ)) δ_j.
  const double gx = arm_.gravity.x(), gy = arm_.gravity.y();
  const double c = std::cos(q(0)), s = std::sin(q(0));
  const double bd = gravity_modal_.dot(q.tail(q.size() - 1));
  g(0) = -(gx * (-first_moment_ * s - bd * c) + gy * (first_moment_ * c - bd * s));
  g.tail(g.size() - 1) = -(-gx * s + gy * c) * gravity_modal_;
}

void OneLinkPlant::forward_dynamics(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const {
  Eigen::VectorXd& rhs = workspace_of<Workspace>(ws).rhs;
  gravity_vector(ws, q, rhs);
  rhs = -rhs;
  rhs += (u(0) + coulomb_torque(joint_rate(0, q, qd))) * lin_.B;
  rhs.noalias() -= lin_.D * qd;
  rhs.noalias() -= lin_.K * q;
  qdd = rhs;
  llt_.solveInPlace(qdd);
}

double OneLinkPlant::kinetic_energy(PlantWorkspace&, const VecRef&, const VecRef& qd) const { return 0.5 * qd.dot(lin_.M * qd); }

double OneLinkPlant::potential_energy(PlantWorkspace&, const VecRef& q) const {
  const double gx = arm_.gravity.x(), gy = arm_.gravity.y();
  const double c = std::cos(q(0)), s = std::sin(q(0));
  const double bd = gravity_modal_.dot(q.tail(q.size() - 1));
  const double ug = -(gx * (first_moment_ * c - bd * s) + gy * (first_moment_ * s + bd * c));
  return 0.5 * q.dot(lin_.K * q) + ug;
}

const Eigen::MatrixXd& OneLinkPlant::shapes_at(Workspace& w, double x) const {
  if (x == basis_->length()) return tip_phi_;
  if (!(x == w.phi_x)) basis_->evaluate(x, w.phi), w.phi_x = x;
  return w.phi;
}

Eigen::Vector2d OneLinkPlant::point_position(PlantWorkspace& ws, int, double x, const VecRef& q) const {
  const double w = shapes_at(workspace_of<Workspace>(ws), x).col(0).dot(q.tail(q.size() - 1));
  const double c = std::cos(q(0)), s = std::sin(q(0));
  return {x * c - w * s, x * s + w * c};  // (6.1)
}

double OneLinkPlant::curvature(PlantWorkspace& ws, int, double x, const VecRef& q) const {
  return shapes_at(workspace_of<Workspace>(ws), x).col(2).dot(q.tail(q.size() - 1));
}

double OneLinkPlant::tip_normal_acceleration(PlantWorkspace&, int, const VecRef& q, const VecRef& qd, const VecRef& qdd) const {
  // p = R(θ)(ℓ, w)ᵀ ⇒ in the link frame p̈ = (−θ̈w − θ̇²ℓ − 2θ̇ẇ, θ̈ℓ − θ̇²w + ẅ); the tip normal is
  // (−w', 1)/√(1 + w'²) in that frame (w' the tip slope).
  const double l = basis_->length();
  const Eigen::MatrixXd& phi = tip_phi_;
  const int n = basis_->size();
  const double w = phi.col(0).dot(q.tail(n)), wd = phi.col(0).dot(qd.tail(n)), wdd = phi.col(0).dot(qdd.tail(n));
  const double slope = phi.col(1).dot(q.tail(n));
  const double th_d = qd(0), th_dd = qdd(0);
  const double ax = -th_dd * w - th_d * th_d * l - 2.0 * th_d * wd;
  const double ay = th_dd * l - th_d * th_d * w + wdd;
  return (-slope * ax + ay) / std::sqrt(1.0 + slope * slope);
}

}  // namespace flexlink
