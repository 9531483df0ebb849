#include "flexlink/dynamics/multilink.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "flexlink/error.hpp"
#include "flexlink/modes/make_basis.hpp"
#include "flexlink/modes/quadrature.hpp"
#include "flexlink/format.hpp"

namespace flexlink {
namespace {

std::string format_vector(const VecRef& v) {
  std::string s = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_number(v(i));
  return s + ")";
}

std::vector<std::unique_ptr<ModalBasis>> default_bases(const ArmSpec& arm) {
  if (arm.links.empty()) throw InputError("multilink arm: needs at least one link");
  std::vector<std::unique_ptr<ModalBasis>> bases;
  for (std::size_t i = 0; i < arm.links.size(); ++i) {
    try {
      bases.push_back(make_basis(arm.links[i], tip_load(arm, static_cast<int>(i))));
    } catch (const InputError& e) {
      throw InputError("links[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return bases;
}

}  // namespace

MultilinkPlant::MultilinkPlant(const ArmSpec& arm) : MultilinkPlant(arm, default_bases(with_rotor_inertia(arm))) {}

MultilinkPlant::MultilinkPlant(const ArmSpec& arm, std::vector<std::unique_ptr<ModalBasis>> bases)
    : arm_(with_rotor_inertia(arm)) {  // the motor rotors in the hub inertia
  build(std::move(bases));
}

void MultilinkPlant::build(std::vector<std::unique_ptr<ModalBasis>> bases) {
  n_ = static_cast<int>(arm_.links.size());
  stiff_ = arm_.geometric_stiffening;
  approx_ = arm_.inertia_approximation;
  cs_ = stiff_ ? 3 : 2;
  if (n_ == 0) throw InputError("multilink arm: needs at least one link");
  if (static_cast<int>(bases.size()) != n_)
    throw InputError("multilink arm: " + std::to_string(bases.size()) + " bases for " + std::to_string(n_) + " links");
  if (!arm_.joints.empty() && static_cast<int>(arm_.joints.size()) != n_)
    throw InputError("joints: " + std::to_string(arm_.joints.size()) + " given for " + std::to_string(n_) + " links");

  // ---- per link: basis, (6.79), index map --------------------------------------------------------------
  links_.resize(n_);
  int off = n_;
  for (int i = 0; i < n_; ++i) {
    const LinkSpec& spec = arm_.links[i];
    Link& L = links_[i];
    const std::string where = "links[" + std::to_string(i) + "]";
    if (!bases[i]) throw InputError(where + ": no basis");
    L.basis = std::move(bases[i]);
    if (std::abs(L.basis->length() - spec.length) > 1e-12 * spec.length)
      throw InputError(where + ": basis length " + std::to_string(L.basis->length()) + " m differs from the link length " +
                       std::to_string(spec.length) + " m");
    L.ne = L.basis->size();
    L.off = off;
    off += L.ne;
    if (!spec.modes.damping_ratio.empty() && static_cast<int>(spec.modes.damping_ratio.size()) != L.ne)
      throw InputError(where + ".modes.damping_ratio: " + std::to_string(spec.modes.damping_ratio.size()) +
                       " values for " + std::to_string(L.ne) + " modes");
    L.mi = modal_integrals(*L.basis, spec);
    L.length = spec.length;
    L.mass = L.mi.m;
    L.moment = L.mi.m * L.mi.r;
    L.body_mass = L.mi.m + spec.hub.mass;
    ne_max_ = std::max(ne_max_, L.ne);
    L.rho_rel = L.mi.rho;
    if (stiff_) {
      L.G_tip = 0.5 * (L.mi.G_tip + L.mi.G_tip.transpose());
      L.G_rho = 0.5 * (L.mi.G_rho + L.mi.G_rho.transpose());
      L.rho_rel -= 0.5 * (L.mi.G_x + L.mi.G_x.transpose());  // α̇²(I_o + δᵀϱδ + 2∫ρxu + …): ϱ − G_x
      ForeshorteningIntegrals fi = foreshortening_integrals(*L.basis, spec);
      L.P = std::move(fi.P);
      L.Q = std::move(fi.Q);
      // Quadrature of G(x)δ = ∫₀ˣ φ'(φ'ᵀδ) dξ: the basis's breakpoints; polynomial shapes exactly (degree p
      // + 1 points per piece), transcendental ones on panels with β_max h ≤ 1.5 and 10 points (as (6.79)).
      std::vector<double> ends = L.basis->breakpoints();
      ends.push_back(0.0);
      ends.push_back(L.length);
      std::sort(ends.begin(), ends.end());
      ends.erase(std::unique(ends.begin(), ends.end(),
                             [&](double a, double b) { return std::abs(a - b) < 1e-12 * L.length; }),
                 ends.end());
      const int degree = L.basis->polynomial_degree();
      int points = 10;
      L.panel_ends.clear();
      if (degree >= 0) {
        points = std::max(2, degree + 1);
        L.panel_ends = ends;
      } else {
        double rho_min = 1e300, ei_max = 0.0;
        for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
          const double mid = 0.5 * (ends[k] + ends[k + 1]);
          rho_min = std::min(rho_min, std::max(linear_density_at(spec, mid), 1e-12));
          ei_max = std::max(ei_max, flexural_rigidity_at(spec, mid));
        }
        const double om = L.ne > 0 ? L.basis->omega(L.ne - 1) : 0.0;
        const double beta = ei_max > 0.0 ? std::pow(rho_min * om * om / ei_max, 0.25) : 0.0;
        L.panel_ends.push_back(ends[0]);
        for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
          const int panels = std::max(1, static_cast<int>(std::ceil(beta * (ends[k + 1] - ends[k]) / 1.5)));
          for (int p = 1; p <= panels; ++p) L.panel_ends.push_back(ends[k] + (ends[k + 1] - ends[k]) * p / panels);
        }
      }
      const Quadrature gl = gauss_legendre(points, -1.0, 1.0);
      L.gl_x = gl.x;
      L.gl_w = gl.w;
      // U_4 = ½∫EI w''²w'²: degree 4p − 6 for polynomial shapes, else 10 points per panel
      const int cp = degree >= 0 ? std::max(1, (4 * degree - 5) / 2 + 1) : 10;
      const Quadrature cq = gauss_legendre(cp, -1.0, 1.0);
      const int nodes = static_cast<int>((L.panel_ends.size() - 1) * cq.x.size());
      L.S1.resize(L.ne, nodes), L.S2.resize(L.ne, nodes), L.wEI.resize(nodes);
      Eigen::MatrixXd phi(L.ne, 4);
      int k = 0;
      for (std::size_t p = 0; p + 1 < L.panel_ends.size(); ++p) {
        const double a = L.panel_ends[p], b = L.panel_ends[p + 1], mid = 0.5 * (a + b), half = 0.5 * (b - a);
        for (std::size_t j = 0; j < cq.x.size(); ++j, ++k) {
          const double x = mid + half * cq.x[j];
          L.basis->evaluate(x, phi);
          L.S1.col(k) = phi.col(1);
          L.S2.col(k) = phi.col(2);
          L.wEI(k) = half * cq.w[j] * flexural_rigidity_at(spec, x);
        }
      }
    }
  }
  nq_ = off;

  // ---- frame-angle vectors a_i (6.58), input map Bᵀ, weights -------------------------------------------
  A_ = Eigen::MatrixXd::Zero(nq_, n_ + 1);
  for (int i = 0; i < n_; ++i) {
    if (i > 0) {
      A_.col(i) = A_.col(i - 1);
      const Link& P = links_[i - 1];
      A_.col(i).segment(P.off, P.ne) += P.mi.phi_tip_slope;  // the previous tip's slope turns this frame
    }
    A_(i, i) += 1.0;
  }
  {
    const Link& L = links_[n_ - 1];
    A_.col(n_) = A_.col(n_ - 1);
    A_.col(n_).segment(L.off, L.ne) += L.mi.phi_tip_slope;
  }
  Bt_ = Eigen::MatrixXd::Zero(nq_, n_);
  for (int i = 0; i < n_; ++i) {
    Bt_(i, i) = 1.0;
    Bt_.col(i).segment(links_[i].off, links_[i].ne) = links_[i].mi.phi_base_slope;
  }
  W_.resize(2 * (n_ + 1));
  for (int i = 0; i < n_; ++i) W_(2 * i) = W_(2 * i + 1) = links_[i].body_mass;
  W_(2 * n_) = W_(2 * n_ + 1) = arm_.payload.mass;

  // ---- constant part of H: I_o a aᵀ, ν cross terms, ϱ blocks, hub and payload rotations ----------------
  H0_ = Eigen::MatrixXd::Zero(nq_, nq_);
  Eigen::MatrixXd& V = V0_;
  V = Eigen::MatrixXd::Zero(nq_, cs_ * n_);
  Eigen::VectorXd nu_bar(nq_), hub(nq_);
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const Eigen::VectorXd a = A_.col(i);
    nu_bar.setZero();
    nu_bar.segment(L.off, L.ne) = L.mi.nu;
    H0_ += L.mi.I_o * a * a.transpose() + a * nu_bar.transpose() + nu_bar * a.transpose();
    H0_.block(L.off, L.off, L.ne, L.ne) += L.mi.rho;
    hub = a;
    hub.segment(L.off, L.ne) += L.mi.phi_base_slope;  // hub i turns with α_i + φ_i'(0)ᵀδ_i
    H0_ += arm_.links[i].hub.inertia * hub * hub.transpose();
    V.col(cs_ * i) = a;
    V.col(cs_ * i + 1).segment(L.off, L.ne) = L.mi.mu;  // (column cs_ i + 2 = −E_iᵀG_ρδ_i is set per q)
  }
  H0_ += arm_.payload.inertia * A_.col(n_) * A_.col(n_).transpose();

