// 04 — diagnose a recording: the nominal open-loop model against a truth-plant recording in which a 15 g
// payload was concealed; prints the verdict, the fitted mass with its 95 % interval and the held-out fit before and after.
#include <cstdio>
#include <flexlink/flexlink.hpp>

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : FLEXLINK_EXAMPLE_DATA "/recordings";
  const flexlink::Scenario nominal = flexlink::load_scenario(dir + "/nominal_open.yaml");
  const flexlink::Recording rec = flexlink::load_recording(dir + "/open_payload_mass.csv", nominal);
  flexlink::DiagnosisOptions options;
  options.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  const flexlink::Diagnosis d = flexlink::diagnose(nominal, rec, options);
  std::printf("verdict: %s\n", d.verdict.c_str());
  if (d.selected.empty()) return 1;
  const flexlink::CandidateFit& best = d.selected.front();
  std::printf("%s = %.4g (95 %% %.4g to %.4g); held-out NRMSE %.3f -> %.3f\n", best.name().c_str(), best.values[0][0],
              best.interval[0][0].first, best.interval[0][0].second, best.heldout_before, best.heldout_after);
  return best.name() == "payload_mass" ? 0 : 1;
}
