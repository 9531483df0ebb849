#include "flexlink/sim/nominal.hpp"

#include <Eigen/LU>
#include <cmath>

#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "flexlink/sim/simulate.hpp"

namespace flexlink {

std::shared_ptr<const InversionNominal> inversion_nominal(const Plant& plant, const JointReference& reference, double duration,
                                                          double rate, const SimulationOptions& options) {
  if (!(duration > 0.0) || !(rate > 0.0) || !std::isfinite(duration) || !std::isfinite(rate))
    throw InputError("inversion_nominal: duration and rate must be > 0, got " + std::to_string(duration) + " s, " +
                     std::to_string(rate) + " Hz");
  const int n = plant.joints(), nq = plant.dofs();
  Eigen::VectorXd th(n), thd(n), thdd(n);
  reference(0.0, th, thd, thdd);
  SimulationSetup setup;
  setup.options = options;
  setup.options.duration = duration;
  setup.options.output_rate = 2.0 * rate;  // the samples t_k and the middles t_k + T/2 of their hold intervals
  const Eigen::VectorXd q0 = static_equilibrium(plant, th);
  setup.initial.theta.assign(th.data(), th.data() + n);
  setup.initial.theta_dot.assign(thd.data(), thd.data() + n);
  setup.initial.delta.assign(q0.data() + n, q0.data() + nq);
  InversionGains g;
  g.kp = {100.0};  // only restoring: the start is on the reference, so θ − θ_d stays at the integrator's error
  g.kd = {20.0};
  g.reference = reference;
  Inversion law(g);
  const SimulationResult r = simulate(plant, setup, &law);

  auto nom = std::make_shared<InversionNominal>();
  nom->rate = rate;
  const Eigen::MatrixXd q_all = r.q(), qd_all = r.qd(), u_all = r.u();
  const Eigen::Index rows = (q_all.rows() + 1) / 2;  // the even rows: t_k = k/rate
  nom->q.resize(rows, nq);
  nom->u.resize(rows, n);
  nom->theta.resize(rows, n);
  nom->theta_rate.resize(rows, n);
  const Eigen::MatrixXd& C = law.output_matrix();
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(n), unit = zero, a0(nq), a1(nq);
  Eigen::MatrixXd G(nq, n);
  const auto ws = plant.make_workspace();
  for (Eigen::Index k = 0; k < rows; ++k) {
    const Eigen::VectorXd q = q_all.row(2 * k).transpose(), v = qd_all.row(2 * k).transpose();
    nom->q.row(k) = q.transpose();
    // u_d held over [t_k, t_k + T): the nominal torque at the interval's middle, its mean to O(T²)
    nom->u.row(k) = u_all.row(std::min<Eigen::Index>(2 * k + 1, u_all.rows() - 1));
    nom->theta.row(k) = (C * q).transpose();
    nom->theta_rate.row(k) = (C * v).transpose();
    plant.forward_dynamics(*ws, q, v, zero, a0);
    for (int j = 0; j < n; ++j) {
      unit.setZero();
      unit(j) = 1.0;
      plant.forward_dynamics(*ws, q, v, unit, a1);
      G.col(j) = a1 - a0;
    }
    nom->S.push_back((C * G).inverse());
  }
  return nom;
}

}  // namespace flexlink
