#pragma once
/// \file truth_two_link.hpp
/// The two-link truth plant (issue #6): a planar two-link arm of higher fidelity than, and independent of, the
/// modal MultilinkPlant that flexdiag fits (no modal basis enters its dynamics), for record_truth() to make
/// recordings of two-link scenarios. The one-link truth is TruthPlant (truth_plant.hpp); both share the
/// effects, options and the recording machinery of record_truth().
///
/// Model. Each link i = 1, 2 is an Euler-Bernoulli beam (uniform or in sections, optional point masses)
/// discretised by N_i Hermite-cubic elements (TruthOptions::elements each) clamped at its own joint in its own
/// frame: w_i(0) = w_i'(0) = 0. Configuration q = (θ1, a1, θ2, a2), a_i = (w_1, w_1', …, w_N, w_N') of link i.
/// Kinematics (MultilinkPlant's conventions, with the geometric nonlinearity kept exactly):
///   α1 = θ1,  α2 = θ1 + θ2 + w1'(ℓ1)   (θ2 is measured from link 1's deformed tip frame, which turns with the
///                                       tip slope; α_i is linear in q, as in MultilinkPlant (6.58)),
///   p1(x) = R(α1) s1(x),  r2 = p1(ℓ1),  p2(x) = r2 + R(α2) s2(x),  s_i(x) = (x + u_i(x), w_i(x)),
///   u_i(x) = −½∫₀ˣ w_i'² dξ (the axial foreshortening of an inextensible centreline; 0 with
///   TruthOptions::foreshortening = false).
/// Masses: the links (6-point Gauss quadrature on each element, the partial integrals of u exact), their
/// point masses, joint 2's hub mass m_h2 at r2 (link 1's tip), the payload M_p (scenario + payload_mass
/// effect) at link 2's tip. Rotations: hub 1's inertia turns with α1, hub 2's with α2 (MultilinkPlant: hub i
/// turns with α_i), the payload's I_p with α2 + w2'(ℓ2). Hub 1's mass sits on the fixed axis.
///
/// Equations. T = ½Σ m|ṗ|² + ½Σ I β̇², every angle β linear in q, so M(q) = Σ m JᵀJ + Σ I b bᵀ (J = ∂p/∂q,
/// b = ∂β/∂q) and the velocity-product and gravity forces are h(q, q̇) = Σ m Jᵀ(J̇q̇ − g) (angles contribute
/// none). Each point's velocity-product acceleration is, in its link's frame,
///   a_vp = (−α̇²(x + u) − 2α̇ẇ − ȧᵀG(x)ȧ,  −α̇²w + 2α̇u̇)   (centrifugal, Coriolis, axial velocity product)
/// plus the base r_i's own a_vp (link 1's tip value, rotated into link 2's frame) — which enters like a
/// gravity, so each link is assembled in its own frame by the same element loop. The joint torques act on θ1
/// and θ2 (τ2 on link 2 and, reacting, on link 1's tip frame, through α2 = θ1 + θ2 + w1'(ℓ1)). Elastic energy
/// ½aᵢᵀK_iaᵢ with the exact Hermite element stiffness (EI × stiffness_error factor), plus with the foreshortening the
/// exact curvature's ½∫EI w_i''²w_i'² (as TruthPlant).
///
/// Damping (the one-link truth's rules, per link): the scenario's modal ratios of link i act on the FEM modes
/// of the same kind of link i carrying the rest of the arm rigid (joint 2 locked, the straight arm — what
/// MultilinkPlant's basis of link i carries, tip_load()): hub free for the unconstrained and pinned bases,
/// hub clamped otherwise; the last ratio carries over to the unmodelled modes below the high-mode cutoff, the
/// free-hub modes above it get ζ = high_mode_damping·ω/ω_c, ω_c = 50 × the arm's first free-joint frequency
/// (TruthOptions::high_mode_cutoff to override). Structural damping D_kv = (2ζ_1/ω_1)K, ω_1 the arm's first
/// clamped-joints frequency (straight arm).
///
/// Evaluation. Each link is assembled in its own frame in O(N) by one element loop (the one-link truth's), the
/// coupling block of M has rank 2 (link 2's points see link 1 only through r2 and α2), so accelerations() solves
/// M q̈ = f by the Schur complement of link 2's block: two Cholesky factorisations of (1 + 2N) × (1 + 2N), no
/// (2 + 4N)² factorisation. The elbow torque's reaction acts on link 1's tip slope, which has almost no
/// inertia (Euler-Bernoulli, no stator inertia: the hub inertia turns with α2 as in MultilinkPlant): θ2 answers
/// an elbow torque step with fast, small transients of the shoulder link's tip, which the modal model's few
/// modes do not have. They cost CVODE steps (about 90 per 2 ms command on data/scenarios/two_link_steel_strip.yaml,
/// 30 for a shoulder torque step), and they make a sampled elbow PD on the encoder unstable for a much smaller
/// kd than on the modal model (see that scenario).
///
/// record_truth() drives it for two-link scenarios (the joint effects on joint 1, one input column per joint).
/// Units SI; links and joints are 0-based in this class (the scenario's 1-based link/joint numbers minus 1).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "flexlink/truth/truth_plant.hpp"
#include "flexlink/model/arm.hpp"