  // ---- K (6.76), D (modal + joint viscous through Bᵀ) ---------------------------------------------------
  K_ = Eigen::MatrixXd::Zero(nq_, nq_);
  D_ = Eigen::MatrixXd::Zero(nq_, nq_);
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    K_.block(L.off, L.off, L.ne, L.ne) = 0.5 * (L.mi.k + L.mi.k.transpose());
    const std::vector<double>& zeta = arm_.links[i].modes.damping_ratio;
    for (int j = 0; j < L.ne; ++j)
      D_(L.off + j, L.off + j) += 2.0 * (zeta.empty() ? 0.0 : zeta[j]) * L.basis->omega(j);
    const double b = arm_.joints.empty() ? 0.0 : arm_.joints[i].friction.viscous;
    D_ += b * Bt_.col(i) * Bt_.col(i).transpose();  // −b θ̇_hub acts through Bᵀ
  }

  build_recursion();
  adopt_own_workspace(make_workspace());

  // ---- H(0), the constant blocks of the Property 6.4 approximations (b), (c) ----------------------------
  Workspace& w = workspace_of<Workspace>(own_workspace());
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(nq_);
  pose(w, q0);
  jacobians(w, q0);
  assemble_inertia(w);
  Hc_ = w.H;
}

std::unique_ptr<PlantWorkspace> MultilinkPlant::make_workspace() const {
  auto ws = std::unique_ptr<Workspace>(new Workspace(*this));
  Workspace& w = *ws;
  w.we.resize(n_);
  w.wpe.resize(n_);
  w.mud.resize(n_);
  w.ue = Eigen::VectorXd::Zero(n_);
  w.urho = Eigen::VectorXd::Zero(n_);
  w.gl = Eigen::VectorXd::Zero(nq_);
  w.grho = Eigen::VectorXd::Zero(nq_);
  w.qz = Eigen::VectorXd::Zero(nq_);
  w.t1 = Eigen::VectorXd::Zero(nq_);
  w.alpha.resize(n_ + 1);
  w.ca.resize(n_);
  w.sa.resize(n_);
  w.r.resize(2, n_ + 1);
  w.rho_delta = Eigen::VectorXd::Zero(nq_);
  for (Eigen::MatrixXd* m : {&w.Jt, &w.Jts, &w.dJt, &w.dJts}) m->setZero(nq_, 2 * (n_ + 1));
  w.U.setZero(nq_, cs_ * n_);
  w.dU.setZero(nq_, cs_ * n_);
  w.H.setZero(nq_, nq_);
  w.dH.setZero(nq_, nq_);
  w.Z.setZero(nq_, nq_);
  w.llt.compute(Eigen::MatrixXd::Identity(nq_, nq_));  // sizes the factor (LLT(n) leaves m_info unset: UBSan)
  w.rhs.setZero(nq_);
  w.tmp.setZero(nq_);
  w.uj.setZero(n_);
  {
    Eigen::Index nodes = 0;
    for (const Link& L : links_) nodes = std::max(nodes, L.wEI.size());
    w.ka.setZero(nodes), w.kb.setZero(nodes);
  }
  w.phi.clear();
  for (int i = 0; i < n_; ++i) w.phi.emplace_back(Eigen::MatrixXd::Zero(links_[i].ne, 4));
  w.gx.clear();
  for (int i = 0; i < n_; ++i) w.gx.emplace_back(Eigen::VectorXd::Zero(links_[i].ne));
  w.rel.assign(stiff_ ? n_ : 0, Workspace::Relative{});
  for (int i = 0; i < static_cast<int>(w.rel.size()); ++i) {
    const int ne = links_[i].ne;
    Workspace::Relative& R = w.rel[i];
    for (Eigen::MatrixXd* m : {&R.Pd, &R.Pw, &R.Y, &R.Z, &R.B, &R.M}) m->setZero(ne, ne);
    R.gradA.setZero(ne);
    R.d.setZero(ne);
    R.db.setZero(ne);
    R.v2.setZero(ne * ne);
    R.y2.setZero(ne * ne);
  }
  w.V = V0_;  // its columns a_i and E_iᵀμ_i are constant; −E_iᵀG_ρδ_i is set per q
  size_recursion(w);
  return ws;
}


int MultilinkPlant::check_link(int link) const {
  if (link < 0 || link >= n_)
    throw InputError("multilink plant: link/joint " + std::to_string(link) + " out of range [0, " + std::to_string(n_) + ")");
  return link;
}

void MultilinkPlant::check_sizes(const VecRef& q) const {
  if (q.size() != nq_)
    throw InputError("multilink plant: q has " + std::to_string(q.size()) + " entries, expected " + std::to_string(nq_));
}

// ---- kinematics ----------------------------------------------------------------------------------------

void MultilinkPlant::pose(Workspace& w, const VecRef& q) const {
  w.r.col(0).setZero();
  double alpha = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const auto d = q.segment(L.off, L.ne);
    w.we(i) = L.mi.phi_tip.dot(d);
    w.wpe(i) = L.mi.phi_tip_slope.dot(d);
    w.mud(i) = L.mi.mu.dot(d);
    if (stiff_) {  // u_i(ℓ) = −½δᵀG(ℓ)δ, ∫ρu_i = −½δᵀG_ρδ
      auto gl = w.gl.segment(L.off, L.ne);
      auto gr = w.grho.segment(L.off, L.ne);
      gl.noalias() = L.G_tip * d;
      gr.noalias() = L.G_rho * d;
      w.ue(i) = -0.5 * d.dot(gl);
      w.urho(i) = -0.5 * d.dot(gr);
    }
    alpha += q(i) + (i > 0 ? w.wpe(i - 1) : 0.0);  // (6.58)
    w.alpha(i) = alpha;
    const double c = std::cos(alpha), s = std::sin(alpha);
    w.ca(i) = c;
    w.sa(i) = s;
    const double lx = L.length + w.ue(i);
    w.r.col(i + 1) = w.r.col(i) + Eigen::Vector2d(c * lx - s * w.we(i), s * lx + c * w.we(i));  // (6.56)
  }
  w.alpha(n_) = alpha + w.wpe(n_ - 1);
}

