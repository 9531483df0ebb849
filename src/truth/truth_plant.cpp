// The truth plant (truth/truth_plant.hpp): a geometrically nonlinear Hermite-element link with the
// effects of the diagnosis vocabulary, integrated by CVODE BDF.
#include "flexlink/truth/truth_plant.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <exception>
#include <memory>
#include <random>
#include <sstream>

#include "flexlink/dynamics/plant.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/planner.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/parse.hpp"
#include "flexlink/sim/input_signal.hpp"
#include "flexlink/sim/sensors.hpp"
#include "flexlink/truth/truth_two_link.hpp"
#include "flexlink/format.hpp"
#include "flexlink/ident/effects.hpp"
#include "sim/detail/sundials.hpp"
#include "truth/detail/truth_curvature.hpp"
#include "truth/detail/truth_damping.hpp"
#include "truth/detail/truth_gauss.hpp"
#include "truth/detail/truth_mesh.hpp"

namespace flexlink {

// ---- effects ------------------------------------------------------------------------------------------------
// Their names are the diagnosis vocabulary's (to_string(EffectKind), ident/effects.hpp: one spelling for the
// effect a recording conceals and the one flexdiag names) and the truth's own two, what only a measurement has.
namespace {
constexpr const char* kNoise = "noise";
constexpr const char* kQuantisation = "quantisation";
}  // namespace

const std::vector<std::pair<std::string, std::vector<std::string>>>& truth_effect_parameters() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> table = {
      {to_string(EffectKind::CoulombFriction), {"torque", "velocity"}},
      {to_string(EffectKind::ViscousFriction), {"coefficient"}},
      {to_string(EffectKind::Stiction), {"torque", "velocity"}},
      {to_string(EffectKind::StructuralDamping), {"ratio"}},
      {to_string(EffectKind::PayloadMass), {"mass", "inertia"}},
      {to_string(EffectKind::Gravity), {"tilt"}},
      {to_string(EffectKind::ActuatorLag), {"time_constant"}},
      {to_string(EffectKind::TimeDelay), {"delay"}},
      {to_string(EffectKind::JointCompliance), {"stiffness", "motor_inertia"}},
      {to_string(EffectKind::Backlash), {"gap"}},
      {to_string(EffectKind::DeadZone), {"width"}},
      {to_string(EffectKind::StiffnessError), {"factor"}},
      {to_string(EffectKind::SensorGain), {"gain", "sensor"}},
      {to_string(EffectKind::SensorBias), {"bias", "sensor"}},
      {kNoise, {"std", "sensor"}},
      {kQuantisation, {"step", "sensor", "counts"}},
  };
  return table;
}

std::vector<std::pair<std::string, std::string>> TruthEffects::set() const {
  std::vector<std::pair<std::string, std::string>> a;
  auto add = [&](EffectKind kind, const std::string& text) { a.emplace_back(to_string(kind), text); };
  auto n = [](double v) { return format_number(v, 4); };
  auto per_channel = [&](const char* name, const std::map<std::string, double>& m) {
    if (m.empty()) return;
    std::string text;
    for (const auto& [c, v] : m) text += (text.empty() ? "" : ", ") + c + " " + n(v);
    a.emplace_back(name, text);
  };
  if (coulomb_friction.torque != 0.0)
    add(EffectKind::CoulombFriction, "torque " + n(coulomb_friction.torque) + " N m, velocity " + n(coulomb_friction.velocity) + " rad/s");
  if (viscous_friction.coefficient != 0.0)
    add(EffectKind::ViscousFriction, "coefficient " + n(viscous_friction.coefficient) + " N m s/rad");
  if (stiction.torque != 0.0)
    add(EffectKind::Stiction, "torque " + n(stiction.torque) + " N m above Coulomb, velocity " + n(stiction.velocity) + " rad/s");
  if (structural_damping.ratio != 0.0) add(EffectKind::StructuralDamping, "ratio " + n(structural_damping.ratio));
  if (payload_mass.mass != 0.0 || payload_mass.inertia != 0.0)
    add(EffectKind::PayloadMass, "mass " + n(payload_mass.mass) + " kg, inertia " + n(payload_mass.inertia) + " kg m^2");
  if (gravity.tilt != 0.0) add(EffectKind::Gravity, "tilt " + n(gravity.tilt) + " rad");
  if (actuator_lag.time_constant != 0.0) add(EffectKind::ActuatorLag, "time_constant " + n(actuator_lag.time_constant) + " s");
  if (time_delay.delay != 0.0) add(EffectKind::TimeDelay, "delay " + n(time_delay.delay) + " s");
  if (joint_compliance.stiffness != 0.0)
    add(EffectKind::JointCompliance, "stiffness " + n(joint_compliance.stiffness) + " N m/rad, motor_inertia " +
                                         (joint_compliance.motor_inertia > 0.0 ? n(joint_compliance.motor_inertia) + " kg m^2" : "default"));
  if (backlash.gap != 0.0) add(EffectKind::Backlash, "gap " + n(backlash.gap) + " rad");
  if (dead_zone.width != 0.0) add(EffectKind::DeadZone, "width " + n(dead_zone.width) + " N m");
  if (stiffness_error.factor != 1.0) add(EffectKind::StiffnessError, "factor " + n(stiffness_error.factor));
  per_channel(to_string(EffectKind::SensorGain), sensor_gain);
  per_channel(to_string(EffectKind::SensorBias), sensor_bias);
  per_channel(kNoise, noise);
  per_channel(kQuantisation, quantisation);
  return a;
}

std::vector<std::string> TruthEffects::active() const {
  std::vector<std::string> names;
  for (const auto& [name, text] : set()) names.push_back(name);
  return names;
}

double default_noise_std(SensorKind kind) {
  switch (kind) {
    case SensorKind::JointAngle: return 2e-5;
    case SensorKind::Strain: return 1e-6;
    case SensorKind::TipAcceleration: return 0.02;
    case SensorKind::TipPosition: return 2e-4;
    case SensorKind::PointAngle: return 5e-4;
    case SensorKind::Deflection: return 1e-4;
  }
  return 0.0;
}

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

double parse_number(const std::string& text, const std::string& what) {
  const ParsedReal r = parse_real(text);
  if (r.status != NumberStatus::Ok) throw InputError("--effect " + what + ": '" + text + "' is not a number");
  return r.value;
}

}  // namespace

void parse_truth_effect(const std::string& spec, const Scenario& scenario, TruthEffects& fx) {
  const std::size_t colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  const auto& table = truth_effect_parameters();
  const auto it = std::find_if(table.begin(), table.end(), [&](const auto& e) { return e.first == name; });
  if (it == table.end()) {
    std::vector<std::string> names;
    for (const auto& e : table) names.push_back(e.first);
    throw InputError("--effect: unknown effect '" + name + "' (valid: " + join(names) + ")");
  }
  const std::vector<std::string>& valid = it->second;
  std::map<std::string, std::string> params;
  if (colon != std::string::npos) {
    std::stringstream ss(spec.substr(colon + 1));
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item.empty()) continue;
      const std::size_t eq = item.find('=');
      const std::string key = item.substr(0, eq);
      if (std::find(valid.begin(), valid.end(), key) == valid.end())
        throw InputError("--effect " + name + ": unknown parameter '" + key + "' (valid: " + join(valid) + ")");
      if (eq == std::string::npos || eq + 1 == item.size())
        throw InputError("--effect " + name + ": parameter '" + key + "' needs a value (" + key + "=VALUE)");
      if (params.count(key)) throw InputError("--effect " + name + ": parameter '" + key + "' given twice");
      params[key] = item.substr(eq + 1);
    }
  }
  const std::string& main = valid.front();
  auto value = [&](const std::string& key, double fallback, bool required) {
    const auto p = params.find(key);
    if (p == params.end()) {
      if (required) throw InputError("--effect " + name + ": needs " + key + "=VALUE (parameters: " + join(valid) + ")");
      return fallback;
    }
    return parse_number(p->second, name + " " + key);
  };
  auto positive = [&](const std::string& key, double v) {
    if (!(v > 0.0)) throw InputError("--effect " + name + ": " + key + " must be > 0, got " + format_number(v));
    return v;
  };
  auto nonnegative = [&](const std::string& key, double v) {
    if (!(v >= 0.0)) throw InputError("--effect " + name + ": " + key + " must be >= 0, got " + format_number(v));
    return v;
  };
  // sensor effects: the channel names of the scenario (a tip_position sensor's name means both channels)
  auto channels = [&]() {
    if (!params.count("sensor")) {
      throw InputError("--effect " + name + ": needs sensor=NAME (sensors: " + join(sensor_columns(scenario.sensors)) + ")");
    }
    const std::string s = params["sensor"];
    std::vector<std::string> out;
    for (const SensorSpec& sen : scenario.sensors) {
      if (sen.kind == SensorKind::TipPosition) {
        if (s == sen.name) out = {sen.name + "_x", sen.name + "_y"};
        else if (s == sen.name + "_x" || s == sen.name + "_y") out = {s};
      } else if (s == sen.name) {
        out = {s};
      }
    }
    if (out.empty())
      throw InputError("--effect " + name + ": no sensor '" + s + "' in the scenario (sensors: " +
                       join(sensor_columns(scenario.sensors)) + ")");
    return out;
  };
  if (name == to_string(EffectKind::CoulombFriction)) {
    fx.coulomb_friction.torque = nonnegative(main, value(main, 0.0, true));
    fx.coulomb_friction.velocity = positive("velocity", value("velocity", 0.01, false));
  } else if (name == to_string(EffectKind::ViscousFriction)) {
    fx.viscous_friction.coefficient = nonnegative(main, value(main, 0.0, true));
  } else if (name == to_string(EffectKind::Stiction)) {
    fx.stiction.torque = nonnegative(main, value(main, 0.0, true));
    fx.stiction.velocity = positive("velocity", value("velocity", 0.02, false));
  } else if (name == to_string(EffectKind::StructuralDamping)) {
    fx.structural_damping.ratio = nonnegative(main, value(main, 0.0, true));
  } else if (name == to_string(EffectKind::PayloadMass)) {
    fx.payload_mass.mass = value(main, 0.0, true);
    fx.payload_mass.inertia = value("inertia", 0.0, false);
  } else if (name == to_string(EffectKind::Gravity)) {
    fx.gravity.tilt = value(main, 0.0, true);
  } else if (name == to_string(EffectKind::ActuatorLag)) {
    fx.actuator_lag.time_constant = nonnegative(main, value(main, 0.0, true));
  } else if (name == to_string(EffectKind::TimeDelay)) {
    fx.time_delay.delay = nonnegative(main, value(main, 0.0, true));
  } else if (name == to_string(EffectKind::JointCompliance)) {
    fx.joint_compliance.stiffness = positive(main, value(main, 0.0, true));
    fx.joint_compliance.motor_inertia = nonnegative("motor_inertia", value("motor_inertia", 0.0, false));
  } else if (name == to_string(EffectKind::Backlash)) {
    fx.backlash.gap = nonnegative(main, value(main, 0.0, true));
  } else if (name == to_string(EffectKind::DeadZone)) {
    fx.dead_zone.width = nonnegative(main, value(main, 0.0, true));
  } else if (name == to_string(EffectKind::StiffnessError)) {
    fx.stiffness_error.factor = positive(main, value(main, 1.0, true));
  } else if (name == to_string(EffectKind::SensorGain)) {
    const double g = value(main, 1.0, true);
    for (const std::string& c : channels()) fx.sensor_gain[c] = g;
  } else if (name == to_string(EffectKind::SensorBias)) {
    const double b = value(main, 0.0, true);
    for (const std::string& c : channels()) fx.sensor_bias[c] = b;
  } else if (name == kNoise) {
    const double s = nonnegative(main, value(main, 0.0, true));
    for (const std::string& c : channels()) fx.noise[c] = s;
  } else if (name == kQuantisation) {
    double step = 0.0;
    if (params.count("step") && params.count("counts"))
      throw InputError("--effect quantisation: give step=STEP or counts=COUNTS_PER_REV, not both");
    if (params.count("counts")) step = 2.0 * M_PI / positive("counts", value("counts", 0.0, true));
    else step = positive(main, value(main, 0.0, true));
    for (const std::string& c : channels()) fx.quantisation[c] = step;
  }
}

