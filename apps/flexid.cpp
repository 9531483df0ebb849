// flexid: identification without a physical model (issue #14 item 4) — the modes from a recording alone.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app_main.hpp"
#include "flexlink/ident/identify.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/parse.hpp"

namespace {

const char* kUsage =
    "usage: flexid --recording REC.csv --input COLUMN --output COLUMN[,COLUMN...] --out DIR\n"
    "              [--max-modes N] [--real-poles N] [--no-direct] [--segment SAMPLES] [--band F_MIN,F_MAX]\n"
    "Identifies a truncated N-mode model from the recording alone: the frequency responses of the outputs to\n"
    "the input (Welch H1, Hann segments, 50 % overlap), a common-pole rational model fitted to them by vector\n"
    "fitting, N chosen among 1..max-modes (default 6) by the held-out/BIC rule of flexdiag (an extra mode is kept\n"
    "when it lowers the held-out error, every third frequency bin, by 20 % and delta BIC < -10). --real-poles\n"
    "(default 2) are the non-oscillating poles (a hub's integrator, a motor's pole); --no-direct drops the\n"
    "feedthrough term. Prints the modes with 95 % intervals (from refits on the recording's four quarters);\n"
    "writes DIR/identification.json and DIR/response.csv (measured and fitted responses, coherence).\n"
    "Exit codes: 0 success, 1 failure while running, 2 bad input.\n";

std::vector<std::string> split(const std::string& s, const std::string& option) {
  std::vector<std::string> out;
  for (std::size_t a = 0; a <= s.size();) {
    const std::size_t b = std::min(s.find(',', a), s.size());
    if (b == a) throw flexlink::InputError("option " + option + ": empty item in '" + s + "'");
    out.push_back(s.substr(a, b - a));
    a = b + 1;
  }
  return out;
}

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream o;
  o.precision(6);
  o << x;
  return o.str();
}

