// MultilinkPlant's O(n) forward dynamics: the articulated-body recursion of multilink.hpp ("O(n) forward
// dynamics"), on the same kinematics and energies as the dense H(q), c, g of multilink.cpp.
#include <cmath>
#include <string>

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/error.hpp"

namespace flexlink {
namespace {

// Relative size of the smallest Cholesky pivot of a D_i below which H(q) counts as singular (the dense path's
// test on H's own factor).
constexpr double kPivotTolerance = 1e-13;

}  // namespace

void MultilinkPlant::build_recursion() {
  for (int i = 0; i < n_; ++i) {
    Link& L = links_[i];
    const int k = 1 + L.ne;
    L.D_nu.resize(k, k);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) L.D_nu(a, b) = D_(a ? L.off + a - 1 : i, b ? L.off + b - 1 : i);
    L.K_nu = K_.block(L.off, L.off, L.ne, L.ne);
  }
  ws_.body.assign(n_, Workspace::Body{});
  for (int i = 0; i < n_; ++i) {
    Workspace::Body& b = ws_.body[i];
    const int ne = links_[i].ne, m = 3 + ne;
    b.IA.setZero(m, m);
    b.pA.setZero(m);
    b.P.setZero(3, m);
    b.P.leftCols<3>().setIdentity();  // r_{i+1} moves with r_i; α_{i+1} with α_i
    b.X.setZero(2, m);
    b.c.setZero();
    b.Ia.setZero();
    b.pa.setZero();
    b.Vz.setZero(1 + ne, 3);
    b.tau.setZero(1 + ne);
    b.acc.setZero(1 + ne);
    b.llt.compute(Eigen::MatrixXd::Identity(1 + ne, 1 + ne));  // sizes the factor
  }
}

