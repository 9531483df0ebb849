#pragma once
/// \file multilink.hpp
/// The planar n-link flexible arm of sect. 6.2, (6.55)-(6.78), with the assumed-modes links (6.54) of any
/// basis and the constant parameters of Property 6.1 (6.79): no quadrature at run time.
///
/// Kinematics (small-deflection E_i of (6.55)): link i's frame turns by the frame angle
///   α_i = Σ_{k≤i} θ_k + Σ_{k<i} w_k'(ℓ_k)                        (linear in q, (6.58)),
///   r_{i+1} = r_i + R(α_i)(ℓ_i, w_i(ℓ_i))ᵀ,   p_i(x) = r_i + R(α_i)(x, w_i(x))ᵀ   (6.56)-(6.57),
/// w_i = φ_iᵀδ_i in link i's frame. θ_i is measured from the previous link's tip frame (the base frame
/// for i = 1). Hub i (m_h, I_h) sits at r_i and turns with α_i + φ_i'(0)ᵀδ_i (φ'(0) ≠ 0 for pinned bases,
/// 0 for hub-frame bases); the payload (6.65) sits at r_{n+1} and turns with α_n + w_n'(ℓ_n).
///
/// Kinetic energy of link i from (6.79), exact for this kinematics (R = R(α_i), S the 90° rotation):
///   ∫ρ|ṗ|² = m|ṙ|² + α̇²(I_o + δᵀϱδ) + δ̇ᵀϱδ̇ + 2α̇ νᵀδ̇ + 2ṙᵀR[α̇ S (m r, μᵀδ)ᵀ + (0, μᵀδ̇)ᵀ],
/// so T = ½ q̇ᵀH(q)q̇ (6.62)-(6.65), and the model is (6.77) with friction and the joint-torque map:
///   H(q)q̈ + c(q,q̇) + g(q) + Dq̇ + Kq = Bᵀ(u + τ_c(q̇)),
/// Bᵀ the nq × n map of joint torques to generalised forces: u_i does work on the relative hub rotation
/// θ_i + φ_i'(0)ᵀδ_i (its reaction on link i−1's tip frame is inside α_i), so Bᵀ(θ_i, i) = 1,
/// Bᵀ(δ_i, i) = φ_i'(0); it is constant. D holds the modal damping 2ζ_jω_j of each basis coordinate and
/// the joint viscous friction b_i Bᵀ_i B_i; τ_c is the smoothed Coulomb torque of each joint.
/// g = ∂U_g/∂q of (6.70)-(6.72) is exact for this kinematics, so g_δ depends on δ through the inner
/// links' tip slopes and deflections (Property 6.5 holds to first order only).
///
/// c(q,q̇) = Ḣq̇ − ½∂(q̇ᵀHq̇)/∂q is computed in O(n·nq) as Σ ∫dm J_pᵀ(J̇_p q̇) (every point velocity is
/// ṗ = J_p q̇ with J_p = ∂p/∂q), from the velocity-product accelerations of the points; gravity is the
/// same sum with the base accelerating by −g_0. coriolis_matrix() gives the Christoffel factorisation
/// (6.78)/(6.80) from the analytic ∂H/∂q_k of inertia_derivative().
///
/// Geometric stiffening (ArmSpec::geometric_stiffening, beyond Assumption 6.3): each link keeps the axial
/// foreshortening u_i(x) = −½δ_iᵀG_i(x)δ_i, G_i(x) = ∫₀ˣ φ_i'φ_i'ᵀ dξ (the inextensible centreline to second
/// order in w'), and the kinematics becomes, exactly,
///   p_i(x) = r_i + R(α_i)(x + u_i(x), w_i(x))ᵀ,   r_{i+1} = r_i + R(α_i)(ℓ_i + u_i(ℓ_i), w_i(ℓ_i))ᵀ.
/// T and U are those of this kinematics with nothing dropped (so the model is one Lagrangian system and
/// conserves energy exactly): with σ_i = ∫ρ(p_i − r_i) = R(m r − ½δᵀG_ρδ, μᵀδ)ᵀ and s = (x + u, w),
///   ∫ρ|ṗ|² = m|ṙ|² + 2ṙᵀσ̇ + α̇²A(δ) + 2α̇ b(δ)ᵀδ̇ + δ̇ᵀC(δ)δ̇,
///   A = ∫ρ|s|² = I_o + δᵀ(ϱ − G_x)δ + ¼∫ρ(δᵀGδ)²,   b = ∫ρ((x + u)φ + w Gδ) = ν + O(δ²),
///   C = ϱ + ∫ρ(Gδ)(Gδ)ᵀ,
/// from the constant integrals G(ℓ), G_ρ = ∫ρG, G_x = ∫ρxG (ModalIntegrals) and the tensors ∫ρφ⊗G, ∫ρG⊗G
/// (ForeshorteningIntegrals; O(n_e⁴) per link and evaluation, only with stiffening); U_g uses σ_i and the
/// r_i above. The bending energy is ½∫EI κ² with the centreline's exact curvature to the same order:
/// for (x + u, w) with u' = −½w'², κ = w''(1 + ½w'²) + O(w⁵) (as the inextensible elastica's w''/√(1 − w'²)), so
///   U_e = ½δᵀKδ + U_4,   U_4 = ½∫EI w''²w'² dx   (derived here; no axial strain energy),
/// both T and U complete to fourth order in the deflection (cubic terms in the equations of motion). U_4 is
/// the hardening that balances the foreshortening's inertial softening at large deflection: without it the
/// model's nonlinear correction was 5.5 times the geometrically exact beam's (README "Large motions").
/// Quadrature on fixed nodes, O(n_e × nodes) per link (nonlinear_elastic_force()). The flexible equations so gain, to leading
/// order, the centrifugal stiffening α̇²(G_x − ϱ)δ + m_tip α̇²ℓG(ℓ)δ (net of the softening already in
/// (6.64)), the axial-load term −a_x G_ρδ (a_x the acceleration of r_i, gravity counted as −g_0, along the
/// link: softening under compression — a link standing up, or its base accelerating towards its tip —,
/// stiffening under tension), α̈∫ρ(uφ + wGδ) from the tangential inertia loads and the axial velocity
/// product −δ̇ᵀGδ̇. The joints' and σ's parts of c come from the point accelerations as above, the links'
/// relative part from the Lagrange equations of ½(α̇²A + 2α̇bᵀδ̇ + δ̇ᵀCδ̇). u_i(x) at an arbitrary x
/// (point_position, point_velocity, point_jacobian) is a fixed quadrature of w'² over [0, x] on
/// precomputed nodes; curvature() stays w''.
///
/// Property 6.4 approximations (ArmSpec::inertia_approximation): H̃(θ) = H(θ, δ = 0) (a), with in addition
/// H̃_δδ = H_δδ(0) (b) and H̃_θδ = H_θδ(0) (c); c̃ = Ḣ̃q̇ − ½∂(q̇ᵀH̃q̇)/∂q from the analytic ∂H/∂θ_k
/// (O(n) derivative assemblies), T̃ = ½q̇ᵀH̃q̇, U unchanged: each is again a Lagrangian model. (b) and (c)
/// keep H̃ positive definite only near the straight arm on two or more links (see InertiaApproximation).
///
/// O(n) forward dynamics (exact model, src/dynamics/multilink_recursive.cpp): link i with its hub is one
/// body with coordinates χ_i = (r_i, α_i, δ_i) and, in them, T_i = ½χ̇ᵀM_i(α_i, δ_i)χ̇ (the blocks above:
/// m I, R S σ_loc, R ∂σ_loc/∂δ; A + I_h, b + I_hφ'(0), C + I_hφ'(0)φ'(0)ᵀ) and Lagrange force M_iχ̈ + b_i.
/// The chain is χ_{i+1} = f_i(χ_i) + S ν_{i+1} with ν_i = (θ_i, δ_i) the coordinates of q that body i adds
/// and f_i touching only (r, α) (r_{i+1} = r_i + R(α_i)e_i(δ_i), α_{i+1} = α_i + φ_i'(ℓ)ᵀδ_i + θ_{i+1}), so
/// only a 2 × 2 articulated inertia on r (its α row vanishes: the joint turns freely) and a 3-vector pass
/// from a body to its parent: a tip-to-base sweep I^A_i = M_i + P̂ᵀ I^a_{i+1} P̂, D_i = I^A_i(ν, ν) = LLᵀ,
/// I^a_i = I^A_i(r, r) − VᵀV with V = L⁻¹I^A_i(ν, r), then a base-to-tip sweep for the body's absolute
/// (α̈_i, δ̈_i) = D_i⁻¹(τ_i − p^A_i(ν) − I^A_i(ν, r) r̈_i) and θ̈_i = α̈_i − (α̈_{i−1} + φ_{i−1}'(ℓ)ᵀδ̈_{i−1}) (the
/// articulated-body algorithm of Featherstone with the joint space of body i widened to (θ_i, δ_i));
/// gravity is the base accelerating by −g_0, the payload a body without coordinates. O(n·(3 + n_e)³) flops;
/// links of 1 to 6 modes run at fixed size (Eigen unrolls the small products and factorisations).
///
/// Model and data apart (plant.hpp): the constructor computes everything that does not depend on q (bases,
/// modal integrals, index maps, the frame-angle vectors a_i, the constant part of H, K, D, Bᵀ); evaluation
/// writes only into the PlantWorkspace it is given (make_workspace()) and does not allocate, so threads with
/// a workspace each share one MultilinkPlant. Every evaluation below that needs buffers takes a workspace and
/// has an overload without one that uses the plant's own (one thread at a time); joint_angle, joint_rate,
/// coulomb_torques and nonlinear_elastic_jacobian need none.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "flexlink/dynamics/plant.hpp"
#include "flexlink/modes/modal_integrals.hpp"