// ---- the link model -----------------------------------------------------------------------------------------

namespace {

using detail::kG6x;  // Gauss-Legendre tables (truth_gauss.hpp)
using detail::kG6w;
using detail::kG3x;
using detail::kG3w;

}  // namespace

int TruthPlant::dof(int e, int k) const {
  const int node = e + (k >= 2 ? 1 : 0);
  return node == 0 ? -1 : 2 * node - 1 + (k % 2);
}

int TruthPlant::element_of(double x) const {
  const auto it = std::upper_bound(nodes_.begin(), nodes_.end(), x);
  const int e = static_cast<int>(it - nodes_.begin()) - 1;
  return std::clamp(e, 0, n_el_ - 1);
}

void TruthPlant::hermite(int e, double xi, Eigen::Vector4d& N, Eigen::Vector4d& dN, Eigen::Vector4d& ddN) const {
  const double h = h_[e], x2 = xi * xi, x3 = x2 * xi;
  N << 1 - 3 * x2 + 2 * x3, h * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, h * (-x2 + x3);
  dN << (-6 * xi + 6 * x2) / h, 1 - 4 * xi + 3 * x2, (6 * xi - 6 * x2) / h, -2 * xi + 3 * x2;
  ddN << (-6 + 12 * xi) / (h * h), (-4 + 6 * xi) / h, (6 - 12 * xi) / (h * h), (-2 + 6 * xi) / h;
}

TruthPlant::TruthPlant(const ArmSpec& arm, const TruthEffects& fx, const TruthOptions& options)
    : foreshortening_(options.foreshortening) {
  const int elements = options.elements;
  if (arm.links.size() != 1)
    throw InputError("truth plant: one link only (the arm has " + std::to_string(arm.links.size()) + ")");
  if (elements < 1 || elements > 400)
    throw InputError("truth plant: elements = " + std::to_string(elements) + " should be in [1, 400]");
  const LinkSpec& link = arm.links[0];
  l_ = link.length;
  if (!(l_ > 0.0) || !std::isfinite(l_)) throw InputError("truth plant: link length must be > 0, got " + format_number(l_));
  J_h_ = link.hub.inertia;
  const double Mp = arm.payload.mass + fx.payload_mass.mass;
  I_p_ = arm.payload.inertia + fx.payload_mass.inertia;
  if (!(Mp >= 0.0) || !(I_p_ >= 0.0))
    throw InputError("truth plant: payload mass " + format_number(Mp) + " kg and inertia " + format_number(I_p_) + " kg m^2 must be >= 0");
  const double factor = fx.stiffness_error.factor;
  if (!(factor > 0.0)) throw InputError("truth plant: stiffness_error factor must be > 0, got " + format_number(factor));
  g_ = arm.gravity + Eigen::Vector2d(0.0, -9.81 * std::sin(fx.gravity.tilt));

  detail::ElementMesh mesh = detail::element_mesh(link, l_, elements, factor, "truth plant: ");
  nodes_ = std::move(mesh.nodes);
  rho_ = std::move(mesh.rho);
  ei_ = std::move(mesh.ei);
  h_ = std::move(mesh.h);
  n_el_ = static_cast<int>(rho_.size());
  nq_ = 1 + 2 * n_el_;

  // points (Gauss points, point masses, payload) with their partial integrals G(ξ) = ∫_{x_e}^{x} N'N'ᵀ
  auto make_point = [&](int e, double xi, double m) {
    Point p;
    p.xi = xi;
    p.x = nodes_[e] + xi * h_[e];
    p.m = m;
    Eigen::Vector4d dd;
    hermite(e, xi, p.N, p.dN, dd);
    p.G.setZero();
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector4d N, dN;
      const double z = xi * 0.5 * (1.0 + kG3x[j]);
      hermite(e, z, N, dN, dd);
      p.G += (xi * 0.5 * kG3w[j] * h_[e]) * dN * dN.transpose();
    }
    return p;
  };
  points_.resize(n_el_);
  J_link_ = I_p_ + Mp * l_ * l_;
  for (int e = 0; e < n_el_; ++e) {
    for (int g = 0; g < 6; ++g) {
      points_[e].push_back(make_point(e, 0.5 * (1.0 + kG6x[g]), rho_[e] * h_[e] * 0.5 * kG6w[g]));
      J_link_ += points_[e].back().m * points_[e].back().x * points_[e].back().x;
    }
    G_elem_.push_back(make_point(e, 1.0, 0.0).G);
  }
  for (const PointMass& pm : link.point_masses) {
    if (!(pm.position > 0.0 && pm.position <= l_ * (1 + 1e-12)) || !(pm.mass >= 0.0))
      throw InputError("truth plant: point mass at " + format_number(pm.position) + " m must lie in (0, length] with mass >= 0");
    const int e = element_of(std::min(pm.position, l_) - 1e-15 * l_);
    points_[e].push_back(make_point(e, std::clamp((pm.position - nodes_[e]) / h_[e], 0.0, 1.0), pm.mass));
    J_link_ += pm.mass * pm.position * pm.position;
  }
  if (Mp > 0.0) points_[n_el_ - 1].push_back(make_point(n_el_ - 1, 1.0, Mp));
  for (int e = 0; e < n_el_; ++e) {
    double m = 0.0, mxx = 0.0;
    Eigen::Vector4d mxN = Eigen::Vector4d::Zero();
    Eigen::Matrix4d mNN = Eigen::Matrix4d::Zero();
    for (const Point& p : points_[e]) {
      m += p.m;
      mxx += p.m * p.x * p.x;
      mxN += p.m * p.x * p.N;
      mNN += p.m * p.N * p.N.transpose();
    }
    elem_m_.push_back(m);
    elem_mxx_.push_back(mxx);
    elem_mxN_.push_back(mxN);
    elem_mNN_.push_back(mNN);
  }

  // stiffness
  K_ = Eigen::MatrixXd::Zero(nq_, nq_);
  for (int e = 0; e < n_el_; ++e) {
    const double h = h_[e];
    Eigen::Matrix4d ke;
    ke << 12, 6 * h, -12, 6 * h, 6 * h, 4 * h * h, -6 * h, 2 * h * h, -12, -6 * h, 12, -6 * h, 6 * h, 2 * h * h, -6 * h,
        4 * h * h;
    ke *= ei_[e] / (h * h * h);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (dof(e, a) >= 0 && dof(e, b) >= 0) K_(dof(e, a), dof(e, b)) += ke(a, b);
  }
  M_.resize(nq_, nq_);
  f4_.resize(nq_);
  hv_.resize(nq_);
  gb_.resize(nq_);
  rhs_.resize(nq_);
  tip_g_.resize(nq_);
  llt_.compute(Eigen::MatrixXd::Identity(nq_, nq_));  // sizes the workspace (not LLT(n): UBSan, m_info)
  build_damping(arm, fx.structural_damping.ratio, options);
}

