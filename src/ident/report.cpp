#include "flexlink/ident/report.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>

#include "flexlink/error.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/version.hpp"
#include "flexlink/format.hpp"
#include "ident/detail/hann_spectrum.hpp"
#include "ident/detail/json.hpp"

namespace fs = std::filesystem;

namespace flexlink {
namespace {

std::string fixed(double x, int decimals) {
  if (!std::isfinite(x)) return "—";
  std::ostringstream o;
  o << std::fixed << std::setprecision(decimals) << x;
  return o.str();
}

std::string q(const std::string& s) { return detail::json_quoted(s); }

std::string escape_html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// "torque 0.00379 N m, 95 % 0.00361 to 0.00397" per parameter, "; " between them
std::string values_text(const CandidateFit& c) {
  std::string s;
  for (std::size_t e = 0; e < c.effects.size(); ++e)
    for (std::size_t k = 0; k < c.effects[e].params.size(); ++k) {
      const EffectParameter& p = c.effects[e].params[k];
      const std::string unit = p.unit.empty() ? "" : " " + p.unit;
      s += (s.empty() ? "" : "; ") + (c.effects.size() > 1 ? c.effects[e].name() + "." : std::string()) + p.name + " " +
           json_number(c.values[e][k], 3) + unit + ", 95 % " + json_number(c.interval[e][k].first, 3) + " to " + json_number(c.interval[e][k].second, 3);
    }
  return s;
}

std::string candidate_json(const CandidateFit& c, const std::string& indent) {
  std::ostringstream o;
  o << indent << "{\"name\": " << q(c.name()) << ", \"parameters\": {";
  bool first = true;
  std::ostringstream u, iv, ab;
  for (std::size_t e = 0; e < c.effects.size(); ++e) {
    const Effect& eff = c.effects[e];
    const std::string prefix = c.effects.size() > 1 ? eff.name() + "." : "";
    if (!eff.sensor.empty()) {
      o << (first ? "" : ", ") << q(prefix + "sensor") << ": " << q(eff.sensor);
      first = false;
    }
    for (std::size_t k = 0; k < eff.params.size(); ++k) {
      o << (first ? "" : ", ") << q(prefix + eff.params[k].name) << ": " << json_number(c.values[e][k], 8);
      u << (u.tellp() > 0 ? ", " : "") << q(prefix + eff.params[k].name) << ": " << json_number(c.uncertainty[e][k], 3);
      iv << (iv.tellp() > 0 ? ", " : "") << q(prefix + eff.params[k].name) << ": [" << json_number(c.interval[e][k].first, 4) << ", "
         << json_number(c.interval[e][k].second, 4) << "]";
      if (c.at_bound[e][k]) ab << (ab.tellp() > 0 ? ", " : "") << q(prefix + eff.params[k].name);
      first = false;
    }
  }
  o << "}, \"uncertainty\": {" << u.str() << "}, \"interval95\": {" << iv.str() << "}, \"at_bound\": [" << ab.str()
    << "], \"evidence\": " << q(c.evidence)
    << ", \"nrmse_before\": " << json_number(c.nrmse_before) << ", \"nrmse_after\": " << json_number(c.nrmse_after)
    << ", \"heldout_nrmse_before\": " << json_number(c.heldout_before) << ", \"heldout_nrmse_after\": " << json_number(c.heldout_after)
    << ", \"delta_bic\": " << json_number(c.delta_bic) << ", \"screening\": " << json_number(c.screening, 4)
    << ", \"significant\": " << (c.significant ? "true" : "false") << ", \"replays\": " << c.evaluations << "}";
  return o.str();
}

// ---- SVG plots ------------------------------------------------------------------------------------------
struct Series {
  std::vector<double> x, y;
  std::string colour, label;
  double width = 1.2;
};

// Tick spacing 1, 2 or 5 × 10^k giving about `target` ticks over [lo, hi].
double nice_step(double lo, double hi, int target) {
  const double raw = (hi - lo) / target, mag = std::pow(10.0, std::floor(std::log10(raw))), r = raw / mag;
  return (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * mag;
}

// Tick positions at multiples of nice_step inside [lo, hi] (snapped to exact 0).
std::vector<double> nice_ticks(double lo, double hi, int target = 5) {
  const double step = nice_step(lo, hi, target);
  std::vector<double> t;
  for (double k = std::ceil(lo / step); k * step <= hi + 1e-9 * step; ++k) t.push_back(std::abs(k) < 0.5 ? 0.0 : k * step);
  return t;
}

// Log-axis ticks (values are log10): whole decades, with 2 and 5 between when the range is under two decades.
std::vector<std::pair<double, std::string>> log_ticks(double lo, double hi) {
  std::vector<std::pair<double, std::string>> t;
  const int every = hi - lo > 8 ? 2 : 1;
  for (int e = static_cast<int>(std::ceil(lo)); e <= static_cast<int>(std::floor(hi)); ++e)
    if (e % every == 0) t.emplace_back(e, "1e" + std::to_string(e));
  if (hi - lo < 2)
    for (int e = static_cast<int>(std::floor(lo)); e <= static_cast<int>(std::ceil(hi)); ++e)
      for (int m : {2, 5})
        if (const double v = e + std::log10(m); v >= lo && v <= hi) t.emplace_back(v, std::to_string(m) + "e" + std::to_string(e));
  return t;
}

// A line plot; `shaded` x intervals (touching ones merged) get a legend entry "located windows".
std::string svg_plot(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                     const std::vector<Series>& series, std::vector<std::pair<double, double>> shaded = {},
                     bool logy = false) {
  const double W = 860, H = 250, L = 84, R = 20, T = 28, B = 38;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : series)
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const double y = logy ? std::log10(std::max(s.y[k], 1e-300)) : s.y[k];
      if (!std::isfinite(y)) continue;
      x0 = std::min(x0, s.x[k]), x1 = std::max(x1, s.x[k]), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!(y1 > y0)) y1 = y0 + 1.0, y0 -= 1.0;
  {  // an x range that stops just short of a tick (a spectrum's 0.1 Hz … 59.9 Hz) is extended to it
    const double step = nice_step(x0, x1, 8), a = std::floor(x0 / step) * step, b = std::ceil(x1 / step) * step;
    if (x0 - a < 0.02 * (x1 - x0)) x0 = a;
    if (b - x1 < 0.02 * (x1 - x0)) x1 = b;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad, y1 += pad;
  auto X = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double y) { return T + (1.0 - (y - y0) / (y1 - y0)) * (H - T - B); };
  std::ostringstream o;
  o << std::setprecision(5);
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' viewBox='0 0 " << W << " " << H
    << "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n";
  std::sort(shaded.begin(), shaded.end());
  std::vector<std::pair<double, double>> merged;
  for (const auto& w : shaded) {
    if (!merged.empty() && w.first <= merged.back().second + 0.002 * (x1 - x0)) merged.back().second = std::max(merged.back().second, w.second);
    else merged.push_back(w);
  }
  for (const auto& [a, b] : merged)
    o << "<rect x='" << X(a) << "' y='" << T << "' width='" << std::max(1.0, X(b) - X(a)) << "' height='" << H - T - B
      << "' fill='#f6d8a8' opacity='0.6'/>\n";
  o << "<rect x='" << L << "' y='" << T << "' width='" << W - L - R << "' height='" << H - T - B
    << "' fill='none' stroke='#888'/>\n";
  std::vector<std::pair<double, std::string>> yt;
  if (logy) yt = log_ticks(y0, y1);
  if (yt.size() < 2) {
    yt.clear();
    for (double v : nice_ticks(y0, y1)) yt.emplace_back(v, logy ? "1e" + json_number(v, 2) : json_number(v, 3));
  }
  for (const auto& [yv, text] : yt)
    o << "<text x='" << L - 6 << "' y='" << Y(yv) + 4 << "' text-anchor='end'>" << text << "</text>\n<line x1='" << L
      << "' x2='" << W - R << "' y1='" << Y(yv) << "' y2='" << Y(yv) << "' stroke='#eee'/>\n";
  for (double xv : nice_ticks(x0, x1, 8))
    o << "<text x='" << X(xv) << "' y='" << H - B + 14 << "' text-anchor='middle'>" << json_number(xv, 4) << "</text>\n<line x1='"
      << X(xv) << "' x2='" << X(xv) << "' y1='" << H - B << "' y2='" << H - B + 4 << "' stroke='#888'/>\n";
  o << "<text x='" << L << "' y='" << T - 10 << "' font-size='13' font-weight='bold'>" << escape_html(title) << "</text>\n";
  o << "<text x='" << (L + W - R) / 2 << "' y='" << H - 6 << "' text-anchor='middle'>" << escape_html(xlabel) << "</text>\n";
  o << "<text transform='translate(14 " << (T + H - B) / 2 << ") rotate(-90)' text-anchor='middle'>" << escape_html(ylabel)
    << "</text>\n";
  // legend, right-aligned; 7 px a character is an upper bound for 11 px sans-serif
  double lx = W - R;
  if (!merged.empty()) {
    lx -= 16.0 + 7.0 * 15;
    o << "<rect x='" << lx << "' y='" << T - 19 << "' width='10' height='10' fill='#f6d8a8'/><text x='" << lx + 13
      << "' y='" << T - 10 << "'>located windows</text>\n";
  }
  for (auto it = series.rbegin(); it != series.rend(); ++it) {
    lx -= 28.0 + 7.0 * static_cast<double>(it->label.size());
    o << "<line x1='" << lx << "' x2='" << lx + 10 << "' y1='" << T - 14 << "' y2='" << T - 14 << "' stroke='" << it->colour
      << "' stroke-width='" << std::max(2.0, it->width) << "'/><text x='" << lx + 13 << "' y='" << T - 10 << "'>"
      << escape_html(it->label) << "</text>\n";
  }
  for (const Series& s : series) {
    o << "<polyline fill='none' stroke='" << s.colour << "' stroke-width='" << s.width << "' stroke-linejoin='round' points='";
    // at most ~1500 points: min/max per pixel column keeps the envelope
    const std::size_t n = s.x.size(), per = std::max<std::size_t>(1, n / 750);
    for (std::size_t a = 0; a < n; a += per) {
      std::size_t lo = a, hi = a;
      for (std::size_t k = a; k < std::min(n, a + per); ++k) {
        if (!std::isfinite(s.y[k])) continue;
        if (!std::isfinite(s.y[lo]) || s.y[k] < s.y[lo]) lo = k;
        if (!std::isfinite(s.y[hi]) || s.y[k] > s.y[hi]) hi = k;
      }
      for (std::size_t k : {std::min(lo, hi), std::max(lo, hi)}) {
        const double y = logy ? std::log10(std::max(s.y[k], 1e-300)) : s.y[k];
        if (std::isfinite(y)) o << X(s.x[k]) << "," << Y(y) << " ";
      }
    }
    o << "'/>\n";
  }
  o << "</svg>\n";
  return o.str();
}

// The unit of a compared channel, from the scenario's sensor of that name ("tauN": the joint torque).
std::string channel_unit(const Scenario& s, const std::string& channel) {
  if (channel.rfind("tau", 0) == 0) return "N m";
  for (const SensorSpec& k : s.sensors) {
    if (k.kind == SensorKind::TipPosition && (channel == k.name + "_x" || channel == k.name + "_y")) return "m";
    if (k.name != channel) continue;
    switch (k.kind) {
      case SensorKind::JointAngle: return "rad";
      case SensorKind::Strain: return "-";
      case SensorKind::TipAcceleration: return "m/s²";
      case SensorKind::TipPosition: return "m";
      case SensorKind::PointAngle: return "rad";
      case SensorKind::Deflection: return k.deflection_metres ? "m" : "rad";
    }
  }
  return "";
}
std::string with_unit(const std::string& what, const std::string& unit) { return unit.empty() ? what : what + " [" + unit + "]"; }

// Amplitude spectrum (Hann window) of a residual, up to `fmax`.
void spectrum(const std::vector<double>& r_in, double dt, double fmax, std::vector<double>& f, std::vector<double>& a) {
  const std::size_t N = r_in.size();
  const std::vector<double> Y = detail::hann_fft_magnitude(r_in);
  f.clear(), a.clear();
  const double df = 1.0 / (static_cast<double>(N) * dt);
  for (std::size_t k = 1; k < N / 2 && k * df <= fmax; ++k) f.push_back(k * df), a.push_back(2.0 * Y[k] / static_cast<double>(N));
}


}  // namespace

