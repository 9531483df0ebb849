#include "flexlink/dynamics/linearize.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <string>

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

const MultilinkPlant* as_multilink(const Plant& p) { return dynamic_cast<const MultilinkPlant*>(&p); }
const OneLinkPlant* as_one_link(const Plant& p) { return dynamic_cast<const OneLinkPlant*>(&p); }

void check_supported(const Plant& p, const char* what) {
  if (!as_multilink(p) && !as_one_link(p))
    throw InputError(std::string(what) + ": needs a MultilinkPlant or a OneLinkPlant");
}

void check_size(const Plant& p, const Eigen::VectorXd& q, const char* what) {
  if (q.size() != p.dofs())
    throw InputError(std::string(what) + ": q has " + std::to_string(q.size()) + " entries, the plant " +
                     std::to_string(p.dofs()) + " coordinates");
}

//! Bᵀ of either plant.
Eigen::MatrixXd input_map(const Plant& p) {
  if (const MultilinkPlant* m = as_multilink(p)) return m->input_matrix();
  return as_one_link(p)->linear_model().B;
}

//! D of either plant (modal damping, joint viscous friction through Bᵀ).
Eigen::MatrixXd damping(const Plant& p) {
  if (const MultilinkPlant* m = as_multilink(p)) return m->damping_matrix();
  return as_one_link(p)->linear_model().D;
}

// The configuration forces beyond Kq: g(q) and, with geometric stiffening, the exact curvature's ∂U_4/∂q — what
// the static equilibrium balances and whose Jacobian (with K) is the stiffness of (6.99).
void potential_force(const Plant& p, const Eigen::VectorXd& q, Eigen::VectorXd& g) {
  const auto ws = p.make_workspace();  // (a workspace of its own, like every function here: they run in threads)
  p.gravity_vector(*ws, q, g);
  if (const MultilinkPlant* m = as_multilink(p); m && m->geometric_stiffening()) {
    Eigen::VectorXd f(q.size());
    m->nonlinear_elastic_force(*ws, q, f);
    g += f;
  }
}

}  // namespace

Eigen::MatrixXd gravity_jacobian(const Plant& plant, const Eigen::VectorXd& q) {
  check_supported(plant, "gravity_jacobian");
  check_size(plant, q, "gravity_jacobian");
  const int nq = plant.dofs();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(nq, nq);
  if (const MultilinkPlant* m = as_multilink(plant)) {
    m->gravity_jacobian(*m->make_workspace(), q, G);
    return G;
  }
  // One-link model (one_link.hpp): U_g = −g_0ᵀR(θ)(F, Γᵀδ)ᵀ with F = ∫ρx + M_pℓ and Γ = μ + M_pφ(ℓ), so
  // ∂²U_g/∂θ² = g_0ᵀR(θ)(F, Γᵀδ)ᵀ, ∂²U_g/∂θ∂δ = g_0ᵀR(θ)e_x Γ, ∂²U_g/∂δ² = 0.
  const OneLinkPlant& p = *as_one_link(plant);
  const ModalIntegrals& mi = p.integrals();
  const ArmSpec& arm = p.arm();
  const double F = mi.m * mi.r + arm.payload.mass * arm.links[0].length;
  const Eigen::VectorXd Gam = mi.mu + arm.payload.mass * mi.phi_tip;
  const double c = std::cos(q(0)), s = std::sin(q(0));
  const double gx = arm.gravity.x() * c + arm.gravity.y() * s, gy = -arm.gravity.x() * s + arm.gravity.y() * c;
  G(0, 0) = gx * F + gy * Gam.dot(q.tail(nq - 1));
  G.block(0, 1, 1, nq - 1) = gx * Gam.transpose();
  G.block(1, 0, nq - 1, 1) = gx * Gam;
  return G;
}

