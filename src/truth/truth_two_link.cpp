// The two-link truth plant (truth/truth_two_link.hpp): two geometrically nonlinear Hermite-element links, each
// assembled in its own frame, coupled through link 1's tip (position, velocity-product acceleration, slope).
#include "flexlink/truth/truth_two_link.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "flexlink/error.hpp"
#include "flexlink/format.hpp"
#include "truth/detail/truth_curvature.hpp"
#include "truth/detail/truth_damping.hpp"
#include "truth/detail/truth_gauss.hpp"
#include "truth/detail/truth_mesh.hpp"

namespace flexlink {

namespace {

using detail::kG6x;  // Gauss-Legendre tables (truth_gauss.hpp)
using detail::kG6w;
using detail::kG3x;
using detail::kG3w;

Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d R;
  const double c = std::cos(a), s = std::sin(a);
  R << c, -s, s, c;
  return R;
}

}  // namespace

int TwoLinkTruthPlant::check(int i) {
  if (i < 0 || i > 1) throw InputError("two-link truth plant: link/joint " + std::to_string(i) + " out of range [0, 2)");
  return i;
}

int TwoLinkTruthPlant::dof(int e, int k) const {
  const int node = e + (k >= 2 ? 1 : 0);
  return node == 0 ? -1 : 2 * node - 1 + (k % 2);
}

int TwoLinkTruthPlant::element_of(const Link& L, double x) const {
  const auto it = std::upper_bound(L.nodes.begin(), L.nodes.end(), x);
  const int e = static_cast<int>(it - L.nodes.begin()) - 1;
  return std::clamp(e, 0, L.n_el - 1);
}

void TwoLinkTruthPlant::hermite(const Link& L, int e, double xi, Eigen::Vector4d& N, Eigen::Vector4d& dN,
                                Eigen::Vector4d& ddN) {
  const double h = L.h[e], x2 = xi * xi, x3 = x2 * xi;
  N << 1 - 3 * x2 + 2 * x3, h * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, h * (-x2 + x3);
  dN << (-6 * xi + 6 * x2) / h, 1 - 4 * xi + 3 * x2, (6 * xi - 6 * x2) / h, -2 * xi + 3 * x2;
  ddN << (-6 + 12 * xi) / (h * h), (-4 + 6 * xi) / h, (6 - 12 * xi) / (h * h), (-2 + 6 * xi) / h;
}

void TwoLinkTruthPlant::build_link(Link& L, const LinkSpec& link, double factor, int elements) {
  L.l = link.length;
  if (!(L.l > 0.0) || !std::isfinite(L.l)) throw InputError("length must be > 0, got " + format_number(L.l));
  detail::ElementMesh mesh = detail::element_mesh(link, L.l, elements, factor, "");
  L.nodes = std::move(mesh.nodes);
  L.rho = std::move(mesh.rho);
  L.ei = std::move(mesh.ei);
  L.h = std::move(mesh.h);
  L.n_el = static_cast<int>(L.rho.size());
  L.n = 1 + 2 * L.n_el;
  L.points.assign(L.n_el, {});
  for (int e = 0; e < L.n_el; ++e) {
    for (int g = 0; g < 6; ++g) add_point(L, e, 0.5 * (1.0 + kG6x[g]), L.rho[e] * L.h[e] * 0.5 * kG6w[g]);
    Point end = make_point(L, e, 1.0, 0.0);
    L.G_elem.push_back(end.G);
  }
  for (const PointMass& pm : link.point_masses) {
    if (!(pm.position > 0.0 && pm.position <= L.l * (1 + 1e-12)) || !(pm.mass >= 0.0))
      throw InputError("point mass at " + format_number(pm.position) + " m must lie in (0, length] with mass >= 0");
    const int e = element_of(L, std::min(pm.position, L.l) - 1e-15 * L.l);
    add_point(L, e, std::clamp((pm.position - L.nodes[e]) / L.h[e], 0.0, 1.0), pm.mass);
  }
  L.K = Eigen::MatrixXd::Zero(L.n, L.n);
  for (int e = 0; e < L.n_el; ++e) {
    const double h = L.h[e];
    Eigen::Matrix4d ke;
    ke << 12, 6 * h, -12, 6 * h, 6 * h, 4 * h * h, -6 * h, 2 * h * h, -12, -6 * h, 12, -6 * h, 6 * h, 2 * h * h, -6 * h,
        4 * h * h;
    ke *= L.ei[e] / (h * h * h);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (dof(e, a) >= 0 && dof(e, b) >= 0) L.K(dof(e, a), dof(e, b)) += ke(a, b);
  }
}