std::string report_json(const Diagnosis& d, const Scenario& nominal, const Recording& rec) {
  std::ostringstream o;
  o << "{\n  \"flexlink_version\": " << q(FLEXLINK_VERSION_STRING) << ",\n  \"scenario\": " << q(nominal.path)
    << ",\n  \"recording\": " << q(rec.path) << ",\n  \"samples\": " << rec.samples()
    << ",\n  \"sample_period\": " << json_number(rec.sample_period) << ",\n  \"replay\": " << q(to_string(d.replay))
    << ",\n  \"replay_reason\": " << q(d.replay_reason) << ",\n  \"verdict\": " << q(d.verdict) << ",\n  \"channels\": [";
  for (std::size_t c = 0; c < d.channels.size(); ++c)
    o << (c ? ", " : "") << "{\"name\": " << q(d.channels[c]) << ", \"missing\": " << d.missing[c]
      << ", \"nrmse_nominal\": " << json_number(d.channel_nrmse_before[c])
      << ", \"nrmse_fitted\": " << json_number(d.selected.empty() ? d.channel_nrmse_before[c] : d.selected[0].channel_nrmse_after[c])
      << ", \"heldout_nominal\": " << json_number(d.channel_heldout_before[c])
      << ", \"heldout_fitted\": " << json_number(d.selected.empty() ? d.channel_heldout_before[c] : d.selected[0].channel_heldout_after[c]) << "}";
  o << "],\n  \"effects\": [\n";
  for (std::size_t i = 0; i < d.selected.size(); ++i) o << candidate_json(d.selected[i], "    ") << (i + 1 < d.selected.size() ? ",\n" : "\n");
  o << "  ],\n  \"candidates\": [\n";
  for (std::size_t i = 0; i < d.candidates.size(); ++i)
    o << candidate_json(d.candidates[i], "    ") << (i + 1 < d.candidates.size() ? ",\n" : "\n");
  o << "  ],\n  \"windows\": [";
  for (std::size_t i = 0; i < d.windows.size(); ++i)
    o << (i ? ", " : "") << "{\"start\": " << json_number(d.windows[i].start) << ", \"end\": " << json_number(d.windows[i].end)
      << ", \"share\": " << json_number(d.windows[i].share, 4) << ", \"what\": " << q(d.windows[i].what) << "}";
  o << "],\n  \"spectral\": [";
  for (std::size_t i = 0; i < d.spectral.size(); ++i) {
    const SpectralFinding& s = d.spectral[i];
    o << (i ? ", " : "") << "{\"channel\": " << q(s.channel) << ", \"measured_hz\": " << json_number(s.measured_hz)
      << ", \"model_hz\": " << (s.model_hz > 0 ? json_number(s.model_hz) : "null") << ", \"measured_bandwidth_hz\": " << json_number(s.measured_decay)
      << ", \"model_bandwidth_hz\": " << (s.model_hz > 0 ? json_number(s.model_decay) : "null") << ", \"what\": " << q(s.what) << "}";
  }
  o << "],\n  \"notes\": [";
  for (std::size_t i = 0; i < d.notes.size(); ++i) o << (i ? ", " : "") << q(d.notes[i]);
  o << "],\n  \"run_time\": " << json_number(d.run_time, 4) << "\n}\n";
  return o.str();
}