void MultilinkPlant::relative_terms(Workspace& w, int link, const VecRef& q) const {
  // T_rel = ½∫ρ|α̇Ss + ṡ|², s = (x + u, w): A = ∫ρ|s|² = I_o + δᵀ(ϱ − G_x)δ + ¼δᵀYδ,
  // b = ∫ρ((x + u)φ + w Gδ) = ν − ½P_dδ + P_wδ, C = ∫ρ(φφᵀ + (Gδ)(Gδ)ᵀ) = ϱ + Z, with
  // P_d(a, b) = ∫ρφ_a(Gδ)_b, P_w = ∫ρ w G, Y = ∫ρ(δᵀGδ)G, Z = ∫ρ(Gδ)(Gδ)ᵀ (needs ϱ̃δ in w.rho_delta).
  const Link& L = links_[link];
  Workspace::Relative& R = w.rel[link];
  const int ne = L.ne;
  const auto d = q.segment(L.off, ne);
  const auto rd = w.rho_delta.segment(L.off, ne);
  R.d = d;
  R.Pd.setZero();
  for (int c = 0; c < ne; ++c) R.Pd.noalias() += d(c) * L.P.middleCols(ne * c, ne);
  R.y2.noalias() = L.P.transpose() * d;
  R.Pw = Eigen::Map<const Eigen::MatrixXd>(R.y2.data(), ne, ne);
  for (int c = 0; c < ne; ++c)
    for (int e = 0; e < ne; ++e) R.v2(e + ne * c) = d(e) * d(c);
  R.y2.noalias() = L.Q * R.v2;
  R.Y = Eigen::Map<const Eigen::MatrixXd>(R.y2.data(), ne, ne);
  R.Z.setZero();
  for (int c = 0; c < ne; ++c)
    for (int e = 0; e < ne; ++e) R.Z.noalias() += (d(c) * d(e)) * L.Q.block(ne * c, ne * e, ne, ne);
  R.gradA.noalias() = R.Y * d;
  R.dA = d.dot(rd) + 0.25 * d.dot(R.gradA);
  R.gradA += 2.0 * rd;
  R.db.noalias() = R.Pw * d;
  R.db.noalias() -= 0.5 * R.Pd * d;
  R.B = R.Pd.transpose();
  R.B -= R.Pd;
  R.B += R.Pw;
}

void MultilinkPlant::jacobians(Workspace& w, const VecRef& q) const {
  w.Jt.col(0).setZero();
  w.Jt.col(1).setZero();
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const auto d = q.segment(L.off, L.ne);
    auto rd = w.rho_delta.segment(L.off, L.ne);
    rd.noalias() = L.rho_rel * d;
    const double c = w.ca(i), s = w.sa(i);
    const Eigen::Vector2d dr = w.r.col(i + 1) - w.r.col(i);
    const auto a = A_.col(i);
    // ∂r_{i+1}/∂q = ∂r_i/∂q + S Δr_i a_iᵀ + R(α_i)(e_y φ_i(ℓ)ᵀ − e_x (G(ℓ)δ_i)ᵀ)E_i
    w.Jt.col(2 * i + 2) = w.Jt.col(2 * i) - dr.y() * a;
    w.Jt.col(2 * i + 3) = w.Jt.col(2 * i + 1) + dr.x() * a;
    w.Jt.col(2 * i + 2).segment(L.off, L.ne) -= s * L.mi.phi_tip;
    w.Jt.col(2 * i + 3).segment(L.off, L.ne) += c * L.mi.phi_tip;
    if (stiff_) {
      const auto gl = w.gl.segment(L.off, L.ne);
      w.Jt.col(2 * i + 2).segment(L.off, L.ne) -= c * gl;
      w.Jt.col(2 * i + 3).segment(L.off, L.ne) -= s * gl;
    }
    // Cross terms J_iᵀG_i with G_i = ∂σ_i/∂q = Sσ_i a_iᵀ + R(e_y μ_iᵀ − e_x (G_ρδ_i)ᵀ)E_i, σ_i = R(m r + ∫ρu,
    // μᵀδ)ᵀ; the α̇²(A − I_o) term rides along as ½(A − I_o) a_i in the first column (δᵀϱδ without stiffening).
    const double mr = L.moment + w.urho(i);
    const double sx = c * mr - s * w.mud(i), sy = s * mr + c * w.mud(i);
    double dd = d.dot(rd);
    if (stiff_) {
      relative_terms(w, i, q);
      dd = w.rel[i].dA;
    }
    w.U.col(cs_ * i) = -sy * w.Jt.col(2 * i) + sx * w.Jt.col(2 * i + 1) + (0.5 * dd) * a;
    w.U.col(cs_ * i + 1) = -s * w.Jt.col(2 * i) + c * w.Jt.col(2 * i + 1);
    if (stiff_) {
      w.U.col(cs_ * i).segment(L.off, L.ne) += w.rel[i].db;  // 2α̇Δbᵀδ̇ rides with a_i too
      w.U.col(cs_ * i + 2) = c * w.Jt.col(2 * i) + s * w.Jt.col(2 * i + 1);
      w.V.col(cs_ * i + 2).segment(L.off, L.ne) = -w.grho.segment(L.off, L.ne);
    }
  }
  w.Jts.noalias() = w.Jt * W_.asDiagonal();
}

void MultilinkPlant::assemble_inertia(Workspace& w) const {
  w.H = H0_;
  w.H.noalias() += w.Jts * w.Jt.transpose();  // Σ m |ṙ_i|² (links, hubs, payload)
  w.H.noalias() += w.U * w.V.transpose();      // Σ 2ṙ_iᵀσ̇_i and α̇²δᵀϱ̃δ
  w.H.noalias() += w.V * w.U.transpose();
  if (stiff_)
    for (int i = 0; i < n_; ++i) w.H.block(links_[i].off, links_[i].off, links_[i].ne, links_[i].ne) += w.rel[i].Z;
}