TwoLinkTruthPlant::Point TwoLinkTruthPlant::make_point(const Link& L, int e, double xi, double m) const {
  Point p;
  p.xi = xi;
  p.x = L.nodes[e] + xi * L.h[e];
  p.m = m;
  Eigen::Vector4d dd;
  hermite(L, e, xi, p.N, p.dN, dd);
  p.G.setZero();
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector4d N, dN;
    const double z = xi * 0.5 * (1.0 + kG3x[j]);
    hermite(L, e, z, N, dN, dd);
    p.G += (xi * 0.5 * kG3w[j] * L.h[e]) * dN * dN.transpose();
  }
  return p;
}

void TwoLinkTruthPlant::add_point(Link& L, int e, double xi, double m) const {
  L.points[e].push_back(make_point(L, e, xi, m));
  L.mass += m;
}

TwoLinkTruthPlant::TwoLinkTruthPlant(const ArmSpec& arm, const TruthEffects& fx, const TruthOptions& options)
    : foreshortening_(options.foreshortening) {
  const int elements = options.elements;
  if (arm.links.size() != 2)
    throw InputError("two-link truth plant: two links only (the arm has " + std::to_string(arm.links.size()) + ")");
  if (elements < 1 || elements > 400)
    throw InputError("truth plant: elements = " + std::to_string(elements) + " should be in [1, 400]");
  const double factor = fx.stiffness_error.factor;
  if (!(factor > 0.0)) throw InputError("truth plant: stiffness_error factor must be > 0, got " + format_number(factor));
  J_h1_ = arm.links[0].hub.inertia;
  J_h2_ = arm.links[1].hub.inertia;
  const double m_h2 = arm.links[1].hub.mass;
  const double Mp = arm.payload.mass + fx.payload_mass.mass;
  I_p_ = arm.payload.inertia + fx.payload_mass.inertia;
  if (!(Mp >= 0.0) || !(I_p_ >= 0.0))
    throw InputError("truth plant: payload mass " + format_number(Mp) + " kg and inertia " + format_number(I_p_) + " kg m^2 must be >= 0");
  if (!(J_h1_ >= 0.0) || !(J_h2_ >= 0.0) || !(m_h2 >= 0.0))
    throw InputError("truth plant: hub masses and inertias must be >= 0");
  g_ = arm.gravity + Eigen::Vector2d(0.0, -9.81 * std::sin(fx.gravity.tilt));
  for (int i = 0; i < 2; ++i) {
    try {
      build_link(L_[i], arm.links[i], factor, elements);
    } catch (const InputError& e) {
      throw InputError("truth plant: links[" + std::to_string(i) + "]: " + e.what());
    }
  }
  // joint 2's hub mass at link 1's tip, the payload at link 2's
  if (m_h2 > 0.0) add_point(L_[0], L_[0].n_el - 1, 1.0, m_h2);
  if (Mp > 0.0) add_point(L_[1], L_[1].n_el - 1, 1.0, Mp);
  for (Link& L : L_) {  // the u-free sums of each element's points
    L.sums.assign(L.n_el, ElementSums{});
    for (int e = 0; e < L.n_el; ++e) {
      ElementSums& E = L.sums[e];
      for (const Point& p : L.points[e]) {
        E.m += p.m;
        E.mxx += p.m * p.x * p.x;
        E.mN += p.m * p.N;
        E.mxN += p.m * p.x * p.N;
        E.mNN += p.m * p.N * p.N.transpose();
      }
    }
  }
  n1_ = L_[0].n;
  nq_ = n1_ + L_[1].n;
  K_ = Eigen::MatrixXd::Zero(nq_, nq_);
  K_.topLeftCorner(n1_, n1_) = L_[0].K;
  K_.bottomRightCorner(L_[1].n, L_[1].n) = L_[1].K;
  for (Link& L : L_) {
    L.M.setZero(L.n, L.n);
    L.C.setZero(2, L.n);
    L.jt.setZero(2, L.n);
    L.hv.setZero(L.n);
    L.gb.setZero(L.n);
  }
  M_.setZero(nq_, nq_);
  h_.setZero(nq_);
  rhs_.setZero(nq_);
  f4_.setZero(nq_);
  z2_.setZero(L_[1].n);
  RC_.setZero(2, L_[1].n);
  Y_.setZero(L_[1].n, 2);
  S11_.setZero(n1_, n1_);
  x1_.setZero(n1_);
  y2_.setZero(L_[1].n);
  llt1_.compute(Eigen::MatrixXd::Identity(n1_, n1_));
  llt2_.compute(Eigen::MatrixXd::Identity(L_[1].n, L_[1].n));
  zd2_.setZero(L_[1].n);
  J_arm_ = mass_matrix(Eigen::VectorXd::Zero(nq_))(0, 0) - J_h1_;
  build_damping(arm, fx.structural_damping.ratio, options);
}