namespace {

// ∂/∂q of potential_force(): ∂g/∂q and ∂²U_4/∂q².
Eigen::MatrixXd potential_jacobian(const Plant& p, const Eigen::VectorXd& q) {
  Eigen::MatrixXd G = gravity_jacobian(p, q);
  if (const MultilinkPlant* m = as_multilink(p); m && m->geometric_stiffening()) {
    Eigen::MatrixXd k(q.size(), q.size());
    m->nonlinear_elastic_jacobian(q, k);
    G += k;
  }
  return G;
}

// The one equilibrium solver. The flexible equations after the joint torque u = g_θ is eliminated (the θ rows
// of Bᵀ are the identity), F(q) = P(g(q) + K q) = 0 with P = [−B_δ  I], over the configurations
// q = q0 + T δ (T: how the held quantities fix θ as δ moves), by Newton's method on ∂F/∂δ = P(∂g/∂q + K) T.
Eigen::VectorXd flexible_equilibrium(const Plant& plant, Eigen::VectorXd q0, const Eigen::MatrixXd& T) {
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  Eigen::VectorXd q = q0, g(nq), delta = Eigen::VectorXd::Zero(ne);
  if (ne == 0) return q;
  const Eigen::MatrixXd Bt = input_map(plant);
  Eigen::MatrixXd P(ne, nq);
  P.leftCols(n) = -Bt.bottomRows(ne);
  P.rightCols(ne).setIdentity();
  const Eigen::MatrixXd& K = plant.stiffness_matrix();
  double scale = 0.0;
  for (int it = 0; it < 50; ++it) {
    potential_force(plant, q, g);
    const Eigen::VectorXd F = P * (g + K * q);
    scale = std::max(scale, (P * g).norm());
    if (F.norm() <= 1e-14 * scale) break;
    const Eigen::MatrixXd Jac = P * (potential_jacobian(plant, q) + K) * T;
    const Eigen::VectorXd step = Jac.partialPivLu().solve(F);
    delta -= step;
    q = q0 + T * delta;
    if (step.norm() <= 1e-15 * (1.0 + delta.norm())) break;
  }
  return q;
}

}  // namespace

Eigen::VectorXd static_equilibrium(const Plant& plant, const Eigen::VectorXd& theta) {
  check_supported(plant, "static_equilibrium");
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  if (theta.size() != n)
    throw InputError("static_equilibrium: " + std::to_string(theta.size()) + " joint angles for " + std::to_string(n) +
                     " joints");
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(nq);
  q0.head(n) = theta;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(nq, ne);  // θ held: δ moves alone
  T.bottomRows(ne).setIdentity();
  return flexible_equilibrium(plant, q0, T);
}

