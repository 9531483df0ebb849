#include "flexlink/dynamics/constraint.hpp"

#include <cmath>

#include "flexlink/error.hpp"

namespace flexlink {

TipConstraint::TipConstraint(const MultilinkPlant& plant, std::vector<Surface> surfaces)
    : plant_(&plant), surfaces_(std::move(surfaces)), ws_(plant) {
  if (surfaces_.empty()) throw InputError("contact: no surface");
  if (static_cast<int>(surfaces_.size()) > plant.joints())
    throw InputError("contact: " + std::to_string(surfaces_.size()) + " surfaces touched at once, but the arm has only " +
                     std::to_string(plant.joints()) + " joints (m <= n, Rocco-Book (3))");
  for (Surface& s : surfaces_) {
    const double len = s.normal.norm();
    if (!(len > 0.0) || !std::isfinite(len)) throw InputError("contact: surface '" + s.name + "' has a zero normal");
    s.normal /= len;
  }
  for (std::size_t a = 0; a < surfaces_.size(); ++a)
    for (std::size_t b = a + 1; b < surfaces_.size(); ++b) {
      const Eigen::Vector2d &na = surfaces_[a].normal, &nb = surfaces_[b].normal;
      if (std::abs(na.x() * nb.y() - na.y() * nb.x()) < 1e-9)
        throw InputError("contact: surfaces '" + surfaces_[a].name + "' and '" + surfaces_[b].name +
                         "' are parallel; the tip cannot touch both");
    }
  J_ = Eigen::MatrixXd::Zero(2, plant.dofs());
  zero_ = Eigen::VectorXd::Zero(plant.dofs());
}

void TipConstraint::gap(const VecRef& q, VecOut phi) const {
  const Eigen::Vector2d p = plant_->tip_position(*ws_, q);
  for (int k = 0; k < size(); ++k) phi(k) = surfaces_[k].normal.dot(p - surfaces_[k].point);  // (3)
}

void TipConstraint::jacobian(const VecRef& q, Eigen::Ref<Eigen::MatrixXd> A) const {
  const int last = plant_->joints() - 1;
  plant_->point_jacobian(*ws_, last, plant_->basis(last).length(), q, J_);
  for (int k = 0; k < size(); ++k) A.row(k).noalias() = surfaces_[k].normal.transpose() * J_;  // [A_r A_f]
}

void TipConstraint::bias(const VecRef& q, const VecRef& qd, VecOut a) const {
  const Eigen::Vector2d acc = plant_->tip_acceleration(*ws_, q, qd, zero_);  // J̇q̇
  for (int k = 0; k < size(); ++k) a(k) = surfaces_[k].normal.dot(acc);
}

}  // namespace flexlink