namespace flexlink {

using MatOut = Eigen::Ref<Eigen::MatrixXd>;

class MultilinkPlant final : public Plant {
 public:
  //! Builds each link's basis with make_basis(link, tip_load(arm, i)) (inner links carry the rest of the
  //! arm as tip load) and its modal integrals; InputError for an inconsistent spec.
  explicit MultilinkPlant(const ArmSpec& arm);
  //! Same with bases supplied by the caller (one per link, lengths matching the links); the modal
  //! integrals are still taken with the links' own densities, rigidities and point masses.
  MultilinkPlant(const ArmSpec& arm, std::vector<std::unique_ptr<ModalBasis>> bases);

  // ---- Plant ---------------------------------------------------------------------------------------
  int joints() const override { return n_; }
  int dofs() const override { return nq_; }
  const ArmSpec& arm() const override { return arm_; }
  const ModalBasis& basis(int link) const override { return *links_[check_link(link)].basis; }
  std::unique_ptr<PlantWorkspace> make_workspace() const override;
  using Plant::curvature;  // the overloads on the plant's own workspace
  using Plant::forward_dynamics;
  using Plant::gravity_vector;
  using Plant::inertia_matrix;
  using Plant::kinetic_energy;
  using Plant::point_position;
  using Plant::potential_energy;
  using Plant::tip_normal_acceleration;