// ---- assembly ---------------------------------------------------------------------------------------------------

void TwoLinkTruthPlant::assemble_link(Link& L, const Eigen::Ref<const Eigen::VectorXd>& z,
                                      const Eigen::Ref<const Eigen::VectorXd>& zd, const Eigen::Vector2d& gl,
                                      bool want_mass) const {
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  if (want_mass) {
    L.M.setZero();
    L.C.setZero();
  }
  L.hv.setZero();
  L.gb.setZero();
  const double ad = zd(0), ad2 = ad * ad;
  double u_before = 0.0, vv_before = 0.0, ud_before = 0.0, Ug = 0.0, Fx = 0.0, Fy = 0.0;
  const bool fs = foreshortening_;
  for (int e = 0; e < L.n_el; ++e) {
    const int idx[5] = {0, dof(e, 0), dof(e, 1), dof(e, 2), dof(e, 3)};
    Eigen::Vector4d a, av;
    for (int k = 0; k < 4; ++k) {
      a(k) = idx[k + 1] >= 0 ? z(idx[k + 1]) : 0.0;
      av(k) = idx[k + 1] >= 0 ? zd(idx[k + 1]) : 0.0;
    }
    // per point: ℓ = (w, G a) and j_y = (x + u, N) on (α, the element's dofs); ∂s/∂z = (−ℓ − gb, j_y). The
    // element's M block Σm(ℓℓᵀ + j_y j_yᵀ): its u-free parts Σm x², Σm xN, Σm NNᵀ are constants, the rest
    // A0 = Σm(w² + (2x + u)u), v4 = Σm(wGa + uN), G44 = Σm(Ga)(Ga)ᵀ is summed here (as the one-link truth)
    const ElementSums& E = L.sums[e];
    const double S0 = E.m;
    double Sf = 0.0, A0 = 0.0, SX = 0.0;
    Vec5 s1 = Vec5::Zero(), hl = Vec5::Zero(), ell, jy;
    Eigen::Vector4d v4 = Eigen::Vector4d::Zero();
    Eigen::Matrix4d G44 = Eigen::Matrix4d::Zero();
    for (const Point& p : L.points[e]) {
      const double w = p.N.dot(a), wd = p.N.dot(av);
      Eigen::Vector4d g4 = Eigen::Vector4d::Zero();
      double u = 0.0, ud = 0.0, vv = 0.0;
      if (fs) {
        g4.noalias() = p.G * a;
        u = u_before - 0.5 * a.dot(g4);
        ud = ud_before - g4.dot(av);
        vv = vv_before + av.dot(p.G * av);
      }
      const double X = p.x + u;
      const double ax = -ad2 * X - 2.0 * ad * wd - vv, ay = -ad2 * w + 2.0 * ad * ud;
      const double fx = ax - gl(0), fy = ay - gl(1);
      ell << w, g4;
      jy << X, p.N;
      if (want_mass) {
        A0 += p.m * (w * w + (2.0 * p.x + u) * u);
        v4 += p.m * (w * g4 + u * p.N);
        if (fs) G44.noalias() += p.m * g4 * g4.transpose();
        SX += p.m * X;
      }
      s1 += p.m * ell;
      hl += p.m * (fy * jy - fx * ell);
      Sf += p.m * fx;
      Fy += p.m * fy;
      Ug -= p.m * (gl(0) * X + gl(1) * w);
    }
    Fx += Sf;
    Mat5 ml;
    Vec5 cy;
    if (want_mass) {
      ml(0, 0) = A0 + E.mxx;
      ml.block<4, 1>(1, 0) = v4 + E.mxN;
      ml.block<1, 4>(0, 1) = ml.block<4, 1>(1, 0).transpose();
      ml.block<4, 4>(1, 1) = G44 + E.mNN;
      cy << SX, E.mN;
    }
    const int me = 1 + 2 * e;  // gb lives on the dofs of nodes 1…e
    if (fs && e > 0) {
      const auto gbh = L.gb.head(me);
      if (want_mass) {
        // S0 gb gbᵀ on the lower triangle (the upper one is filled at the end); the cross terms s1 ⊗ gb both ways
        L.M.topLeftCorner(me, me).selfadjointView<Eigen::Lower>().rankUpdate(gbh, S0);
        for (int r = 0; r < 5; ++r) {
          if (idx[r] < 0) continue;
          L.M.col(idx[r]).head(me) += s1(r) * gbh;
          L.M.row(idx[r]).head(me) += s1(r) * gbh.transpose();
        }
        L.C.row(0).head(me) -= S0 * gbh.transpose();
      }
      L.hv.head(me) -= Sf * gbh;
    }
    for (int r = 0; r < 5; ++r) {
      if (idx[r] < 0) continue;
      L.hv(idx[r]) += hl(r);
      if (want_mass) {
        L.C(0, idx[r]) -= s1(r);
        L.C(1, idx[r]) += cy(r);
        for (int c = 0; c < 5; ++c)
          if (idx[c] >= 0) L.M(idx[r], idx[c]) += ml(r, c);
      }
    }
    if (fs) {
      const Eigen::Vector4d ge = L.G_elem[e] * a;
      for (int k = 0; k < 4; ++k)
        if (idx[k + 1] >= 0) L.gb(idx[k + 1]) += ge(k);
      u_before -= 0.5 * a.dot(ge);
      vv_before += av.dot(L.G_elem[e] * av);
      ud_before -= ge.dot(av);
    }
  }
  if (want_mass) L.M.triangularView<Eigen::StrictlyUpper>() = L.M.transpose();
  L.F = Eigen::Vector2d(Fx, Fy);
  L.Ug = Ug;
  L.u_tip = u_before;
  const int n = L.n;
  const double w = z(n - 2), wd = zd(n - 2), X = L.l + u_before;
  L.s_tip = Eigen::Vector2d(X, w);
  L.jt.setZero();
  L.jt.row(0) = -L.gb.transpose();
  L.jt(0, 0) = -w;
  L.jt(1, 0) = X;
  L.jt(1, n - 2) = 1.0;
  L.a_tip = Eigen::Vector2d(-ad2 * X - 2.0 * ad * wd - vv_before, -ad2 * w + 2.0 * ad * ud_before);
}

