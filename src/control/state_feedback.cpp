#include "flexlink/control/state_feedback.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <sstream>

#include "flexlink/control/lqr.hpp"
#include "flexlink/control/pole_placement.hpp"
#include "flexlink/dynamics/discretize.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "control/detail/gains.hpp"

namespace flexlink {
namespace {

const char* kSf = "controller 'state_feedback': ";

[[noreturn]] void fail(const std::string& what) { throw InputError(kSf + what); }

// The link (0-based) each coordinate belongs to: θ_j to joint j, δ of link i to i.
std::vector<int> owner_of_coordinates(const Plant& plant) {
  std::vector<int> owner;
  for (int j = 0; j < plant.joints(); ++j) owner.push_back(j);
  for (int i = 0; i < plant.joints(); ++i)
    for (int k = 0; k < plant.basis(i).size(); ++k) owner.push_back(i);
  return owner;
}

}  // namespace

StateFeedback::StateFeedback(StateFeedbackDesign design) : design_(std::move(design)) {
  detail::check_rate(design_.rate, kSf);
  if (!design_.outputs.empty()) {
    if (!(design_.rate > 0.0)) fail("an observer is sampled: give the controller a rate > 0");
    if (!design_.output_map) fail("an observer needs the outputs' map (output_map)");
    if (!(design_.observer_warmup >= 0.0) || !std::isfinite(design_.observer_warmup))
      fail("observer warmup must be >= 0 s, got " + std::to_string(design_.observer_warmup));
    if (!(design_.observer_speed > 0.0) || !std::isfinite(design_.observer_speed))
      fail("observer speed must be > 0, got " + std::to_string(design_.observer_speed));
  }
}

ControllerReads StateFeedback::reads() const {
  ControllerReads r;
  r.full_state = design_.outputs.empty();
  r.sensors = design_.outputs;
  return r;
}

void StateFeedback::reset(const Plant& plant) {
  const int n = plant.joints(), nq = plant.dofs(), nx = 2 * nq;
  const Eigen::VectorXd theta_d = detail::per_joint(design_.setpoint, n, kSf, "setpoint", true);
  u_d_ = equilibrium_gravity_torque(plant, std::vector<double>(theta_d.data(), theta_d.data() + n), &q_d_);
  const Linearization lin = linearize(plant, q_d_);

  try {
    switch (design_.method) {
      case FeedbackDesign::Lqr: {
        if (design_.q_weight.size() != nx)
          fail("q has " + std::to_string(design_.q_weight.size()) + " weights for " + std::to_string(nx) +
               " states (the coordinates, then their rates)");
        if ((design_.q_weight.array() < 0.0).any() || !design_.q_weight.allFinite()) fail("the weights q must be finite and >= 0");
        Eigen::VectorXd r = design_.r_weight.size() == 1 ? Eigen::VectorXd::Constant(n, design_.r_weight(0)) : design_.r_weight;
        if (r.size() != n) fail("r has " + std::to_string(design_.r_weight.size()) + " weights for " + std::to_string(n) + " joints");
        if (!(r.array() > 0.0).all() || !r.allFinite()) fail("the weights r must be finite and > 0");
        F_ = lqr(lin.A, lin.B, design_.q_weight.asDiagonal().toDenseMatrix(), r.asDiagonal().toDenseMatrix());
        break;
      }
      case FeedbackDesign::Poles:
        if (design_.poles.size() != nx)
          fail(std::to_string(design_.poles.size()) + " poles for " + std::to_string(nx) + " states (2 × " +
               std::to_string(nq) + " coordinates)");
        F_ = place_poles(lin.A, lin.B, design_.poles);
        break;
      case FeedbackDesign::Gain:
        if (design_.gain.rows() != n || design_.gain.cols() != nx)
          fail("the gain is " + std::to_string(design_.gain.rows()) + " x " + std::to_string(design_.gain.cols()) +
               ", expected " + std::to_string(n) + " x " + std::to_string(nx) + " (joints x 2 coordinates)");
        F_ = design_.gain;
        break;
    }
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(kSf, 0) == 0) throw;
    fail(what);
  }
  if (design_.pure_damping) F_.middleCols(n, nq - n).setZero();  // K_Pδ = 0
  if (design_.decentralised) {
    const std::vector<int> owner = owner_of_coordinates(plant);
    for (int j = 0; j < n; ++j)
      for (int c = 0; c < nq; ++c)
        if (owner[static_cast<std::size_t>(c)] != j) F_(j, c) = F_(j, nq + c) = 0.0;
  }
  poles_ = (lin.A + lin.B * F_).eigenvalues();
  if (poles_.real().maxCoeff() >= 0.0) {
    std::ostringstream o;
    o << "the closed loop is unstable (a pole at " << poles_.real().maxCoeff() << " 1/s real part)";
    if (design_.pure_damping || design_.decentralised) o << " with " << (design_.pure_damping ? "pure_damping" : "decentralised");
    fail(o.str());
  }

  dx_ = xbar_ = xhat_ = Eigen::VectorXd::Zero(nx);
  du_ = Eigen::VectorXd::Zero(n);
  L_.resize(0, 0);
  first_sample_ = true;
  sample_ = 0;
  if (design_.outputs.empty()) return;

