#include "flexlink/io/tables.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexlink/dynamics/coordinate_partition.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/modes/make_basis.hpp"

namespace flexlink {

CsvTable frequency_table(const ArmSpec& arm) {
  CsvTable t;
  t.names = {"link", "mode", "omega_rad_s", "freq_hz"};
  t.columns.assign(4, {});
  for (int i = 0; i < static_cast<int>(arm.links.size()); ++i) {
    const auto basis = make_basis(arm.links[i], tip_load(arm, i));
    for (int j = 0; j < basis->size(); ++j) {
      t.columns[0].push_back(i + 1);
      t.columns[1].push_back(j + 1);
      t.columns[2].push_back(basis->omega(j));
      t.columns[3].push_back(basis->omega(j) / (2.0 * M_PI));
    }
  }
  return t;
}

CsvTable contact_frequency_table(const Scenario& s) {
  std::vector<Surface> on;
  std::vector<int> dependent;
  for (const ContactSurface& c : s.contact.surfaces)
    if (c.in_contact) on.push_back(c.surface), dependent.push_back(c.dependent - 1);
  if (on.empty()) throw InputError("--contact: the scenario has no contact surface with in_contact: true");
  const MultilinkPlant plant(s.arm);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.dofs());
  for (int j = 0; j < plant.joints() && j < static_cast<int>(s.initial.theta.size()); ++j) q(j) = s.initial.theta[j];
  const TipConstraint con(plant, on);
  if (std::find(dependent.begin(), dependent.end(), -1) != dependent.end()) dependent = CoordinatePartition::choose_dependent(con, q);
  const CoordinatePartition part(con, dependent);
  const Eigen::VectorXd wf = fast_frequencies(plant, q), wc = part.fast_frequencies(q);
  CsvTable t;
  t.names = {"mode", "free_rad_s", "contact_rad_s", "free_hz", "contact_hz"};
  t.columns.assign(5, {});
  for (Eigen::Index i = 0; i < wf.size(); ++i) {
    t.columns[0].push_back(static_cast<double>(i + 1));
    t.columns[1].push_back(wf(i));
    t.columns[2].push_back(wc(i));
    t.columns[3].push_back(wf(i) / (2.0 * M_PI));
    t.columns[4].push_back(wc(i) / (2.0 * M_PI));
  }
  return t;
}

CsvTable arm_frequency_table(const Plant& plant, const Eigen::VectorXd& q, bool clamped) {
  const int n = plant.joints();
  const bool gravity = plant.arm().gravity.norm() > 0.0;
  // With gravity: at the static deflection (6.86) for q's joint angles, with the gravity stiffness ∂g/∂q (6.99).
  const Eigen::VectorXd at = gravity ? static_equilibrium(plant, q.head(n)) : q;
  Eigen::VectorXd w2 = natural_frequencies_squared(plant, at, clamped);
  if (!clamped && !gravity) w2 = Eigen::VectorXd(w2.tail(w2.size() - n));  // the n rigid-body zeros left out
  CsvTable t;
  t.names = {"mode", "omega_rad_s", "freq_hz"};
  t.columns.assign(3, {});
  for (int i = 0; i < w2.size(); ++i) {
    // an unstable (falling) mode, ω² < 0, is printed with ω = −√|ω²| (its growth rate)
    const double w = w2(i) >= 0.0 ? std::sqrt(w2(i)) : -std::sqrt(-w2(i));
    t.columns[0].push_back(i + 1);
    t.columns[1].push_back(w);
    t.columns[2].push_back(w / (2.0 * M_PI));
  }
  return t;
}

CsvTable shape_table(const ModalBasis& basis, int points, int derivative) {
  if (points < 2) throw InputError("--shapes: N = " + std::to_string(points) + " should be >= 2");
  const int n = basis.size();
  CsvTable t;
  t.names.push_back("x");
  for (int j = 1; j <= n; ++j) t.names.push_back("phi" + std::to_string(j));
  t.columns.assign(n + 1, {});
  Eigen::MatrixXd phi(n, 4);
  for (int k = 0; k < points; ++k) {
    const double x = basis.length() * k / (points - 1);
    basis.evaluate(x, phi);
    t.columns[0].push_back(x);
    for (int j = 0; j < n; ++j) t.columns[j + 1].push_back(phi(j, derivative));
  }
  return t;
}

std::string transfer_csv(const std::vector<std::pair<std::string, TransferFunction>>& tfs) {
  std::ostringstream o;
  o.precision(17);
  o << "kind,re,im\n";
  for (const auto& [prefix, tf] : tfs) {
    // + 0.0 turns a negative zero into 0 (QZ returns −0 for real roots)
    for (const auto& p : tf.poles) o << prefix << "pole," << p.real() + 0.0 << "," << p.imag() + 0.0 << "\n";
    for (const auto& z : tf.zeros) o << prefix << "zero," << z.real() + 0.0 << "," << z.imag() + 0.0 << "\n";
    o << prefix << "gain," << tf.gain << ",0\n";
  }
  return o.str();
}

CsvTable bode_table(const ArmSpec& arm, const TransferOutput& output, double f0, double f1, int points) {
  if (arm.links.size() != 1) throw InputError("--bode: the distributed model is for one link");
  if (!(f0 > 0.0) || !(f1 > f0)) throw InputError("--bode: need 0 < --from < --to (Hz)");
  if (points < 2) throw InputError("--points should be >= 2");
  const LinkSpec& l = arm.links[0];
  if (!l.sections.empty() || !l.point_masses.empty() || !(l.linear_density > 0.0))
    throw InputError("--bode: the distributed model needs a uniform link with linear_density > 0");
  BeamParameters p;
  p.length = l.length;
  p.linear_density = l.linear_density;
  p.flexural_rigidity = l.flexural_rigidity;
  p.hub_inertia = l.hub.inertia;
  p.tip_mass = arm.payload.mass;
  p.tip_inertia = arm.payload.inertia;
  if (!(p.hub_inertia > 0.0)) throw InputError("--bode: the distributed model needs a hub inertia > 0");
  CsvTable t;
  t.names = {"freq_hz", "mag_db", "phase_deg"};
  t.columns.assign(3, {});
  for (int k = 0; k < points; ++k) {
    const double f = f0 * std::pow(f1 / f0, static_cast<double>(k) / (points - 1));
    const double g = distributed_response(p, output, 2.0 * M_PI * f);
    t.columns[0].push_back(f);
    t.columns[1].push_back(20.0 * std::log10(std::abs(g)));
    // Undamped: G(jω) is real; its sign gives −180° (as the rigid body's 1/(J s²)) or 0°.
    t.columns[2].push_back(g < 0.0 ? -180.0 : 0.0);
  }
  return t;
}

}  // namespace flexlink