double TwoLinkTruthPlant::assemble(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                   const Eigen::Vector2d& g, bool want_mass, bool in_q) const {
  Link& A = L_[0];
  Link& B = L_[1];
  const int n1 = n1_, n2 = B.n;
  // link 1 in its frame α1 = θ1
  const Eigen::Matrix2d R1 = rotation(q(0));
  assemble_link(A, q.head(n1), qd.head(n1), R1.transpose() * g, want_mass);
  // link 2 in its frame α2 = θ1 + θ2 + w1'(ℓ1): z2 = (α2, a2); its base r2 accelerates by R1 a_tip (velocity
  // products), which acts on link 2 like gravity −R1 a_tip
  const double beta = q(n1) + q(n1 - 1);
  z2_(0) = q(0) + beta;
  zd2_(0) = qd(0) + qd(n1) + qd(n1 - 1);
  z2_.tail(n2 - 1) = q.tail(n2 - 1);
  zd2_.tail(n2 - 1) = qd.tail(n2 - 1);
  const Eigen::Matrix2d R2 = rotation(z2_(0)), Rb = rotation(beta);
  assemble_link(B, z2_, zd2_, R2.transpose() * g - Rb.transpose() * A.a_tip, want_mass);
  // in z = (θ1, a1, α2, a2): link 2's points move with r2 = R1 s1(ℓ1), ∂r2/∂z1 = R1 jt1, so they add
  // jt1ᵀRᵦF2 to h and m2 jt1ᵀjt1, jt1ᵀRᵦC2 to M
  h_.head(n1) = A.hv;
  h_.head(n1).noalias() += A.jt.transpose() * (Rb * B.F);
  h_.tail(n2) = B.hv;
  if (want_mass) {
    // jt1 = [r0; r1]: r0 = −(w1(ℓ), ∂u1(ℓ)/∂a) dense, r1 = (ℓ1 + u1(ℓ), e_{w1(ℓ)}) two entries
    const int wt = n1 - 2;
    const double X1 = A.s_tip(0);
    auto M11 = M_.topLeftCorner(n1, n1);
    M11 = A.M;
    M11.noalias() += (B.mass * A.jt.row(0).transpose()) * A.jt.row(0);
    M11(0, 0) += J_h1_ + B.mass * X1 * X1;
    M11(0, wt) += B.mass * X1;
    M11(wt, 0) += B.mass * X1;
    M11(wt, wt) += B.mass;
    auto M22 = M_.bottomRightCorner(n2, n2);
    M22 = B.M;
    M22(0, 0) += J_h2_ + I_p_;  // hub 2 turns with α2, the payload with α2 + w2'(ℓ2)
    M22(0, n2 - 1) += I_p_;
    M22(n2 - 1, 0) += I_p_;
    M22(n2 - 1, n2 - 1) += I_p_;
    RC_.noalias() = Rb * B.C;  // M12 = jt1ᵀ RC_ (rank 2)
    if (in_q) {
      auto M12 = M_.topRightCorner(n1, n2);
      M12.noalias() = A.jt.row(0).transpose() * RC_.row(0);
      M12.row(0) += X1 * RC_.row(1);
      M12.row(wt) += RC_.row(1);
      M_.bottomLeftCorner(n2, n1) = M12.transpose();
      // to q: z = P q, P = I + e_α2 dᵀ with d = e_θ1 + e_{w1'(ℓ1)}: M_q = PᵀM_zP
      M_.col(0) += M_.col(n1);
      M_.col(n1 - 1) += M_.col(n1);
      M_.row(0) += M_.row(n1);
      M_.row(n1 - 1) += M_.row(n1);
    }
  }
  if (in_q) {  // h_q = Pᵀh_z
    h_(0) += h_(n1);
    h_(n1 - 1) += h_(n1);
  }
  return A.Ug + B.Ug - B.mass * g.dot(R1 * A.s_tip);
}