namespace detail {

ElementMesh element_mesh(const LinkSpec& link, double length, int elements, double ei_factor, const std::string& prefix) {
  std::vector<LinkSection> sections = link.sections;
  if (sections.empty()) sections.push_back({0.0, length, link.linear_density, link.flexural_rigidity});
  for (std::size_t s = 0; s < sections.size(); ++s) {
    const LinkSection& sec = sections[s];
    if (!(sec.linear_density > 0.0))
      throw InputError(prefix + "linear density must be > 0 (a massless beam has no finite-element mass), got " +
                       format_number(sec.linear_density));
    if (!(sec.flexural_rigidity > 0.0)) throw InputError(prefix + "EI must be > 0, got " + format_number(sec.flexural_rigidity));
    if (!(sec.end > sec.start)) throw InputError(prefix + "section " + std::to_string(s) + " has no length");
  }
  const std::size_t ns = sections.size();
  std::vector<int> per(ns, 1);
  for (int extra = static_cast<int>(ns); extra < elements; ++extra) {
    std::size_t best = 0;
    for (std::size_t s = 1; s < ns; ++s)
      if ((sections[s].end - sections[s].start) / per[s] > (sections[best].end - sections[best].start) / per[best]) best = s;
    ++per[best];
  }
  ElementMesh m;
  for (std::size_t s = 0; s < ns; ++s) {
    const double a = s == 0 ? 0.0 : sections[s].start, b = s + 1 == ns ? length : sections[s].end;
    for (int i = 0; i < per[s]; ++i) {
      m.nodes.push_back(a + (b - a) * i / per[s]);
      m.rho.push_back(sections[s].linear_density);
      m.ei.push_back(ei_factor * sections[s].flexural_rigidity);
    }
  }
  m.nodes.push_back(length);
  for (std::size_t e = 0; e < m.rho.size(); ++e) m.h.push_back(m.nodes[e + 1] - m.nodes[e]);
  return m;
}

FreeHubModes free_hub_modes(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K) {
  const int na = static_cast<int>(M.rows()) - 1;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  return {(M * es.eigenvectors().rightCols(na)).bottomRows(na), es.eigenvalues().tail(na).cwiseMax(0.0).cwiseSqrt()};
}

Eigen::MatrixXd nodal_modal_damping(const ModesSpec& modes, const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                                    const FreeHubModes& free, double cutoff, double high_mode_damping) {
  const int na = static_cast<int>(M.rows()) - 1;
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(na, na);
  auto add = [&](const Eigen::VectorXd& p, double c) { D += c * p * p.transpose(); };
  // the scenario's modal damping on the FEM modes of the same kind, its last ratio extended to the
  // unmodelled modes up to the cutoff
  std::vector<double> zeta = modes.damping_ratio;
  if (zeta.size() == 1) zeta.assign(static_cast<std::size_t>(std::max(modes.count, 1)), zeta[0]);
  if (!zeta.empty()) {
    const bool free_hub = modes.basis == BasisKind::Unconstrained || modes.basis == BasisKind::PinnedFree ||
                          modes.basis == BasisKind::PinnedPinned;
    Eigen::MatrixXd P;
    Eigen::VectorXd omega;
    if (free_hub) {
      P = free.P;
      omega = free.omega;
    } else {
      const Eigen::MatrixXd Maa = M.bottomRightCorner(na, na);
      const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K.bottomRightCorner(na, na), Maa);
      P = Maa * es.eigenvectors();
      omega = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    }
    for (int j = 0; j < na; ++j) {
      const double z = j < static_cast<int>(zeta.size()) ? zeta[j] : (omega(j) <= cutoff ? zeta.back() : 0.0);
      if (z != 0.0) add(P.col(j), 2.0 * z * omega(j));
    }
  }
  // above the cutoff: ζ_j = ζ_hf ω_j/ω_c (stiffness-proportional there, so the highest modes are
  // overdamped, with real eigenvalues BDF steps over)
  if (high_mode_damping > 0.0)
    for (int j = 0; j < na; ++j)
      if (free.omega(j) > cutoff) add(free.P.col(j), 2.0 * high_mode_damping * free.omega(j) * free.omega(j) / cutoff);
  return D;
}

}  // namespace detail

void TruthPlant::build_damping(const ArmSpec& arm, double structural_ratio, const TruthOptions& options) {
  D_ = Eigen::MatrixXd::Zero(nq_, nq_);
  D_kv_ = Eigen::MatrixXd::Zero(nq_, nq_);
  const int na = nq_ - 1;
  const Eigen::MatrixXd M0 = mass_matrix(Eigen::VectorXd::Zero(nq_));
  if (structural_ratio > 0.0) D_kv_ = (2.0 * structural_ratio / clamped_frequencies(1).at(0)) * K_;
  // Modal dissipation ½Σc_jη̇_j² on mass-normalised modes v_j: η_j = v_jᵀMq. For the free-hub modes
  // (v_0 = e_0 the rigid rotation) (Mv_j)_θ = e_0ᵀMv_j = 0, so η_j = (Mv_j)_aᵀa and the force is
  // −c_j(Mv_j)_a(Mv_j)_aᵀȧ on the nodes only; for the clamped modes (θ fixed) the same with M_aa.
  const detail::FreeHubModes free = detail::free_hub_modes(M0, K_);
  cutoff_ = 2.0 * M_PI * (options.high_mode_cutoff > 0.0 ? options.high_mode_cutoff : 50.0 * free.omega(0) / (2.0 * M_PI));
  D_.bottomRightCorner(na, na) =
      detail::nodal_modal_damping(arm.links[0].modes, M0, K_, free, cutoff_, options.high_mode_damping);
  D_ += D_kv_;
}

std::vector<double> TruthPlant::clamped_frequencies(int count) const {
  const int na = nq_ - 1;
  const Eigen::MatrixXd M0 = mass_matrix(Eigen::VectorXd::Zero(nq_));
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K_.bottomRightCorner(na, na), M0.bottomRightCorner(na, na),
                                                                Eigen::EigenvaluesOnly);
  std::vector<double> w;
  for (int j = 0; j < std::min(count, na); ++j) w.push_back(std::sqrt(std::max(es.eigenvalues()(j), 0.0)));
  return w;
}

std::vector<double> TruthPlant::free_frequencies(int count) const {
  const Eigen::MatrixXd M0 = mass_matrix(Eigen::VectorXd::Zero(nq_));
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K_, M0, Eigen::EigenvaluesOnly);
  std::vector<double> w;
  for (int j = 1; j <= std::min(count, nq_ - 1); ++j) w.push_back(std::sqrt(std::max(es.eigenvalues()(j), 0.0)));
  return w;
}

double TruthPlant::assemble(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                            bool want_mass) const {
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  const int nq = nq_;
  if (want_mass) {
    M_.setZero();
    M_(0, 0) = J_h_ + I_p_;  // payload rotation θ + w'(ℓ)
    M_(0, nq - 1) += I_p_;
    M_(nq - 1, 0) += I_p_;
    M_(nq - 1, nq - 1) += I_p_;
  }
  hv_.setZero();
  gb_.setZero();
  const double th = q(0), thd = qd(0), c = std::cos(th), s = std::sin(th);
  const double grx = c * g_(0) + s * g_(1), gry = -s * g_(0) + c * g_(1);  // gravity in the link frame
  double u_before = 0.0, vv_before = 0.0, ud_before = 0.0, Ug = 0.0;
  const bool fs = foreshortening_;
  for (int e = 0; e < n_el_; ++e) {
    const int idx[5] = {0, dof(e, 0), dof(e, 1), dof(e, 2), dof(e, 3)};
    Eigen::Vector4d a, ad;
    for (int k = 0; k < 4; ++k) {
      a(k) = idx[k + 1] >= 0 ? q(idx[k + 1]) : 0.0;
      ad(k) = idx[k + 1] >= 0 ? qd(idx[k + 1]) : 0.0;
    }
    // M_e = Σm(ℓℓᵀ + j_y j_yᵀ), ℓ = (w, g_l), j_y = (x + u, N): the u-free parts of j_y j_yᵀ are constants of the
    // element (Σmx², ΣmxN, ΣmNNᵀ), the rest is summed here
    const double S0 = elem_m_[e];
    double Sf = 0.0, A0 = 0.0;
    Vec5 s1 = Vec5::Zero(), hl = Vec5::Zero(), ell, jy;
    Eigen::Vector4d v4 = Eigen::Vector4d::Zero();
    Eigen::Matrix4d G44 = Eigen::Matrix4d::Zero();
    for (const Point& p : points_[e]) {
      const double w = p.N.dot(a), wd = p.N.dot(ad);
      Eigen::Vector4d gl = Eigen::Vector4d::Zero();
      double u = 0.0, ud = 0.0, vv = 0.0;
      if (fs) {
        gl.noalias() = p.G * a;
        u = u_before - 0.5 * a.dot(gl);
        ud = ud_before - gl.dot(ad);
        vv = vv_before + ad.dot(p.G * ad);
      }
      const double X = p.x + u;
      const double ax = -thd * thd * X - 2.0 * thd * wd - vv, ay = -thd * thd * w + 2.0 * thd * ud;
      const double fx = ax - grx, fy = ay - gry;
      ell << w, gl;
      jy << X, p.N;
      if (want_mass) {
        A0 += p.m * (w * w + (2.0 * p.x + u) * u);
        v4 += p.m * (w * gl + u * p.N);
        if (fs) G44.noalias() += p.m * gl * gl.transpose();
        s1 += p.m * ell;
      }
      hl += p.m * (fy * jy - fx * ell);
      Sf += p.m * fx;
      Ug -= p.m * (grx * X + gry * w);
    }
    Mat5 ml;
    if (want_mass) {
      ml(0, 0) = A0 + elem_mxx_[e];
      ml.block<4, 1>(1, 0) = v4 + elem_mxN_[e];
      ml.block<1, 4>(0, 1) = ml.block<4, 1>(1, 0).transpose();
      ml.block<4, 4>(1, 1) = G44 + elem_mNN_[e];
    }
    const int me = 1 + 2 * e;  // gb lives on the DOFs of nodes 1…e
    if (fs && e > 0) {
      const auto gbh = gb_.head(me);
      if (want_mass) {
        for (int j = 0; j < me; ++j)  // S0 gb gbᵀ, lower triangle only
          M_.col(j).segment(j, me - j) += (S0 * gbh(j)) * gbh.segment(j, me - j);
        for (int r = 0; r < 5; ++r) {
          if (idx[r] < 0) continue;
          M_.col(idx[r]).head(me) += s1(r) * gbh;
          M_.row(idx[r]).head(me) += s1(r) * gbh.transpose();
        }
      }
      hv_.head(me) -= Sf * gbh;
    }
    for (int r = 0; r < 5; ++r) {
      if (idx[r] < 0) continue;
      hv_(idx[r]) += hl(r);
      if (want_mass)
        for (int cc = 0; cc < 5; ++cc)
          if (idx[cc] >= 0) M_(idx[r], idx[cc]) += ml(r, cc);
    }
    if (fs) {
      const Eigen::Vector4d ge = G_elem_[e] * a;
      for (int k = 0; k < 4; ++k)
        if (idx[k + 1] >= 0) gb_(idx[k + 1]) += ge(k);
      u_before -= 0.5 * a.dot(ge);
      vv_before += ad.dot(G_elem_[e] * ad);
      ud_before -= ge.dot(ad);
    }
  }
  tip_u_ = u_before;
  tip_g_ = gb_;
  const double w = q(nq - 2), wd = qd(nq - 2);
  tip_ax_ = -thd * thd * (l_ + u_before) - 2.0 * thd * wd - vv_before;
  tip_ay_ = -thd * thd * w + 2.0 * thd * ud_before;
  return Ug;
}