std::string verdict_line(const Diagnosis& d) {
  if (d.selected.empty()) return d.verdict;
  const CandidateFit& c = d.selected[0];
  const std::string v = values_text(c);
  return d.verdict + " (" + v + (v.empty() ? "" : "; ") + "held-out NRMSE " + json_number(c.heldout_before) + " -> " +
         json_number(c.heldout_after) + ")";
}

std::string report_html(const Diagnosis& d, const Scenario& nominal, const Recording& rec) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'><title>flexdiag: " << escape_html(nominal.name)
    << "</title>\n<style>body{font-family:sans-serif;max-width:900px;margin:20px auto;color:#222}"
       "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right;white-space:nowrap}"
       "td:first-child,th:first-child,td.t,th.t{text-align:left}td.t{white-space:normal}.nw{white-space:nowrap}.ok{color:#1a7f37;font-weight:bold}.miss{color:#b42318;font-weight:bold}"
       "tr.sig{background:#eef7ee}</style></head><body>\n";
  o << "<h1>flexdiag report</h1>\n<p>Scenario <code>" << escape_html(nominal.path) << "</code>, recording <code>"
    << escape_html(rec.path) << "</code> (" << rec.samples() << " samples, one every " << json_number(rec.sample_period * 1e3, 4)
    << " ms). Replay: <b>" << to_string(d.replay) << "</b> — " << escape_html(d.replay_reason) << ".</p>\n";
  for (const std::string& n : d.notes) o << "<p><b>Set aside:</b> " << escape_html(n) << ".</p>\n";
  o << "<p>Verdict: <span class='" << (d.selected.empty() ? "ok" : "miss") << "'>" << escape_html(d.verdict) << "</span>";
  if (!d.selected.empty()) {
    const CandidateFit& c = d.selected[0];
    o << " — ";
    const std::string v = values_text(c);
    o << escape_html(v) << (v.empty() ? "" : "; ") << "held-out NRMSE " << json_number(c.heldout_before, 4) << " → " << json_number(c.heldout_after, 4) << ".<br><small>"
      << escape_html(c.evidence) << "</small>";
  }
  o << "</p>\n";
  std::vector<std::pair<double, double>> shaded;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, d.windows.size()); ++i) shaded.emplace_back(d.windows[i].start, d.windows[i].end);
  for (std::size_t c = 0; c < d.channels.size(); ++c) {
    const std::string unit = channel_unit(nominal, d.channels[c]);
    o << "<h2>" << escape_html(d.channels[c]) << "</h2>\n";
    // measured as a wide grey band under the replays, so that it stays visible where a replay matches it
    std::vector<Series> s = {{d.t, d.measured[c], "#a0a0a0", "measured", 2.4}, {d.t, d.nominal[c], "#d62728", "nominal", 1.2}};
    if (!d.selected.empty()) s.push_back({d.t, d.fitted[c], "#1f77b4", "fitted", 1.2});
    o << svg_plot(d.channels[c] + ": measured, nominal and fitted", "t [s]", with_unit(d.channels[c], unit), s);
    std::vector<double> r0(d.t.size()), r1(d.t.size());
    for (std::size_t k = 0; k < d.t.size(); ++k) r0[k] = d.measured[c][k] - d.nominal[c][k], r1[k] = d.measured[c][k] - d.fitted[c][k];
    std::vector<Series> rs = {{d.t, r0, "#d62728", "residual, nominal", 1.0}};
    if (!d.selected.empty()) rs.push_back({d.t, r1, "#1f77b4", "residual, fitted", 1.0});
    o << svg_plot(d.channels[c] + ": residual, measured − replay", "t [s]", with_unit("residual", unit), rs, shaded);
    std::vector<double> f0, a0, f1, a1;
    const double fmax = std::min(0.5 / rec.sample_period, 60.0);
    spectrum(r0, rec.sample_period, fmax, f0, a0);
    std::vector<Series> ss = {{f0, a0, "#d62728", "nominal", 1.0}};
    if (!d.selected.empty()) spectrum(r1, rec.sample_period, fmax, f1, a1), ss.push_back({f1, a1, "#1f77b4", "fitted", 1.0});
    o << svg_plot(d.channels[c] + ": residual amplitude spectrum (Hann window)", "f [Hz]", with_unit("amplitude", unit), ss, {}, true);
  }
  o << "<h2>Where the nominal residual concentrates</h2>\n<table><tr><th>window [s]</th><th>share</th><th class='t'>what happens</th></tr>\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(5, d.windows.size()); ++i)
    o << "<tr><td>" << json_number(d.windows[i].start, 4) << " – " << json_number(d.windows[i].end, 4) << "</td><td>"
      << json_number(100.0 * d.windows[i].share, 3) << " %</td><td class='t'>" << escape_html(d.windows[i].what) << "</td></tr>\n";
  o << "</table>\n<h2>Spectral findings</h2>\n<table><tr><th>channel</th><th>measured [Hz]</th><th>model [Hz]</th><th class='t'>finding</th></tr>\n";
  for (const SpectralFinding& s : d.spectral)
    o << "<tr><td>" << escape_html(s.channel) << "</td><td>" << json_number(s.measured_hz, 4) << "</td><td>"
      << (s.model_hz > 0 ? json_number(s.model_hz, 4) : "—") << "</td><td class='t'>" << escape_html(s.what) << "</td></tr>\n";
  o << "</table>\n<h2>Candidates</h2>\n<p>Kept when the held-out NRMSE falls by at least 20 % and ΔBIC &lt; −10.</p>\n"
       "<table><tr><th>effect</th><th class='t'>parameters</th><th>screening</th><th>NRMSE train</th><th>NRMSE held out</th><th>ΔBIC</th><th>kept</th></tr>\n";
  for (const CandidateFit& c : d.candidates) {
    o << "<tr" << (c.significant ? " class='sig'" : "") << "><td>" << escape_html(c.name()) << "</td><td class='t'>";
    for (std::size_t e = 0; e < c.effects.size(); ++e) {
      if (!c.effects[e].sensor.empty()) o << escape_html(c.effects[e].sensor) << ": ";
      for (std::size_t k = 0; k < c.effects[e].params.size(); ++k)
        o << "<span class='nw'>" << escape_html(c.effects[e].params[k].name) << " " << json_number(c.values[e][k], 4) << " "
          << escape_html(c.effects[e].params[k].unit) << "</span>" << (k + 1 < c.effects[e].params.size() ? ", " : " ");
    }
    o << "</td><td>" << json_number(100.0 * std::max(0.0, c.screening), 3) << " %</td><td>" << json_number(c.nrmse_before, 4) << " → "
      << json_number(c.nrmse_after, 4) << "</td><td>" << json_number(c.heldout_before, 4) << " → " << json_number(c.heldout_after, 4) << "</td><td>"
      << fixed(c.delta_bic, 1) << "</td><td>" << (c.significant ? "yes" : "no") << "</td></tr>\n";
  }
  o << "</table>\n<p><small>flexlink " << FLEXLINK_VERSION_STRING << ", run time " << json_number(d.run_time, 3) << " s.</small></p>\n</body></html>\n";
  return o.str();
}