namespace flexlink {

//! The two-link truth model: mass matrix, forces, energies, kinematics and sensors of q = (θ1, a1, θ2, a2).
//! Scratch buffers inside: not for concurrent use.
class TwoLinkTruthPlant {
 public:
  //! Builds the model of `arm` (two links) with the effects that change it (payload_mass at link 2's tip,
  //! stiffness_error on both links, structural_damping, gravity tilt) and the options' elements (per link),
  //! foreshortening and high-mode damping; InputError on an arm it cannot model.
  TwoLinkTruthPlant(const ArmSpec& arm, const TruthEffects& effects = {}, const TruthOptions& options = {});

  int dofs() const { return nq_; }                                   //!< 2 + 2N1 + 2N2
  int joints() const { return 2; }
  int elements(int link) const { return L_[check(link)].n_el; }    //!< link 0 or 1
  //! Index of θ_j in q (0, 1 + 2N1).
  int theta_index(int joint) const { return check(joint) == 0 ? 0 : n1_; }
  //! Index of w_i(ℓ_i) in q (the tip slope follows it).
  int tip_index(int link) const { return check(link) == 0 ? n1_ - 2 : nq_ - 2; }
  double length(int link) const { return L_[check(link)].l; }
  const std::vector<double>& nodes(int link) const { return L_[check(link)].nodes; }
  const Eigen::MatrixXd& stiffness() const { return K_; }     //!< nq × nq, zero θ rows and columns
  const Eigen::MatrixXd& damping() const { return D_; }       //!< modal + high-mode + Kelvin-Voigt
  const Eigen::MatrixXd& kelvin_voigt() const { return D_kv_; }
  double hub_inertia(int joint) const { return check(joint) == 0 ? J_h1_ : J_h2_; }
  //! The arm's inertia about joint 1, straight, without hub 1's (M_θ1θ1(0) − J_h1).
  double arm_inertia() const { return J_arm_; }
  Eigen::Vector2d gravity() const { return g_; }
  double high_mode_cutoff() const { return cutoff_; }  //!< ω_c [rad/s]

  //! Natural frequencies [rad/s] of the linearisation about the straight arm at rest, gravity left out: both
  //! joints clamped, or both free (the two zero rigid-body frequencies skipped).
  std::vector<double> clamped_frequencies(int count) const;
  std::vector<double> free_frequencies(int count) const;