void MultilinkPlant::recursive_forward_dynamics(const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const {
  check_sizes(q);
  check_sizes(qd);
  if (u.size() != n_ || qdd.size() != nq_)
    throw InputError("forward_dynamics: u has " + std::to_string(u.size()) + " entries (expected " + std::to_string(n_) +
                     "), q̈ has " + std::to_string(qdd.size()) + " (expected " + std::to_string(nq_) + ")");
  Workspace& w = ws_;
  pose(q);

  // ---- base to tip: M_i, b_i (χ̈_i = 0), the child's map P̂ and velocity products, τ_i ---------------------
  double ad = 0.0, wped_prev = 0.0;  // α̇_i, φ_{i−1}'(ℓ)ᵀδ̇_{i−1}
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    Workspace::Body& b = w.body[i];
    const int ne = L.ne;
    const auto d = q.segment(L.off, ne), dd = qd.segment(L.off, ne);
    auto rd = w.rho_delta.segment(L.off, ne);
    rd.noalias() = L.rho_rel * d;
    ad += qd(i) + wped_prev;
    wped_prev = L.mi.phi_tip_slope.dot(dd);
    const double c = w.ca(i), s = w.sa(i), ad2 = ad * ad;
    const double mr = L.moment + w.urho(i);                               // ∫ρ(x + u)
    const double sx = c * mr - s * w.mud(i), sy = s * mr + c * w.mud(i);  // σ_i = R σ_loc
    const double Ih = arm_.links[i].hub.inertia;
    const Eigen::VectorXd& phi0 = L.mi.phi_base_slope;

    // M_i: (r, r) m I; (r, α) R S σ_loc; (r, δ) R ∂σ_loc/∂δ = R(−G_ρδ, μ)ᵀ; (α, α) A + I_h; (α, δ) b + I_hφ'(0);
    // (δ, δ) C + I_hφ'(0)φ'(0)ᵀ (the hub turns with α_i + φ_i'(0)ᵀδ_i).
    Eigen::MatrixXd& M = b.IA;
    M(0, 0) = M(1, 1) = L.body_mass;
    M(0, 1) = M(1, 0) = 0.0;
    M(0, 2) = M(2, 0) = -sy;
    M(1, 2) = M(2, 1) = sx;
    auto Mdd = M.bottomRightCorner(ne, ne);
    Mdd = L.mi.rho;
    Mdd.noalias() += Ih * phi0 * phi0.transpose();
    auto Mad = M.row(2).tail(ne);
    Mad = (L.mi.nu + Ih * phi0).transpose();
    double dA = d.dot(rd);
    if (stiff_) {
      relative_terms(i, q);
      const Workspace::Relative& R = w.rel[i];
      dA = R.dA;
      Mdd += R.Z;
      Mad += R.db.transpose();
    }
    M(2, 2) = L.mi.I_o + dA + Ih;
    for (int j = 0; j < ne; ++j) {
      const double gx = stiff_ ? -w.grho(L.off + j) : 0.0, gy = L.mi.mu(j);
      M(0, 3 + j) = M(3 + j, 0) = c * gx - s * gy;
      M(1, 3 + j) = M(3 + j, 1) = s * gx + c * gy;
      M(3 + j, 2) = M(2, 3 + j);
    }

    // b_i: ∫ρ p̈ at χ̈ = 0 is σ̈ = R(−α̇²(m r + ∫ρu) − 2α̇ μᵀδ̇ + (∫ρu)¨, −α̇² μᵀδ + 2α̇(∫ρu)˙)ᵀ; the (α, δ) rows
    // are the relative part d/dt ∂T_rel/∂(α̇, δ̇) − ∂T_rel/∂(α, δ) (as bias_forces()).
    double mudd = L.mi.mu.dot(dd), urd = 0.0, urdd = 0.0;
    auto t = w.t1.segment(L.off, ne);
    if (stiff_) {
      urd = -w.grho.segment(L.off, ne).dot(dd);
      t.noalias() = L.G_rho * dd;
      urdd = -dd.dot(t);
    }
    const double flx = -ad2 * mr - 2.0 * ad * mudd + urdd, fly = -ad2 * w.mud(i) + 2.0 * ad * urd;
    b.pA(0) = c * flx - s * fly;
    b.pA(1) = s * flx + c * fly;
    auto pd = b.pA.tail(ne);
    if (!stiff_) {
      b.pA(2) = 2.0 * ad * rd.dot(dd);
      pd = -ad2 * rd;
    } else {
      Workspace::Relative& R = w.rel[i];
      t.noalias() = R.B * dd;
      b.pA(2) = ad * R.gradA.dot(dd) + dd.dot(t);
      t.noalias() -= R.B.transpose() * dd;
      pd = ad * t - (0.5 * ad2) * R.gradA;
      for (int k = 0; k < ne; ++k)
        for (int e = 0; e < ne; ++e) R.v2(e + ne * k) = dd(e) * dd(k);
      R.y2.noalias() = L.Q * R.v2;  // ∫ρ G(δ̇ᵀGδ̇), then times δ
      pd.noalias() += Eigen::Map<const Eigen::MatrixXd>(R.y2.data(), ne, ne) * R.d;
    }

    // The child's base: r_{i+1} = r_i + R(α_i)(ℓ + u_e, w_e)ᵀ, α_{i+1} − θ_{i+1} = α_i + φ'(ℓ)ᵀδ_i.
    const Eigen::Vector2d dr = w.r.col(i + 1) - w.r.col(i);
    b.P(0, 2) = -dr.y();
    b.P(1, 2) = dr.x();
    for (int j = 0; j < ne; ++j) {
      const double ex = stiff_ ? -w.gl(L.off + j) : 0.0, ey = L.mi.phi_tip(j);
      b.P(0, 3 + j) = c * ex - s * ey;
      b.P(1, 3 + j) = s * ex + c * ey;
      b.P(2, 3 + j) = L.mi.phi_tip_slope(j);
    }
    const double wed = L.mi.phi_tip.dot(dd);
    double ued = 0.0, uedd = 0.0;
    if (stiff_) {
      ued = -w.gl.segment(L.off, ne).dot(dd);
      t.noalias() = L.G_tip * dd;
      uedd = -dd.dot(t);
    }
    const double lx = -ad2 * (L.length + w.ue(i)) - 2.0 * ad * wed + uedd, ly = -ad2 * w.we(i) + 2.0 * ad * ued;
    b.c = Eigen::Vector3d(c * lx - s * ly, s * lx + c * ly, 0.0);

    // τ_i: the generalised forces on ν_i = (θ_i, δ_i) other than inertia and gravity.
    const double uj = u(i) + coulomb(i, qd(i) + phi0.dot(dd));
    b.acc(0) = qd(i);  // ν̇_i (acc as scratch)
    b.acc.tail(ne) = dd;
    b.tau(0) = uj;
    b.tau.tail(ne) = uj * phi0;
    b.tau.noalias() -= L.D_nu * b.acc;
    b.tau.tail(ne).noalias() -= L.K_nu * d;
  }

  // ---- tip to base: I^A_i, p^A_i, D_i = LLᵀ, and what passes to the parent -------------------------------------
  for (int i = n_ - 1; i >= 0; --i) {
    Workspace::Body& b = w.body[i];
    const int k = 1 + links_[i].ne, m = 2 + k;
    if (i < n_ - 1) {  // the child: P̂ᵀ I^a P̂ on r only, P̂ᵀ(I^a c + p^a) with p^a(α) the child's joint torque
      const Workspace::Body& ch = w.body[i + 1];
      b.X.noalias() = ch.Ia * b.P.topRows<2>();
      b.IA.noalias() += b.P.topRows<2>().transpose() * b.X;
      Eigen::Vector3d f = ch.pa;
      f.head<2>().noalias() += ch.Ia * b.c.head<2>();
      b.pA.noalias() += b.P.transpose() * f;
    } else if (arm_.payload.mass != 0.0 || arm_.payload.inertia != 0.0) {  // a body without coordinates
      const Eigen::Vector3d mp(arm_.payload.mass, arm_.payload.mass, arm_.payload.inertia);
      for (int a = 0; a < m; ++a)
        for (int c = 0; c < m; ++c)
          b.IA(a, c) += mp(0) * (b.P(0, a) * b.P(0, c) + b.P(1, a) * b.P(1, c)) + mp(2) * b.P(2, a) * b.P(2, c);
      b.pA.noalias() += b.P.transpose() * mp.cwiseProduct(b.c);
    }
    b.llt.compute(b.IA.bottomRightCorner(k, k));
    bool ok = b.llt.info() == Eigen::Success;
    if (ok) {
      const double lmin = b.llt.matrixLLT().diagonal().minCoeff();
      ok = lmin * lmin > kPivotTolerance * b.IA.diagonal().tail(k).maxCoeff();
    }
    if (!ok) throw_singular(q);
    b.Vz.leftCols<2>() = b.IA.bottomLeftCorner(k, 2);
    b.Vz.col(2) = b.tau - b.pA.tail(k);
    b.llt.matrixL().solveInPlace(b.Vz);
    const auto V = b.Vz.leftCols<2>();
    b.Ia = b.IA.topLeftCorner<2, 2>();
    b.Ia.noalias() -= V.transpose() * V;
    b.pa.head<2>() = b.pA.head<2>();
    b.pa.head<2>().noalias() += V.transpose() * b.Vz.col(2);
    b.pa(2) = b.tau(0);  // the joint's equation: what the subtree exerts on θ_i is τ_i(θ)
  }

  // ---- base to tip: (α̈_i, δ̈_i) = L⁻ᵀ(z − V r̈_i), θ̈_i = α̈_i − ÿ_α, ÿ_{i+1} = P̂_i χ̈_i + c_i; the base accelerates
  // by −g_0 ---------------------------------------------------------------------------------------------------------
  Eigen::Vector3d y(-arm_.gravity.x(), -arm_.gravity.y(), 0.0);  // (r̈_i, α̈_i − θ̈_i)
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    Workspace::Body& b = w.body[i];
    b.acc = b.Vz.col(2);
    b.acc.noalias() -= b.Vz.leftCols<2>() * y.head<2>();
    b.llt.matrixU().solveInPlace(b.acc);
    qdd(i) = b.acc(0) - y(2);
    qdd.segment(L.off, L.ne) = b.acc.tail(L.ne);
    if (i + 1 < n_) {
      y(2) = b.acc(0);
      Eigen::Vector3d next = b.c;
      next.noalias() += b.P.leftCols<3>() * y;
      next.noalias() += b.P.rightCols(L.ne) * b.acc.tail(L.ne);
      y = next;
    }
  }
}

}  // namespace flexlink
