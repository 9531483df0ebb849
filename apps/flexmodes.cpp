// flexmodes SCENARIO: frequencies, transfer functions, mode shapes and frequency responses of an arm.
#include <cmath>
#include <iostream>

#include "app_main.hpp"
#include "flexlink/parse.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/dynamics/transfer.hpp"
#include "flexlink/control/two_time_scale.hpp"
#include "flexlink/io/make_controller.hpp"
#include "flexlink/io/scenario.hpp"
#include "flexlink/io/tables.hpp"
#include "flexlink/modes/make_basis.hpp"

static const char* kUsage =
    "usage: flexmodes SCENARIO.yaml [--transfer hub|tip|point:X | --shapes N [--link I] [--derivative D]\n"
    "                 | --arm free|clamped | --bode hub|tip --from F0 --to F1 [--points N] | --fast-poles N\n"
    "                 | --contact]\n"
    "                 [-o OUT.csv]\n"
    "Without an option: CSV link,mode,omega_rad_s,freq_hz for every mode of every link's basis.\n"
    "--transfer OUT   poles, zeros and gain of the torque-to-OUT transfer function of a one-link arm\n"
    "                 (finite model of the scenario's basis) as kind,re,im rows; hub is the joint angle,\n"
    "                 tip the tip angle seen from the joint, point:X the angle of the point at X metres.\n"
    "                 A lumped-mass link adds massI_pole/zero/gain rows for theta_I/theta_m (motor angle\n"
    "                 as input, seed 002 (34)-(35)).\n"
    "--shapes N       x,phi1,phi2,... sampled at N points along link I (default 1); --derivative D (0-3).\n"
    "--arm free|clamped  mode,omega_rad_s,freq_hz of the whole arm at the scenario's initial configuration,\n"
    "                 joints free (rigid-body zeros left out) or clamped. Under gravity: at the static\n"
    "                 deflection for the initial joint angles, with the gravity stiffness dg/dq, and with\n"
    "                 free joints the pendulum modes listed too (omega < 0: unstable, its growth rate).\n"
    "--bode OUT       freq_hz,mag_db,phase_deg of the distributed (exact Euler-Bernoulli) torque-to-OUT\n"
    "                 response, OUT = hub or tip, at --points (default 400) log-spaced frequencies [Hz].\n"
    "--fast-poles N   theta1,...,re1,im1,... : the closed-loop poles of the fast subsystem (6.133) under the\n"
    "                 scenario's two_time_scale controller's fast gains, on an N-per-joint grid of joint angles.\n"
    "--contact        mode,free_rad_s,contact_rad_s,free_hz,contact_hz: the fast frequencies (Rocco-Book (14)) at\n"
    "                 the initial joint angles, free and with the tip on the surfaces marked in_contact.\n"
    "-o OUT.csv       write to a file (atomically) instead of stdout.\n"
    "Exit codes: 0 success, 1 failure while running, 2 bad input.\n";

namespace {
int integer_option(const std::string& name, const std::string& v) {
  const flexlink::ParsedInteger r = flexlink::parse_integer(v);
  if (r.status != flexlink::NumberStatus::Ok || r.value < -1000000000L || r.value > 1000000000L)
    throw flexlink::InputError("option " + name + ": '" + v + "' is not an integer");
  return static_cast<int>(r.value);
}
double number_option(const std::string& name, const std::string& v) {
  const flexlink::ParsedReal r = flexlink::parse_real(v);
  if (r.status != flexlink::NumberStatus::Ok) throw flexlink::InputError("option " + name + ": '" + v + "' is not a number");
  return r.value;
}
}  // namespace