  //! M(q), nq × nq.
  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) const;
  //! c(q, q̇) = Σ m Jᵀ J̇q̇, the velocity-product (Coriolis, centrifugal, axial) generalised forces.
  Eigen::VectorXd velocity_forces(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;
  //! g(q) = ∂U_g/∂q = −Σ m Jᵀ g_0.
  Eigen::VectorXd gravity_forces(const Eigen::VectorXd& q) const;
  //! ∂U_4/∂q, the exact curvature's force (0 without the foreshortening; allocates, for checks).
  Eigen::VectorXd curvature_forces(const Eigen::VectorXd& q) const;
  //! q̈ for joint torques tau = (τ1, τ2) on θ1, θ2 (joint friction is the caller's, in tau; the links' K a and
  //! D ȧ are applied here).
  void accelerations(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Vector2d& tau, Eigen::Ref<Eigen::VectorXd> qdd) const;
  double kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;
  //! Elastic ½aᵀKa plus gravitational −Σ m g_0·p.
  double potential_energy(const Eigen::VectorXd& q) const;

  // ---- kinematics and sensors (link 0 or 1) -------------------------------------------------------------
  double joint_angle(int joint, const Eigen::Ref<const Eigen::VectorXd>& q) const { return q(theta_index(joint)); }
  //! α_i, the angle of link i's frame.
  double frame_angle(int link, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  //! w_i(x), w_i'(x), w_i''(x) by Hermite interpolation (the element to the right at a node).
  double deflection(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q, int derivative = 0) const;
  //! u_i(x) = −½∫₀ˣ w_i'² (0 without foreshortening).
  double axial_displacement(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  //! Absolute position of the point x of link i: r_i + R(α_i)(x + u_i, w_i).
  Eigen::Vector2d point_position(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  //! Its velocity ṗ = J q̇ (analytic).
  Eigen::Vector2d point_velocity(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd) const;
  //! Absolute acceleration of link i's tip along its deformed tip normal R(α_i)(−w', 1 + u')/|·|, kinematic
  //! only (MultilinkPlant::tip_normal_acceleration's convention).
  double tip_normal_acceleration(int link, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdd) const;

 private:
  struct Point {  // a mass on element e at local ξ
    double xi, x, m;
    Eigen::Vector4d N, dN;
    Eigen::Matrix4d G;  // ∫_{x_e}^{x} N'N'ᵀ
  };
  struct ElementSums {  // Σm, Σm x², Σm N, Σm xN, Σm NNᵀ over an element's points
    double m = 0.0, mxx = 0.0;
    Eigen::Vector4d mN = Eigen::Vector4d::Zero(), mxN = Eigen::Vector4d::Zero();
    Eigen::Matrix4d mNN = Eigen::Matrix4d::Zero();
  };
  struct Link {
    double l = 0.0;
    int n_el = 0, n = 0;  // elements, local coordinates (α, a): 1 + 2 n_el
    std::vector<double> nodes, h, rho, ei;
    std::vector<std::vector<Point>> points;  // per element
    std::vector<Eigen::Matrix4d> G_elem;
    std::vector<ElementSums> sums;
    double mass = 0.0;  // Σ m of the points
    Eigen::MatrixXd K;  // n × n, zero α row/column
    // scratch of assemble_link()
    Eigen::MatrixXd M;      // n × n (lower triangle)
    Eigen::Matrix2Xd C;     // Σ m ∂s/∂z (2 × n)
    Eigen::VectorXd hv, gb; // Σ m (∂s/∂z)ᵀ f; the foreshortening gradient ∫N'w' up to the current node
    Eigen::Matrix2Xd jt;    // ∂s(ℓ)/∂z (2 × n)
    Eigen::Vector2d F = Eigen::Vector2d::Zero(), s_tip = Eigen::Vector2d::Zero(), a_tip = Eigen::Vector2d::Zero();
    double Ug = 0.0, u_tip = 0.0;
  };
  static int check(int i);
  int dof(int e, int k) const;  // local index of element dof k (-1: clamped node 0)
  int element_of(const Link& L, double x) const;
  static void hermite(const Link& L, int e, double xi, Eigen::Vector4d& N, Eigen::Vector4d& dN, Eigen::Vector4d& ddN);
  //! f += ∂U_4/∂(α, a) of link L, U_4 = ½∫EI w''²w'² (its local coordinates a; f likewise); returns U_4.
  double add_curvature_force(const Link& L, const Eigen::Ref<const Eigen::VectorXd>& a, Eigen::Ref<Eigen::VectorXd> f) const;
  Point make_point(const Link& L, int e, double xi, double m) const;
  void add_point(Link& L, int e, double xi, double m) const;
  void build_link(Link& L, const LinkSpec& spec, double factor, int elements);
  //! Link i's local coordinates z = (α_i, a_i) of q (or their rates of q̇: the same linear map).
  Eigen::VectorXd local(int link, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  //! (u(x), u̇(x)) of link L from its local z, ż.
  Eigen::Vector2d axial(const Link& L, double x, const Eigen::VectorXd& z, const Eigen::VectorXd& zd) const;
  std::vector<int> nodal_indices() const;  // every index of q but θ1, θ2
  //! The element loop of one link in its own frame: z = (α, a), ż, g_loc = Rᵀ(g_0 − r̈_base,vp).
  void assemble_link(Link& L, const Eigen::Ref<const Eigen::VectorXd>& z, const Eigen::Ref<const Eigen::VectorXd>& zd,
                     const Eigen::Vector2d& g_loc, bool want_mass) const;
  //! M (if want_mass) into M_ and h = Σ m Jᵀ(a_vp − g) into h_, in q coordinates, or (in_q false) in z = (θ1, a1,
  //! α2, a2) with only M_'s diagonal blocks filled (the coupling block is jt1ᵀRC_); returns U_g.
  double assemble(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                  const Eigen::Vector2d& g, bool want_mass, bool in_q = true) const;
  void build_damping(const ArmSpec& arm, double structural_ratio, const TruthOptions& options);

  mutable Link L_[2];
  int n1_ = 0, nq_ = 0;
  bool foreshortening_ = true;
  double J_h1_ = 0.0, J_h2_ = 0.0, I_p_ = 0.0, J_arm_ = 0.0, cutoff_ = 0.0;
  Eigen::Vector2d g_ = Eigen::Vector2d::Zero();
  Eigen::MatrixXd K_, D_, D_kv_;
  mutable Eigen::MatrixXd M_;
  mutable Eigen::VectorXd h_, rhs_, f4_, z2_, zd2_, x1_, y2_;
  mutable Eigen::Matrix2Xd RC_;
  mutable Eigen::MatrixX2d Y_;
  mutable Eigen::MatrixXd S11_;
  mutable Eigen::LLT<Eigen::MatrixXd> llt1_, llt2_;
};

}  // namespace flexlink
