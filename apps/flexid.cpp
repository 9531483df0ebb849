// flexid: identification without a physical model (issue #14 item 4) — the modes from a recording alone.
#include <cmath>
#include <iostream>
#include <sstream>

#include "app_main.hpp"
#include "flexlink/ident/identify.hpp"
#include "flexlink/ident/identify_report.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/parse.hpp"
#include "flexlink/format.hpp"

namespace {
using flexlink::format_number;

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
        const auto b = app::comma_list(app::option_value(args, i), a);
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
        throw InputError(recording + ": row " + std::to_string(k + 2) + ", column 't': step " + format_number(t[k] - t[k - 1]) +
                         " s where the recording's mean is " + format_number(Ts) + " s (identification needs uniform sampling)");
    const std::vector<double>& u = column(input);
    for (std::size_t k = 0; k < u.size(); ++k)
      if (!std::isfinite(u[k]))
        throw InputError(recording + ": row " + std::to_string(k + 2) + ", column '" + input + "': missing input sample");
    const std::vector<std::string> names = app::comma_list(output, "--output");
    std::vector<std::vector<double>> y;
    for (const std::string& n : names) y.push_back(column(n));
    const Identification id = identify(u, y, names, Ts, opt);

    write_identification(out, id, recording, input);
    std::cout << "flexid: " << identification_summary(id) << "  wrote " << out << "/identification.json, response.csv\n";
    return 0;
  });
}
