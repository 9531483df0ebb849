// Spellings of the integrators as the scenario contract writes them.
#include "flexlink/sim/options.hpp"

namespace flexlink {

const char* to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::CvodeBdf: return "cvode_bdf";
    case Integrator::CvodeAdams: return "cvode_adams";
  }
  return "?";
}

}  // namespace flexlink