std::string fitted_yaml(const Diagnosis& d, const Scenario& nominal, const Recording& rec) {
  if (nominal.path.empty()) throw InputError("fitted.yaml: the nominal scenario must come from a file");
  YAML::Node root = YAML::LoadFile(nominal.path);
  const Scenario& f = d.fitted_scenario;
  const bool closed = d.replay == ReplayMode::ClosedLoop;
  // Physics: write every key an effect may have changed, from the fitted scenario (the single source).
  YAML::Node links = root["links"];
  for (std::size_t i = 0; i < f.arm.links.size(); ++i) {
    const LinkSpec& l = f.arm.links[i];
    YAML::Node link = links[i];
    if (!l.sections.empty()) {
      for (std::size_t k = 0; k < l.sections.size(); ++k) {
        if (link["sections"][k]["flexural_rigidity"]) link["sections"][k]["flexural_rigidity"] = l.sections[k].flexural_rigidity;
        else link["sections"][k]["flexural_rigidity"] = l.sections[k].flexural_rigidity;
      }
    } else if (link["flexural_rigidity"] || l.flexural_rigidity != nominal.arm.links[i].flexural_rigidity) {
      link["flexural_rigidity"] = l.flexural_rigidity;
    }
    link["modes"]["count"] = l.modes.count;
    YAML::Node z(YAML::NodeType::Sequence);
    for (double v : l.modes.damping_ratio) z.push_back(v);
    z.SetStyle(YAML::EmitterStyle::Flow);
    link["modes"]["damping_ratio"] = z;
  }
  root["payload"]["mass"] = f.arm.payload.mass;
  YAML::Node g(YAML::NodeType::Sequence);
  g.push_back(f.arm.gravity.x());
  g.push_back(f.arm.gravity.y());
  g.SetStyle(YAML::EmitterStyle::Flow);
  root["gravity"] = g;
  if (f.arm.geometric_stiffening) root["dynamics"]["geometric_stiffening"] = true;
  YAML::Node joints(YAML::NodeType::Sequence);
  const YAML::Node given = root["joints"];
  for (std::size_t j = 0; j < f.arm.joints.size(); ++j) {
    const JointSpec& js = f.arm.joints[j];
    // the nominal's joint (its motor) with the keys an effect may have changed written over it
    YAML::Node joint = given && given.IsSequence() && j < given.size() ? YAML::Clone(given[j]) : YAML::Node(YAML::NodeType::Map);
    YAML::Node fr, act;
    fr["viscous"] = js.friction.viscous;
    fr["coulomb"] = js.friction.coulomb;
    fr["coulomb_velocity"] = js.friction.coulomb_velocity;
    if (js.friction.stiction > 0) fr["stiction"] = js.friction.stiction, fr["stribeck_velocity"] = js.friction.stribeck_velocity;
    joint["friction"] = fr;
    const ActuatorSpec& a = js.actuator;
    if (a.delay > 0) act["delay"] = a.delay;
    if (a.lag > 0) act["lag"] = a.lag;
    if (a.dead_zone_negative >= 0) {
      YAML::Node w(YAML::NodeType::Sequence);
      w.push_back(a.dead_zone);
      w.push_back(a.dead_zone_negative);
      w.SetStyle(YAML::EmitterStyle::Flow);
      act["dead_zone"] = w;
    } else if (a.dead_zone > 0) {
      act["dead_zone"] = a.dead_zone;
    }
    if (a.joint_stiffness > 0) act["joint_stiffness"] = a.joint_stiffness, act["motor_inertia"] = a.motor_inertia;
    if (a.backlash > 0) act["backlash"] = a.backlash;
    if (act.size() > 0) joint["actuator"] = act;
    else joint.remove("actuator");
    if (js.motor.active() && joint["motor"]) {
      if (js.motor.current_lag > 0) joint["motor"]["current_lag"] = js.motor.current_lag;
      if (js.motor.inductance > 0) joint["motor"]["inductance"] = js.motor.inductance;
    }
    joints.push_back(joint);
  }
  root["joints"] = joints;
  for (std::size_t k = 0; k < f.sensors.size(); ++k) {
    if (f.sensors[k].gain != 1.0) root["sensors"][k]["gain"] = f.sensors[k].gain;
    if (f.sensors[k].bias != 0.0) root["sensors"][k]["bias"] = f.sensors[k].bias;
  }
  // Files the nominal names relative to itself (a controller's reference column) are absolute in fitted.yaml,
  // which is written elsewhere.
  if (YAML::Node ref = root["controller"]["reference"]; ref && ref.IsMap() && ref["file"]) {
    const fs::path file = ref["file"].as<std::string>();
    if (file.is_relative()) ref["file"] = fs::absolute(fs::path(nominal.path).parent_path() / file).lexically_normal().string();
  }
  // Replay: the recording's torque (open loop) or the scenario's controller (closed loop).
  const Scenario rs = replay_scenario(f, rec, closed ? ReplayMode::ClosedLoop : ReplayMode::OpenLoop);
  if (!closed) {
    root.remove("controller");
    root.remove("trajectory");
    YAML::Node in;
    in["type"] = "file";
    in["file"] = fs::absolute(rec.path).lexically_normal().string();
    in["column"] = rec.input_names.size() == 1 ? YAML::Node(rec.input_names[0]) : YAML::Node(rec.input_names);
    in["interpolation"] = "zoh";
    root["input"] = in;
    YAML::Node init;
    YAML::Node th(YAML::NodeType::Sequence);
    for (double v : rs.initial.theta) th.push_back(v);
    th.SetStyle(YAML::EmitterStyle::Flow);
    init["theta"] = th;
    root["initial"] = init;
  } else if (root["initial"]) {
    root.remove("initial");  // the mode count may have changed; the closed-loop replay starts from the scenario's θ
    if (!nominal.initial.theta.empty()) {
      YAML::Node th(YAML::NodeType::Sequence);
      for (double v : nominal.initial.theta) th.push_back(v);
      th.SetStyle(YAML::EmitterStyle::Flow);
      root["initial"]["theta"] = th;
    }
  }
  YAML::Node sim;
  sim["duration"] = rs.simulate.duration;
  sim["integrator"] = to_string(rs.simulate.integrator);
  sim["rtol"] = rs.simulate.rtol;
  sim["atol"] = rs.simulate.atol;
  sim["output_rate"] = rs.simulate.output_rate;
  sim["max_steps"] = rs.simulate.max_steps;
  root["simulate"] = sim;
  root.remove("output");
  root["name"] = nominal.name + "_fitted";
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  std::string head = "# flexdiag: " + nominal.name + " with the physics found in " + rec.path + " (" + d.verdict + ").\n";
  if (d.replay == ReplayMode::MultipleShooting)
    head += "# The diagnosis replayed the recording in segments; this file replays it in one piece (it may drift).\n";
  return head + e.c_str() + "\n";
}

void write_diagnosis(const std::string& out_dir, const Diagnosis& d, const Scenario& nominal, const Recording& rec) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create '" + out_dir + "': " + ec.message());
  const std::string json = report_json(d, nominal, rec), html = report_html(d, nominal, rec), yaml = fitted_yaml(d, nominal, rec);
  write_file_atomically((fs::path(out_dir) / "fitted.yaml").string(), yaml);
  write_file_atomically((fs::path(out_dir) / "report.html").string(), html);
  write_file_atomically((fs::path(out_dir) / "report.json").string(), json);
}

}  // namespace flexlink
