#pragma once
/// \file report.hpp
/// The three files flexdiag writes (DESIGN.md "Diagnosis", step 4): report.json (machine-readable),
/// report.html (self-contained, inline SVG plots, opens offline) and fitted.yaml (the nominal scenario
/// with the found physics added, replaying the recording: `flexsim fitted.yaml` reproduces the fitted
/// curves). Each is written to a temporary name and renamed when complete.

#include <string>

#include "flexlink/ident/diagnosis.hpp"

namespace flexlink {

//! The verdict in one line with every fitted value and its 95 % interval, e.g. "missing: coulomb_friction
//! (torque 0.00379 N m, 95 % 0.00361 to 0.00397; held-out NRMSE 0.107 -> 0.0154)".
std::string verdict_line(const Diagnosis& d);
//! report.json text.
std::string report_json(const Diagnosis& d, const Scenario& nominal, const Recording& recording);
//! report.html text (inline SVG; no scripts, no external resources).
std::string report_html(const Diagnosis& d, const Scenario& nominal, const Recording& recording);
//! fitted.yaml text for a scenario file written into `out_dir` (the recording is referenced by its
//! absolute path). Needs `nominal.path` (the scenario loaded from a file).
std::string fitted_yaml(const Diagnosis& d, const Scenario& nominal, const Recording& recording);
//! Writes report.json, report.html and fitted.yaml into `out_dir` (created if missing).
void write_diagnosis(const std::string& out_dir, const Diagnosis& d, const Scenario& nominal, const Recording& recording);

}  // namespace flexlink
