// flexlink._flexlink: the C++ library for Python. The package (python/flexlink/__init__.py) re-exports it and adds
// the parts written in Python (the Controller base class, scenario dicts, sweeps on Dask).
#include <algorithm>

#include "bindings.hpp"
#include "flexlink/error.hpp"
#include "flexlink/version.hpp"

namespace flexlink::python {

nb::object copy_array(const std::vector<double>& v) {
  double* data = nullptr;
  nb::object a = owned_array(v.size(), data);
  std::copy(v.begin(), v.end(), data);
  return a;
}

nb::dict table_dict(const CsvTable& table) {
  nb::dict d;
  for (std::size_t c = 0; c < table.names.size(); ++c) d[table.names[c].c_str()] = copy_array(table.columns[c]);
  return d;
}

}  // namespace flexlink::python

NB_MODULE(_flexlink, m) {
  namespace nb = nanobind;
  using namespace flexlink::python;
  m.doc() = "flexlink: modelling, simulation, control and diagnosis of flexible-link robot arms (C++ core)";
  m.attr("__version__") = flexlink::version;

  // One line each, as the apps print them: InputError ↔ exit code 2, the other errors ↔ exit code 1. The
  // translators run newest first, so the base class is registered before its subclasses.
  static nb::exception<flexlink::Error> error(m, "Error", PyExc_RuntimeError);
  static nb::exception<flexlink::InputError> input_error(m, "InputError", error.ptr());
  static nb::exception<flexlink::SolverError> solver_error(m, "SolverError", error.ptr());
  (void)input_error;
  (void)solver_error;

  bind_simulation(m);
  bind_model(m);
  bind_diagnosis(m);
}