  // ---- the observer: C, D about q_d by central differences, then L on (Φ, CΦ) ----------------------------
  const Eigen::Index ny = static_cast<Eigen::Index>(design_.outputs.size());
  const auto ws = plant.make_workspace();
  auto y_at = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
    Eigen::VectorXd y(ny);
    design_.output_map(plant, *ws, q, qd, qdd, y);
    return y;
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nq);
  y_d_ = y_at(q_d_, zero, zero);
  const double h = 1e-6;
  Eigen::MatrixXd Cq(ny, nq), Cqd(ny, nq), Cqdd(ny, nq);
  for (int c = 0; c < nq; ++c) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nq);
    e(c) = h;
    Cq.col(c) = (y_at(q_d_ + e, zero, zero) - y_at(q_d_ - e, zero, zero)) / (2 * h);
    Cqd.col(c) = (y_at(q_d_, e, zero) - y_at(q_d_, -e, zero)) / (2 * h);
    Cqdd.col(c) = (y_at(q_d_, zero, e) - y_at(q_d_, zero, -e)) / (2 * h);
  }
  // Δq̈ = A₂₁Δq + A₂₂Δq̇ + B₂Δu, the lower rows of (A, B).
  C_.resize(ny, nx);
  C_ << Cq, Cqd;
  C_ += Cqdd * lin.A.bottomRows(nq);
  D_ = Cqdd * lin.B.bottomRows(nq);
  const double T = 1.0 / design_.rate;
  zoh_discretisation(lin.A, lin.B, T, Phi_, Gamma_);
  // By default every observer pole keeps its closed-loop pole's frequency and decays at `speed` × the closed loop's
  // fastest rate: slow closed-loop poles (a lightly weighted hub) would otherwise leave a slow estimation error.
  Eigen::VectorXcd p = design_.observer_poles;
  if (!p.size()) {
    const double rate = design_.observer_speed * (-poles_.real().minCoeff());
    p = poles_;
    for (Eigen::Index i = 0; i < p.size(); ++i) p(i) = std::complex<double>(-rate * (1.0 + 1e-3 * static_cast<double>(i)), poles_(i).imag());
    for (Eigen::Index i = 0; i < p.size(); ++i)  // a conjugate pair keeps one real part
      for (Eigen::Index k = 0; k < i; ++k)
        if (poles_(i) == std::conj(poles_(k)) && poles_(i).imag() != 0.0) p(i) = std::conj(p(k));
  }
  if (p.size() != nx) fail(std::to_string(p.size()) + " observer poles for " + std::to_string(nx) + " states");
  const Eigen::VectorXcd z = (p * T).array().exp();
  try {
    L_ = -place_poles(Phi_.transpose(), (C_ * Phi_).transpose(), z).transpose();
  } catch (const InputError& e) {
    std::string what = e.what();
    const std::string pair = "the pair (A, B) is not controllable";
    if (const auto at = what.find(pair); at != std::string::npos)
      what.replace(at, pair.size(), "the state is not observable from the outputs");
    fail("observer: " + what);
  }
  C_pinv_ = C_.leftCols(nq).completeOrthogonalDecomposition().pseudoInverse();
  dy_ = Eigen::VectorXd::Zero(ny);
}

void StateFeedback::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  const Eigen::Index nq = q_d_.size();
  if (design_.outputs.empty()) {
    dx_.head(nq) = m.q - q_d_;
    dx_.tail(nq) = m.qd;
  } else {
    dy_ = m.sensors - y_d_;
    if (first_sample_) {
      xbar_.head(nq).noalias() = C_pinv_ * dy_;
      xbar_.tail(nq).setZero();
    } else {
      xbar_.noalias() = Phi_ * xhat_;
      xbar_.noalias() += Gamma_ * du_;
    }
    dy_.noalias() -= C_ * xbar_;
    dy_.noalias() -= D_ * du_;
    xhat_ = xbar_;
    xhat_.noalias() += L_ * dy_;
    dx_ = xhat_;
  }
  if (static_cast<double>(sample_) < design_.observer_warmup * design_.rate - 1e-9)
    du_.setZero();  // warming up: the observer runs, the feedback waits
  else
    du_.noalias() = F_ * dx_;
  tau = u_d_ + du_;
  first_sample_ = false;
  ++sample_;
}

std::string StateFeedback::describe() const {
  std::ostringstream o;
  o.precision(4);
  o << "state feedback ("
    << (design_.method == FeedbackDesign::Lqr ? "LQR" : design_.method == FeedbackDesign::Poles ? "pole placement" : "given gain");
  if (design_.pure_damping) o << ", pure damping";
  if (design_.decentralised) o << ", decentralised";
  if (!design_.setpoint.empty()) o << ", setpoint " << design_.setpoint[0] << " rad";
  if (poles_.size()) {
    double slowest = -poles_.real().maxCoeff();
    o << ", slowest closed-loop decay " << slowest << " 1/s";
  }
  o << (design_.outputs.empty() ? ", full state" : ", observer on " + std::to_string(design_.outputs.size()) + " channels");
  if (design_.rate > 0.0) o << ", sampled at " << design_.rate << " Hz";
  o << ")";
  return o.str();
}

}  // namespace flexlink
