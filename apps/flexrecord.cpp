// flexrecord SCENARIO [--effect NAME:param=value,...]... [--seed N] [-o rec.csv]: a recording of the scenario
// made on the truth plant (truth/truth_plant.hpp), with concealed effects and sensor noise.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "app_main.hpp"
#include "flexlink/parse.hpp"
#include "flexlink/truth/truth_plant.hpp"
#include "flexlink/truth/truth_two_link.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/format.hpp"

static const char* kUsage =
    "usage: flexrecord SCENARIO.yaml [--effect NAME:param=value,...]... [--seed N] [--duration S] [--rate HZ]\n"
    "                  [--no-noise] [--true-rate] [--elements N] [--truth FILE] [--quiet] [-o REC.csv]\n"
    "Records the scenario on the truth plant: geometrically nonlinear Hermite-element links (one or two, 24\n"
    "elements each, independent of the modal models), the scenario's own friction, damping, payload and\n"
    "gravity, its input (sampled at the output rate, zero-order hold) or its joint PD acting on the measured\n"
    "encoder, and the effects given. Writes t, the input column(s) (input.column, else tau1[, tau2]: the\n"
    "command), one column per sensor. On two links the joint effects act on joint 1, time_delay on both.\n"
    "Effects (first parameter required; defaults in brackets):\n"
    "  coulomb_friction:torque=N_M[,velocity=0.01]    F_c tanh(rate/velocity) on the joint (motor) rate\n"
    "  viscous_friction:coefficient=N_M_S\n"
    "  stiction:torque=N_M[,velocity=0.02]            Stribeck (F_s - F_c) exp(-(rate/velocity)^2) tanh(rate/v_c)\n"
    "  structural_damping:ratio=ZETA1                 Kelvin-Voigt D = (2 zeta1/omega1) K\n"
    "  payload_mass:mass=KG[,inertia=0]               added to the scenario's payload\n"
    "  gravity:tilt=RAD                               plane tilted: gravity (0, -9.81 sin(tilt))\n"
    "  actuator_lag:time_constant=S                   first-order lag of the applied torque\n"
    "  time_delay:delay=S                             pure delay of the command\n"
    "  joint_compliance:stiffness=N_M_RAD[,motor_inertia=hub inertia]   encoder on the motor side\n"
    "  backlash:gap=RAD                               dead band (total width) in the joint spring\n"
    "  dead_zone:width=N_M                            applied = sign(u) max(|u| - width, 0)\n"
    "  stiffness_error:factor=F                       EI_true = F x EI\n"
    "  sensor_gain:sensor=NAME,gain=G   sensor_bias:sensor=NAME,bias=B   noise:sensor=NAME,std=S\n"
    "  quantisation:sensor=NAME,step=Q (or counts=COUNTS_PER_REV)\n"
    "Noise is on by default (joint_angle 2e-5 rad, strain 1e-6, tip_acceleration 0.02 m/s^2, tip_position\n"
    "2e-4 m; std::mt19937_64 seeded by --seed, default 1); --no-noise turns every default off.\n"
    "A joint PD acts on the measured encoder angle, its rate the backward difference of the measurements\n"
    "(--true-rate: the true joint/motor rate, as flexsim). --elements N (>= 20) changes the mesh.\n"
    "--duration and --rate override the scenario's simulate.duration and output_rate; --truth FILE also writes\n"
    "the noise-free companions (theta, theta_motor, tip_deflection, tau_applied, clean sensors, energies).\n"
    "The output file is -o, else NAME_recording.csv in the current folder; '-o -' writes to stdout.\n"
    "Exit codes: 0 success, 1 failure while running (reported with the simulated time), 2 bad input.\n";

namespace {
using flexlink::format_number;

double positive_number(const std::string& flag, const std::string& text) {
  const flexlink::ParsedReal r = flexlink::parse_real(text);
  if (r.status != flexlink::NumberStatus::Ok || !(r.value > 0.0))
    throw flexlink::InputError("option " + flag + ": '" + text + "' should be a number > 0");
  return r.value;
}

// "8" or "8, 1": one value per joint
std::string list(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_number(v[i], 4);
  return s;
}

// "coulomb_friction (torque 0.02 N m, velocity 0.01 rad/s); …" for the effects set
std::string describe(const flexlink::TruthEffects& fx) {
  std::string s;
  for (const auto& [name, text] : fx.set()) s += (s.empty() ? "" : "; ") + name + " (" + text + ")";
  return s.empty() ? "none" : s;
}

}  // namespace