void MultilinkPlant::assemble_inertia_derivative(Workspace& w, int k, MatOut dH) const {
  w.dJt.col(0).setZero();
  w.dJt.col(1).setZero();
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const double c = w.ca(i), s = w.sa(i), aik = A_(k, i);
    const auto a = A_.col(i);
    // ∂/∂q_k of S Δr_i a_iᵀ is S (∂Δr_i/∂q_k) a_iᵀ, and ∂Δr_i/∂q_k is column k of ∂r_{i+1}/∂q − ∂r_i/∂q.
    const double tx = w.Jt(k, 2 * i + 2) - w.Jt(k, 2 * i), ty = w.Jt(k, 2 * i + 3) - w.Jt(k, 2 * i + 1);
    w.dJt.col(2 * i + 2) = w.dJt.col(2 * i) - ty * a;
    w.dJt.col(2 * i + 3) = w.dJt.col(2 * i + 1) + tx * a;
    const bool own = k >= L.off && k < L.off + L.ne;
    if (aik != 0.0) {  // ∂R(α_i)/∂q_k = a_ik S R(α_i)
      w.dJt.col(2 * i + 2).segment(L.off, L.ne) -= (aik * c) * L.mi.phi_tip;
      w.dJt.col(2 * i + 3).segment(L.off, L.ne) -= (aik * s) * L.mi.phi_tip;
      if (stiff_) {
        const auto gl = w.gl.segment(L.off, L.ne);
        w.dJt.col(2 * i + 2).segment(L.off, L.ne) += (aik * s) * gl;
        w.dJt.col(2 * i + 3).segment(L.off, L.ne) -= (aik * c) * gl;
      }
    }
    if (stiff_ && own) {  // ∂(G(ℓ)δ_i)/∂q_k = G(ℓ) e_k
      w.dJt.col(2 * i + 2).segment(L.off, L.ne) -= c * L.G_tip.col(k - L.off);
      w.dJt.col(2 * i + 3).segment(L.off, L.ne) -= s * L.G_tip.col(k - L.off);
    }
    const double mu_k = own ? L.mi.mu(k - L.off) : 0.0;
    const double dmr = (stiff_ && own) ? -w.grho(k) : 0.0;  // ∂(∫ρu_i)/∂q_k
    const double mr = L.moment + w.urho(i);
    const double sx = c * mr - s * w.mud(i), sy = s * mr + c * w.mud(i);
    const double dsx = -aik * sy + c * dmr - s * mu_k, dsy = aik * sx + s * dmr + c * mu_k;
    const double ddd = own ? (stiff_ ? w.rel[i].gradA(k - L.off) : 2.0 * w.rho_delta(k)) : 0.0;
    w.dU.col(cs_ * i) = -sy * w.dJt.col(2 * i) + sx * w.dJt.col(2 * i + 1) - dsy * w.Jt.col(2 * i) +
                        dsx * w.Jt.col(2 * i + 1) + (0.5 * ddd) * a;
    if (stiff_ && own) w.dU.col(cs_ * i).segment(L.off, L.ne) += w.rel[i].B.col(k - L.off);
    w.dU.col(cs_ * i + 1) = -s * w.dJt.col(2 * i) + c * w.dJt.col(2 * i + 1) -
                            aik * (c * w.Jt.col(2 * i) + s * w.Jt.col(2 * i + 1));
    if (stiff_)
      w.dU.col(cs_ * i + 2) = c * w.dJt.col(2 * i) + s * w.dJt.col(2 * i + 1) +
                              aik * (-s * w.Jt.col(2 * i) + c * w.Jt.col(2 * i + 1));
  }
  w.dJts.noalias() = w.dJt * W_.asDiagonal();
  dH.noalias() = w.dJts * w.Jt.transpose();
  dH.noalias() += w.Jts * w.dJt.transpose();
  dH.noalias() += w.dU * w.V.transpose();
  dH.noalias() += w.V * w.dU.transpose();
  if (stiff_ && k >= n_) {  // the varying factor −E_iᵀG_ρδ_i of V: ∂/∂q_k = −E_iᵀG_ρ e_k (link i owns k)
    int i = n_ - 1;
    while (k < links_[i].off) --i;
    const Link& L = links_[i];
    const int kk = k - L.off;
    const auto g = L.G_rho.col(kk);
    const auto u = w.U.col(cs_ * i + 2);
    dH.middleCols(L.off, L.ne).noalias() -= u * g.transpose();
    dH.middleRows(L.off, L.ne).noalias() -= g * u.transpose();
    // ∂Z/∂δ_k = M + Mᵀ, M = Σ_e δ_e Q(· + n_e k, · + n_e e)
    Workspace::Relative& R = w.rel[i];
    R.M.setZero();
    for (int e = 0; e < L.ne; ++e) R.M.noalias() += R.d(e) * L.Q.block(L.ne * kk, L.ne * e, L.ne, L.ne);
    dH.block(L.off, L.off, L.ne, L.ne) += R.M;
    dH.block(L.off, L.off, L.ne, L.ne) += R.M.transpose();
  }
}

void MultilinkPlant::kinetic_pose(Workspace& w, const VecRef& q) const {
  if (approx_ == InertiaApproximation::Exact) {
    pose(w, q);
    jacobians(w, q);
    return;
  }
  w.qz.head(n_) = q.head(n_);  // T evaluated at δ = 0 (Property 6.4)
  w.qz.tail(nq_ - n_).setZero();
  pose(w, w.qz);
  jacobians(w, w.qz);
}

void MultilinkPlant::assemble_kinetic_inertia(Workspace& w) const {
  assemble_inertia(w);
  const int ne = nq_ - n_;
  if (approx_ == InertiaApproximation::ConstantDeltaDelta || approx_ == InertiaApproximation::ConstantCoupling)
    w.H.bottomRightCorner(ne, ne) = Hc_.bottomRightCorner(ne, ne);
  if (approx_ == InertiaApproximation::ConstantCoupling) {
    w.H.topRightCorner(n_, ne) = Hc_.topRightCorner(n_, ne);
    w.H.bottomLeftCorner(ne, n_) = Hc_.bottomLeftCorner(ne, n_);
  }
}

void MultilinkPlant::kinetic_inertia_derivative(Workspace& w, int k, MatOut dH) const {
  if (approx_ != InertiaApproximation::Exact && k >= n_) {  // H̃ does not depend on δ
    dH.setZero();
    return;
  }
  assemble_inertia_derivative(w, k, dH);
  const int ne = nq_ - n_;
  if (approx_ == InertiaApproximation::ConstantDeltaDelta || approx_ == InertiaApproximation::ConstantCoupling)
    dH.bottomRightCorner(ne, ne).setZero();
  if (approx_ == InertiaApproximation::ConstantCoupling) {
    dH.topRightCorner(n_, ne).setZero();
    dH.bottomLeftCorner(ne, n_).setZero();
  }
}

void MultilinkPlant::add_approximate_coriolis(Workspace& w, const VecRef& qd, VecOut out) const {
  // c̃_i = Σ_k (∂H̃_ij/∂q_k − ½∂H̃_jk/∂q_i) q̇_j q̇_k (6.78), only the θ_k derivatives being non-zero
  for (int k = 0; k < n_; ++k) {
    kinetic_inertia_derivative(w, k, w.dH);
    w.tmp.noalias() = w.dH * qd;
    out += qd(k) * w.tmp;
    out(k) -= 0.5 * qd.dot(w.tmp);
  }
}

double MultilinkPlant::foreshortening(Workspace& w, int link, double x, const VecRef& q) const {
  const Link& L = links_[link];
  Eigen::VectorXd& g = w.gx[link];
  g.setZero();
  if (!stiff_) return 0.0;
  const auto d = q.segment(L.off, L.ne);
  if (x >= L.length * (1.0 - 1e-14)) {
    g.noalias() = L.G_tip * d;
  } else if (x > 0.0) {  // G(x)δ = ∫₀ˣ φ'(φ'ᵀδ) dξ on the precomputed panels, the last one cut at x
    Eigen::MatrixXd& phi = w.phi[link];
    for (std::size_t p = 0; p + 1 < L.panel_ends.size(); ++p) {
      const double a = L.panel_ends[p], b = std::min(L.panel_ends[p + 1], x);
      if (b <= a) break;
      const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
      for (std::size_t j = 0; j < L.gl_x.size(); ++j) {
        L.basis->evaluate(mid + half * L.gl_x[j], phi);
        g += (half * L.gl_w[j] * phi.col(1).dot(d)) * phi.col(1);
      }
    }
  }
  return -0.5 * d.dot(g);
}

