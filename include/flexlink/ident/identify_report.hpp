#pragma once
/// \file identify_report.hpp
/// What flexid writes and prints for an Identification (identify.hpp): identification.json (the orders tried, the
/// modes with their 95 % intervals, the real poles, where the residual is largest), response.csv (the measured and
/// fitted responses with the coherence) and a summary of a few lines. Each file is written to a temporary name and
/// renamed when complete.

#include <string>

#include "flexlink/ident/identify.hpp"
#include "flexlink/io/csv.hpp"

namespace flexlink {

//! identification.json text; `recording` and `input` name where the data came from.
std::string identification_json(const Identification& id, const std::string& recording, const std::string& input);
//! response.csv: f, then per output NAME_mag, NAME_phase, NAME_coherence, NAME_fit_mag, NAME_fit_phase (bins from 1).
CsvTable identification_response(const Identification& id);
//! "N modes chosen (...)" and one line per mode with its intervals, and the residual's peak.
std::string identification_summary(const Identification& id);
//! Writes identification.json and response.csv into `out_dir` (created if missing).
void write_identification(const std::string& out_dir, const Identification& id, const std::string& recording,
                          const std::string& input);

}  // namespace flexlink