Eigen::MatrixXd TruthPlant::mass_matrix(const Eigen::VectorXd& q) const {
  assemble(q, Eigen::VectorXd::Zero(nq_), true);
  return M_.selfadjointView<Eigen::Lower>();
}

void TruthPlant::accelerations(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                               double tau, Eigen::Ref<Eigen::VectorXd> qdd) const {
  assemble(q, qd, true);
  const int na = nq_ - 1;
  rhs_ = -hv_;
  rhs_(0) += tau;
  rhs_.tail(na).noalias() -= K_.bottomRightCorner(na, na) * q.tail(na);
  rhs_.tail(na).noalias() -= D_.bottomRightCorner(na, na) * qd.tail(na);
  if (foreshortening_) {
    f4_.setZero();
    add_curvature_force(q, f4_);
    rhs_ -= f4_;
  }
  llt_.compute(M_);
  if (llt_.info() != Eigen::Success) throw SolverError("truth plant: mass matrix not positive definite", 0.0);
  qdd = llt_.solve(rhs_);
}

double TruthPlant::kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  assemble(q, qd, true);
  return 0.5 * qd.dot(M_.selfadjointView<Eigen::Lower>() * qd);
}

double TruthPlant::potential_energy(const Eigen::VectorXd& q) const {
  const double Ug = assemble(q, Eigen::VectorXd::Zero(nq_), false);
  const int na = nq_ - 1;
  double U4 = 0.0;
  if (foreshortening_) {
    f4_.setZero();
    U4 = add_curvature_force(q, f4_);
  }
  return Ug + U4 + 0.5 * q.tail(na).dot(K_.bottomRightCorner(na, na) * q.tail(na));
}

double TruthPlant::add_curvature_force(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> f) const {
  return detail::add_curvature_force(
      h_, ei_, [this](int e, int k) { return dof(e, k); },
      [this](int e, double xi, Eigen::Vector4d& N, Eigen::Vector4d& dN, Eigen::Vector4d& ddN) { hermite(e, xi, N, dN, ddN); }, q, f);
}

double TruthPlant::deflection(double x, const Eigen::Ref<const Eigen::VectorXd>& q, int derivative) const {
  const int e = element_of(x);
  Eigen::Vector4d N, dN, ddN, a;
  hermite(e, std::clamp((x - nodes_[e]) / h_[e], 0.0, 1.0), N, dN, ddN);
  for (int k = 0; k < 4; ++k) a(k) = dof(e, k) >= 0 ? q(dof(e, k)) : 0.0;
  return derivative == 0 ? N.dot(a) : derivative == 1 ? dN.dot(a) : ddN.dot(a);
}

double TruthPlant::axial_displacement(double x, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (!foreshortening_) return 0.0;
  const int e_x = element_of(x);
  double u = 0.0;
  for (int e = 0; e <= e_x; ++e) {
    Eigen::Vector4d a;
    for (int k = 0; k < 4; ++k) a(k) = dof(e, k) >= 0 ? q(dof(e, k)) : 0.0;
    Eigen::Matrix4d G = G_elem_[e];
    if (e == e_x) {
      const double xi = std::clamp((x - nodes_[e]) / h_[e], 0.0, 1.0);
      G.setZero();
      Eigen::Vector4d N, dN, dd;
      for (int j = 0; j < 3; ++j) {
        hermite(e, xi * 0.5 * (1.0 + kG3x[j]), N, dN, dd);
        G += (xi * 0.5 * kG3w[j] * h_[e]) * dN * dN.transpose();
      }
    }
    u -= 0.5 * a.dot(G * a);
  }
  return u;
}

Eigen::Vector2d TruthPlant::point_position(double x, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const double X = x + axial_displacement(x, q), w = deflection(x, q), c = std::cos(q(0)), s = std::sin(q(0));
  return {c * X - s * w, s * X + c * w};
}

double TruthPlant::tip_normal_acceleration(const Eigen::Ref<const Eigen::VectorXd>& q,
                                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                                           const Eigen::Ref<const Eigen::VectorXd>& qdd) const {
  assemble(q, qd, false);
  const int nq = nq_;
  const double w = q(nq - 2), slope = q(nq - 1);
  // link-frame tip acceleration: J_tip q̈ + velocity products, J_x = −(w, g_tip), J_y = (ℓ + u, e_{w_N})
  const double px = -w * qdd(0) - tip_g_.tail(nq - 1).dot(qdd.tail(nq - 1)) + tip_ax_;
  const double py = (l_ + tip_u_) * qdd(0) + qdd(nq - 2) + tip_ay_;
  const double nx = -slope, ny = foreshortening_ ? 1.0 - 0.5 * slope * slope : 1.0;
  return (nx * px + ny * py) / std::hypot(nx, ny);
}

// ---- CVODE plumbing -------------------------------------------------------------------------------------------