void MultilinkPlant::bias_forces(Workspace& w, const VecRef& qd, bool velocity, const Eigen::Vector2d& a0, VecOut out) const {
  out.setZero();
  Eigen::Vector2d acc = a0;  // r̈_i at q̈ = 0
  double ad = 0.0, wped_prev = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const auto rd = w.rho_delta.segment(L.off, L.ne);
    double wed = 0.0, mudd = 0.0, rdd = 0.0;
    double ued = 0.0, uedd = 0.0, urd = 0.0, urdd = 0.0;  // u̇_e, ü_e and (∫ρu)˙, (∫ρu)¨ at q̈ = 0
    if (velocity) {
      const auto dd = qd.segment(L.off, L.ne);
      ad += qd(i) + wped_prev;
      wped_prev = L.mi.phi_tip_slope.dot(dd);
      wed = L.mi.phi_tip.dot(dd);
      mudd = L.mi.mu.dot(dd);
      rdd = rd.dot(dd);
      if (stiff_) {
        auto t = w.t1.segment(L.off, L.ne);
        ued = -w.gl.segment(L.off, L.ne).dot(dd);
        urd = -w.grho.segment(L.off, L.ne).dot(dd);
        t.noalias() = L.G_tip * dd;
        uedd = -dd.dot(t);
        t.noalias() = L.G_rho * dd;
        urdd = -dd.dot(t);
      }
    }
    const double c = w.ca(i), s = w.sa(i), ad2 = ad * ad;
    const double ax = c * acc.x() + s * acc.y(), ay = -s * acc.x() + c * acc.y();  // Rᵀ r̈_i
    const double mr = L.moment + w.urho(i);
    // ∫ρ p̈ = m r̈_i + σ̈_i, σ̈_i = R(−α̇²(m r + ∫ρu) − 2α̇ μᵀδ̇ + (∫ρu)¨, −α̇² μᵀδ + 2α̇(∫ρu)˙)ᵀ (+ the hub's m_h r̈_i)
    const double flx = -ad2 * mr - 2.0 * ad * mudd + urdd, fly = -ad2 * w.mud(i) + 2.0 * ad * urd;
    const double fx = L.body_mass * acc.x() + c * flx - s * fly, fy = L.body_mass * acc.y() + s * flx + c * fly;
    // (∂σ/∂q)ᵀ r̈_i and the relative part ∂T_rel: a_i((m r + ∫ρu) a_y − μᵀδ a_x + 2α̇ δᵀϱ̃δ̇), E_iᵀ(a_y μ −
    // a_x G_ρδ − α̇² ϱ̃δ)
    double e = mr * ay - w.mud(i) * ax;
    if (!stiff_) {
      e += 2.0 * ad * rdd;
      out.segment(L.off, L.ne) += ay * L.mi.mu - ad2 * rd;
    } else {
      // relative part d/dt ∂T_rel/∂q̇ − ∂T_rel/∂q at q̈ = 0: a_i(α̇∇A·δ̇ + δ̇ᵀBδ̇) and
      // E_iᵀ(α̇(B − Bᵀ)δ̇ + ∫ρ(Gδ)(δ̇ᵀGδ̇) − ½α̇²∇A)
      const Workspace::Relative& R = w.rel[i];
      auto out_d = out.segment(L.off, L.ne);
      out_d += ay * L.mi.mu - ax * w.grho.segment(L.off, L.ne) - (0.5 * ad2) * R.gradA;
      if (velocity) {
        const auto dd = qd.segment(L.off, L.ne);
        auto t = w.t1.segment(L.off, L.ne);
        t.noalias() = R.B * dd;
        e += ad * R.gradA.dot(dd) + dd.dot(t);
        t.noalias() -= R.B.transpose() * dd;
        out_d += ad * t;
        Workspace::Relative& Rm = w.rel[i];
        for (int c = 0; c < L.ne; ++c)
          for (int k = 0; k < L.ne; ++k) Rm.v2(k + L.ne * c) = dd(k) * dd(c);
        Rm.y2.noalias() = L.Q * Rm.v2;  // ∫ρ G(δ̇ᵀGδ̇), then times δ
        out_d.noalias() += Eigen::Map<const Eigen::MatrixXd>(Rm.y2.data(), L.ne, L.ne) * R.d;
      }
    }
    out.noalias() += fx * w.Jt.col(2 * i) + fy * w.Jt.col(2 * i + 1) + e * A_.col(i);
    // r̈_{i+1} = r̈_i + R(−α̇²(ℓ + u_e) − 2α̇ ẇ_e + ü_e, −α̇² w_e + 2α̇ u̇_e)ᵀ at q̈ = 0
    const double lx = -ad2 * (L.length + w.ue(i)) - 2.0 * ad * wed + uedd, ly = -ad2 * w.we(i) + 2.0 * ad * ued;
    acc += Eigen::Vector2d(c * lx - s * ly, s * lx + c * ly);
  }
  out.noalias() += arm_.payload.mass * (acc.x() * w.Jt.col(2 * n_) + acc.y() * w.Jt.col(2 * n_ + 1));
}

// ---- public kinematics ---------------------------------------------------------------------------------

void MultilinkPlant::frame_angles(PlantWorkspace& ws, const VecRef& q, VecOut alpha) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  pose(w, q);
  alpha = w.alpha.head(n_);
}

void MultilinkPlant::joint_positions(PlantWorkspace& ws, const VecRef& q, MatOut r) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  pose(w, q);
  r = w.r;
}

Eigen::Vector2d MultilinkPlant::tip_position(PlantWorkspace& ws, const VecRef& q) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  pose(w, q);
  return w.r.col(n_);
}

double MultilinkPlant::tip_orientation(PlantWorkspace& ws, const VecRef& q) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  pose(w, q);
  return w.alpha(n_);
}

Eigen::Vector2d MultilinkPlant::point_position(PlantWorkspace& ws, int link, double x, const VecRef& q) const {
  Workspace& w = workspace_of<Workspace>(ws);
  const Link& L = links_[check_link(link)];
  check_sizes(q);
  pose(w, q);
  const double xu = x + foreshortening(w, link, x, q);
  Eigen::MatrixXd& phi = w.phi[link];
  L.basis->evaluate(x, phi);
  const double wx = phi.col(0).dot(q.segment(L.off, L.ne));
  const double c = w.ca(link), s = w.sa(link);
  return w.r.col(link) + Eigen::Vector2d(c * xu - s * wx, s * xu + c * wx);
}

double MultilinkPlant::axial_displacement(PlantWorkspace& ws, int link, double x, const VecRef& q) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_link(link);
  check_sizes(q);
  return foreshortening(w, link, x, q);
}

Eigen::Vector2d MultilinkPlant::point_velocity(PlantWorkspace& ws, int link, double x, const VecRef& q, const VecRef& qd) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_link(link);
  check_sizes(q);
  check_sizes(qd);
  pose(w, q);
  Eigen::Vector2d rd = Eigen::Vector2d::Zero();
  double ad = 0.0;
  for (int i = 0; i <= link; ++i) {
    const Link& L = links_[i];
    ad += qd(i) + (i > 0 ? links_[i - 1].mi.phi_tip_slope.dot(qd.segment(links_[i - 1].off, links_[i - 1].ne)) : 0.0);
    const double c = w.ca(i), s = w.sa(i);
    if (i == link) {
      const double xu = x + foreshortening(w, i, x, q);
      const double uxd = -w.gx[i].dot(qd.segment(L.off, L.ne));  // u̇(x) = −(G(x)δ)ᵀδ̇
      Eigen::MatrixXd& phi = w.phi[i];
      L.basis->evaluate(x, phi);
      const double wx = phi.col(0).dot(q.segment(L.off, L.ne)), wxd = phi.col(0).dot(qd.segment(L.off, L.ne));
      // ṗ = ṙ_i + α̇ S R(x + u, w)ᵀ + R(u̇, ẇ)ᵀ (6.59)
      return rd + Eigen::Vector2d(-ad * (s * xu + c * wx) + c * uxd - s * wxd, ad * (c * xu - s * wx) + s * uxd + c * wxd);
    }
    const Eigen::Vector2d dr = w.r.col(i + 1) - w.r.col(i);
    const double wed = L.mi.phi_tip.dot(qd.segment(L.off, L.ne));
    const double ued = stiff_ ? -w.gl.segment(L.off, L.ne).dot(qd.segment(L.off, L.ne)) : 0.0;
    rd += Eigen::Vector2d(-ad * dr.y() - s * wed + c * ued, ad * dr.x() + c * wed + s * ued);
  }
  return rd;  // not reached
}

