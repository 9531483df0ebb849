// MultilinkPlant's O(n) forward dynamics: the articulated-body recursion of multilink.hpp ("O(n) forward
// dynamics"), on the same kinematics and energies as the dense H(q), c, g of multilink.cpp.
#include <type_traits>

#include "flexlink/dynamics/multilink.hpp"

namespace flexlink {
namespace {

//! n + k at compile time, Eigen::Dynamic staying Dynamic.
constexpr int plus(int n, int k) { return n == Eigen::Dynamic ? Eigen::Dynamic : n + k; }

//! Calls f(std::integral_constant<int, n_e>) for n_e = 1 … 6 (the per-body algebra at fixed size, unrolled
//! by Eigen) and f(std::integral_constant<int, Eigen::Dynamic>) otherwise.
template <class F>
void with_modes(int ne, F&& f) {
  switch (ne) {
    case 1: f(std::integral_constant<int, 1>{}); return;
    case 2: f(std::integral_constant<int, 2>{}); return;
    case 3: f(std::integral_constant<int, 3>{}); return;
    case 4: f(std::integral_constant<int, 4>{}); return;
    case 5: f(std::integral_constant<int, 5>{}); return;
    case 6: f(std::integral_constant<int, 6>{}); return;
    default: f(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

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
}

void MultilinkPlant::size_recursion(Workspace& w) const {
  w.body.clear();
  w.body.resize(n_);  // each default-constructed: a copied LLT would read its unset info (UBSan)
  for (int i = 0; i < n_; ++i) {
    Workspace::Body& b = w.body[i];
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

void MultilinkPlant::recursive_forward_dynamics(Workspace& w, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const {
  check_forward_sizes(q, qd, u, qdd);
  pose(w, q);
  using Eigen::Map;
  using Eigen::Matrix;

  // ---- base to tip: M_i, b_i (χ̈_i = 0), the child's map P̂ and velocity products, τ_i ---------------------
  double ad = 0.0, wped_prev = 0.0;  // α̇_i, φ_{i−1}'(ℓ)ᵀδ̇_{i−1}
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    Workspace::Body& b = w.body[i];
    ad += qd(i) + wped_prev;
    wped_prev = L.mi.phi_tip_slope.dot(qd.segment(L.off, L.ne));
    with_modes(L.ne, [&](auto tag) {
      constexpr int NE = decltype(tag)::value, M = plus(NE, 3);
      using VecE = Matrix<double, NE, 1>;
      using MatE = Matrix<double, NE, NE>;
      const int ne = L.ne, m = 3 + ne;
      const Map<const VecE> d(q.data() + L.off, ne), dd(qd.data() + L.off, ne);
      const Map<const VecE> phi0(L.mi.phi_base_slope.data(), ne), mu(L.mi.mu.data(), ne), nu(L.mi.nu.data(), ne);
      const Map<const VecE> phi_e(L.mi.phi_tip.data(), ne), slope_e(L.mi.phi_tip_slope.data(), ne);
      Map<VecE> rd(w.rho_delta.data() + L.off, ne), t(w.t1.data() + L.off, ne);
      rd.noalias() = Map<const MatE>(L.rho_rel.data(), ne, ne) * d;
      const double c = w.ca(i), s = w.sa(i), ad2 = ad * ad;
      const double mr = L.moment + w.urho(i);                               // ∫ρ(x + u)
      const double sx = c * mr - s * w.mud(i), sy = s * mr + c * w.mud(i);  // σ_i = R σ_loc
      const double Ih = arm_.links[i].hub.inertia;

      // M_i: (r, r) m I; (r, α) R S σ_loc; (r, δ) R ∂σ_loc/∂δ = R(−G_ρδ, μ)ᵀ; (α, α) A + I_h; (α, δ) b + I_hφ'(0);
      // (δ, δ) C + I_hφ'(0)φ'(0)ᵀ (the hub turns with α_i + φ_i'(0)ᵀδ_i).
      Map<Matrix<double, M, M>> IA(b.IA.data(), m, m);
      IA(0, 0) = IA(1, 1) = L.body_mass;
      IA(0, 1) = IA(1, 0) = 0.0;
      IA(0, 2) = IA(2, 0) = -sy;
      IA(1, 2) = IA(2, 1) = sx;
      auto Mdd = IA.template bottomRightCorner<NE, NE>(ne, ne);
      Mdd = Map<const MatE>(L.mi.rho.data(), ne, ne);
      Mdd.noalias() += Ih * phi0 * phi0.transpose();
      auto Mad = IA.row(2).template segment<NE>(3, ne);
      Mad = (nu + Ih * phi0).transpose();
      double dA = d.dot(rd);
      if (stiff_) {
        relative_terms(w, i, q);
        const Workspace::Relative& R = w.rel[i];
        dA = R.dA;
        Mdd += R.Z;
        Mad += R.db.transpose();
      }
      IA(2, 2) = L.mi.I_o + dA + Ih;
      for (int j = 0; j < ne; ++j) {
        const double gx = stiff_ ? -w.grho(L.off + j) : 0.0, gy = mu(j);
        IA(0, 3 + j) = IA(3 + j, 0) = c * gx - s * gy;
        IA(1, 3 + j) = IA(3 + j, 1) = s * gx + c * gy;
        IA(3 + j, 2) = IA(2, 3 + j);
      }

      // b_i: ∫ρ p̈ at χ̈ = 0 is σ̈ = R(−α̇²(m r + ∫ρu) − 2α̇ μᵀδ̇ + (∫ρu)¨, −α̇² μᵀδ + 2α̇(∫ρu)˙)ᵀ; the (α, δ) rows
      // are the relative part d/dt ∂T_rel/∂(α̇, δ̇) − ∂T_rel/∂(α, δ) (as bias_forces()).
      Map<Matrix<double, M, 1>> pA(b.pA.data(), m);
      double mudd = mu.dot(dd), urd = 0.0, urdd = 0.0;
      if (stiff_) {
        urd = -w.grho.segment(L.off, ne).dot(dd);
        t.noalias() = L.G_rho * dd;
        urdd = -dd.dot(t);
      }
      const double flx = -ad2 * mr - 2.0 * ad * mudd + urdd, fly = -ad2 * w.mud(i) + 2.0 * ad * urd;
      pA(0) = c * flx - s * fly;
      pA(1) = s * flx + c * fly;
      auto pd = pA.template segment<NE>(3, ne);
      if (!stiff_) {
        pA(2) = 2.0 * ad * rd.dot(dd);
        pd = -ad2 * rd;
      } else {
        Workspace::Relative& R = w.rel[i];
        t.noalias() = R.B * dd;
        pA(2) = ad * R.gradA.dot(dd) + dd.dot(t);
        t.noalias() -= R.B.transpose() * dd;
        pd = ad * t - (0.5 * ad2) * R.gradA;
        for (int k = 0; k < ne; ++k)
          for (int e = 0; e < ne; ++e) R.v2(e + ne * k) = dd(e) * dd(k);
        R.y2.noalias() = L.Q * R.v2;  // ∫ρ G(δ̇ᵀGδ̇), then times δ
        pd.noalias() += Map<const Eigen::MatrixXd>(R.y2.data(), ne, ne) * R.d;
      }

      // The child's base: r_{i+1} = r_i + R(α_i)(ℓ + u_e, w_e)ᵀ, α_{i+1} − θ_{i+1} = α_i + φ'(ℓ)ᵀδ_i.
      Map<Matrix<double, 3, M>> P(b.P.data(), 3, m);
      const Eigen::Vector2d dr = w.r.col(i + 1) - w.r.col(i);
      P(0, 2) = -dr.y();
      P(1, 2) = dr.x();
      for (int j = 0; j < ne; ++j) {
        const double ex = stiff_ ? -w.gl(L.off + j) : 0.0, ey = phi_e(j);
        P(0, 3 + j) = c * ex - s * ey;
        P(1, 3 + j) = s * ex + c * ey;
        P(2, 3 + j) = slope_e(j);
      }
      const double wed = phi_e.dot(dd);
      double ued = 0.0, uedd = 0.0;
      if (stiff_) {
        ued = -w.gl.segment(L.off, ne).dot(dd);
        t.noalias() = L.G_tip * dd;
        uedd = -dd.dot(t);
      }
      const double lx = -ad2 * (L.length + w.ue(i)) - 2.0 * ad * wed + uedd, ly = -ad2 * w.we(i) + 2.0 * ad * ued;
      b.c = Eigen::Vector3d(c * lx - s * ly, s * lx + c * ly, 0.0);

      // τ_i: the generalised forces on ν_i = (θ_i, δ_i) other than inertia and gravity.
      constexpr int K = plus(NE, 1);
      Map<Matrix<double, K, 1>> tau(b.tau.data(), 1 + ne), nud(b.acc.data(), 1 + ne);  // acc as scratch: ν̇_i
      const double uj = u(i) + coulomb(i, qd(i) + phi0.dot(dd));
      nud(0) = qd(i);
      nud.template segment<NE>(1, ne) = dd;
      tau(0) = uj;
      tau.template segment<NE>(1, ne) = uj * phi0;
      tau.noalias() -= Map<const Matrix<double, K, K>>(L.D_nu.data(), 1 + ne, 1 + ne) * nud;
      tau.template segment<NE>(1, ne).noalias() -= Map<const MatE>(L.K_nu.data(), ne, ne) * d;
      if (stiff_) subtract_curvature_force(w, i, d, tau.segment(1, ne));
    });
  }

  // ---- tip to base: I^A_i, p^A_i, D_i = LLᵀ (L kept in I^A_i's (ν, ν) corner), and what passes to the parent ----
  for (int i = n_ - 1; i >= 0; --i) {
    Workspace::Body& b = w.body[i];
    with_modes(links_[i].ne, [&](auto tag) {
      constexpr int NE = decltype(tag)::value, M = plus(NE, 3), K = plus(NE, 1);
      const int k = 1 + links_[i].ne, m = 2 + k;
      Map<Matrix<double, M, M>> IA(b.IA.data(), m, m);
      Map<Matrix<double, M, 1>> pA(b.pA.data(), m);
      const Map<const Matrix<double, 3, M>> P(b.P.data(), 3, m);
      if (i < n_ - 1) {  // the child: P̂ᵀ I^a P̂ on r only, P̂ᵀ(I^a c + p^a) with p^a(α) the child's joint torque
        const Workspace::Body& ch = w.body[i + 1];
        Map<Matrix<double, 2, M>> X(b.X.data(), 2, m);
        X.noalias() = ch.Ia * P.template topRows<2>();
        IA.noalias() += P.template topRows<2>().transpose() * X;
        Eigen::Vector3d f = ch.pa;
        f.head<2>().noalias() += ch.Ia * b.c.head<2>();
        pA.noalias() += P.transpose() * f;
      } else if (arm_.payload.mass != 0.0 || arm_.payload.inertia != 0.0) {  // a body without coordinates
        const Eigen::Vector3d mp(arm_.payload.mass, arm_.payload.mass, arm_.payload.inertia);
        for (int a = 0; a < m; ++a)  // P̂ᵀ diag(m_p, m_p, I_p) P̂, without a temporary
          for (int c = 0; c < m; ++c)
            IA(a, c) += mp(0) * (P(0, a) * P(0, c) + P(1, a) * P(1, c)) + mp(2) * P(2, a) * P(2, c);
        pA.noalias() += P.transpose() * mp.cwiseProduct(b.c);
      }
      auto D = IA.template bottomRightCorner<K, K>(k, k);
      const double dmax = D.diagonal().maxCoeff();
      bool ok;
      if constexpr (NE == Eigen::Dynamic) {  // the preallocated factorisation (a local one would allocate)
        b.llt.compute(D);
        ok = b.llt.info() == Eigen::Success;
        D = b.llt.matrixLLT();
      } else {  // fixed size: on the stack, unrolled
        const Eigen::LLT<Matrix<double, K, K>> llt(D);
        ok = llt.info() == Eigen::Success;
        D = llt.matrixLLT();
      }
      if (ok) {
        const double lmin = D.diagonal().minCoeff();
        ok = lmin * lmin > kPivotTolerance * dmax;
      }
      if (!ok) throw_singular(q);
      const auto Lv = D.template triangularView<Eigen::Lower>();
      Map<Matrix<double, K, 3>> Vz(b.Vz.data(), k, 3);
      Vz.template leftCols<2>() = IA.template bottomLeftCorner<K, 2>(k, 2);
      Vz.col(2) = Map<const Matrix<double, K, 1>>(b.tau.data(), k) - pA.template segment<K>(2, k);
      for (int col = 0; col < 3; ++col) Lv.solveInPlace(Vz.col(col));
      const auto V = Vz.template leftCols<2>();
      b.Ia = IA.template topLeftCorner<2, 2>();
      b.Ia.noalias() -= V.transpose() * V;
      b.pa.head<2>() = pA.template head<2>();
      b.pa.head<2>().noalias() += V.transpose() * Vz.col(2);
      b.pa(2) = b.tau(0);  // the joint's equation: what the subtree exerts on θ_i is τ_i(θ)
    });
  }

  // ---- base to tip: (α̈_i, δ̈_i) = L⁻ᵀ(z − V r̈_i), θ̈_i = α̈_i − ÿ_α, ÿ_{i+1} = P̂_i χ̈_i + c_i; the base accelerates
  // by −g_0 ---------------------------------------------------------------------------------------------------------
  Eigen::Vector3d y(-arm_.gravity.x(), -arm_.gravity.y(), 0.0);  // (r̈_i, α̈_i − θ̈_i)
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    Workspace::Body& b = w.body[i];
    with_modes(L.ne, [&](auto tag) {
      constexpr int NE = decltype(tag)::value, M = plus(NE, 3), K = plus(NE, 1);
      const int ne = L.ne, k = 1 + ne, m = 3 + ne;
      const Map<const Matrix<double, M, M>> IA(b.IA.data(), m, m);
      const Map<const Matrix<double, K, 3>> Vz(b.Vz.data(), k, 3);
      Map<Matrix<double, K, 1>> acc(b.acc.data(), k);
      acc = Vz.col(2);
      acc.noalias() -= Vz.template leftCols<2>() * y.head<2>();
      IA.template bottomRightCorner<K, K>(k, k).template triangularView<Eigen::Lower>().transpose().solveInPlace(acc);
      qdd(i) = acc(0) - y(2);
      qdd.segment(L.off, ne) = acc.template segment<NE>(1, ne);
      if (i + 1 < n_) {
        const Map<const Matrix<double, 3, M>> P(b.P.data(), 3, m);
        y(2) = acc(0);
        Eigen::Vector3d next = b.c;
        next.noalias() += P.template leftCols<3>() * y;
        next.noalias() += P.template rightCols<NE>(ne) * acc.template segment<NE>(1, ne);
        y = next;
      }
    });
  }
}

}  // namespace flexlink