namespace {

using detail::ContextPtr;  // the simulators' RAII for SUNDIALS (sim/detail/sundials.hpp)
using detail::CvodePtr;
using detail::LinSolPtr;
using detail::MatrixPtr;
using detail::VectorPtr;

// Box-Muller on std::mt19937_64 (portable: std::normal_distribution differs between standard libraries).
struct Gaussian {
  std::mt19937_64 gen;
  bool have = false;
  double spare = 0.0;
  explicit Gaussian(std::uint64_t seed) : gen(seed) {}
  double uniform() { return (static_cast<double>(gen() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double operator()() {
    if (have) {
      have = false;
      return spare;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform())), phi = 2.0 * M_PI * uniform();
    spare = r * std::sin(phi);
    have = true;
    return r * std::cos(phi);
  }
};

// S(z) with S' = sp(z) = ½(z + √(z² + ε²)), the smoothed ramp of the backlash spring.
double soft_ramp(double z, double eps) { return 0.5 * (z + std::sqrt(z * z + eps * eps)); }
double soft_ramp_integral(double z, double eps) {
  return 0.25 * z * z + 0.25 * (z * std::sqrt(z * z + eps * eps) + eps * eps * std::asinh(z / eps));
}

// The mechanics record_truth() drives: the one-link TruthPlant or the TwoLinkTruthPlant, behind one interface
// (joints j and links i 0-based; q the plant's configuration, θ_j at theta_index(j)).
struct TruthModel {
  virtual ~TruthModel() = default;
  virtual int dofs() const = 0;
  virtual int joints() const = 0;
  virtual int theta_index(int joint) const = 0;
  //! Index of node `node` (1…N)'s deflection w in q for link i (its slope follows).
  virtual int node_index(int link, int node) const = 0;
  virtual const std::vector<double>& nodes(int link) const = 0;
  virtual int tip_index(int link) const = 0;
  virtual double length(int link) const = 0;
  //! q̈ under the joint torques tau[0…joints) (friction included by the caller).
  virtual void accelerations(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                             const double* tau, Eigen::Ref<Eigen::VectorXd> qdd) const = 0;
  virtual double kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const = 0;
  virtual double potential_energy(const Eigen::VectorXd& q) const = 0;
  //! ȧᵀDȧ, the power of the links' damping.
  virtual double dissipation(const Eigen::Ref<const Eigen::VectorXd>& qd) const = 0;
  virtual double curvature(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
  virtual double tip_acceleration(int link, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                                  const Eigen::Ref<const Eigen::VectorXd>& qdd) const = 0;
  virtual Eigen::Vector2d point_position(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
  Eigen::Vector2d tip_position(int link, const Eigen::Ref<const Eigen::VectorXd>& q) const { return point_position(link, length(link), q); }
  //! For the drive defaults of joint 1: its hub inertia, the inertia it moves (hub excluded), the first
  //! clamped frequency.
  virtual double hub_inertia() const = 0;
  virtual double link_inertia() const = 0;
  virtual double first_clamped_frequency() const = 0;
};

struct OneLinkModel final : TruthModel {
  const TruthPlant& p;
  explicit OneLinkModel(const TruthPlant& plant) : p(plant) {}
  int dofs() const override { return p.dofs(); }
  int joints() const override { return 1; }
  int theta_index(int) const override { return 0; }
  int node_index(int, int node) const override { return 2 * node - 1; }
  const std::vector<double>& nodes(int) const override { return p.nodes(); }
  int tip_index(int) const override { return p.tip_index(); }
  double length(int) const override { return p.length(); }
  void accelerations(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const double* tau, Eigen::Ref<Eigen::VectorXd> qdd) const override {
    p.accelerations(q, qd, tau[0], qdd);
  }
  double kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const override { return p.kinetic_energy(q, qd); }
  double potential_energy(const Eigen::VectorXd& q) const override { return p.potential_energy(q); }
  double dissipation(const Eigen::Ref<const Eigen::VectorXd>& qd) const override {
    const int na = p.dofs() - 1;
    return qd.tail(na).dot(p.damping().bottomRightCorner(na, na) * qd.tail(na));
  }
  double curvature(int, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const override { return p.deflection(x, q, 2); }
  double tip_acceleration(int, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                          const Eigen::Ref<const Eigen::VectorXd>& qdd) const override {
    return p.tip_normal_acceleration(q, qd, qdd);
  }
  Eigen::Vector2d point_position(int, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    return p.point_position(x, q);
  }
  double hub_inertia() const override { return p.hub_inertia(); }
  double link_inertia() const override { return p.link_inertia(); }
  double first_clamped_frequency() const override { return p.clamped_frequencies(1).at(0); }
};

struct TwoLinkModel final : TruthModel {
  const TwoLinkTruthPlant& p;
  explicit TwoLinkModel(const TwoLinkTruthPlant& plant) : p(plant) {}
  int dofs() const override { return p.dofs(); }
  int joints() const override { return 2; }
  int theta_index(int joint) const override { return p.theta_index(joint); }
  int node_index(int link, int node) const override { return p.theta_index(link) + 2 * node - 1; }
  const std::vector<double>& nodes(int link) const override { return p.nodes(link); }
  int tip_index(int link) const override { return p.tip_index(link); }
  double length(int link) const override { return p.length(link); }
  void accelerations(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const double* tau, Eigen::Ref<Eigen::VectorXd> qdd) const override {
    p.accelerations(q, qd, Eigen::Vector2d(tau[0], tau[1]), qdd);
  }
  double kinetic_energy(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const override { return p.kinetic_energy(q, qd); }
  double potential_energy(const Eigen::VectorXd& q) const override { return p.potential_energy(q); }
  double dissipation(const Eigen::Ref<const Eigen::VectorXd>& qd) const override { return qd.dot(p.damping() * qd); }
  double curvature(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    return p.deflection(link, x, q, 2);
  }
  double tip_acceleration(int link, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                          const Eigen::Ref<const Eigen::VectorXd>& qdd) const override {
    return p.tip_normal_acceleration(link, q, qd, qdd);
  }
  Eigen::Vector2d point_position(int link, double x, const Eigen::Ref<const Eigen::VectorXd>& q) const override {
    return p.point_position(link, x, q);
  }
  double hub_inertia() const override { return p.hub_inertia(0); }
  double link_inertia() const override { return p.arm_inertia(); }
  double first_clamped_frequency() const override { return p.clamped_frequencies(1).at(0); }
};

constexpr int kMaxJoints = 2;
using JointValues = std::array<double, kMaxJoints>;

// The friction law of one joint: the scenario's viscous + smoothed Coulomb, and (joint 1) the effects'.
struct JointFriction {
  double b = 0.0, Fn = 0.0, vn = 1e-3, Fe = 0.0, ve = 0.01, dFs = 0.0, vs = 0.02;
  double operator()(double v) const {
    double f = -b * v;
    if (Fn > 0.0) f -= Fn * std::tanh(v / vn);
    if (Fe > 0.0 || dFs > 0.0) f -= (Fe + dFs * std::exp(-(v / vs) * (v / vs))) * std::tanh(v / ve);
    return f;
  }
};

// Everything the right-hand side needs. The drive (motor DOF of a compliant joint, lag, dead zone) sits on
// joint 1; the other joint's torque reaches it directly.
struct TruthSim {
  const TruthModel* plant = nullptr;
  int nq = 0, np = 0, n = 0, nj = 1;
  int ti[kMaxJoints] = {0, 0};  // θ_j's index in q
  bool motor = false, lag = false;
  int i_lag = -1, i_wd = 0, i_win = 0;
  double Jm = 0.0, k = 0.0, gap = 0.0, eps = 0.0, Ta = 0.0;
  JointFriction fr[kMaxJoints];
  MotorSpec dc[kMaxJoints];  // a DC motor per joint (active(): the command is a current or a voltage)
  JointValues applied{};  // torque entering the lag (or the joint) from now on: after delay and dead zone
  // The torque a DC motor puts on joint j: η N K_t i, i the current command or (v − K_e N θ̇)/R, through the
  // amplifier's voltage and current limits (model/motor.hpp; no loop lag, no inductance here).
  double motor_torque(int j, double command, double rate) const {
    const MotorSpec& m = dc[j];
    if (m.command == MotorCommand::Voltage && m.voltage_limit > 0.0) command = std::max(-m.voltage_limit, std::min(m.voltage_limit, command));
    double i = m.command == MotorCommand::Current ? command : (command - m.back_emf * m.gear_ratio * rate) / m.resistance;
    if (m.current_limit > 0.0) i = std::max(-m.current_limit, std::min(m.current_limit, i));
    return m.joint_torque_per_ampere() * i;
  }
  Eigen::VectorXd qdd;
  long rhs_count = 0;
  std::exception_ptr failure;
  std::string last_error;
  // Jacobian cache
  void* cvode = nullptr;
  Eigen::MatrixXd Jc;
  bool have_j = false;
  double t_j = 0.0, refresh = 0.02;
  long ncfn_seen = 0, jac_count = 0;
  Eigen::VectorXd yw, fw, f0;

  double spring(double d) const {
    if (gap <= 0.0) return k * d;
    return k * (soft_ramp(d - 0.5 * gap, eps) - soft_ramp(-d - 0.5 * gap, eps));
  }
  double spring_energy(double d) const {
    if (!motor) return 0.0;
    if (gap <= 0.0) return 0.5 * k * d * d;
    return k * (soft_ramp_integral(d - 0.5 * gap, eps) + soft_ramp_integral(-d - 0.5 * gap, eps) -
                2.0 * soft_ramp_integral(-0.5 * gap, eps));
  }
  // joint-side torques, friction torques and the rates the actuators and friction act on
  void rhs(const double* xp, double* xdp) {
    ++rhs_count;
    const Eigen::Map<const Eigen::VectorXd> x(xp, n);
    Eigen::Map<Eigen::VectorXd> xd(xdp, n);
    const auto q = x.head(nq), qd = x.segment(np, nq);
    JointValues tau_act{}, tau_joint{}, tf{}, rate{};
    for (int j = 0; j < nj; ++j) tau_act[j] = (j == 0 && lag) ? x(i_lag) : applied[j];
    for (int j = 0; j < nj; ++j) {
      if (j == 0 && motor) {
        const double d = x(nq) - q(ti[0]), ts = spring(d);
        rate[0] = x(np + nq);
        tf[0] = fr[0](rate[0]);
        tau_joint[0] = ts;
        xd(np + nq) = (tau_act[0] + tf[0] - ts) / Jm;
        xd(nq) = rate[0];
      } else {
        rate[j] = qd(ti[j]);
        tf[j] = fr[j](rate[j]);
        if (dc[j].active()) tau_act[j] = motor_torque(j, tau_act[j], rate[j]);  // the command (A or V) → torque
        tau_joint[j] = tau_act[j] + tf[j];
      }
    }
    plant->accelerations(q, qd, tau_joint.data(), qdd);
    xd.head(nq) = qd;
    xd.segment(np, nq) = qdd;
    if (lag) xd(i_lag) = (applied[0] - x(i_lag)) / Ta;
    double friction_power = -tf[0] * rate[0], input_power = tau_act[0] * rate[0];
    for (int j = 1; j < nj; ++j) {
      friction_power += -tf[j] * rate[j];
      input_power += tau_act[j] * rate[j];
    }
    xd(i_wd) = friction_power + plant->dissipation(qd);
    xd(i_win) = input_power;
  }
  double kinetic(const Eigen::VectorXd& x) const {
    double T = plant->kinetic_energy(x.head(nq), x.segment(np, nq));
    if (motor) T += 0.5 * Jm * x(np + nq) * x(np + nq);
    return T;
  }
  double potential(const Eigen::VectorXd& x) const {
    return plant->potential_energy(x.head(nq)) + (motor ? spring_energy(x(nq) - x(ti[0])) : 0.0);
  }
  // J = ∂f/∂y by forward differences on the position, velocity and lag columns (the energy states enter
  // nothing), the position rows [0 I 0] exact. Reused while CVODE allows (jok) and, when it asks for a new
  // one, still for `refresh` s of simulated time unless its Newton iteration has failed since.
  bool update_jacobian(double t, const double* y, const double* fy, bool jok) {
    long ncfn = 0;
    if (cvode) CVodeGetNumNonlinSolvConvFails(cvode, &ncfn);
    bool fresh = !have_j;
    if (!jok && (std::abs(t - t_j) > refresh || ncfn > ncfn_seen)) fresh = true;
    ncfn_seen = ncfn;
    if (fresh) {
      ++jac_count;
      yw = Eigen::Map<const Eigen::VectorXd>(y, n);
      f0 = Eigen::Map<const Eigen::VectorXd>(fy, n);
      Jc.setZero();
      const int cols = lag ? i_lag + 1 : 2 * np;
      for (int j = 0; j < cols; ++j) {
        const double inc = 1.5e-8 * std::max(std::abs(yw(j)), 1e-3);
        const double keep = yw(j);
        yw(j) = keep + inc;
        rhs(yw.data(), fw.data());
        yw(j) = keep;
        Jc.col(j) = (fw - f0) / inc;
      }
      Jc.topRows(np).setZero();
      for (int i = 0; i < np; ++i) Jc(i, np + i) = 1.0;
      have_j = true;
      t_j = t;
    }
    return fresh || !jok;
  }
  // The Newton matrix I − γJ in the first-order form of the mechanics: the position rows of J are exactly
  // [0 I 0] (ṗ = v), so x_p = b_p + γx_v eliminates the positions and leaves the (velocity + extra) block
  // R = I − γJ_rr − γ²J_rp (columns: velocities), an LU of a quarter of the cost of the whole system's.
  int factor(double g) {
    gamma = g;
    const int nr = n - np;
    R = -g * Jc.bottomRightCorner(nr, nr);
    R.diagonal().array() += 1.0;
    R.leftCols(np) -= (g * g) * Jc.bottomLeftCorner(nr, np);
    lu.compute(R);
    const double piv = lu.matrixLU().diagonal().cwiseAbs().minCoeff();
    return (piv > 0.0 && std::isfinite(piv)) ? 0 : 1;  // 1: recoverable (CVODE retries with a smaller step)
  }
  void solve(const double* bp, double* xp) {
    const int nr = n - np;
    const Eigen::Map<const Eigen::VectorXd> b(bp, n);
    Eigen::Map<Eigen::VectorXd> xv(xp, n);
    r = b.tail(nr);
    r.noalias() += gamma * (Jc.bottomLeftCorner(nr, np) * b.head(np));
    xr = lu.solve(r);
    xv.head(np) = b.head(np) + gamma * xr.head(np);
    xv.tail(nr) = xr;
  }
  double gamma = 0.0;
  Eigen::MatrixXd R;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd r, xr;
};

int truth_rhs(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
  auto& sim = *static_cast<TruthSim*>(data);
  try {
    sim.rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (const SolverError&) {
    return 1;  // not positive definite at a trial state: recoverable
  } catch (...) {
    sim.failure = std::current_exception();
    return -1;
  }
  const Eigen::Map<const Eigen::VectorXd> xd(N_VGetArrayPointer(ydot), sim.n);
  return xd.allFinite() ? 0 : 1;
}

// CVODE's linear-system hook: the Jacobian (cached) and the factorisation of the reduced Newton matrix;
// the SUNMatrix A is not used (the linear solver below works on the cache).
int truth_linsys(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix, sunbooleantype jok, sunbooleantype* jcur,
                 sunrealtype gamma, void* data, N_Vector, N_Vector, N_Vector) {
  auto& sim = *static_cast<TruthSim*>(data);
  try {
    *jcur = sim.update_jacobian(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy), jok) ? SUNTRUE : SUNFALSE;
    return sim.factor(gamma);
  } catch (const SolverError&) {
    return 1;
  } catch (...) {
    sim.failure = std::current_exception();
    return -1;
  }
}

SUNLinearSolver_Type reduced_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
int reduced_setup(SUNLinearSolver, SUNMatrix) { return 0; }  // factored in truth_linsys
int reduced_solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  static_cast<TruthSim*>(S->content)->solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x));
  return 0;
}
int reduced_free(SUNLinearSolver S) {
  S->content = nullptr;  // the TruthSim is owned by record_truth
  SUNLinSolFreeEmpty(S);
  return 0;
}

void truth_error_handler(int, const char* module, const char* function, char* msg, void* data) {
  static_cast<TruthSim*>(data)->last_error = std::string(module) + " " + function + ": " + msg;
}

void check(int flag, const char* call, const TruthSim& sim, double t, void* mem = nullptr) {
  if (flag >= 0) return;
  if (sim.failure) std::rethrow_exception(sim.failure);
  if (mem) CVodeGetCurrentTime(mem, &t);
  std::string msg = std::string("truth plant: ") + call + " failed (" + CVodeGetReturnFlagName(flag) + ")";
  if (!sim.last_error.empty()) msg += ": " + sim.last_error;
  throw SolverError(msg, t);
}

// Entry j of a per-joint list, 0 when it has none.
double entry(const std::vector<double>& v, int j) { return j < static_cast<int>(v.size()) ? v[j] : 0.0; }

struct Channel {
  std::string name;
  SensorKind kind;
  const SensorSpec* sensor;
  int component;  // tip_position: 0 = x, 1 = y
  double gain = 1.0, bias = 0.0, noise = 0.0, step = 0.0;
};

// The drive of the scenario's joints and joint 1's effects (friction, compliance to a motor, lag) into `sim`, and
// the state's layout: (q, motor) positions, their rates, the lag, the dissipated energy and the input work.
void configure_drive(TruthSim& sim, const Scenario& s, const TruthModel& plant, const TruthEffects& fx, const TruthOptions& opt) {
  const int nq = plant.dofs(), nj = plant.joints();
  const bool drive_effects = fx.joint_compliance.stiffness > 0.0 || fx.backlash.gap > 0.0 || fx.actuator_lag.time_constant > 0.0 ||
                             fx.time_delay.delay > 0.0 || fx.dead_zone.width > 0.0;
  for (std::size_t j = 0; j < s.arm.joints.size() && static_cast<int>(j) < nj; ++j) {
    const MotorSpec& m = s.arm.joints[j].motor;
    if (!m.active()) continue;
    const std::string who = "joints[" + std::to_string(j) + "].motor: ";
    if (m.current_lag > 0.0 || m.inductance > 0.0)
      throw InputError(who + "the truth plant models a current drive without loop lag and a voltage drive without inductance");
    if (s.arm.joints[j].actuator.active() || (j == 0 && drive_effects))
      throw InputError(who + "the truth plant does not combine a DC motor with an actuator or a drive effect on that joint");
    sim.dc[j] = m;
  }
  sim.plant = &plant;
  sim.nq = nq;
  sim.nj = nj;
  for (int j = 0; j < nj; ++j) {
    sim.ti[j] = plant.theta_index(j);
    const JointFrictionSpec nominal =
        static_cast<int>(s.arm.joints.size()) <= j ? JointFrictionSpec{} : s.arm.joints[j].friction;
    JointFriction& f = sim.fr[j];
    f.b = nominal.viscous;
    f.Fn = nominal.coulomb;
    f.vn = nominal.coulomb_velocity > 0.0 ? nominal.coulomb_velocity : 1e-3;
  }
  sim.fr[0].b = sim.fr[0].b + fx.viscous_friction.coefficient;
  sim.fr[0].Fe = fx.coulomb_friction.torque;
  sim.fr[0].ve = fx.coulomb_friction.velocity > 0.0 ? fx.coulomb_friction.velocity : 0.01;
  sim.fr[0].dFs = fx.stiction.torque;
  sim.fr[0].vs = fx.stiction.velocity > 0.0 ? fx.stiction.velocity : 0.02;
  sim.motor = fx.joint_compliance.stiffness > 0.0 || fx.backlash.gap > 0.0;
  if (sim.motor) {
    const double Jh = plant.hub_inertia(), Jl = plant.link_inertia();
    if (fx.joint_compliance.stiffness > 0.0) {
      sim.k = fx.joint_compliance.stiffness;
      sim.Jm = fx.joint_compliance.motor_inertia > 0.0 ? fx.joint_compliance.motor_inertia : (Jh > 0.0 ? Jh : 1e-3 * Jl);
    } else {
      const double w1 = plant.first_clamped_frequency();
      sim.k = 100.0 * w1 * w1 * Jl;
      sim.Jm = Jh > 0.0 ? 0.1 * Jh : 1e-3 * Jl;
    }
    sim.gap = fx.backlash.gap;
    sim.eps = 1e-3 * sim.gap;
  }
  sim.lag = fx.actuator_lag.time_constant > 0.0;
  sim.Ta = fx.actuator_lag.time_constant;
  sim.np = nq + (sim.motor ? 1 : 0);
  int n = 2 * sim.np;
  if (sim.lag) sim.i_lag = n++;
  sim.i_wd = n++;
  sim.i_win = n++;
  sim.n = n;
  sim.qdd = Eigen::VectorXd::Zero(nq);
  sim.Jc = Eigen::MatrixXd::Zero(n, n);
  sim.yw = sim.fw = sim.f0 = Eigen::VectorXd::Zero(n);
  sim.refresh = opt.jacobian_refresh;
}

// The scenario's initial state on the truth's nodes: θ, θ̇ per joint; δ, δ̇ of the scenario's modes evaluated at
// the nodes (the modal bases map the initial state only); the motor with its hub.
Eigen::VectorXd initial_state(const Scenario& s, const TruthModel& plant, const TruthSim& sim) {
  const int nq = plant.dofs(), nj = plant.joints();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(sim.n);
  for (int j = 0; j < nj; ++j) {
    x0(sim.ti[j]) = entry(s.initial.theta, j);
    x0(sim.np + sim.ti[j]) = entry(s.initial.theta_dot, j);
  }
  auto nonzero = [](const std::vector<double>& v) {
    return std::any_of(v.begin(), v.end(), [](double d) { return d != 0.0; });
  };
  if (nonzero(s.initial.delta) || nonzero(s.initial.delta_dot)) {
    // modal coordinates of the scenario's bases → nodal values (the bases only map the initial state)
    for (const LinkSpec& link : s.arm.links) {
      const BasisKind kind = link.modes.basis;
      if (kind == BasisKind::PinnedPinned || kind == BasisKind::PinnedFree)
        throw InputError("truth plant: initial.delta of a pinned basis (chord frame) is not supported");
    }
    const auto modal = make_plant(s.arm);
    int m = 0;
    for (int i = 0; i < nj; ++i) m += modal->basis(i).size();
    auto nodal = [&](const std::vector<double>& d, int offset) {
      if (d.empty()) return;
      if (static_cast<int>(d.size()) != m)
        throw InputError("initial.delta: " + std::to_string(d.size()) + " values for " + std::to_string(m) + " modes");
      int first_mode = 0;
      for (int i = 0; i < nj; ++i) {
        const ModalBasis& basis = modal->basis(i);
        const int mi = basis.size();
        const Eigen::Map<const Eigen::VectorXd> dv(d.data() + first_mode, mi);
        for (std::size_t k = 1; k < plant.nodes(i).size(); ++k) {
          const double xi = plant.nodes(i)[k];
          const int node = static_cast<int>(k);
          x0(offset + plant.node_index(i, node)) = basis.shape(xi, 0).dot(dv);
          x0(offset + plant.node_index(i, node) + 1) = basis.shape(xi, 1).dot(dv);
        }
        first_mode += mi;
      }
    };
    nodal(s.initial.delta, 0);
    nodal(s.initial.delta_dot, sim.np);
  }
  if (sim.motor) {
    x0(nq) = x0(0);
    x0(sim.np + nq) = x0(sim.np);
  }
  return x0;
}

// One channel per sensor column, with the sensor effects' gain, bias, noise and quantisation.
std::vector<Channel> truth_channels(const Scenario& s, const TruthModel& plant, const TruthEffects& fx) {
  std::vector<Channel> channels;
  for (const SensorSpec& sen : s.sensors) {
    if ((sen.kind == SensorKind::Strain || sen.kind == SensorKind::PointAngle || sen.kind == SensorKind::Deflection) && !(sen.position >= 0.0 && sen.position <= plant.length(sen.link - 1)))
      throw InputError("sensor '" + sen.name + "': position " + format_number(sen.position) + " outside the link");
    const int comps = sen.kind == SensorKind::TipPosition ? 2 : 1;
    for (int c = 0; c < comps; ++c) {
      Channel ch{comps == 2 ? sen.name + (c ? "_y" : "_x") : sen.name, sen.kind, &sen, c};
      auto pick = [&](const std::map<std::string, double>& m, double fallback) {
        const auto it = m.find(ch.name);
        return it == m.end() ? fallback : it->second;
      };
      ch.gain = pick(fx.sensor_gain, 1.0);
      ch.bias = pick(fx.sensor_bias, 0.0);
      ch.noise = pick(fx.noise, fx.default_noise ? default_noise_std(sen.kind) : 0.0);
      ch.step = pick(fx.quantisation, sen.resolution);  // the scenario's resolution unless an effect quantises
      channels.push_back(ch);
    }
  }
  for (const auto* m : {&fx.sensor_gain, &fx.sensor_bias, &fx.noise, &fx.quantisation})
    for (const auto& kv : *m)
      if (std::none_of(channels.begin(), channels.end(), [&](const Channel& c) { return c.name == kv.first; }))
        throw InputError("truth plant: sensor effect on '" + kv.first + "', which is not a sensor channel (" +
                         join(sensor_columns(s.sensors)) + ")");
  return channels;
}

// A command, an output or the application of a command `delay` later at time t (-1: not this kind).
struct Event {
  double t;
  long cmd = -1, out = -1, apply = -1;
};

// Commands k/rc (k ≤ n_cmd), outputs j/ro (j ≤ n_out) and applications k/rc + delay, in time order, those within
// 1e-9 s merged into one event.
std::vector<Event> event_schedule(double T, double rc, double ro, double delay, long n_cmd, long n_out) {
  std::vector<Event> raw;
  for (long k = 0; k <= n_cmd; ++k) raw.push_back({k / rc, k, -1, -1});
  for (long j = 0; j <= n_out; ++j) raw.push_back({j / ro, -1, j, -1});
  for (long k = 0; k <= n_cmd && k / rc + delay <= T * (1.0 + 1e-12); ++k) raw.push_back({k / rc + delay, -1, -1, k});
  std::stable_sort(raw.begin(), raw.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  std::vector<Event> events;
  for (const Event& e : raw) {
    if (!events.empty() && e.t - events.back().t <= 1e-9) {
      Event& m = events.back();
      if (e.cmd >= 0) m.cmd = e.cmd;
      if (e.out >= 0) m.out = e.out;
      if (e.apply >= 0) m.apply = e.apply;
    } else {
      events.push_back(e);
    }
  }
  return events;
}

// CVODE's objects for a recording, in the order they are released.
struct TruthCvode {
  ContextPtr ctx;
  VectorPtr y, atol_v;
  CvodePtr mem;
  MatrixPtr A;
  LinSolPtr LS;
};

// BDF from x0 with the truth's tolerances (rates and flexible rates their own) and its reduced linear solver.
void start_cvode(TruthCvode& cv, TruthSim& sim, const Eigen::VectorXd& x0, const Scenario& s, const TruthOptions& opt) {
  const double rtol = opt.rtol, atol = opt.atol;
  const int n = sim.n, nq = sim.nq;
  const bool one = sim.nj == 1;
  SUNContext raw_ctx = nullptr;
  if (SUNContext_Create(nullptr, &raw_ctx) != 0) throw SolverError("SUNContext_Create failed", 0.0);
  cv.ctx.reset(raw_ctx);
  cv.y.reset(N_VNew_Serial(n, cv.ctx.get()));
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(cv.y.get()), n) = x0;
  cv.mem.reset(CVodeCreate(CV_BDF, cv.ctx.get()));
  if (!cv.mem) throw SolverError("CVodeCreate failed", 0.0);
  void* const mem = cv.mem.get();
  sim.cvode = mem;
  CVodeSetErrHandlerFn(mem, truth_error_handler, &sim);
  check(CVodeInit(mem, truth_rhs, 0.0, cv.y.get()), "CVodeInit", sim, 0.0);
  check(CVodeSetUserData(mem, &sim), "CVodeSetUserData", sim, 0.0);
  cv.atol_v.reset(N_VNew_Serial(n, cv.ctx.get()));
  {
    Eigen::Map<Eigen::VectorXd> av(N_VGetArrayPointer(cv.atol_v.get()), n);
    av.setConstant(atol);
    av.segment(sim.np, sim.np).setConstant(opt.atol_rate);
    if (!one)  // the rates of the nodes and of the elbow (every rate but joint 1's and the motor's)
      av.segment(sim.np + 1, nq - 1).setConstant(opt.atol_flexible_rate > 0.0 ? opt.atol_flexible_rate : 10.0 * opt.atol_rate);
  }
  check(CVodeSVtolerances(mem, rtol, cv.atol_v.get()), "CVodeSVtolerances", sim, 0.0);
  check(CVodeSetMaxNumSteps(mem, s.simulate.max_steps), "CVodeSetMaxNumSteps", sim, 0.0);
  if (s.simulate.max_step > 0.0) check(CVodeSetMaxStep(mem, s.simulate.max_step), "CVodeSetMaxStep", sim, 0.0);
  cv.A.reset(SUNDenseMatrix(n, n, cv.ctx.get()));  // required by CVLS for a direct solver, never filled
  const int nr = n - sim.np;
  sim.R = Eigen::MatrixXd::Zero(nr, nr);
  sim.lu.compute(Eigen::MatrixXd::Identity(nr, nr));  // sizes the workspace
  sim.r = sim.xr = Eigen::VectorXd::Zero(nr);
  cv.LS.reset(SUNLinSolNewEmpty(cv.ctx.get()));
  if (!cv.LS) throw SolverError("SUNLinSolNewEmpty failed", 0.0);
  cv.LS->content = &sim;
  cv.LS->ops->gettype = reduced_type;
  cv.LS->ops->setup = reduced_setup;
  cv.LS->ops->solve = reduced_solve;
  cv.LS->ops->free = reduced_free;
  check(CVodeSetLinearSolver(mem, cv.LS.get(), cv.A.get()), "CVodeSetLinearSolver", sim, 0.0);
  check(CVodeSetLinSysFn(mem, truth_linsys), "CVodeSetLinSysFn", sim, 0.0);
}

// The recording's tables with their columns named: t, the inputs, the sensors (the measured table); t, the
// noise-free states, commands and sensors, the energies (the truth table).
TruthRecording recording_tables(const Scenario& s, const std::vector<Channel>& channels, int nj, long n_out) {
  TruthRecording rec;
  const bool one = nj == 1;
  for (int j = 0; j < nj; ++j)
    rec.input_columns.push_back(static_cast<int>(s.input.columns.size()) > j ? s.input.columns[j]
                                                                              : "tau" + std::to_string(j + 1));
  rec.input_column = rec.input_columns[0];
  rec.table.names = {"t"};
  for (const std::string& c : rec.input_columns) rec.table.names.push_back(c);
  // the noise-free companions: one link keeps the names it always had, two links number them per joint/link
  auto numbered = [&](const std::string& base) {
    std::vector<std::string> v;
    if (one) v.push_back(base);
    else
      for (int j = 1; j <= nj; ++j) v.push_back(base + std::to_string(j));
    return v;
  };
  rec.truth.names = {"t"};
  for (const char* base : {"theta", "theta_motor", "dtheta", "tip_deflection", "tau_command", "tau_applied"}) {
    if (!one && std::string(base) == "theta_motor") {  // joint 1's motor (the drive's joint)
      rec.truth.names.push_back(base);
      continue;
    }
    for (const std::string& name : numbered(base)) rec.truth.names.push_back(name);
  }
  for (const Channel& c : channels) {
    if (c.name == "t" || std::find(rec.input_columns.begin(), rec.input_columns.end(), c.name) != rec.input_columns.end())
      throw InputError("sensor '" + c.name + "': its column name clashes with the recording's t/input column");
    rec.table.names.push_back(c.name);
    rec.truth.names.push_back(c.name);
  }
  for (const char* e : {"kinetic_energy", "potential_energy", "dissipated_energy", "input_work"}) rec.truth.names.push_back(e);
  rec.table.columns.assign(rec.table.names.size(), {});
  rec.truth.columns.assign(rec.truth.names.size(), {});
  for (auto* tab : {&rec.table, &rec.truth})
    for (auto& col : tab->columns) col.reserve(static_cast<std::size_t>(n_out) + 1);
  return rec;
}

// The recording of `s` (checked by record_truth) on `plant`: one or two joints, the drive on joint 1.
TruthRecording record_model(const Scenario& s, const TruthModel& plant, const TruthEffects& fx, const TruthOptions& opt,
                            double T, double ro) {
  const int nq = plant.dofs(), nj = plant.joints();

  // ---- the joints: friction, compliance, actuator (the effects on joint 1) -------------------------------
  TruthSim sim;
  configure_drive(sim, s, plant, fx, opt);
  const int n = sim.n;
  const double delay = fx.time_delay.delay, dz = fx.dead_zone.width;
  auto dead_zone = [&](JointValues u) {  // joint 1's drive
    if (dz > 0.0) u[0] = std::copysign(std::max(std::abs(u[0]) - dz, 0.0), u[0]);
    return u;
  };
  // the motor angle and rate of joint 1 under compliance, else θ_j and its rate
  auto joint_angle = [&](const Eigen::Ref<const Eigen::VectorXd>& xs, int j) {
    return (j == 0 && sim.motor) ? xs(nq) : xs(sim.ti[j]);
  };
  auto joint_rate = [&](const Eigen::Ref<const Eigen::VectorXd>& xs, int j) {
    return (j == 0 && sim.motor) ? xs(sim.np + nq) : xs(sim.np + sim.ti[j]);
  };

  // ---- initial state --------------------------------------------------------------------------------------
  const Eigen::VectorXd x0 = initial_state(s, plant, sim);

  // ---- sensors ----------------------------------------------------------------------------------------------
  const std::vector<Channel> channels = truth_channels(s, plant, fx);
  int encoder[kMaxJoints] = {-1, -1};  // each joint's first joint_angle channel
  for (int j = 0; j < nj; ++j)
    for (std::size_t c = 0; c < channels.size(); ++c)
      if (channels[c].kind == SensorKind::JointAngle && channels[c].sensor->joint == j + 1) {
        encoder[j] = static_cast<int>(c);
        break;
      }

  // ---- commands: open-loop input and/or joint PD --------------------------------------------------------
  InputSpec input_spec = s.input;
  read_input_file(input_spec);
  const InputSignal input(input_spec, nj);
  // The scenario's controller, sampled at its rate (a continuous law at the output rate), on the measured
  // encoders; its rate the encoders' backward difference unless TruthOptions::rate_from_encoder is off. It is
  // reset on the scenario's modal model (its gravity compensation is the controller's own model's).
  ControllerSpec ctrl = s.controller;
  const bool pd = ctrl.kind != ControllerKind::None;
  const double rc = pd && ctrl.rate > 0.0 ? ctrl.rate : ro;
  ctrl.rate = rc;
  ctrl.rate_from_encoder = opt.rate_from_encoder;
  const std::unique_ptr<Controller> controller = make_controller(ctrl);
  Measurement meas;
  std::vector<std::size_t> read_channel;
  std::unique_ptr<Plant> controller_model;
  if (controller) {
    std::vector<std::string> names;
    for (const Channel& c : channels) names.push_back(c.name);
    check_controller(*controller, names, false);
    for (const std::string& name : controller->reads().sensors)
      read_channel.push_back(static_cast<std::size_t>(
          std::find_if(channels.begin(), channels.end(), [&](const Channel& c) { return c.name == name; }) - channels.begin()));
    controller_model = make_plant(s.arm);
    controller->reset(*controller_model);
    size_measurement(*controller, *controller_model, meas);
  }
  Eigen::VectorXd u_ff(nj), tau_c(nj);

  // ---- events: commands k/rc, outputs j/ro, applications k/rc + delay ------------------------------------
  const long n_cmd = static_cast<long>(std::floor(T * rc * (1.0 + 1e-12)));
  const long n_out = static_cast<long>(std::floor(T * ro * (1.0 + 1e-12)));
  const std::vector<Event> events = event_schedule(T, rc, ro, delay, n_cmd, n_out);
  // Open loop the commands are known now: only the applications that change the torque restart CVODE.
  std::vector<JointValues> open_cmd;
  if (!pd) {
    open_cmd.resize(static_cast<std::size_t>(n_cmd) + 1);
    for (long k = 0; k <= n_cmd; ++k) {
      input.evaluate(k / rc, u_ff);
      open_cmd[k] = JointValues{};
      for (int j = 0; j < nj; ++j) open_cmd[k][j] = u_ff(j);
    }
  }
  std::vector<char> restart(events.size(), 0);
  {
    JointValues a{};
    for (std::size_t i = 0; i < events.size(); ++i) {
      if (events[i].apply < 0) continue;
      if (pd) {
        restart[i] = 1;
      } else {
        const JointValues v = dead_zone(open_cmd[events[i].apply]);
        restart[i] = v != a;
        a = v;
      }
    }
  }
  std::vector<double> next_stop(events.size() + 1, T);
  for (std::size_t i = events.size(); i-- > 0;) next_stop[i] = restart[i] ? events[i].t : next_stop[i + 1];

  // ---- CVODE ----------------------------------------------------------------------------------------------------
  TruthCvode cv;
  start_cvode(cv, sim, x0, s, opt);
  Eigen::Map<Eigen::VectorXd> x(N_VGetArrayPointer(cv.y.get()), n);
  void* const mem = cv.mem.get();
  N_Vector y = cv.y.get();

  // ---- output tables ---------------------------------------------------------------------------------------
  TruthRecording rec = recording_tables(s, channels, nj, n_out);

  Gaussian gauss(opt.seed);
  std::vector<double> clean(channels.size()), measured(channels.size());
  Eigen::VectorXd xdot(n);
  auto measure = [&]() {
    const auto q = x.head(nq), qd = x.segment(sim.np, nq);
    bool have_acc = false;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const Channel& ch = channels[c];
      double v = 0.0;
      switch (ch.kind) {
        case SensorKind::JointAngle: v = joint_angle(x, ch.sensor->joint - 1); break;
        case SensorKind::Strain:
          v = -ch.sensor->half_thickness * plant.curvature(ch.sensor->link - 1, ch.sensor->position, q);
          break;
        case SensorKind::TipAcceleration:
          if (!have_acc) {
            sim.rhs(x.data(), xdot.data());  // with the torque in force before this sample
            have_acc = true;
          }
          v = plant.tip_acceleration(ch.sensor->link - 1, q, qd, xdot.segment(sim.np, nq));
          break;
        case SensorKind::TipPosition: v = plant.tip_position(ch.sensor->link - 1, q)(ch.component); break;
        case SensorKind::PointAngle: {
          const Eigen::Vector2d p = plant.point_position(ch.sensor->link - 1, ch.sensor->position, q);
          v = std::atan2(p.y(), p.x());
          break;
        }
        case SensorKind::Deflection:
          v = strain_deflection(*ch.sensor, plant.length(ch.sensor->link - 1),
                                plant.curvature(ch.sensor->link - 1, ch.sensor->position, q));
          break;
      }
      clean[c] = v;
      double m = ch.gain * v + ch.bias;
      if (ch.noise > 0.0) m += ch.noise * gauss();
      if (ch.step > 0.0) m = ch.step * std::round(m / ch.step);
      measured[c] = m;
    }
  };

  std::deque<JointValues> pending;  // commands issued, not yet applied
  JointValues command{};
  double t = 0.0;
  long stats_steps = 0;
  auto accumulate = [&]() {
    long v = 0;
    CVodeGetNumSteps(mem, &v);
    stats_steps += v;
  };
  for (std::size_t i = 0; i < events.size(); ++i) {
    const Event& ev = events[i];
    if (ev.t > t) {
      const double stop = next_stop[i];
      check(CVodeSetStopTime(mem, std::max(stop, ev.t)), "CVodeSetStopTime", sim, t);
      sunrealtype tret = t;
      check(CVode(mem, ev.t, y, &tret, CV_NORMAL), "CVode", sim, tret, mem);
      t = ev.t;
    }
    if (ev.cmd >= 0 || ev.out >= 0) measure();
    if (ev.cmd >= 0) {
      if (pd) {
        input.evaluate(ev.t, u_ff);
        meas.t = ev.t;
        for (int j = 0; j < nj; ++j) {
          meas.joint_angle(j) = encoder[j] >= 0 ? measured[encoder[j]] : joint_angle(x, j);
          meas.joint_rate(j) = joint_rate(x, j);
        }
        for (std::size_t i = 0; i < read_channel.size(); ++i) meas.sensors(static_cast<Eigen::Index>(i)) = measured[read_channel[i]];
        controller->update(meas, tau_c);
        for (int j = 0; j < nj; ++j) command[j] = u_ff(j) + tau_c(j);
      } else {
        command = open_cmd[ev.cmd];
      }
      pending.push_back(command);
    }
    if (ev.apply >= 0) {
      const JointValues v = dead_zone(pending.front());
      pending.pop_front();
      if (v != sim.applied) {
        sim.applied = v;
        accumulate();
        check(CVodeReInit(mem, t, y), "CVodeReInit", sim, t);
        sim.ncfn_seen = 0;
        ++rec.restarts;
      }
    }
    if (ev.out >= 0) {
      std::size_t c = 0;
      rec.table.columns[c++].push_back(ev.t);
      for (int j = 0; j < nj; ++j) rec.table.columns[c++].push_back(command[j]);
      for (double m : measured) rec.table.columns[c++].push_back(m);
      c = 0;
      auto& tc = rec.truth.columns;
      tc[c++].push_back(ev.t);
      for (int j = 0; j < nj; ++j) tc[c++].push_back(x(sim.ti[j]));
      tc[c++].push_back(sim.motor ? x(nq) : x(0));
      for (int j = 0; j < nj; ++j) tc[c++].push_back(x(sim.np + sim.ti[j]));
      for (int i = 0; i < nj; ++i) tc[c++].push_back(x(plant.tip_index(i)));
      for (int j = 0; j < nj; ++j) tc[c++].push_back(command[j]);
      for (int j = 0; j < nj; ++j) tc[c++].push_back((j == 0 && sim.lag) ? x(sim.i_lag) : sim.applied[j]);
      for (double v : clean) tc[c++].push_back(v);
      const Eigen::VectorXd xs = x;
      tc[c++].push_back(sim.kinetic(xs));
      tc[c++].push_back(sim.potential(xs));
      tc[c++].push_back(x(sim.i_wd));
      tc[c++].push_back(x(sim.i_win));
    }
  }
  accumulate();
  rec.steps = stats_steps;
  rec.rhs_evaluations = sim.rhs_count;
  rec.jacobian_evaluations = sim.jac_count;
  return rec;
}

}  // namespace

// ---- recording ----------------------------------------------------------------------------------------------

TruthRecording record_truth(const Scenario& scenario_in, const TruthEffects& fx, const TruthOptions& opt) {
  // a trajectory section becomes the feedforward torque and the controller's reference (as flexsim)
  Scenario s = scenario_in;
  if (s.trajectory.kind != TrajectoryKind::None && s.input.kind == InputKind::None) apply_plan(plan_torque(s), s);
  const std::size_t links = s.arm.links.size();
  if (links != 1 && links != 2)
    throw InputError("truth plant: one or two links (the scenario has " + std::to_string(links) + " links)");
  const double T = opt.duration > 0.0 ? opt.duration : s.simulate.duration;
  const double ro = opt.output_rate > 0.0 ? opt.output_rate : s.simulate.output_rate;
  const double rtol = opt.rtol, atol = opt.atol;
  if (!(T > 0.0) || !(ro > 0.0) || !(rtol > 0.0) || !(atol > 0.0))
    throw InputError("truth plant: duration, output rate and tolerances must be > 0");
  for (const SensorSpec& sen : s.sensors) {
    const int idx = sen.kind == SensorKind::JointAngle ? sen.joint : sen.link;
    if (links == 1 && idx != 1)
      throw InputError("sensor '" + sen.name + "': joint/link " + std::to_string(idx) + " out of range (one link)");
    if (idx < 1 || idx > static_cast<int>(links))
      throw InputError("sensor '" + sen.name + "': joint/link " + std::to_string(idx) + " out of range (two links)");
  }
  s.arm = with_rotor_inertia(s.arm);  // a DC motor's rotor N² J_r turns with the hub, as in the modal models
  if (links == 1) {
    const TruthPlant plant(s.arm, fx, opt);
    return record_model(s, OneLinkModel(plant), fx, opt, T, ro);
  }
  const TwoLinkTruthPlant plant(s.arm, fx, opt);
  return record_model(s, TwoLinkModel(plant), fx, opt, T, ro);
}

}  // namespace flexlink