void MultilinkPlant::point_jacobian(PlantWorkspace& ws, int link, double x, const VecRef& q, MatOut J) const {
  Workspace& w = workspace_of<Workspace>(ws);
  const Link& L = links_[check_link(link)];
  check_sizes(q);
  pose(w, q);
  jacobians(w, q);
  const double xu = x + foreshortening(w, link, x, q);
  Eigen::MatrixXd& phi = w.phi[link];
  L.basis->evaluate(x, phi);
  const double wx = phi.col(0).dot(q.segment(L.off, L.ne));
  const double c = w.ca(link), s = w.sa(link);
  const double px = c * xu - s * wx, py = s * xu + c * wx;  // p − r_i
  J.row(0) = w.Jt.col(2 * link).transpose() - py * A_.col(link).transpose();
  J.row(1) = w.Jt.col(2 * link + 1).transpose() + px * A_.col(link).transpose();
  J.row(0).segment(L.off, L.ne) -= s * phi.col(0).transpose();
  J.row(1).segment(L.off, L.ne) += c * phi.col(0).transpose();
  if (stiff_) {  // ∂u(x)/∂δ = −(G(x)δ)ᵀ along R e_x
    J.row(0).segment(L.off, L.ne) -= c * w.gx[link].transpose();
    J.row(1).segment(L.off, L.ne) -= s * w.gx[link].transpose();
  }
}

double MultilinkPlant::joint_angle(int joint, const VecRef& q) const { return Bt_.col(check_link(joint)).dot(q); }

double MultilinkPlant::joint_rate(int joint, const VecRef&, const VecRef& qd) const {
  return Bt_.col(check_link(joint)).dot(qd);
}

double MultilinkPlant::curvature(PlantWorkspace& ws, int link, double x, const VecRef& q) const {
  Workspace& w = workspace_of<Workspace>(ws);
  const Link& L = links_[check_link(link)];
  Eigen::MatrixXd& phi = w.phi[link];
  L.basis->evaluate(x, phi);
  return phi.col(2).dot(q.segment(L.off, L.ne));
}

void MultilinkPlant::link_tip_acceleration(Workspace& w, int link, const VecRef& q, const VecRef& qd, const VecRef& qdd,
                                           Eigen::Vector2d& base, double& lx, double& ly) const {
  check_link(link);
  check_sizes(q);
  check_sizes(qd);
  check_sizes(qdd);
  pose(w, q);
  Eigen::Vector2d acc = Eigen::Vector2d::Zero();  // r̈_i
  double ad = 0.0, add = 0.0;
  for (int i = 0; i <= link; ++i) {
    const Link& L = links_[i];
    if (i > 0) {
      const Link& P = links_[i - 1];
      ad += P.mi.phi_tip_slope.dot(qd.segment(P.off, P.ne));
      add += P.mi.phi_tip_slope.dot(qdd.segment(P.off, P.ne));
    }
    ad += qd(i);
    add += qdd(i);
    const double we = w.we(i), wd = L.mi.phi_tip.dot(qd.segment(L.off, L.ne));
    const double wdd = L.mi.phi_tip.dot(qdd.segment(L.off, L.ne)), l = L.length + w.ue(i);
    double ud = 0.0, udd = 0.0;  // u̇(ℓ) = −(G(ℓ)δ)ᵀδ̇, ü(ℓ) = −δ̇ᵀG(ℓ)δ̇ − (G(ℓ)δ)ᵀδ̈
    if (stiff_) {
      const auto dd = qd.segment(L.off, L.ne);
      auto t = w.t1.segment(L.off, L.ne);
      t.noalias() = L.G_tip * dd;
      ud = -w.gl.segment(L.off, L.ne).dot(dd);
      udd = -dd.dot(t) - w.gl.segment(L.off, L.ne).dot(qdd.segment(L.off, L.ne));
    }
    // tip acceleration relative to r_i, in link i's frame: α̈ S(ℓ + u, w) − α̇²(ℓ + u, w) + 2α̇ S(u̇, ẇ) + (ü, ẅ)
    lx = -add * we - ad * ad * l - 2.0 * ad * wd + udd, ly = add * l - ad * ad * we + 2.0 * ad * ud + wdd;
    if (i == link) {
      base = acc;
      return;
    }
    const double c = w.ca(i), s = w.sa(i);
    acc += Eigen::Vector2d(c * lx - s * ly, s * lx + c * ly);
  }
}

double MultilinkPlant::tip_normal_acceleration(PlantWorkspace& ws, int link, const VecRef& q, const VecRef& qd, const VecRef& qdd) const {
  Workspace& w = workspace_of<Workspace>(ws);
  Eigen::Vector2d acc;
  double lx = 0.0, ly = 0.0;
  link_tip_acceleration(w, link, q, qd, qdd, acc, lx, ly);
  const double c = w.ca(link), s = w.sa(link);
  const double ax = c * acc.x() + s * acc.y() + lx, ay = -s * acc.x() + c * acc.y() + ly;
  const double slope = w.wpe(link);
  const double tx = stiff_ ? 1.0 - 0.5 * slope * slope : 1.0;  // tangent (1 + u', w'), u' = −½w'²
  return (-slope * ax + tx * ay) / std::sqrt(tx * tx + slope * slope);
}

Eigen::Vector2d MultilinkPlant::tip_acceleration(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& qdd) const {
  Workspace& w = workspace_of<Workspace>(ws);
  Eigen::Vector2d acc;
  double lx = 0.0, ly = 0.0;
  link_tip_acceleration(w, n_ - 1, q, qd, qdd, acc, lx, ly);
  const double c = w.ca(n_ - 1), s = w.sa(n_ - 1);
  return acc + Eigen::Vector2d(c * lx - s * ly, s * lx + c * ly);
}

// ---- dynamics ------------------------------------------------------------------------------------------

void MultilinkPlant::inertia_matrix(PlantWorkspace& ws, const VecRef& q, MatOut H) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  kinetic_pose(w, q);
  assemble_kinetic_inertia(w);
  H = w.H;
}

void MultilinkPlant::inertia_derivative(PlantWorkspace& ws, const VecRef& q, int k, MatOut dH) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  if (k < 0 || k >= nq_) throw InputError("inertia_derivative: coordinate " + std::to_string(k) + " out of range");
  kinetic_pose(w, q);
  kinetic_inertia_derivative(w, k, dH);
}

void MultilinkPlant::coriolis_vector(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, VecOut c) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  check_sizes(qd);
  kinetic_pose(w, q);
  if (approx_ == InertiaApproximation::Exact) {
    bias_forces(w, qd, true, Eigen::Vector2d::Zero(), c);
  } else {
    c.setZero();
    add_approximate_coriolis(w, qd, c);
  }
}

void MultilinkPlant::coriolis_matrix(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, MatOut C) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  check_sizes(qd);
  kinetic_pose(w, q);
  // C = ½(Ḣ + Z − Zᵀ) with Ḣ = Σ_k q̇_k ∂H/∂q_k and column j of Z = (∂H/∂q_j) q̇.
  C.setZero();
  for (int k = 0; k < nq_; ++k) {
    if (approx_ != InertiaApproximation::Exact && k >= n_) {  // ∂H̃/∂δ = 0
      w.Z.col(k).setZero();
      continue;
    }
    kinetic_inertia_derivative(w, k, w.dH);
    C += qd(k) * w.dH;
    w.Z.col(k).noalias() = w.dH * qd;
  }
  C += w.Z;
  C -= w.Z.transpose();
  C *= 0.5;
}

void MultilinkPlant::gravity_vector(PlantWorkspace& ws, const VecRef& q, VecOut g) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  pose(w, q);
  jacobians(w, q);
  bias_forces(w, q, false, -arm_.gravity, g);  // gravity acts like the base accelerating by −g_0
}