Eigen::MatrixXd TwoLinkTruthPlant::mass_matrix(const Eigen::VectorXd& q) const {
  assemble(q, Eigen::VectorXd::Zero(nq_), Eigen::Vector2d::Zero(), true);
  return M_;
}

Eigen::VectorXd TwoLinkTruthPlant::velocity_forces(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  assemble(q, qd, Eigen::Vector2d::Zero(), false);
  return h_;
}

Eigen::VectorXd TwoLinkTruthPlant::gravity_forces(const Eigen::VectorXd& q) const {
  assemble(q, Eigen::VectorXd::Zero(nq_), g_, false);
  return h_;
}

void TwoLinkTruthPlant::accelerations(const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Vector2d& tau,
                                      Eigen::Ref<Eigen::VectorXd> qdd) const {
  assemble(q, qd, g_, true, false);  // M and h in z = (θ1, a1, α2, a2)
  const int n1 = n1_, n2 = nq_ - n1_;
  // generalised forces in q (joint torques on θ1, θ2; −Ka − Dȧ on the nodes), then in z: r_z = P⁻ᵀr_q − h_z, where
  // P⁻ᵀ moves the elbow torque's reaction onto θ1 and link 1's tip slope
  rhs_.setZero();
  rhs_(0) = tau(0);
  rhs_(n1) = tau(1);
  for (int i = 0; i < 2; ++i) {
    const int b = i == 0 ? 1 : n1 + 1, na = L_[i].n - 1;
    rhs_.segment(b, na).noalias() -= K_.block(b, b, na, na) * q.segment(b, na);
    rhs_.segment(b, na).noalias() -= D_.block(b, b, na, na) * qd.segment(b, na);
  }
  if (foreshortening_) {  // the exact curvature's U_4
    f4_.setZero();
    add_curvature_force(L_[0], q.head(n1), f4_.head(n1));
    add_curvature_force(L_[1], q.tail(n2), f4_.tail(n2));
    rhs_ -= f4_;
  }
  rhs_(0) -= tau(1);
  rhs_(n1 - 1) -= tau(1);
  rhs_ -= h_;
  // M_z = [A11, U W; WᵀUᵀ, A22] with U = jt1ᵀ, W = Rᵦ C2: the Schur complement of A22, A11 − U (W A22⁻¹ Wᵀ) Uᵀ
  llt2_.compute(M_.bottomRightCorner(n2, n2));
  if (llt2_.info() != Eigen::Success) throw SolverError("two-link truth plant: mass matrix not positive definite", 0.0);
  Y_ = RC_.transpose();
  llt2_.solveInPlace(Y_);
  const Eigen::Matrix2d S = RC_ * Y_;
  const auto U = L_[0].jt.transpose();
  // S11 = A11 − U S Uᵀ with U = (r0ᵀ, r1ᵀ), r0 dense, r1 = X1 e_θ1 + e_w1(ℓ): a rank-1 update on the lower triangle
  // (which LLT reads) and the r1 parts on two rows and columns
  const int wt = n1 - 2;
  const double X1 = L_[0].s_tip(0), Sc = 0.5 * (S(0, 1) + S(1, 0));
  const auto r0 = L_[0].jt.row(0).transpose();
  S11_ = M_.topLeftCorner(n1, n1);
  S11_.selfadjointView<Eigen::Lower>().rankUpdate(r0, -S(0, 0));
  S11_.col(0) -= (Sc * X1) * r0;
  S11_.col(wt) -= Sc * r0;
  S11_.row(0) -= (Sc * X1) * r0.transpose();
  S11_.row(wt) -= Sc * r0.transpose();
  S11_(0, 0) -= S(1, 1) * X1 * X1;
  S11_(wt, 0) -= S(1, 1) * X1;
  S11_(0, wt) -= S(1, 1) * X1;
  S11_(wt, wt) -= S(1, 1);
  llt1_.compute(S11_);
  if (llt1_.info() != Eigen::Success) throw SolverError("two-link truth plant: mass matrix not positive definite", 0.0);
  y2_ = rhs_.tail(n2);
  llt2_.solveInPlace(y2_);
  x1_ = rhs_.head(n1);
  x1_.noalias() -= U * (RC_ * y2_);
  llt1_.solveInPlace(x1_);
  qdd.head(n1) = x1_;
  qdd.tail(n2) = y2_;
  qdd.tail(n2).noalias() -= Y_ * (L_[0].jt * x1_);
  qdd(n1) -= x1_(0) + x1_(n1 - 1);  // θ̈2 = α̈2 − θ̈1 − ẅ1'(ℓ1)
}