Linearization linearize(const Plant& plant, const Eigen::VectorXd& q_d, double tolerance) {
  check_supported(plant, "linearize");
  check_size(plant, q_d, "linearize");
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  Linearization L;
  L.q_d = q_d;
  L.Bt = input_map(plant);
  Eigen::VectorXd g(nq);
  potential_force(plant, q_d, g);
  const Eigen::MatrixXd& K = plant.stiffness_matrix();
  const Eigen::VectorXd Kq = K * q_d;
  // u_d = g_θ(q_d) (6.99): K and the friction vanish on the θ rows at rest, which Bᵀ maps one to one.
  L.u_d = g.head(n) + Kq.head(n);
  const Eigen::VectorXd residual = L.Bt * L.u_d - g - Kq;
  const double size = g.norm() + Kq.norm();
  if (ne > 0 && residual.tail(ne).norm() > tolerance * size + 1e-300) {
    throw InputError("linearize: q_d is not an equilibrium (flexible-equation residual " + format_number(residual.tail(ne).norm(), 3) +
                     " of " + format_number(size, 3) +
                     "); take q_d = static_equilibrium(plant, θ_d), the static deflection (6.86)");
  }
  L.H.resize(nq, nq);
  plant.inertia_matrix(*plant.make_workspace(), q_d, L.H);
  L.K = K + potential_jacobian(plant, q_d);
  L.D = damping(plant);
  const ArmSpec& arm = plant.arm();
  for (int j = 0; j < n && j < static_cast<int>(arm.joints.size()); ++j) {
    const JointFrictionSpec& f = arm.joints[j].friction;
    const double level = std::max(f.coulomb, 0.0) + std::max(f.stiction, 0.0);
    if (level > 0.0) L.D += (level / f.coulomb_velocity) * L.Bt.col(j) * L.Bt.col(j).transpose();  // −level tanh(ṙ/v_c)
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(L.H);
  if (llt.info() != Eigen::Success) throw InputError("linearize: H(q_d) is not positive definite");
  const Eigen::MatrixXd M = llt.solve(Eigen::MatrixXd::Identity(nq, nq));  // (6.101)
  L.A = Eigen::MatrixXd::Zero(2 * nq, 2 * nq);
  L.A.topRightCorner(nq, nq).setIdentity();
  L.A.bottomLeftCorner(nq, nq) = -M * L.K;
  L.A.bottomRightCorner(nq, nq) = -M * L.D;
  L.B = Eigen::MatrixXd::Zero(2 * nq, n);
  L.B.bottomRows(nq) = M * L.Bt;
  // (6.100)-(6.102): Δẋ_p = (Δq̇, Δṗ) = (M p, −K Δq − D M p + Bᵀ Δu)
  L.A_momentum = Eigen::MatrixXd::Zero(2 * nq, 2 * nq);
  L.A_momentum.topRightCorner(nq, nq) = M;
  L.A_momentum.bottomLeftCorner(nq, nq) = -L.K;
  L.A_momentum.bottomRightCorner(nq, nq) = -L.D * M;
  L.B_momentum = Eigen::MatrixXd::Zero(2 * nq, n);
  L.B_momentum.bottomRows(nq) = L.Bt;
  return L;
}

Eigen::VectorXd natural_frequencies_squared(const Plant& plant, const Eigen::VectorXd& q, bool joints_clamped) {
  check_supported(plant, "natural_frequencies_squared");
  check_size(plant, q, "natural_frequencies_squared");
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  Eigen::MatrixXd H(nq, nq);
  plant.inertia_matrix(*plant.make_workspace(), q, H);
  Eigen::MatrixXd K = plant.stiffness_matrix();
  K += potential_jacobian(plant, q);
  K = 0.5 * (K + K.transpose());
  if (joints_clamped) {
    if (ne == 0) return Eigen::VectorXd();
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K.bottomRightCorner(ne, ne),
                                                                       H.bottomRightCorner(ne, ne), Eigen::EigenvaluesOnly);
    return es.eigenvalues();
  }
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, H, Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}

Eigen::VectorXd equilibrium_gravity_torque(const Plant& plant, const std::vector<double>& hub_angles, Eigen::VectorXd* q_eq) {
  check_supported(plant, "equilibrium_gravity_torque");
  const int n = plant.joints(), nq = plant.dofs(), ne = nq - n;
  if (static_cast<int>(hub_angles.size()) != n)
    throw InputError("equilibrium_gravity_torque: " + std::to_string(hub_angles.size()) + " hub angles for " +
                     std::to_string(n) + " joints");
  // The hub angles are linear in q, θ_hub = θ + S_δ δ (S_δ = 0 for hub-frame bases, φ'(0)ᵀ for pinned ones):
  // holding them, θ = θ_d − S_δ δ, so q = q0 + T δ with q0 = (θ_d, 0) and T = [−S_δ; I].
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(nq), unit = Eigen::VectorXd::Zero(nq);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(nq, ne);
  T.bottomRows(ne).setIdentity();
  for (int j = 0; j < n; ++j) {
    q0(j) = hub_angles[static_cast<std::size_t>(j)];
    for (int k = 0; k < ne; ++k) {
      unit.setZero();
      unit(n + k) = 1.0;
      T(j, k) = -plant.joint_angle(j, unit);
    }
  }
  const Eigen::VectorXd q = flexible_equilibrium(plant, q0, T);
  Eigen::VectorXd g(nq);
  potential_force(plant, q, g);
  if (q_eq) *q_eq = q;
  return g.head(n);  // u_d = g_θ(q_d): the joint rows (the θ rows of Bᵀ are the identity)
}

}  // namespace flexlink