void write_atomically(const std::filesystem::path& p, const std::string& text) {
  const std::filesystem::path tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) throw flexlink::Error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, p);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flexlink;
  return app::run(argc, argv, "flexid", kUsage, [](const std::vector<std::string>& args) {
    std::string recording, input, output, out;
    IdentifyOptions opt;
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--recording") recording = app::option_value(args, i);
      else if (a == "--input") input = app::option_value(args, i);
      else if (a == "--output") output = app::option_value(args, i);
      else if (a == "--out" || a == "-o") out = app::option_value(args, i);
      else if (a == "--max-modes") opt.max_modes = static_cast<int>(std::min(integer_option(a, app::option_value(args, i), 1), 20L));
      else if (a == "--real-poles") opt.real_poles = static_cast<int>(std::min(integer_option(a, app::option_value(args, i), 0), 6L));
      else if (a == "--segment") opt.segment = static_cast<int>(std::min(integer_option(a, app::option_value(args, i), 16), 1L << 24));
      else if (a == "--no-direct") opt.direct_term = false;
      else if (a == "--band") {
        const auto b = split(app::option_value(args, i), a);
        if (b.size() != 2) throw InputError("option --band: expected F_MIN,F_MAX");
        opt.f_min = real_option(a, b[0], 0.0);
        opt.f_max = real_option(a, b[1], 0.0);
        if (!(opt.f_max > opt.f_min)) throw InputError("option --band: F_MAX must exceed F_MIN");
      } else {
        throw InputError("unknown option " + a + " (see --help)");
      }
    }
    if (recording.empty() || input.empty() || output.empty() || out.empty())
      throw InputError("--recording, --input, --output and --out are all required (see --help)");
    CsvReadOptions ro;
    ro.allow_missing = true;
    const CsvTable table = read_csv(recording, ro);
    auto column = [&](const std::string& name) -> const std::vector<double>& {
      const int c = table.find(name);
      if (c < 0) throw InputError(recording + ": no column '" + name + "'");
      return table.columns[static_cast<std::size_t>(c)];
    };
    const std::vector<double>& t = column("t");
    if (t.size() < 2) throw InputError(recording + ": fewer than 2 rows");
    const double Ts = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
    for (std::size_t k = 1; k < t.size(); ++k)
      if (!(std::abs(t[k] - t[k - 1] - Ts) <= 1e-3 * Ts))
        throw InputError(recording + ": row " + std::to_string(k + 2) + ", column 't': step " + num(t[k] - t[k - 1]) +
                         " s where the recording's mean is " + num(Ts) + " s (identification needs uniform sampling)");
    const std::vector<double>& u = column(input);
    for (std::size_t k = 0; k < u.size(); ++k)
      if (!std::isfinite(u[k]))
        throw InputError(recording + ": row " + std::to_string(k + 2) + ", column '" + input + "': missing input sample");
    const std::vector<std::string> names = split(output, "--output");
    std::vector<std::vector<double>> y;
    for (const std::string& n : names) y.push_back(column(n));
    const Identification id = identify(u, y, names, Ts, opt);

    std::ostringstream js;
    js << "{\"recording\": \"" << recording << "\", \"input\": \"" << input << "\", \"sample_period\": " << num(Ts)
       << ", \"modes_chosen\": " << id.modes.size() << ",\n \"orders\": [";
    for (std::size_t i = 0; i < id.orders.size(); ++i)
      js << (i ? ", " : "") << "{\"modes\": " << id.orders[i].modes << ", \"pairs\": " << id.orders[i].pairs << ", \"train\": " << num(id.orders[i].train)
         << ", \"heldout\": " << num(id.orders[i].heldout) << ", \"delta_bic\": " << num(id.orders[i].delta_bic)
         << ", \"kept\": " << (id.orders[i].kept ? "true" : "false") << "}";
    js << "],\n \"modes\": [";
    for (std::size_t i = 0; i < id.modes.size(); ++i) {
      const IdentifiedMode& m = id.modes[i];
      js << (i ? ",\n  " : "\n  ") << "{\"frequency_hz\": " << num(m.frequency) << ", \"frequency_interval95\": [" << num(m.frequency_low)
         << ", " << num(m.frequency_high) << "], \"damping_ratio\": " << num(m.damping) << ", \"damping_interval95\": ["
         << num(m.damping_low) << ", " << num(m.damping_high) << "], \"static_gain\": {";
      for (std::size_t j = 0; j < names.size(); ++j) js << (j ? ", " : "") << "\"" << names[j] << "\": " << num(m.gain[j]);
      js << "}}";
    }
    js << "],\n \"real_poles_rad_s\": [";
    for (std::size_t i = 0; i < id.real_poles.size(); ++i) js << (i ? ", " : "") << num(id.real_poles[i]);
    js << "], \"residual_peak_hz\": " << num(id.residual_peak_hz) << ", \"residual_peak_share\": " << num(id.residual_peak_share) << "}\n";
    CsvTable resp;
    resp.names = {"f"};
    for (const std::string& n : names)
      for (const char* c : {"_mag", "_phase", "_coherence", "_fit_mag", "_fit_phase"}) resp.names.push_back(n + c);
    resp.columns.resize(resp.names.size());
    for (std::size_t k = 1; k < id.response.f.size(); ++k) {
      resp.columns[0].push_back(id.response.f[k]);
      for (std::size_t j = 0; j < names.size(); ++j) {
        const auto g = id.response.G[j][k], m = id.model(j, id.response.f[k]);
        const double row[5] = {std::abs(g), std::arg(g), id.response.coherence[j][k], std::abs(m), std::arg(m)};
        for (std::size_t c = 0; c < 5; ++c) resp.columns[1 + 5 * j + c].push_back(row[c]);
      }
    }
    std::filesystem::create_directories(out);
    write_atomically(std::filesystem::path(out) / "identification.json", js.str());
    write_csv(resp, (std::filesystem::path(out) / "response.csv").string());

    std::cout << "flexid: " << id.modes.size() << " mode" << (id.modes.size() == 1 ? "" : "s") << " chosen (held-out error";
    for (const OrderCandidate& o : id.orders)
      std::cout << " N=" << o.modes << (o.pairs != o.modes ? " (" + std::to_string(o.pairs) + " pairs)" : "") << ": " << num(o.heldout)
                << (o.kept ? " kept" : "");
    std::cout << "; 1 = the error of the estimate itself)\n";
    for (std::size_t i = 0; i < id.modes.size(); ++i) {
      const IdentifiedMode& m = id.modes[i];
      const bool iv = std::isfinite(m.frequency_low);
      std::cout << "  mode " << i + 1 << ": " << num(m.frequency) << " Hz"
                << (iv ? " (95 % " + num(m.frequency_low) + " to " + num(m.frequency_high) + ")" : "") << ", damping ratio "
                << num(m.damping) << (iv ? " (95 % " + num(m.damping_low) + " to " + num(m.damping_high) + ")" : "")
                << (iv ? "" : " (no interval: not found in all four quarters of the recording)") << "\n";
    }
    std::cout << "  residual: largest at " << num(id.residual_peak_hz) << " Hz (" << num(100.0 * id.residual_peak_share)
              << " % of the remaining weighted error)\n  wrote " << out << "/identification.json, response.csv\n";
    return 0;
  });
}
