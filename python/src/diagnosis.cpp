// Recordings and flexdiag's diagnosis: the report as Python objects, and the same files.
#include <nanobind/stl/function.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <memory>

#include "bindings.hpp"
#include "flexlink/error.hpp"
#include "flexlink/ident/diagnosis.hpp"
#include "flexlink/ident/recording.hpp"
#include "flexlink/ident/report.hpp"

namespace flexlink::python {
namespace {

// A diagnosis with what it was run on (the report files need both).
struct DiagnosisRun {
  Diagnosis d;
  Scenario nominal;
  Recording recording;
};

nb::dict per_channel(const std::vector<std::string>& names, const std::vector<std::vector<double>>& values) {
  nb::dict d;
  for (std::size_t c = 0; c < names.size() && c < values.size(); ++c) d[names[c].c_str()] = copy_array(values[c]);
  return d;
}

nb::dict candidate_dict(const CandidateFit& f) {
  nb::dict d;
  d["name"] = f.name();
  nb::list params;
  for (std::size_t e = 0; e < f.effects.size(); ++e)
    for (std::size_t k = 0; k < f.effects[e].params.size(); ++k) {
      nb::dict p;
      p["effect"] = f.effects[e].name();
      p["name"] = f.effects[e].params[k].name;
      p["unit"] = f.effects[e].params[k].unit;
      p["value"] = f.values[e][k];
      p["sigma"] = f.uncertainty.size() > e && f.uncertainty[e].size() > k ? f.uncertainty[e][k] : NAN;
      if (f.interval.size() > e && f.interval[e].size() > k)
        p["interval95"] = nb::make_tuple(f.interval[e][k].first, f.interval[e][k].second);
      else
        p["interval95"] = nb::none();
      p["at_bound"] = f.at_bound.size() > e && f.at_bound[e].size() > k && f.at_bound[e][k];
      params.append(p);
    }
  d["parameters"] = params;
  d["screening"] = f.screening;
  d["nrmse_before"] = f.nrmse_before;
  d["nrmse_after"] = f.nrmse_after;
  d["heldout_before"] = f.heldout_before;
  d["heldout_after"] = f.heldout_after;
  d["delta_bic"] = f.delta_bic;
  d["significant"] = f.significant;
  d["evaluations"] = f.evaluations;
  d["evidence"] = f.evidence;
  d["failure"] = f.failure;
  return d;
}

}  // namespace

void bind_diagnosis(nb::module_& m) {
  using namespace nb::literals;

  nb::class_<Recording>(m, "Recording", "a checked recording (flexdiag's --recording)")
      .def_ro("path", &Recording::path)
      .def_prop_ro("t", [](nb::handle self) { return view(nb::cast<const Recording&>(self).t, self); })
      .def_prop_ro("inputs", [](const Recording& r) { return per_channel(r.input_names, r.inputs); })
      .def_prop_ro("channels", [](const Recording& r) { return per_channel(r.channel_names, r.channels); },
                   "sensor channel → values (NaN where missing)")
      .def_ro("notes", &Recording::notes, "what the loader set aside")
      .def_ro("sample_period", &Recording::sample_period);
  m.def("load_recording", [](const std::string& path, const Scenario& s, const std::vector<std::string>& input_columns) {
    return load_recording(path, s, input_columns);
  }, "path"_a, "scenario"_a, "input_columns"_a = std::vector<std::string>{});

  nb::class_<DiagnosisRun>(m, "Diagnosis", "flexdiag's finding: what the nominal model left out, fitted, with its evidence")
      .def_prop_ro("verdict", [](const DiagnosisRun& r) { return r.d.verdict; }, "'nothing missing' or 'missing: NAME[+NAME]'")
      .def_prop_ro("verdict_line", [](const DiagnosisRun& r) { return verdict_line(r.d); },
                   "the verdict with each fitted value and its 95 % interval (flexdiag's last line)")
      .def_prop_ro("replay", [](const DiagnosisRun& r) { return std::string(to_string(r.d.replay)); })
      .def_prop_ro("replay_reason", [](const DiagnosisRun& r) { return r.d.replay_reason; })
      .def_prop_ro("channels", [](const DiagnosisRun& r) { return r.d.channels; })
      .def_prop_ro("t", [](nb::handle self) { return view(nb::cast<const DiagnosisRun&>(self).d.t, self); })
      .def_prop_ro("measured", [](const DiagnosisRun& r) { return per_channel(r.d.channels, r.d.measured); })
      .def_prop_ro("nominal", [](const DiagnosisRun& r) { return per_channel(r.d.channels, r.d.nominal); },
                   "the nominal model's replay per channel")
      .def_prop_ro("fitted", [](const DiagnosisRun& r) { return per_channel(r.d.channels, r.d.fitted); },
                   "the replay with the selected effects per channel")
      .def_prop_ro("heldout_nominal", [](const DiagnosisRun& r) {
        nb::dict d;
        for (std::size_t c = 0; c < r.d.channels.size() && c < r.d.channel_heldout_before.size(); ++c)
          d[r.d.channels[c].c_str()] = r.d.channel_heldout_before[c];
        return d;
      }, "the nominal model's held-out NRMSE per channel")
      .def_prop_ro("candidates", [](const DiagnosisRun& r) {
        nb::list l;
        for (const CandidateFit& f : r.d.candidates) l.append(candidate_dict(f));
        return l;
      }, "every fit, best held-out NRMSE first: dicts with parameters (value, sigma, interval95, at_bound), …")
      .def_prop_ro("selected", [](const DiagnosisRun& r) {
        nb::list l;
        for (const CandidateFit& f : r.d.selected) l.append(candidate_dict(f));
        return l;
      })
      .def_prop_ro("noise_floor_nrmse", [](const DiagnosisRun& r) { return r.d.noise_floor_nrmse; })
      .def_prop_ro("notes", [](const DiagnosisRun& r) { return r.d.notes; })
      .def_prop_ro("fitted_scenario", [](const DiagnosisRun& r) { return r.d.fitted_scenario; })
      .def_prop_ro("run_time", [](const DiagnosisRun& r) { return r.d.run_time; }, "[s] wall clock")
      .def("report_json", [](const DiagnosisRun& r) { return report_json(r.d, r.nominal, r.recording); })
      .def("fitted_yaml", [](const DiagnosisRun& r) { return fitted_yaml(r.d, r.nominal, r.recording); })
      .def("write", [](const DiagnosisRun& r, const std::string& out_dir) { write_diagnosis(out_dir, r.d, r.nominal, r.recording); },
           "out_dir"_a, "report.json, report.html and fitted.yaml, as flexdiag writes them");

  m.def("_diagnose", [](const Scenario& nominal, const Recording& recording, const std::string& replay, int threads,
                        double segment, nb::object progress) {
    DiagnosisOptions opt;
    opt.replay = replay_mode(replay, "replay");
    if (threads < 1) throw InputError("threads: must be at least 1, got " + std::to_string(threads));
    opt.threads = threads;
    if (!(segment >= 0.05)) throw InputError("segment: must be at least 0.05 s");
    opt.segment_duration = segment;
    if (!progress.is_none()) {
      // Called from the fitting threads: take the GIL, and let an exception in the callback not stop the fit.
      // A borrowed handle: the caller's frame keeps the callable alive, and copies of the std::function touch no
      // reference count without the GIL.
      opt.progress = [h = nb::handle(progress)](const std::string& line) {
        nb::gil_scoped_acquire gil;
        try {
          h(line);
        } catch (nb::python_error& e) {
          e.discard_as_unraisable("flexlink.diagnose progress callback");
        }
      };
    }
    auto run = std::make_unique<DiagnosisRun>();
    run->nominal = nominal;
    run->recording = recording;
    {
      nb::gil_scoped_release unlocked;
      run->d = diagnose(run->nominal, run->recording, opt);
    }
    return run;
  }, "nominal"_a, "recording"_a, "replay"_a, "threads"_a, "segment"_a, "progress"_a.none());
}

}  // namespace flexlink::python