  //! q̈ of (6.77) in O(n) by the articulated-body recursion over the links (below); with a Property 6.4
  //! approximation, forward_dynamics_dense(). InputError naming q when H(q) is not (numerically) positive
  //! definite.
  void forward_dynamics(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const override;
  //! q̈ = H⁻¹(Bᵀ(u + τ_c) − c − g − Dq̇ − Kq) (6.77) with H(q) assembled (O(n·nq²)) and factorised by an
  //! in-place Cholesky (O(nq³)): the reference the recursion is tested against, and the path of the
  //! Property 6.4 approximations.
  void forward_dynamics_dense(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const;
  //! T(q, q̇) = Σ T_hi + Σ T_li + T_p (6.62)-(6.65), from the velocities (not from H).
  double kinetic_energy(PlantWorkspace& ws, const VecRef& q, const VecRef& qd) const override;
  //! U(q) = ½δᵀKδ + U_g(q) (6.68)-(6.72), (6.76).
  double potential_energy(PlantWorkspace& ws, const VecRef& q) const override;
  //! θ_j + φ_j'(0)ᵀδ_j: hub j relative to link j−1's tip frame (what the encoder of joint j reads).
  double joint_angle(int joint, const VecRef& q) const override;
  //! Its rate B_j q̇ (joint friction acts on it).
  double joint_rate(int joint, const VecRef& q, const VecRef& qd) const override;
  //! p_i(x) = r_i + R(α_i)(x + u_i(x), w_i(x))ᵀ (6.56); u_i = 0 without geometric stiffening.
  Eigen::Vector2d point_position(PlantWorkspace& ws, int link, double x, const VecRef& q) const override;
  //! w_i''(x) = φ_i''(x)ᵀδ_i.
  double curvature(PlantWorkspace& ws, int link, double x, const VecRef& q) const override;
  //! p̈ of link i's tip along the centreline normal R(α_i)(−w', 1 + u')ᵀ/|·| at the tip (w' the tip slope,
  //! u' = −½w'² with geometric stiffening, else 0), kinematic only.
  double tip_normal_acceleration(PlantWorkspace& ws, int link, const VecRef& q, const VecRef& qd, const VecRef& qdd) const override;

  // ---- kinematics (6.55)-(6.61) ----------------------------------------------------------------------
  //! α_i of every link (n values) (6.58).
  void frame_angles(PlantWorkspace& ws, const VecRef& q, VecOut alpha) const;
  //! r_1 = 0, r_2 … r_{n+1} (the last is link n's tip) as the columns of a 2 × (n+1) matrix (6.56).
  void joint_positions(PlantWorkspace& ws, const VecRef& q, MatOut r) const;
  //! r_{n+1}, the tip of the last link.
  Eigen::Vector2d tip_position(PlantWorkspace& ws, const VecRef& q) const;
  //! α_n + w_n'(ℓ_n), the angle of the last link's tip frame (the payload's orientation).
  double tip_orientation(PlantWorkspace& ws, const VecRef& q) const;
  //! p̈ of the last link's tip, R-frame sum of (6.56) differentiated twice (kinematic only): J_p q̈ + J̇_p q̇, so with
  //! q̈ = 0 it is the velocity-product term J̇_p q̇ a tip constraint's Ȧq̇ needs.
  Eigen::Vector2d tip_acceleration(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& qdd) const;
  //! ṗ_i(x) = J_p(x) q̇ (6.59).
  Eigen::Vector2d point_velocity(PlantWorkspace& ws, int link, double x, const VecRef& q, const VecRef& qd) const;
  //! J_p = ∂p_i(x)/∂q (2 × nq: θ columns, then δ columns) = ∂r_i/∂q + S(p − r_i)a_iᵀ + R(α_i)e_y φ_i(x)ᵀE_i
  //! (− R(α_i)e_x (G_i(x)δ_i)ᵀE_i with geometric stiffening).
  void point_jacobian(PlantWorkspace& ws, int link, double x, const VecRef& q, MatOut J) const;
  //! u_i(x) = −½δ_iᵀG_i(x)δ_i, the axial foreshortening of link i at x (0 without geometric stiffening).
  double axial_displacement(PlantWorkspace& ws, int link, double x, const VecRef& q) const;

  // ---- dynamics (6.75)-(6.80) -------------------------------------------------------------------------
  //! H(q), symmetric positive definite (6.75); blocks H_θθ = top-left n × n, H_θδ, H_δδ. With a Property 6.4
  //! approximation, H̃(q) (the matrix the model uses everywhere).
  void inertia_matrix(PlantWorkspace& ws, const VecRef& q, MatOut H) const;
  //! Block views of an nq × nq matrix partitioned as (6.75) (H, C, K, D): θθ (n × n), θδ, δθ, δδ.
  auto theta_theta(const Eigen::MatrixXd& M) const { return M.topLeftCorner(n_, n_); }
  auto theta_delta(const Eigen::MatrixXd& M) const { return M.topRightCorner(n_, nq_ - n_); }
  auto delta_theta(const Eigen::MatrixXd& M) const { return M.bottomLeftCorner(nq_ - n_, n_); }
  auto delta_delta(const Eigen::MatrixXd& M) const { return M.bottomRightCorner(nq_ - n_, nq_ - n_); }
  //! ∂H/∂q_k (analytic; of H̃ with an approximation, so zero for a δ coordinate there).
  void inertia_derivative(PlantWorkspace& ws, const VecRef& q, int k, MatOut dH) const;
  //! c(q, q̇) = Ḣq̇ − ½∂(q̇ᵀHq̇)/∂q (6.77), exact, O(n·nq) (O(n) ∂H̃/∂θ_k with an approximation).
  void coriolis_vector(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, VecOut c) const;
  //! C(q, q̇) of (6.78)/(6.80): C_ij = Σ_k ½(∂H_ij/∂q_k + ∂H_ik/∂q_j − ∂H_jk/∂q_i) q̇_k, so Cq̇ = c and
  //! Ḣ − 2C is skew-symmetric (Property 6.2). Builds every ∂H/∂q_k (O(nq) times the cost of H).
  void coriolis_matrix(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, MatOut C) const;
  //! g(q) = ∂U_g/∂q (6.70)-(6.72).
  void gravity_vector(PlantWorkspace& ws, const VecRef& q, VecOut g) const;
  //! ∂g/∂q = ∂²U_g/∂q² (nq × nq, symmetric), analytic, with or without geometric stiffening: the gravity
  //! stiffness blocks ∂g_θ/∂θ, ∂g_θ/∂δ, ∂g_δ/∂θ of (6.99) (and ∂g_δ/∂δ, which (6.99) neglects). From
  //! U_g = −Σ_i g_0ᵀR(α_i)h_i(δ_i), h_i = m_i⁺(ℓ_i + u_i(ℓ_i), w_i(ℓ_i))ᵀ + (m_i r_i + ∫ρu_i, μ_iᵀδ_i)ᵀ with
  //! m_i⁺ the mass beyond link i (hubs, links, payload) and α_i = a_iᵀq. Does not allocate.
  void gravity_jacobian(PlantWorkspace& ws, const VecRef& q, MatOut dg) const;
  //! ∂U_4/∂q (nq; 0 on the joint rows, and everywhere without geometric stiffening): the elastic force beyond Kq.
  void nonlinear_elastic_force(PlantWorkspace& ws, const VecRef& q, VecOut f) const;
  //! ∂²U_4/∂q² (nq × nq, symmetric): its tangent stiffness, for linearising about a deflected equilibrium.
  void nonlinear_elastic_jacobian(const VecRef& q, MatOut k) const;
  //! K: block diagonal, link i's block k_i of (6.79) on its δ_i, zero on θ (6.76).
  const Eigen::MatrixXd& stiffness_matrix() const { return K_; }
  //! D: 2ζ_jω_j on each modal coordinate plus the joint viscous friction b_j Bᵀ_j B_j.
  const Eigen::MatrixXd& damping_matrix() const { return D_; }
  //! Bᵀ (nq × n): column j maps joint torque u_j to generalised forces, (e_θj; φ_j'(0) on δ_j).
  const Eigen::MatrixXd& input_matrix() const { return Bt_; }
  //! Smoothed Coulomb torques −F_c tanh(θ̇_hub / v_c) of every joint (the viscous part is in D).
  void coulomb_torques(const VecRef& qd, VecOut tau) const;
  //! Inverse dynamics of (6.77): τ = Hq̈ + c + g + Dq̇ + Kq − Bᵀτ_c; u = τ_θ (the θ rows of Bᵀ are the
  //! identity) and `flexible_residual` = τ_δ − (Bᵀu)_δ, zero when (q, q̇, q̈) satisfies the flexible
  //! equations (6.74).
  void inverse_dynamics(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& qdd, VecOut u,
                        VecOut flexible_residual) const;
  //! ½δᵀKδ (6.76).
  double elastic_energy(PlantWorkspace& ws, const VecRef& q) const;
  //! U_g(q) (6.70)-(6.72).
  double gravitational_energy(PlantWorkspace& ws, const VecRef& q) const;

  // ---- the same on the plant's own workspace (one thread at a time) ----------------------------------
  void forward_dynamics_dense(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const {
    forward_dynamics_dense(own_workspace(), q, qd, u, qdd);
  }
  void frame_angles(const VecRef& q, VecOut alpha) const { frame_angles(own_workspace(), q, alpha); }
  void joint_positions(const VecRef& q, MatOut r) const { joint_positions(own_workspace(), q, r); }
  Eigen::Vector2d tip_position(const VecRef& q) const { return tip_position(own_workspace(), q); }
  double tip_orientation(const VecRef& q) const { return tip_orientation(own_workspace(), q); }
  Eigen::Vector2d tip_acceleration(const VecRef& q, const VecRef& qd, const VecRef& qdd) const {
    return tip_acceleration(own_workspace(), q, qd, qdd);
  }
  Eigen::Vector2d point_velocity(int link, double x, const VecRef& q, const VecRef& qd) const {
    return point_velocity(own_workspace(), link, x, q, qd);
  }
  void point_jacobian(int link, double x, const VecRef& q, MatOut J) const { point_jacobian(own_workspace(), link, x, q, J); }
  double axial_displacement(int link, double x, const VecRef& q) const { return axial_displacement(own_workspace(), link, x, q); }
  void inertia_derivative(const VecRef& q, int k, MatOut dH) const { inertia_derivative(own_workspace(), q, k, dH); }
  void coriolis_vector(const VecRef& q, const VecRef& qd, VecOut c) const { coriolis_vector(own_workspace(), q, qd, c); }
  void coriolis_matrix(const VecRef& q, const VecRef& qd, MatOut C) const { coriolis_matrix(own_workspace(), q, qd, C); }
  void gravity_jacobian(const VecRef& q, MatOut dg) const { gravity_jacobian(own_workspace(), q, dg); }
  void nonlinear_elastic_force(const VecRef& q, VecOut f) const { nonlinear_elastic_force(own_workspace(), q, f); }
  void inverse_dynamics(const VecRef& q, const VecRef& qd, const VecRef& qdd, VecOut u, VecOut flexible_residual) const {
    inverse_dynamics(own_workspace(), q, qd, qdd, u, flexible_residual);
  }
  double elastic_energy(const VecRef& q) const { return elastic_energy(own_workspace(), q); }
  double gravitational_energy(const VecRef& q) const { return gravitational_energy(own_workspace(), q); }

  // ---- model data ------------------------------------------------------------------------------------
  bool geometric_stiffening() const { return stiff_; }
  InertiaApproximation inertia_approximation() const { return approx_; }
  //! Index of δ_i's first amplitude in q.
  int offset(int link) const { return links_[check_link(link)].off; }
  //! n_ei.
  int modes(int link) const { return links_[check_link(link)].ne; }
  //! (6.79) of link i (point masses included).
  const ModalIntegrals& integrals(int link) const { return links_[check_link(link)].mi; }

 private:
  // Model: constant after construction.
  struct Link {
    std::unique_ptr<ModalBasis> basis;
    ModalIntegrals mi;
    int off = 0, ne = 0;       // δ_i = q.segment(off, ne)
    double length = 0.0;
    double mass = 0.0;         // m_i
    double moment = 0.0;       // m_i r_i = ∫ρx
    double body_mass = 0.0;    // m_i + m_hi: what moves with r_i
    Eigen::MatrixXd rho_rel;   // ϱ − G_x with geometric stiffening, else ϱ: the α̇² coefficient in T
    Eigen::MatrixXd G_tip, G_rho;  // symmetrised G(ℓ), G_ρ (stiffening)
    Eigen::MatrixXd P, Q;          // ForeshorteningIntegrals (stiffening)
    std::vector<double> panel_ends, gl_x, gl_w;  // quadrature of G(x)δ on [0, x]: panels, rule on [−1, 1]
    Eigen::MatrixXd D_nu;      // (1 + n_e)²: D on (θ_i, δ_i) (D couples nothing else)
    Eigen::MatrixXd K_nu;      // n_e²: K on δ_i
    // U_4 = ½∫EI w''²w'² (stiffening) by quadrature: φ', φ'' at its nodes, and its weights × EI
    Eigen::MatrixXd S1, S2;    // n_e × nodes
    Eigen::VectorXd wEI;       // nodes
  };
  ArmSpec arm_;
  int n_ = 0, nq_ = 0, ne_max_ = 0;
  bool stiff_ = false;
  InertiaApproximation approx_ = InertiaApproximation::Exact;
  int cs_ = 2;          // columns per link in U and V: (a_i, μ_i) and, with stiffening, G_ρδ_i
  std::vector<Link> links_;
  Eigen::MatrixXd A_;   // nq × (n+1): column i = a_i with α_i = a_iᵀq; column n = the payload angle
  Eigen::VectorXd W_;   // 2(n+1): mass moving with r_i (twice: x and y columns of Jt)
  Eigen::MatrixXd H0_;  // the q-independent part of H
  Eigen::MatrixXd Hc_;  // H(0): the constant blocks of the approximations (b), (c)
  Eigen::MatrixXd K_, D_, Bt_;
  Eigen::MatrixXd V0_;  // nq × cs·n: the constant columns of the workspace's V (a_i, E_iᵀμ_i)

  // Workspace: per-evaluation buffers (sized in the constructor; nothing below allocates).
  struct Workspace final : PlantWorkspace {
    explicit Workspace(const MultilinkPlant& p) : PlantWorkspace(p) {}
    Eigen::VectorXd we, wpe, mud;  // per link: w_i(ℓ), w_i'(ℓ), μᵀδ_i
    Eigen::VectorXd ue, urho;      // per link: u_i(ℓ) = −½δᵀG(ℓ)δ, ∫ρu_i = −½δᵀG_ρδ (stiffening)
    Eigen::VectorXd gl, grho;      // G(ℓ)δ_i, G_ρδ_i stacked like δ (nq, θ part unused)
    Eigen::VectorXd qz;            // q with δ = 0 (approximations)
    Eigen::VectorXd t1;            // nq scratch for quadratic forms
    Eigen::VectorXd alpha;         // α_1 … α_n and the payload angle (n+1)
    Eigen::VectorXd ca, sa;        // cos α_i, sin α_i (n)
    Eigen::Matrix2Xd r;            // r_1 … r_{n+1}
    Eigen::VectorXd rho_delta;     // ϱ̃_iδ_i (rho_rel) stacked like δ (nq, θ part unused)
    Eigen::MatrixXd Jt, Jts, dJt, dJts;  // nq × 2(n+1): column 2i, 2i+1 = x, y rows of ∂r_i/∂q (Jts weighted)
    Eigen::MatrixXd U, dU;         // nq × cs·n: the varying factors of H's link cross terms
    Eigen::MatrixXd V;             // nq × cs·n: their other factors (a_i, E_iᵀμ_i, −E_iᵀG_ρδ_i)
    Eigen::MatrixXd H, dH, Z;      // nq × nq
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::VectorXd rhs, tmp, uj;  // nq, nq, n
    Eigen::VectorXd ka, kb;        // w'', w' at the curvature nodes (largest link)
    std::vector<Eigen::MatrixXd> phi;  // per link ne × 4 (shape evaluation at an arbitrary x)
    std::vector<Eigen::VectorXd> gx;   // per link G_i(x)δ_i at an arbitrary x
    //! Per link, stiffening: the δ-dependent parts of the relative kinetic energy ½(α̇²A + 2α̇bᵀδ̇ + δ̇ᵀCδ̇):
    //! ΔA = A − I_o = δᵀϱ̃δ + ¼δᵀYδ, ∇A, Δb = b − ν, B = ∂b/∂δ, ΔC = C − ϱ = Z.
    struct Relative {
      Eigen::MatrixXd Pd, Pw, Y, Z, B, M;  // ne × ne (M: scratch for ∂Z/∂δ_k)
      Eigen::VectorXd d, gradA, db, v2, y2;  // δ_i, ne, ne, ne², ne²
      double dA = 0.0;
    };
    std::vector<Relative> rel;
    //! Per body (link and hub), the recursion of recursive_forward_dynamics: m = 3 + n_e rows (r, α, δ),
    //! k = 1 + n_e of them (α, δ) the body's own.
    struct Body {
      Eigen::MatrixXd IA;               // m × m: M_i, then I^A_i, then L of D_i = LLᵀ in its (ν, ν) corner
      Eigen::VectorXd pA;               // m: b_i, then p^A_i
      Eigen::Matrix<double, 3, Eigen::Dynamic> P;  // 3 × m: ∂(r, α)_{i+1}/∂χ_i (the child's base)
      Eigen::Matrix<double, 2, Eigen::Dynamic> X;  // 2 × m: I^a_{i+1} P̂_r
      Eigen::Vector3d c;                // (r̈, α̈)_{i+1} at χ̈_i = 0, ν̈_{i+1} = 0: the velocity products
      Eigen::Matrix2d Ia;               // I^a_i on r (its α row and column vanish: the joint turns freely)
      Eigen::Vector3d pa;               // p^a_i: on r, and τ_i(θ) on α
      Eigen::Matrix<double, Eigen::Dynamic, 3> Vz;  // k × 3: L⁻¹(I^A_i(ν, r), τ_i − p^A_i(ν)), D_i = LLᵀ
      Eigen::VectorXd tau, acc;         // k: τ_i; (α̈_i, δ̈_i)
      Eigen::LLT<Eigen::MatrixXd> llt;  // of D_i when n_e > 6 (up to 6, a fixed-size one on the stack)
    };
    std::vector<Body> body;
  };

  void build(std::vector<std::unique_ptr<ModalBasis>> bases);
  int check_link(int link) const;
  void check_sizes(const VecRef& q) const;
  //! check_sizes(q), check_sizes(q̇), u of n, q̈ of nq: the arguments of either forward dynamics.
  void check_forward_sizes(const VecRef& q, const VecRef& qd, const VecRef& u, const VecOut& qdd) const;
  //! Relative size of the smallest Cholesky pivot (of H, or of a D_i in the recursion) below which H(q)
  //! counts as singular.
  static constexpr double kPivotTolerance = 1e-13;
  //! Per-link deflection scalars, frame angles, joint positions.
  void pose(Workspace& w, const VecRef& q) const;
  //! After pose(): ϱδ, Jt (and Jts), U.
  void jacobians(Workspace& w, const VecRef& q) const;
  //! Stiffening: w.rel[i] at δ_i (O(n_e⁴)).
  void relative_terms(Workspace& w, int link, const VecRef& q) const;
  //! After jacobians(): H into w.H.
  void assemble_inertia(Workspace& w) const;
  //! After jacobians(): ∂H/∂q_k into dH.
  void assemble_inertia_derivative(Workspace& w, int k, MatOut dH) const;
  //! pose() and jacobians() at the configuration the kinetic energy is evaluated at (q, or (θ, 0)).
  void kinetic_pose(Workspace& w, const VecRef& q) const;
  //! After kinetic_pose(): H̃ into w.H (H with the approximation's constant blocks).
  void assemble_kinetic_inertia(Workspace& w) const;
  //! After kinetic_pose(): ∂H̃/∂q_k into dH.
  void kinetic_inertia_derivative(Workspace& w, int k, MatOut dH) const;
  //! After kinetic_pose() with an approximation: adds c̃ = Σ_k θ̇_k (∂H̃/∂θ_k)q̇ − ½(q̇ᵀ∂H̃/∂θ_i q̇)_i to out.
  void add_approximate_coriolis(Workspace& w, const VecRef& qd, VecOut out) const;
  //! G_i(x)δ_i into w.gx[link] and u_i(x) returned (stiffening; pose() not needed).
  double foreshortening(Workspace& w, int link, double x, const VecRef& q) const;
  //! f −= ∂U_4/∂δ_i of link i (f its δ segment); returns U_4 of the link. Stiffening only.
  double subtract_curvature_force(Workspace& w, int link, const Eigen::Ref<const Eigen::VectorXd>& d, Eigen::Ref<Eigen::VectorXd> f) const;
  //! After jacobians(): Σ∫dm J_pᵀ p̈_0 with p̈_0 the point accelerations at q̈ = 0 for a base accelerating by
  //! a0: c(q, q̇) when a0 = 0, + g(q) when a0 = −g_0; `velocity` false takes q̇ = 0 (qd unused).
  void bias_forces(Workspace& w, const VecRef& qd, bool velocity, const Eigen::Vector2d& a0, VecOut out) const;
  double coulomb(int joint, double rate) const;
  //! p̈ of link `link`'s tip as r̈_link (`base`, world frame) plus (lx, ly) in link `link`'s frame.
  void link_tip_acceleration(Workspace& w, int link, const VecRef& q, const VecRef& qd, const VecRef& qdd, Eigen::Vector2d& base,
                             double& lx, double& ly) const;
  //! forward_dynamics of the exact model by the recursion (multilink_recursive.cpp); needs no earlier call.
  void recursive_forward_dynamics(Workspace& w, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const;
  //! D_ν and K_ν of each link (end of build()).
  void build_recursion();
  //! Sizes the recursion's per-body buffers of a new workspace.
  void size_recursion(Workspace& w) const;
  //! InputError naming q: H(q) not positive definite.
  [[noreturn]] void throw_singular(const VecRef& q) const;
};

}  // namespace flexlink