int main(int argc, char** argv) {
  return flexlink::app::run(argc, argv, "flexrecord", kUsage, [](const std::vector<std::string>& args) {
    std::string scenario_path, out, truth_out;
    std::vector<std::string> effects;
    bool quiet = false, noise = true;
    flexlink::TruthOptions opt;
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "-o" || a == "--output") out = flexlink::app::option_value(args, i);
      else if (a == "--effect") effects.push_back(flexlink::app::option_value(args, i));
      else if (a == "--truth") truth_out = flexlink::app::option_value(args, i);
      else if (a == "--seed") {
        const std::string v = flexlink::app::option_value(args, i);
        if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || v.size() > 19)
          throw flexlink::InputError("option --seed: '" + v + "' should be a non-negative integer");
        opt.seed = std::stoull(v);
      } else if (a == "--duration") opt.duration = positive_number(a, flexlink::app::option_value(args, i));
      else if (a == "--rate") opt.output_rate = positive_number(a, flexlink::app::option_value(args, i));
      else if (a == "--elements") {
        const double e = positive_number(a, flexlink::app::option_value(args, i));
        if (e != std::floor(e) || e < 20 || e > 400)
          throw flexlink::InputError("option --elements: " + format_number(e, 4) + " should be an integer in [20, 400]");
        opt.elements = static_cast<int>(e);
      } else if (a == "--no-noise") noise = false;
      else if (a == "--true-rate") opt.rate_from_encoder = false;
      else if (a == "--quiet") quiet = true;
      else if (!a.empty() && a[0] == '-') throw flexlink::InputError("unknown option " + a + " (see --help)");
      else if (scenario_path.empty()) scenario_path = a;
      else throw flexlink::InputError("unexpected argument " + a + " (one scenario at a time)");
    }
    if (scenario_path.empty()) throw flexlink::InputError("no scenario given (see --help)");
    const flexlink::Scenario scenario = flexlink::load_scenario(scenario_path);
    flexlink::TruthEffects fx;
    for (const std::string& e : effects) flexlink::parse_truth_effect(e, scenario, fx);
    fx.default_noise = noise;
    if (out.empty()) out = scenario.name + "_recording.csv";

    const auto t0 = std::chrono::steady_clock::now();
    const flexlink::TruthRecording rec = flexlink::record_truth(scenario, fx, opt);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!truth_out.empty()) flexlink::write_csv(rec.truth, truth_out);
    flexlink::write_csv(rec.table, out);
    if (quiet) return 0;

    const bool two = scenario.arm.links.size() == 2;
    std::vector<double> w;
    int elements = 0;
    double cutoff = 0.0;
    if (two) {
      const flexlink::TwoLinkTruthPlant plant(scenario.arm, fx, opt);
      w = plant.free_frequencies(3);
      elements = plant.elements(0);
      cutoff = plant.high_mode_cutoff();
    } else {
      const flexlink::TruthPlant plant(scenario.arm, fx, opt);
      w = plant.free_frequencies(3);
      elements = plant.elements();
      cutoff = plant.high_mode_cutoff();
    }
    std::ostringstream o;
    o << "Recorded '" << scenario.name << "' on the truth plant: " << (two ? "two links of " : "") << elements
      << " Hermite elements" << (two ? " each" : "") << ", geometrically nonlinear (" << (two ? "free-joint" : "free-hub")
      << " modes";
    for (std::size_t j = 0; j < w.size(); ++j) o << (j ? ", " : " ") << format_number(w[j] / (2.0 * M_PI), 4);
    o << " Hz; modes above " << format_number(cutoff / (2.0 * M_PI), 4) << " Hz damped). Effects: " << describe(fx)
      << ". Noise: " << (noise ? "kind defaults" : "off") << (fx.noise.empty() ? "" : " (and as set)") << ", seed "
      << opt.seed << ". Input: ";
    const bool pd = scenario.controller.kind == flexlink::ControllerKind::JointPd;
    if (scenario.input.kind == flexlink::InputKind::None && scenario.trajectory.kind == flexlink::TrajectoryKind::None)
      o << "none";
    else if (scenario.trajectory.kind != flexlink::TrajectoryKind::None && scenario.input.kind == flexlink::InputKind::None)
      o << "the planned trajectory's torque";
    else
      o << "the scenario's open-loop torque";
    if (pd)
      o << "; joint PD on the measured encoder" << (opt.rate_from_encoder ? "" : " and the true rate") << " (kp "
        << list(scenario.controller.kp) << ", kd " << list(scenario.controller.kd) << ", "
        << (scenario.controller.rate > 0.0 ? "sampled at " + format_number(scenario.controller.rate, 4) + " Hz" : "sampled at the output rate")
        << ")";
    const double rate = opt.output_rate > 0.0 ? opt.output_rate : scenario.simulate.output_rate;
    o << ". CVODE BDF (rtol " << format_number(opt.rtol, 4) << "): " << rec.steps << " steps, " << rec.restarts << " restarts, "
      << rec.jacobian_evaluations << " Jacobians in " << format_number(seconds, 4) << " s. " << rec.table.rows() << " rows at "
      << format_number(rate, 4) << " Hz (";
    for (std::size_t c = 0; c < rec.table.names.size(); ++c) o << (c ? ", " : "") << rec.table.names[c];
    o << ") written to " << (out == "-" ? "stdout" : out) << (truth_out.empty() ? "" : ", the noise-free truth to " + truth_out)
      << ".";
    std::cerr << o.str() << "\n";
    return 0;
  });
}
