// Plants (forward dynamics, H, g, K, energies, kinematics), modes and frequencies, transfer functions,
// linearize() and the trajectory planners.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/complex.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/planner.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/tables.hpp"
#include "flexlink/modes/make_basis.hpp"

namespace flexlink::python {
namespace {

using Vec = Eigen::VectorXd;

void check_size(const char* what, const Vec& v, int n) {
  if (v.size() != n)
    throw InputError(std::string(what) + ": expected " + std::to_string(n) + " values, got " + std::to_string(v.size()));
}

// Python owns a plant it asked for; a controller's reset() gets the simulator's (valid during that run only).
Vec forward_dynamics(const Plant& p, const Vec& q, const Vec& qd, const Vec& u) {
  check_size("q", q, p.dofs());
  check_size("qd", qd, p.dofs());
  check_size("u", u, p.joints());
  Vec qdd(p.dofs());
  p.forward_dynamics(q, qd, u, qdd);
  return qdd;
}

nb::object complex_array(const std::vector<std::complex<double>>& v) {
  std::complex<double>* data = nullptr;
  nb::object a = owned_array(v.size(), data);
  std::copy(v.begin(), v.end(), data);
  return a;
}

}  // namespace

void bind_model(nb::module_& m) {
  using namespace nb::literals;

  nb::class_<Plant>(m, "Plant", "An arm's dynamic model, q = (θ_1…θ_n, δ_11…δ_nm) as in (6.75)")
      .def_prop_ro("joints", &Plant::joints)
      .def_prop_ro("dofs", &Plant::dofs)
      .def("forward_dynamics", &forward_dynamics, "q"_a, "qd"_a, "u"_a, "q̈ = H⁻¹(Bᵀu − c − g − Kδ − Dδ̇ − friction) (6.77)")
      .def("inertia_matrix", [](const Plant& p, const Vec& q) {
        check_size("q", q, p.dofs());
        Eigen::MatrixXd H(p.dofs(), p.dofs());
        p.inertia_matrix(q, H);
        return H;
      }, "q"_a, "H(q) (6.75)")
      .def("gravity_vector", [](const Plant& p, const Vec& q) {
        check_size("q", q, p.dofs());
        Vec g(p.dofs());
        p.gravity_vector(q, g);
        return g;
      }, "q"_a, "g(q) (6.70)-(6.72)")
      .def_prop_ro("stiffness_matrix", [](const Plant& p) { return Eigen::MatrixXd(p.stiffness_matrix()); }, "K (6.76)")
      .def("kinetic_energy", [](const Plant& p, const Vec& q, const Vec& qd) {
        check_size("q", q, p.dofs());
        check_size("qd", qd, p.dofs());
        return p.kinetic_energy(q, qd);
      }, "q"_a, "qd"_a)
      .def("potential_energy", [](const Plant& p, const Vec& q) {
        check_size("q", q, p.dofs());
        return p.potential_energy(q);
      }, "q"_a)
      .def("joint_angle", [](const Plant& p, int joint, const Vec& q) {
        check_size("q", q, p.dofs());
        if (joint < 1 || joint > p.joints()) throw InputError("joint " + std::to_string(joint) + " out of range 1.." + std::to_string(p.joints()));
        return p.joint_angle(joint - 1, q);
      }, "joint"_a, "q"_a, "what joint's encoder reads (1-based) [rad]")
      .def("curvature", [](const Plant& p, int link, double x, const Vec& q) {
        check_size("q", q, p.dofs());
        if (link < 1 || link > p.joints()) throw InputError("link " + std::to_string(link) + " out of range 1.." + std::to_string(p.joints()));
        return p.curvature(link - 1, x, q);
      }, "link"_a, "x"_a, "q"_a, "w''(x) of link (1-based) [1/m]")
      .def("point_position", [](const Plant& p, int link, double x, const Vec& q) {
        check_size("q", q, p.dofs());
        if (link < 1 || link > p.joints()) throw InputError("link " + std::to_string(link) + " out of range 1.." + std::to_string(p.joints()));
        return Vec(p.point_position(link - 1, x, q));
      }, "link"_a, "x"_a, "q"_a, "absolute position of the point at x [m] along link (1-based) (6.56)");

  m.def("plant", [](const Scenario& s) { return scenario_plant(s); }, "scenario"_a,
        "the plant a run of the scenario uses (the one-link or the multilink model)");

  nb::class_<Linearization>(m, "Linearization", "ẋ = A x + B Δu about an equilibrium, x = (Δq, Δq̇) (6.99)-(6.102)")
      .def_ro("q_d", &Linearization::q_d)
      .def_ro("u_d", &Linearization::u_d)
      .def_ro("H", &Linearization::H)
      .def_ro("K", &Linearization::K)
      .def_ro("D", &Linearization::D)
      .def_ro("Bt", &Linearization::Bt)
      .def_ro("A", &Linearization::A)
      .def_ro("B", &Linearization::B)
      .def_ro("A_momentum", &Linearization::A_momentum)
      .def_ro("B_momentum", &Linearization::B_momentum);
  m.def("linearize", [](const Plant& p, const Vec& q_d, double tolerance) {
    check_size("q_d", q_d, p.dofs());
    return linearize(p, q_d, tolerance);
  }, "plant"_a, "q_d"_a, "tolerance"_a = 1e-8);
  m.def("static_equilibrium", [](const Plant& p, const Vec& theta) {
    check_size("theta", theta, p.joints());
    return static_equilibrium(p, theta);
  }, "plant"_a, "theta"_a, "q with these joint angles where K δ + g_δ = 0");

  m.def("frequencies", [](const Scenario& s) { return table_dict(frequency_table(s.arm)); }, "scenario"_a,
        "link, mode, omega_rad_s, freq_hz of every mode of every link's basis (flexmodes)");
  m.def("arm_frequencies", [](const Scenario& s, bool clamped) {
    const auto plant = make_plant(s.arm);
    Vec q = Vec::Zero(plant->dofs());
    for (int j = 0; j < plant->joints() && !s.initial.theta.empty(); ++j) q(j) = s.initial.theta[j];
    for (int k = 0; k < plant->dofs() - plant->joints() && !s.initial.delta.empty(); ++k) q(plant->joints() + k) = s.initial.delta[k];
    return table_dict(arm_frequency_table(*plant, q, clamped));
  }, "scenario"_a, "clamped"_a = false, "the whole arm's modes at the initial configuration (flexmodes --arm)");
  m.def("mode_shapes", [](const Scenario& s, int points, int link, int derivative) {
    if (link < 1 || link > static_cast<int>(s.arm.links.size())) throw InputError("link " + std::to_string(link) + " out of range");
    if (derivative < 0 || derivative > 3) throw InputError("derivative must be 0, 1, 2 or 3");
    if (points < 2) throw InputError("points must be at least 2");
    const auto basis = make_basis(s.arm.links[link - 1], tip_load(s.arm, link - 1));
    return table_dict(shape_table(*basis, points, derivative));
  }, "scenario"_a, "points"_a = 101, "link"_a = 1, "derivative"_a = 0, "x, phi1, phi2, … (flexmodes --shapes)");

  nb::class_<TransferFunction>(m, "TransferFunction", "poles, zeros and gain of a torque-to-output transfer function")
      .def_prop_ro("poles", [](const TransferFunction& tf) { return complex_array(tf.poles); })
      .def_prop_ro("zeros", [](const TransferFunction& tf) { return complex_array(tf.zeros); })
      .def_ro("gain", &TransferFunction::gain)
      .def("__call__", [](const TransferFunction& tf, std::complex<double> s) { return tf(s); }, "s"_a);
  m.def("transfer_function", [](const Scenario& s, const std::string& output) {
    const OneLinkPlant plant(s.arm);
    return transfer_function(torque_system(plant, parse_transfer_output(output, s.arm.links[0].length)));
  }, "scenario"_a, "output"_a = "tip", "one link: output 'hub', 'tip' or 'point:X' (flexmodes --transfer)");
  m.def("bode", [](const Scenario& s, const std::string& output, double f_from, double f_to, int points) {
    return table_dict(bode_table(s.arm, parse_transfer_output(output, s.arm.links[0].length), f_from, f_to, points));
  }, "scenario"_a, "output"_a, "f_from"_a, "f_to"_a, "points"_a = 400,
        "freq_hz, mag_db, phase_deg of the distributed (Euler-Bernoulli) response (flexmodes --bode)");

  m.def("plan", [](const Scenario& s) {
    if (s.trajectory.kind == TrajectoryKind::None) throw InputError((s.path.empty() ? s.name : s.path) + ": no trajectory section to plan");
    std::shared_ptr<const TorquePlan> p;
    PlanReport report;
    CsvTable table;
    {
      nb::gil_scoped_release unlocked;
      p = plan_torque(s);
      report = report_plan(*p, s);
      table = plan_table(*p, s.simulate.output_rate);
    }
    nb::dict d = table_dict(table);
    nb::dict r;
    r["duration"] = report.duration;
    r["peak_torque"] = report.peak_torque;
    r["rigid_minimum"] = report.rigid_minimum;
    r["peak_deflection"] = report.peak_deflection;
    r["residual"] = report.residual;
    r["large_motion_peak"] = report.large_motion_peak;
    r["large_motion_residual"] = report.large_motion_residual;
    r["summary"] = report.summary;
    return nb::make_tuple(d, r);
  }, "scenario"_a, "plans the trajectory section: (table as flextraj writes it, report dict)");
}

}  // namespace flexlink::python