void MultilinkPlant::gravity_jacobian(PlantWorkspace& ws, const VecRef& q, MatOut dg) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  if (dg.rows() != nq_ || dg.cols() != nq_)
    throw InputError("gravity_jacobian: the output must be " + std::to_string(nq_) + " × " + std::to_string(nq_));
  pose(w, q);
  dg.setZero();
  // U_g = Σ_i f_i, f_i = −g_0ᵀR(α_i)h_i(δ_i) (the r_j of gravitational_energy() summed link by link), so
  //   ∂²f_i/∂α² = g_0ᵀR h_i,  ∂²f_i/∂α∂δ = −g_0ᵀSR ∂h_i/∂δ,  ∂²f_i/∂δ² = −g_0ᵀR ∂²h_i/∂δ²,
  // with ∂h_y/∂δ = m⁺φ(ℓ) + μ and, with stiffening only, ∂h_x/∂δ = −(m⁺G(ℓ) + G_ρ)δ, ∂²h_x/∂δ² = −(m⁺G(ℓ) + G_ρ).
  const Eigen::Vector2d& g0 = arm_.gravity;
  double beyond = arm_.payload.mass;  // m⁺: the mass moving with r_{i+1} and the links after it
  for (int i = n_ - 1; i >= 0; --i) {
    const Link& L = links_[i];
    const double c = w.ca(i), s = w.sa(i);
    const double gx = g0.x() * c + g0.y() * s, gy = -g0.x() * s + g0.y() * c;  // g_0ᵀR e_x, g_0ᵀR e_y
    const double hx = beyond * (L.length + w.ue(i)) + L.moment + w.urho(i);
    const double hy = beyond * w.we(i) + w.mud(i);
    const auto a = A_.col(i);
    dg.noalias() += (gx * hx + gy * hy) * a * a.transpose();
    auto v = w.t1.segment(L.off, L.ne);  // ∂²f_i/∂α∂δ_i = g_xᵀ∂h_y/∂δ − g_yᵀ∂h_x/∂δ
    v = gx * (beyond * L.mi.phi_tip + L.mi.mu);
    if (stiff_) {
      v += gy * (beyond * w.gl.segment(L.off, L.ne) + w.grho.segment(L.off, L.ne));
      dg.block(L.off, L.off, L.ne, L.ne) += gx * (beyond * L.G_tip + L.G_rho);
    }
    dg.middleCols(L.off, L.ne).noalias() += a * v.transpose();
    dg.middleRows(L.off, L.ne).noalias() += v * a.transpose();
    beyond += L.body_mass;
  }
}

double MultilinkPlant::coulomb(int joint, double rate) const {
  if (arm_.joints.empty()) return 0.0;
  const JointFrictionSpec& f = arm_.joints[joint].friction;
  return nonlinear_friction_torque(f, rate);
}

void MultilinkPlant::coulomb_torques(const VecRef& qd, VecOut tau) const {
  check_sizes(qd);
  for (int j = 0; j < n_; ++j) tau(j) = coulomb(j, Bt_.col(j).dot(qd));
}

void MultilinkPlant::forward_dynamics(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const {
  Workspace& w = workspace_of<Workspace>(ws);
  if (approx_ == InertiaApproximation::Exact)
    recursive_forward_dynamics(w, q, qd, u, qdd);
  else
    forward_dynamics_dense(w, q, qd, u, qdd);
}

void MultilinkPlant::check_forward_sizes(const VecRef& q, const VecRef& qd, const VecRef& u, const VecOut& qdd) const {
  check_sizes(q);
  check_sizes(qd);
  if (u.size() != n_ || qdd.size() != nq_)
    throw InputError("forward_dynamics: u has " + std::to_string(u.size()) + " entries (expected " + std::to_string(n_) +
                     "), q̈ has " + std::to_string(qdd.size()) + " (expected " + std::to_string(nq_) + ")");
}

void MultilinkPlant::throw_singular(const VecRef& q) const {
  // (the error path: the factorisation of H(0) below may allocate)
  if (!q.allFinite())
    throw Error("multilink model: q = " + format_vector(q) + " is not finite (the motion diverged)");
  if (Eigen::LLT<Eigen::MatrixXd>(Hc_).info() == Eigen::Success)  // the arm has mass: H(0) is positive definite
    throw InputError("multilink model: the inertia matrix H(q) is not positive definite at q = " + format_vector(q) +
                     ", a deflection beyond what the model holds (H(0) is positive definite: the motion diverged, or an "
                     "inertia approximation left its range)");
  throw InputError("multilink model: the inertia matrix H(q) is not positive definite at q = " + format_vector(q) +
                   " (links, hubs or payload without mass or inertia?)");
}

void MultilinkPlant::forward_dynamics_dense(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& u, VecOut qdd) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_forward_sizes(q, qd, u, qdd);
  pose(w, q);
  jacobians(w, q);
  if (approx_ == InertiaApproximation::Exact) {
    assemble_inertia(w);
    bias_forces(w, qd, true, -arm_.gravity, w.rhs);  // c + g in one pass
  } else {
    bias_forces(w, qd, false, -arm_.gravity, w.rhs);  // g at q, then H̃ and c̃ at (θ, 0)
    kinetic_pose(w, q);
    assemble_kinetic_inertia(w);
    add_approximate_coriolis(w, qd, w.rhs);
  }
  for (int j = 0; j < n_; ++j) w.uj(j) = u(j) + coulomb(j, Bt_.col(j).dot(qd));
  w.rhs = -w.rhs;
  w.rhs.noalias() += Bt_ * w.uj;
  w.rhs.noalias() -= D_ * qd;
  w.rhs.noalias() -= K_ * q;
  if (stiff_)
    for (int i = 0; i < n_; ++i) subtract_curvature_force(w, i, q.segment(links_[i].off, links_[i].ne), w.rhs.segment(links_[i].off, links_[i].ne));
  w.llt.compute(w.H);
  bool ok = w.llt.info() == Eigen::Success;
  if (ok) {  // LLT only fails on a non-positive pivot; a rounding-level one means singular too
    const double lmin = w.llt.matrixLLT().diagonal().minCoeff();
    ok = lmin * lmin > kPivotTolerance * w.H.diagonal().maxCoeff();
  }
  if (!ok) throw_singular(q);
  qdd = w.rhs;
  w.llt.solveInPlace(qdd);
}

void MultilinkPlant::inverse_dynamics(PlantWorkspace& ws, const VecRef& q, const VecRef& qd, const VecRef& qdd, VecOut u,
                                      VecOut flexible_residual) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  check_sizes(qd);
  check_sizes(qdd);
  if (u.size() != n_ || flexible_residual.size() != nq_ - n_)
    throw InputError("inverse_dynamics: u needs " + std::to_string(n_) + " entries and the residual " +
                     std::to_string(nq_ - n_));
  pose(w, q);
  jacobians(w, q);
  if (approx_ == InertiaApproximation::Exact) {
    assemble_inertia(w);
    bias_forces(w, qd, true, -arm_.gravity, w.rhs);
  } else {
    bias_forces(w, qd, false, -arm_.gravity, w.rhs);
    kinetic_pose(w, q);
    assemble_kinetic_inertia(w);
    add_approximate_coriolis(w, qd, w.rhs);
  }
  w.rhs.noalias() += w.H * qdd;
  w.rhs.noalias() += D_ * qd;
  w.rhs.noalias() += K_ * q;
  if (stiff_)
    for (int i = 0; i < n_; ++i) {
      w.t1.setZero();
      subtract_curvature_force(w, i, q.segment(links_[i].off, links_[i].ne), w.t1.segment(links_[i].off, links_[i].ne));
      w.rhs -= w.t1;
    }
  coulomb_torques(qd, w.uj);
  w.rhs.noalias() -= Bt_ * w.uj;  // τ = Bᵀu
  w.uj = w.rhs.head(n_);
  w.tmp.noalias() = Bt_ * w.uj;
  flexible_residual = w.rhs.tail(nq_ - n_) - w.tmp.tail(nq_ - n_);
  u = w.uj;
}