double TwoLinkTruthPlant::kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  assemble(q, qd, g_, true);
  return 0.5 * qd.dot(M_ * qd);
}

double TwoLinkTruthPlant::potential_energy(const Eigen::VectorXd& q) const {
  const double Ug = assemble(q, Eigen::VectorXd::Zero(nq_), g_, false);
  double U4 = 0.0;
  if (foreshortening_) {
    f4_.setZero();
    U4 = add_curvature_force(L_[0], q.head(n1_), f4_.head(n1_)) + add_curvature_force(L_[1], q.tail(nq_ - n1_), f4_.tail(nq_ - n1_));
  }
  return Ug + U4 + 0.5 * q.dot(K_ * q);
}

Eigen::VectorXd TwoLinkTruthPlant::curvature_forces(const Eigen::VectorXd& q) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nq_);
  if (foreshortening_) {
    add_curvature_force(L_[0], q.head(n1_), f.head(n1_));
    add_curvature_force(L_[1], q.tail(nq_ - n1_), f.tail(nq_ - n1_));
  }
  return f;
}

double TwoLinkTruthPlant::add_curvature_force(const Link& L, const Eigen::Ref<const Eigen::VectorXd>& a,
                                              Eigen::Ref<Eigen::VectorXd> f) const {
  return detail::add_curvature_force(
      L.h, L.ei, [this](int e, int k) { return dof(e, k); },
      [&L](int e, double xi, Eigen::Vector4d& N, Eigen::Vector4d& dN, Eigen::Vector4d& ddN) { hermite(L, e, xi, N, dN, ddN); }, a, f);
}

