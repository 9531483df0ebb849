#include "flexlink/ident/identify_report.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flexlink/error.hpp"
#include "flexlink/format.hpp"
#include "ident/detail/json.hpp"

namespace fs = std::filesystem;

namespace flexlink {

std::string identification_json(const Identification& id, const std::string& recording, const std::string& input) {
  using detail::json_quoted;
  std::ostringstream js;
  js << "{\"recording\": " << json_quoted(recording) << ", \"input\": " << json_quoted(input)
     << ", \"sample_period\": " << json_number(id.model.sample_period) << ", \"modes_chosen\": " << id.modes.size() << ",\n \"orders\": [";
  for (std::size_t i = 0; i < id.orders.size(); ++i) {
    const OrderCandidate& o = id.orders[i];
    js << (i ? ", " : "") << "{\"modes\": " << o.modes << ", \"pairs\": " << o.pairs << ", \"train\": " << json_number(o.train)
       << ", \"heldout\": " << json_number(o.heldout) << ", \"delta_bic\": " << json_number(o.delta_bic) << ", \"kept\": " << (o.kept ? "true" : "false") << "}";
  }
  js << "],\n \"modes\": [";
  for (std::size_t i = 0; i < id.modes.size(); ++i) {
    const IdentifiedMode& m = id.modes[i];
    js << (i ? ",\n  " : "\n  ") << "{\"frequency_hz\": " << json_number(m.frequency) << ", \"frequency_interval95\": [" << json_number(m.frequency_low)
       << ", " << json_number(m.frequency_high) << "], \"damping_ratio\": " << json_number(m.damping) << ", \"damping_interval95\": ["
       << json_number(m.damping_low) << ", " << json_number(m.damping_high) << "], \"static_gain\": {";
    for (std::size_t j = 0; j < id.outputs.size() && j < m.gain.size(); ++j)
      js << (j ? ", " : "") << json_quoted(id.outputs[j]) << ": " << json_number(m.gain[j]);
    js << "}}";
  }
  js << "],\n \"real_poles_per_s\": [";
  for (std::size_t i = 0; i < id.real_poles.size(); ++i) js << (i ? ", " : "") << json_number(id.real_poles[i]);
  js << "], \"residual_peak_hz\": " << json_number(id.residual_peak_hz) << ", \"residual_peak_share\": " << json_number(id.residual_peak_share) << "}\n";
  return js.str();
}

CsvTable identification_response(const Identification& id) {
  CsvTable t;
  t.names = {"f"};
  for (const std::string& n : id.outputs)
    for (const char* c : {"_mag", "_phase", "_coherence", "_fit_mag", "_fit_phase"}) t.names.push_back(n + c);
  t.columns.resize(t.names.size());
  for (std::size_t k = 1; k < id.response.f.size(); ++k) {
    t.columns[0].push_back(id.response.f[k]);
    for (std::size_t j = 0; j < id.outputs.size(); ++j) {
      const auto g = id.response.G[j][k], m = id.model(j, id.response.f[k]);
      const double row[5] = {std::abs(g), std::arg(g), id.response.coherence[j][k], std::abs(m), std::arg(m)};
      for (std::size_t c = 0; c < 5; ++c) t.columns[1 + 5 * j + c].push_back(row[c]);
    }
  }
  return t;
}

std::string identification_summary(const Identification& id) {
  std::ostringstream o;
  o << id.modes.size() << " mode" << (id.modes.size() == 1 ? "" : "s") << " chosen (held-out error";
  for (const OrderCandidate& c : id.orders)
    o << " N=" << c.modes << (c.pairs != c.modes ? " (" + std::to_string(c.pairs) + " pairs)" : "") << ": " << json_number(c.heldout)
      << (c.kept ? " kept" : "");
  o << "; 1 = the error of the estimate itself)\n";
  for (std::size_t i = 0; i < id.modes.size(); ++i) {
    const IdentifiedMode& m = id.modes[i];
    const bool iv = std::isfinite(m.frequency_low);
    o << "  mode " << i + 1 << ": " << json_number(m.frequency) << " Hz"
      << (iv ? " (95 % " + json_number(m.frequency_low) + " to " + json_number(m.frequency_high) + ")" : "") << ", damping ratio " << json_number(m.damping)
      << (iv ? " (95 % " + json_number(m.damping_low) + " to " + json_number(m.damping_high) + ")" : " (no interval: not found in all four quarters of the recording)")
      << "\n";
  }
  o << "  residual: largest at " << json_number(id.residual_peak_hz) << " Hz (" << json_number(100.0 * id.residual_peak_share)
    << " % of the remaining weighted error)\n";
  return o.str();
}

void write_identification(const std::string& out_dir, const Identification& id, const std::string& recording,
                          const std::string& input) {
  const std::string json = identification_json(id, recording, input);
  const CsvTable response = identification_response(id);
  fs::create_directories(out_dir);
  const fs::path p = fs::path(out_dir) / "identification.json", tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << json;
    if (!f) throw Error("cannot write " + tmp.string());
  }
  fs::rename(tmp, p);
  write_csv(response, (fs::path(out_dir) / "response.csv").string());
}

}  // namespace flexlink
