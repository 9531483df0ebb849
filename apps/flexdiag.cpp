// flexdiag --scenario S.yaml --recording R.csv --out DIR: where do model and recording disagree, what
// physics is missing, and how much better the fit gets with it (DESIGN.md "Diagnosis").
#include <iostream>
#include <thread>

#include "app_main.hpp"
#include "flexlink/parse.hpp"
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
    std::string scenario, recording, out, input_column;
    DiagnosisOptions opt;
    opt.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    bool quiet = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--scenario") scenario = app::option_value(args, i);
      else if (a == "--recording") recording = app::option_value(args, i);
      else if (a == "--out" || a == "-o") out = app::option_value(args, i);
      else if (a == "--input-column") input_column = app::option_value(args, i);
      else if (a == "--segment") opt.segment_duration = real_option(a, app::option_value(args, i), 0.05);
      else if (a == "--threads") opt.threads = static_cast<int>(std::min(integer_option(a, app::option_value(args, i), 1), 1024L));
      else if (a == "--quiet") quiet = true;
      else if (a == "--replay") {
        const std::string v = app::option_value(args, i);
        if (v == "auto") opt.replay = ReplayMode::Auto;
        else if (v == "open_loop") opt.replay = ReplayMode::OpenLoop;
        else if (v == "closed_loop") opt.replay = ReplayMode::ClosedLoop;
        else if (v == "multiple_shooting") opt.replay = ReplayMode::MultipleShooting;
        else throw InputError("option --replay: '" + v + "' is not one of auto, open_loop, closed_loop, multiple_shooting");
      } else {
        throw InputError("unknown option " + a + " (see --help)");
      }
    }
    if (scenario.empty() || recording.empty() || out.empty())
      throw InputError("--scenario, --recording and --out are all required (see --help)");
    const Scenario nominal = load_scenario(scenario);
    const std::vector<std::string> columns = input_column.empty() ? std::vector<std::string>{} : app::comma_list(input_column, "--input-column");
    const Recording rec = load_recording(recording, nominal, columns);
    if (!quiet) {
      opt.progress = [](const std::string& line) { std::cerr << "flexdiag: " << line << "\n"; };
      for (const std::string& n : rec.notes) std::cerr << "flexdiag: note: " << n << "\n";
    }
    const Diagnosis d = diagnose(nominal, rec, opt);
    write_diagnosis(out, d, nominal, rec);
    if (!quiet) {
      std::cerr << "flexdiag: verdict: " << verdict_line(d) << "; replay " << to_string(d.replay) << "; " << d.run_time << " s; wrote " << out
                << "/report.json, report.html, fitted.yaml\n";
    }
    return 0;
  });
}