// ---- damping and frequencies ----------------------------------------------------------------------------------

std::vector<int> TwoLinkTruthPlant::nodal_indices() const {
  std::vector<int> idx;
  for (int k = 0; k < nq_; ++k)
    if (k != 0 && k != n1_) idx.push_back(k);
  return idx;
}

std::vector<double> TwoLinkTruthPlant::clamped_frequencies(int count) const {
  const Eigen::MatrixXd M0 = mass_matrix(Eigen::VectorXd::Zero(nq_));
  const std::vector<int> idx = nodal_indices();
  const Eigen::MatrixXd Ka = K_(idx, idx), Ma = M0(idx, idx);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Ka, Ma, Eigen::EigenvaluesOnly);
  std::vector<double> w;
  for (int j = 0; j < std::min(count, static_cast<int>(idx.size())); ++j)
    w.push_back(std::sqrt(std::max(es.eigenvalues()(j), 0.0)));
  return w;
}

std::vector<double> TwoLinkTruthPlant::free_frequencies(int count) const {
  const Eigen::MatrixXd M0 = mass_matrix(Eigen::VectorXd::Zero(nq_));
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K_, M0, Eigen::EigenvaluesOnly);
  std::vector<double> w;
  for (int j = 2; j < std::min(count + 2, nq_); ++j) w.push_back(std::sqrt(std::max(es.eigenvalues()(j), 0.0)));
  return w;
}

void TwoLinkTruthPlant::build_damping(const ArmSpec& arm, double structural_ratio, const TruthOptions& options) {
  D_ = Eigen::MatrixXd::Zero(nq_, nq_);
  D_kv_ = Eigen::MatrixXd::Zero(nq_, nq_);
  const Eigen::MatrixXd M0 = mass_matrix(Eigen::VectorXd::Zero(nq_));
  if (structural_ratio > 0.0) D_kv_ = (2.0 * structural_ratio / clamped_frequencies(1).at(0)) * K_;
  const double w_arm = free_frequencies(1).at(0);
  cutoff_ = 2.0 * M_PI * (options.high_mode_cutoff > 0.0 ? options.high_mode_cutoff : 50.0 * w_arm / (2.0 * M_PI));
  for (int i = 0; i < 2; ++i) {
    // link i carrying the rest of the arm rigid (the other joint locked): the (θ_i, a_i) block of M(0)
    const int b = i == 0 ? 0 : n1_, n = L_[i].n, na = n - 1;
    const Eigen::MatrixXd Mi = M0.block(b, b, n, n), Ki = K_.block(b, b, n, n);
    D_.block(b + 1, b + 1, na, na) = detail::nodal_modal_damping(arm.links[i].modes, Mi, Ki, detail::free_hub_modes(Mi, Ki),
                                                              cutoff_, options.high_mode_damping);
  }
  D_ += D_kv_;
}

// ---- kinematics and sensors -----------------------------------------------------------------------------------

Eigen::VectorXd TwoLinkTruthPlant::local(int link, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (check(link) == 0) return q.head(n1_);
  Eigen::VectorXd z = q.tail(L_[1].n);
  z(0) = q(0) + q(n1_) + q(n1_ - 1);  // α2 (α̇2 for a rate vector: the same linear map)
  return z;
}

double TwoLinkTruthPlant::frame_angle(int link, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return check(link) == 0 ? q(0) : q(0) + q(n1_) + q(n1_ - 1);
}

double TwoLinkTruthPlant::deflection(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q, int derivative) const {
  const Link& L = L_[check(link)];
  const Eigen::VectorXd z = local(link, q);
  const int e = element_of(L, x);
  Eigen::Vector4d N, dN, ddN, a;
  hermite(L, e, std::clamp((x - L.nodes[e]) / L.h[e], 0.0, 1.0), N, dN, ddN);
  for (int k = 0; k < 4; ++k) a(k) = dof(e, k) >= 0 ? z(dof(e, k)) : 0.0;
  return derivative == 0 ? N.dot(a) : derivative == 1 ? dN.dot(a) : ddN.dot(a);
}