int main(int argc, char** argv) {
  return flexlink::app::run(argc, argv, "flexmodes", kUsage, [](const std::vector<std::string>& args) {
    std::string scenario_path, transfer, bode, arm, out = "-";
    int shapes = 0, link = 1, derivative = 0, points = 400, fast = 0;
    bool contact = false;
    double f0 = NAN, f1 = NAN;
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--transfer") transfer = flexlink::app::option_value(args, i);
      else if (a == "--shapes") shapes = integer_option(a, flexlink::app::option_value(args, i));
      else if (a == "--link") link = integer_option(a, flexlink::app::option_value(args, i));
      else if (a == "--derivative") derivative = integer_option(a, flexlink::app::option_value(args, i));
      else if (a == "--bode") bode = flexlink::app::option_value(args, i);
      else if (a == "--arm") arm = flexlink::app::option_value(args, i);
      else if (a == "--from") f0 = number_option(a, flexlink::app::option_value(args, i));
      else if (a == "--to") f1 = number_option(a, flexlink::app::option_value(args, i));
      else if (a == "--points") points = integer_option(a, flexlink::app::option_value(args, i));
      else if (a == "--fast-poles") fast = integer_option(a, flexlink::app::option_value(args, i));
      else if (a == "--contact") contact = true;
      else if (a == "-o" || a == "--output") out = flexlink::app::option_value(args, i);
      else if (!a.empty() && a[0] == '-') throw flexlink::InputError("unknown option " + a + " (see --help)");
      else if (scenario_path.empty()) scenario_path = a;
      else throw flexlink::InputError("unexpected argument " + a);
    }
    if (scenario_path.empty()) throw flexlink::InputError("no scenario given (see --help)");
    if (!transfer.empty() + (shapes != 0) + !bode.empty() + !arm.empty() + (fast != 0) + contact > 1)
      throw flexlink::InputError("--transfer, --shapes, --bode, --arm, --fast-poles and --contact are exclusive: give one");
    if (bode.empty() && (!std::isnan(f0) || !std::isnan(f1))) throw flexlink::InputError("--from/--to go with --bode");
    const flexlink::Scenario s = flexlink::load_scenario(scenario_path);
    const int n_links = static_cast<int>(s.arm.links.size());

    if (contact) {
      flexlink::write_csv(flexlink::contact_frequency_table(s), out);
      return 0;
    }
    if (fast != 0) {
      if (fast < 1 || fast > 1000) throw flexlink::InputError("--fast-poles: N must be in [1, 1000]");
      if (s.controller.kind != flexlink::ControllerKind::TwoTimeScale)
        throw flexlink::InputError("--fast-poles needs a scenario whose controller is of type two_time_scale");
      const auto plant = flexlink::make_plant(s.arm);
      const auto c = flexlink::make_controller(s.controller, s.sensors, plant.get());
      c->reset(*plant);
      const auto& tts = dynamic_cast<const flexlink::TwoTimeScale&>(*c);
      flexlink::write_csv(flexlink::fast_pole_scan(*plant, tts.fast_gain(), fast), out);
      return 0;
    }
    if (!transfer.empty()) {
      const flexlink::OneLinkPlant plant(s.arm);  // InputError for more than one link
      const auto output = flexlink::parse_transfer_output(transfer, s.arm.links[0].length);
      std::vector<std::pair<std::string, flexlink::TransferFunction>> tfs;
      tfs.emplace_back("", flexlink::transfer_function(flexlink::torque_system(plant, output)));
      if (s.arm.links[0].modes.basis == flexlink::BasisKind::Lumped)
        for (std::size_t k = 0; k < s.arm.links[0].point_masses.size(); ++k)
          tfs.emplace_back("mass" + std::to_string(k + 1) + "_",
                           flexlink::motor_angle_transfer(plant, s.arm.links[0].point_masses[k].position));
      flexlink::write_file_atomically(out, flexlink::transfer_csv(tfs));
      return 0;
    }
    if (shapes != 0) {
      if (link < 1 || link > n_links) throw flexlink::InputError("--link " + std::to_string(link) + " out of range");
      if (derivative < 0 || derivative > 3) throw flexlink::InputError("--derivative must be 0, 1, 2 or 3");
      const auto basis = flexlink::make_basis(s.arm.links[link - 1], flexlink::tip_load(s.arm, link - 1));
      flexlink::write_csv(flexlink::shape_table(*basis, shapes, derivative), out);
      return 0;
    }
    if (!arm.empty()) {
      if (arm != "free" && arm != "clamped") throw flexlink::InputError("--arm: expected free or clamped, got '" + arm + "'");
      const auto plant = flexlink::make_plant(s.arm);
      Eigen::VectorXd q = Eigen::VectorXd::Zero(plant->dofs());
      for (int j = 0; j < plant->joints(); ++j) q(j) = s.initial.theta.empty() ? 0.0 : s.initial.theta[j];
      for (int k = 0; k < plant->dofs() - plant->joints(); ++k)
        q(plant->joints() + k) = s.initial.delta.empty() ? 0.0 : s.initial.delta[k];
      flexlink::write_csv(flexlink::arm_frequency_table(*plant, q, arm == "clamped"), out);
      return 0;
    }
    if (!bode.empty()) {
      if (bode != "hub" && bode != "tip") throw flexlink::InputError("--bode: expected hub or tip, got '" + bode + "'");
      if (std::isnan(f0) || std::isnan(f1)) throw flexlink::InputError("--bode needs --from F0 and --to F1 (Hz)");
      const auto output = flexlink::parse_transfer_output(bode, s.arm.links[0].length);
      flexlink::write_csv(flexlink::bode_table(s.arm, output, f0, f1, points), out);
      return 0;
    }
    flexlink::write_csv(flexlink::frequency_table(s.arm), out);
    return 0;
  });
}
