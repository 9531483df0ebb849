// flexdiag --scenario S.yaml --recording R.csv --out DIR: where do model and recording disagree, what
// physics is missing, and how much better the fit gets with it (DESIGN.md "Diagnosis").
#include <iostream>
#include <thread>

#include "app_main.hpp"
#include "flexdiag_args.hpp"
#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/ident/report.hpp"
#include "flexlink/io/scenario.hpp"

static const char* kUsage =
    "usage: flexdiag --scenario SCENARIO.yaml --recording REC.csv --out DIR\n"
    "                [--replay auto|open_loop|closed_loop|multiple_shooting] [--segment SECONDS]\n"
    "                [--threads N] [--input-column NAME[,NAME...]] [--quiet]\n"
    "Replays the nominal scenario under the recording's input, locates where the residuals concentrate\n"
    "(time windows, spectra), fits every physics extension of the vocabulary (coulomb_friction,\n"
    "viscous_friction, structural_damping, payload_mass, gravity, actuator_lag, time_delay,\n"
    "unmodelled_mode, joint_compliance, centrifugal_stiffening, stiffness_error, sensor_gain, sensor_bias,\n"
    "backlash, dead_zone, stiction) and keeps those that lower the held-out NRMSE by at least 20 % and\n"
    "pass the information criterion (delta BIC < -10); otherwise the verdict is \"nothing missing\".\n"
    "Writes DIR/report.json, DIR/report.html (self-contained) and DIR/fitted.yaml (the scenario with the\n"
    "found physics; `flexsim DIR/fitted.yaml` reproduces the fitted curves). One progress line per\n"
    "candidate on stderr. --input-column names the recording's applied input (open loop) or, in closed\n"
    "loop, the controller's logged command, one column per joint (default: the scenario's input column,\n"
    "or tau1, tau2, ... with a controller), e.g. --input-column i1_cmd,i2_cmd.\n"
    "Exit codes: 0 success, 1 failure while running, 2 bad input.\n";

int main(int argc, char** argv) {
  using namespace flexlink;
  return app::run(argc, argv, "flexdiag", kUsage, [](const std::vector<std::string>& args) {
    app::DiagArgs a = app::parse_flexdiag_args(args, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    const Scenario nominal = load_scenario(a.scenario);
    const Recording rec = load_recording(a.recording, nominal, a.input_columns);
    if (!a.quiet) {
      a.options.progress = [](const std::string& line) { std::cerr << "flexdiag: " << line << "\n"; };
      for (const std::string& n : rec.notes) std::cerr << "flexdiag: note: " << n << "\n";
    }
    const Diagnosis d = diagnose(nominal, rec, a.options);
    write_diagnosis(a.out, d, nominal, rec);
    if (!a.quiet) {
      std::cerr << "flexdiag: verdict: " << verdict_line(d) << "; replay " << to_string(d.replay) << "; " << d.run_time << " s; wrote " << a.out
                << "/report.json, report.html, fitted.yaml\n";
    }
    return 0;
  });
}