// u(x) = −½∫₀ˣw'² and u̇(x) = −∫₀ˣw'ẇ' of the local coordinates z, ż.
Eigen::Vector2d TwoLinkTruthPlant::axial(const Link& L, double x, const Eigen::VectorXd& z, const Eigen::VectorXd& zd) const {
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  if (!foreshortening_) return out;
  const int e_x = element_of(L, x);
  for (int e = 0; e <= e_x; ++e) {
    Eigen::Vector4d a, av;
    for (int k = 0; k < 4; ++k) {
      a(k) = dof(e, k) >= 0 ? z(dof(e, k)) : 0.0;
      av(k) = dof(e, k) >= 0 ? zd(dof(e, k)) : 0.0;
    }
    Eigen::Matrix4d G = L.G_elem[e];
    if (e == e_x) G = make_point(L, e, std::clamp((x - L.nodes[e]) / L.h[e], 0.0, 1.0), 0.0).G;
    out(0) -= 0.5 * a.dot(G * a);
    out(1) -= a.dot(G * av);
  }
  return out;
}

double TwoLinkTruthPlant::axial_displacement(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const Eigen::VectorXd z = local(link, q);
  return axial(L_[check(link)], x, z, z)(0);
}

Eigen::Vector2d TwoLinkTruthPlant::point_position(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const Eigen::Vector2d s(x + axial_displacement(link, x, q), deflection(link, x, q));
  const Eigen::Vector2d p = rotation(frame_angle(link, q)) * s;
  return link == 0 ? p : point_position(0, L_[0].l, q) + p;
}

Eigen::Vector2d TwoLinkTruthPlant::point_velocity(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qd) const {
  // ṗ = ṙ_i + R(α_i)(α̇_i S s + ṡ), s = (x + u, w), ṡ = (u̇, ẇ)
  const Link& L = L_[check(link)];
  const Eigen::VectorXd z = local(link, q), zd = local(link, qd);
  const int e = element_of(L, x);
  Eigen::Vector4d N, dN, ddN, a, av;
  hermite(L, e, std::clamp((x - L.nodes[e]) / L.h[e], 0.0, 1.0), N, dN, ddN);
  for (int k = 0; k < 4; ++k) {
    a(k) = dof(e, k) >= 0 ? z(dof(e, k)) : 0.0;
    av(k) = dof(e, k) >= 0 ? zd(dof(e, k)) : 0.0;
  }
  const Eigen::Vector2d u = axial(L, x, z, zd);
  const double X = x + u(0), w = N.dot(a);
  const Eigen::Vector2d v_loc(-zd(0) * w + u(1), zd(0) * X + N.dot(av));
  const Eigen::Vector2d v = rotation(z(0)) * v_loc;
  return link == 0 ? v : point_velocity(0, L_[0].l, q, qd) + v;
}

double TwoLinkTruthPlant::tip_normal_acceleration(int link, const Eigen::Ref<const Eigen::VectorXd>& q,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                  const Eigen::Ref<const Eigen::VectorXd>& qdd) const {
  check(link);
  assemble(q, qd, Eigen::Vector2d::Zero(), false);  // the tips' Jacobians and velocity-product accelerations
  const Link& A = L_[0];
  const Link& B = L_[1];
  const int n1 = n1_, n2 = B.n;
  // link 1's tip in link 1's frame: jt1 z̈1 + a_tip1
  Eigen::Vector2d acc = A.jt * qdd.head(n1) + A.a_tip;
  double slope = q(n1 - 1);
  if (link == 1) {  // into link 2's frame, plus link 2's tip relative to r2
    Eigen::VectorXd zdd2 = qdd.tail(n2);
    zdd2(0) = qdd(0) + qdd(n1) + qdd(n1 - 1);
    acc = rotation(q(n1) + q(n1 - 1)).transpose() * acc + B.jt * zdd2 + B.a_tip;
    slope = q(nq_ - 1);
  }
  const double nx = -slope, ny = foreshortening_ ? 1.0 - 0.5 * slope * slope : 1.0;
  return (nx * acc(0) + ny * acc(1)) / std::hypot(nx, ny);
}

}  // namespace flexlink