double MultilinkPlant::kinetic_energy(PlantWorkspace& ws, const VecRef& q, const VecRef& qd) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  check_sizes(qd);
  if (approx_ != InertiaApproximation::Exact) {  // T̃ = ½q̇ᵀH̃q̇
    kinetic_pose(w, q);
    assemble_kinetic_inertia(w);
    w.tmp.noalias() = w.H * qd;
    return 0.5 * qd.dot(w.tmp);
  }
  pose(w, q);
  Eigen::Vector2d rd = Eigen::Vector2d::Zero();  // ṙ_i
  double ad = 0.0, twice_t = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const auto d = q.segment(L.off, L.ne), dd = qd.segment(L.off, L.ne);
    if (i > 0) ad += links_[i - 1].mi.phi_tip_slope.dot(qd.segment(links_[i - 1].off, links_[i - 1].ne));
    ad += qd(i);
    auto rho_d = w.tmp.segment(L.off, L.ne);
    rho_d.noalias() = L.mi.rho * dd;
    auto rho_q = w.rho_delta.segment(L.off, L.ne);
    rho_q.noalias() = L.rho_rel * d;
    const double c = w.ca(i), s = w.sa(i);
    const double mr = L.moment + w.urho(i);
    const double sx = c * mr - s * w.mud(i), sy = s * mr + c * w.mud(i);  // σ_i = R(m r + ∫ρu, μᵀδ)ᵀ
    const double mudd = L.mi.mu.dot(dd);
    const double urd = stiff_ ? -w.grho.segment(L.off, L.ne).dot(dd) : 0.0;  // (∫ρu)˙
    double dA = d.dot(rho_q), bd = L.mi.nu.dot(dd), cdd = dd.dot(rho_d);
    if (stiff_) {  // A = I_o + ΔA, b = ν + Δb, C = ϱ + Z
      relative_terms(w, i, q);
      const Workspace::Relative& R = w.rel[i];
      auto t = w.t1.segment(L.off, L.ne);
      t.noalias() = R.Z * dd;
      dA = R.dA;
      bd += R.db.dot(dd);
      cdd += dd.dot(t);
    }
    // m|ṙ|² + α̇²A + 2α̇bᵀδ̇ + δ̇ᵀCδ̇ + 2ṙᵀ(α̇ Sσ + R(∫ρu̇, μᵀδ̇)ᵀ) (6.64), hub mass included
    twice_t += L.body_mass * rd.squaredNorm() + ad * ad * (L.mi.I_o + dA) + cdd + 2.0 * ad * bd +
               2.0 * (rd.x() * (-ad * sy + c * urd - s * mudd) + rd.y() * (ad * sx + s * urd + c * mudd));
    const double hub_rate = ad + L.mi.phi_base_slope.dot(dd);
    twice_t += arm_.links[i].hub.inertia * hub_rate * hub_rate;  // (6.63)
    const Eigen::Vector2d dr = w.r.col(i + 1) - w.r.col(i);
    const double wed = L.mi.phi_tip.dot(dd);
    const double ued = stiff_ ? -w.gl.segment(L.off, L.ne).dot(dd) : 0.0;
    rd += Eigen::Vector2d(-ad * dr.y() - s * wed + c * ued, ad * dr.x() + c * wed + s * ued);
  }
  const Link& last = links_[n_ - 1];
  const double tip_rate = ad + last.mi.phi_tip_slope.dot(qd.segment(last.off, last.ne));
  twice_t += arm_.payload.mass * rd.squaredNorm() + arm_.payload.inertia * tip_rate * tip_rate;  // (6.65)
  return 0.5 * twice_t;
}

double MultilinkPlant::subtract_curvature_force(Workspace& w, int link, const Eigen::Ref<const Eigen::VectorXd>& d,
                                                Eigen::Ref<Eigen::VectorXd> f) const {
  const Link& L = links_[link];
  const Eigen::Index nodes = L.wEI.size();
  auto a = w.ka.head(nodes), b = w.kb.head(nodes);
  a.noalias() = L.S2.transpose() * d;  // w''
  b.noalias() = L.S1.transpose() * d;  // w'
  double u4 = 0.0;
  for (Eigen::Index k = 0; k < nodes; ++k) {
    const double ab = a(k) * b(k);
    u4 += 0.5 * L.wEI(k) * ab * ab;
    const double s2 = L.wEI(k) * ab * b(k), s1 = L.wEI(k) * ab * a(k);
    a(k) = s2, b(k) = s1;
  }
  f.noalias() -= L.S2 * a;
  f.noalias() -= L.S1 * b;
  return u4;
}

void MultilinkPlant::nonlinear_elastic_force(PlantWorkspace& ws, const VecRef& q, VecOut f) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  f.setZero();
  if (!stiff_) return;
  for (int i = 0; i < n_; ++i) subtract_curvature_force(w, i, q.segment(links_[i].off, links_[i].ne), f.segment(links_[i].off, links_[i].ne));
  f = -f;
}

void MultilinkPlant::nonlinear_elastic_jacobian(const VecRef& q, MatOut k) const {
  check_sizes(q);
  k.setZero();
  if (!stiff_) return;
  // ∂²U_4/∂δ² = ∫EI (w'²φ''φ''ᵀ + w''²φ'φ'ᵀ + 2w'w''(φ''φ'ᵀ + φ'φ''ᵀ))
  for (const Link& L : links_) {
    const auto d = q.segment(L.off, L.ne);
    auto blk = k.block(L.off, L.off, L.ne, L.ne);
    for (Eigen::Index j = 0; j < L.wEI.size(); ++j) {
      const double a = L.S2.col(j).dot(d), b = L.S1.col(j).dot(d), w = L.wEI(j);
      blk.noalias() += (w * b * b) * L.S2.col(j) * L.S2.col(j).transpose();
      blk.noalias() += (w * a * a) * L.S1.col(j) * L.S1.col(j).transpose();
      blk.noalias() += (2.0 * w * a * b) * (L.S2.col(j) * L.S1.col(j).transpose() + L.S1.col(j) * L.S2.col(j).transpose());
    }
  }
}

double MultilinkPlant::elastic_energy(PlantWorkspace& ws, const VecRef& q) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  double u = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const auto d = q.segment(L.off, L.ne);
    auto kd = w.tmp.segment(L.off, L.ne);
    kd.noalias() = K_.block(L.off, L.off, L.ne, L.ne) * d;
    u += 0.5 * d.dot(kd);
    if (stiff_) u += subtract_curvature_force(w, i, d, w.t1.segment(L.off, L.ne));
  }
  return u;
}

double MultilinkPlant::gravitational_energy(PlantWorkspace& ws, const VecRef& q) const {
  Workspace& w = workspace_of<Workspace>(ws);
  check_sizes(q);
  pose(w, q);
  // U_g = −g_0ᵀ(Σ m_hi r_i + Σ ∫ρ p_i + m_p r_{n+1}) with ∫ρ p_i = m_i r_i + R(α_i)(m r, μᵀδ)ᵀ
  Eigen::Vector2d first = arm_.payload.mass * w.r.col(n_);
  for (int i = 0; i < n_; ++i) {
    const Link& L = links_[i];
    const double c = w.ca(i), s = w.sa(i);
    const double mr = L.moment + w.urho(i);  // ∫ρ(x + u)
    first += L.body_mass * w.r.col(i) + Eigen::Vector2d(c * mr - s * w.mud(i), s * mr + c * w.mud(i));
  }
  return -arm_.gravity.dot(first);
}

double MultilinkPlant::potential_energy(PlantWorkspace& ws, const VecRef& q) const { return elastic_energy(ws, q) + gravitational_energy(ws, q); }

}  // namespace flexlink
