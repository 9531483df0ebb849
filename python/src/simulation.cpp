// Scenarios, simulate() with numpy results, and controllers written in Python (the Controller interface of
// flexlink/control/controller.hpp, implemented by any object with its methods).
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>

#include "bindings.hpp"
#include "flexlink/error.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/io/run.hpp"
#include "flexlink/io/scenario.hpp"

namespace flexlink::python {
namespace {

std::string shape_text(nb::handle shape) {
  std::string s = "(";
  const nb::tuple t = nb::borrow<nb::tuple>(shape);
  for (std::size_t i = 0; i < t.size(); ++i) s += (i ? ", " : "") + std::to_string(nb::cast<long>(t[i]));
  return s + (t.size() == 1 ? ",)" : ")");
}

// The adapter between a Python object with the Controller interface's methods — name(), rate(), reads(),
// reset(plant), update(m) → torques, optionally clone() and describe() — and the C++ hosts. It holds the GIL
// only while Python runs, so simulate() itself runs without it.
class PythonController final : public Controller {
 public:
  explicit PythonController(nb::object obj) : obj_(std::move(obj)) {
    name_ = nb::cast<std::string>(obj_.attr("name")());
    const nb::object rate = obj_.attr("rate")();
    if (!nb::try_cast(rate, rate_)) throw InputError("controller '" + name_ + "': rate() must return a number [Hz]");
    reads_ = parse_reads(obj_.attr("reads")());
    update_ = obj_.attr("update");
  }
  ~PythonController() override {
    nb::gil_scoped_acquire gil;
    obj_ = nb::object();
    update_ = nb::object();
    m_ = nb::object();
  }
  std::string name() const override { return name_; }
  double rate() const override { return rate_; }
  ControllerReads reads() const override { return reads_; }

  void reset(const Plant& plant) override {
    nb::gil_scoped_acquire gil;
    joints_ = plant.joints();
    m_ = nb::object();  // the measurement's arrays are made at the first update, once the host has sized them
    obj_.attr("reset")(nb::cast(&plant, nb::rv_policy::reference));
  }

  void update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) override {
    nb::gil_scoped_acquire gil;
    if (!m_.is_valid()) make_measurement(m);
    nb::setattr(m_, "t", nb::float_(m.t));
    for (Field& f : fields_) {
      const Eigen::VectorXd& v = m.*(f.member);
      if (static_cast<std::size_t>(v.size()) == f.size && f.size) std::memcpy(f.data, v.data(), f.size * sizeof(double));
    }
    store(update_(m_), tau);
  }

  std::unique_ptr<Controller> clone() const override {
    nb::gil_scoped_acquire gil;
    nb::object copy = nb::hasattr(obj_, "clone") ? obj_.attr("clone")() : nb::module_::import_("copy").attr("deepcopy")(obj_);
    return std::make_unique<PythonController>(copy);
  }

  std::string describe() const override {
    nb::gil_scoped_acquire gil;
    return nb::hasattr(obj_, "describe") ? nb::cast<std::string>(obj_.attr("describe")()) : name_;
  }

 private:
  struct Field {
    const char* name;
    Eigen::VectorXd Measurement::*member;
    std::size_t size = 0;
    double* data = nullptr;
  };

  ControllerReads parse_reads(nb::handle r) const {
    ControllerReads out;
    if (!nb::isinstance<nb::dict>(r)) throw InputError("controller '" + name_ + "': reads() must return a dict");
    for (auto [key, value] : nb::cast<nb::dict>(r)) {
      const std::string k = nb::cast<std::string>(nb::str(key));
      if (k == "joint_angles") out.joint_angles = nb::cast<bool>(value);
      else if (k == "joint_rates") out.joint_rates = nb::cast<bool>(value);
      else if (k == "full_state") out.full_state = nb::cast<bool>(value);
      else if (k == "contact_forces") out.contact_forces = nb::cast<bool>(value);
      else if (k == "sensors") out.sensors = nb::cast<std::vector<std::string>>(value);
      else
        throw InputError("controller '" + name_ + "': reads(): unknown key '" + k +
                         "' (allowed: joint_angles, joint_rates, full_state, contact_forces, sensors)");
    }
    return out;
  }

  void make_measurement(const Measurement& m) {
    fields_ = {{"joint_angle", &Measurement::joint_angle}, {"joint_rate", &Measurement::joint_rate},
               {"sensors", &Measurement::sensors},         {"q", &Measurement::q},
               {"qd", &Measurement::qd},                   {"contact_force", &Measurement::contact_force}};
    m_ = nb::module_::import_("types").attr("SimpleNamespace")();
    for (Field& f : fields_) {
      f.size = static_cast<std::size_t>((m.*(f.member)).size());
      nb::setattr(m_, f.name, owned_array(f.size, f.data));
    }
  }

  void store(nb::handle r, Eigen::Ref<Eigen::VectorXd> tau) const {
    const std::string expected = "(" + std::to_string(joints_) + ",)";
    if (nb::hasattr(r, "shape")) {
      const std::string shape = shape_text(r.attr("shape"));
      if (shape != expected)
        throw InputError("controller '" + name_ + "': update() returned an array of shape " + shape + "; expected " +
                         expected + ", one torque per joint");
      nb::ndarray<const double, nb::ndim<1>, nb::device::cpu> a;
      if (!nb::try_cast(r, a)) throw InputError("controller '" + name_ + "': update() returned an array that is not of numbers");
      for (int j = 0; j < joints_; ++j) tau(j) = a(j);
      return;
    }
    if (nb::isinstance<nb::list>(r) || nb::isinstance<nb::tuple>(r)) {
      const nb::sequence s = nb::borrow<nb::sequence>(r);
      if (nb::len(s) != static_cast<std::size_t>(joints_))
        throw InputError("controller '" + name_ + "': update() returned " + std::to_string(nb::len(s)) +
                         " torques; expected " + std::to_string(joints_) + ", one per joint");
      for (int j = 0; j < joints_; ++j)
        if (!nb::try_cast(s[j], tau(j))) throw InputError("controller '" + name_ + "': update() returned a torque that is not a number");
      return;
    }
    throw InputError("controller '" + name_ + "': update() must return the joint torques as an array of shape " +
                     expected + ", got " + nb::cast<std::string>(nb::str(nb::handle(reinterpret_cast<PyObject*>(Py_TYPE(r.ptr()))).attr("__name__"))));
  }

  nb::object obj_, update_, m_;
  std::string name_;
  double rate_ = 0.0;
  ControllerReads reads_;
  int joints_ = 0;
  std::vector<Field> fields_;
};

// A simulation's result with the matrices the numpy views show.
struct Result {
  SimulationResult result;
  Eigen::MatrixXd q, qd, u, contact_forces;
  std::string summary;
  double run_time = 0.0;  // [s] wall clock of the C++ simulation alone (the Python layer's overhead is the rest)
};

nb::dict stats_dict(const SimulationStats& s) {
  nb::dict d;
  d["steps"] = s.steps;
  d["rhs_evaluations"] = s.rhs_evaluations;
  d["restarts"] = s.restarts;
  d["final_time"] = s.final_time;
  d["saturated_rows"] = s.saturated_rows;
  d["peak_demand"] = s.peak_demand;
  d["noisy_samples"] = s.noisy_samples;
  d["exact"] = s.exact;
  d["exact_blocker"] = s.exact_blocker;
  return d;
}

}  // namespace

void bind_simulation(nb::module_& m) {
  using namespace nb::literals;

  nb::class_<Scenario>(m, "Scenario", "A loaded and validated scenario (the YAML contract of the README)")
      .def_ro("name", &Scenario::name)
      .def_ro("path", &Scenario::path, "the file it was loaded from ('' for a dict or text)")
      .def_prop_ro("joints", [](const Scenario& s) { return s.arm.links.size(); })
      .def_prop_ro("duration", [](const Scenario& s) { return s.simulate.duration; }, "simulate.duration [s]")
      .def_prop_ro("output_rate", [](const Scenario& s) { return s.simulate.output_rate; }, "simulate.output_rate [Hz]")
      .def("__repr__", [](const Scenario& s) {
        char duration[32];
        std::snprintf(duration, sizeof duration, "%g", s.simulate.duration);
        return "<flexlink.Scenario '" + s.name + "': " + std::to_string(s.arm.links.size()) + " link(s), " + duration + " s>";
      });

  m.def("_load_scenario_file", [](const std::string& path) { return load_scenario(path); }, "path"_a);
  m.def("_parse_scenario", [](const std::string& text, const std::string& origin, const std::string& base_dir) {
    return parse_scenario(text, origin, base_dir);
  }, "text"_a, "origin"_a, "base_dir"_a);

  nb::class_<Result>(m, "SimulationResult",
                     "A simulation: numpy arrays over the C++ result (read-only views; copy them to change them)")
      .def_prop_ro("t", [](nb::handle self) { const Result& r = nb::cast<const Result&>(self); return view(r.result.table.columns[0], self); },
                   "output times [s] (rows)")
      .def_prop_ro("q", [](nb::handle self) { return view(nb::cast<const Result&>(self).q, self); },
                   "q(t_k): rows × coordinates, theta… then delta… (the CSV's order)")
      .def_prop_ro("qd", [](nb::handle self) { return view(nb::cast<const Result&>(self).qd, self); }, "q̇(t_k): rows × coordinates")
      .def_prop_ro("u", [](nb::handle self) { return view(nb::cast<const Result&>(self).u, self); },
                   "the commanded joint torques from t_k on (input + controller): rows × joints [N m]")
      .def_prop_ro("sensors", [](nb::handle self) {
        const Result& r = nb::cast<const Result&>(self);
        const CsvTable& t = r.result.table;
        const std::size_t first = static_cast<std::size_t>(t.find("tip_y")) + 1;
        nb::dict d;
        for (std::size_t c = first; c < first + r.result.sensor_channels; ++c) d[t.names[c].c_str()] = view(t.columns[c], self);
        return d;
      }, "sensor channel name → array (the CSV's sensor columns)")
      .def_prop_ro("contact_forces", [](nb::handle self) { return view(nb::cast<const Result&>(self).contact_forces, self); },
                   "λ_k per contact surface [N]: rows × surfaces (contact runs)")
      .def_prop_ro("columns", [](const Result& r) { return r.result.table.names; }, "the CSV header")
      .def_prop_ro("table", [](nb::handle self) {
        const CsvTable& t = nb::cast<const Result&>(self).result.table;
        nb::dict d;
        for (std::size_t c = 0; c < t.names.size(); ++c) d[t.names[c].c_str()] = view(t.columns[c], self);
        return d;
      }, "every CSV column, name → array")
      .def_prop_ro("joints", [](const Result& r) { return r.result.joints; })
      .def_prop_ro("dofs", [](const Result& r) { return r.result.dofs; })
      .def_prop_ro("controller", [](const Result& r) { return r.result.controller; }, "the controller's describe()")
      .def_prop_ro("stats", [](const Result& r) { return stats_dict(r.result.stats); }, "the integrator's statistics")
      .def_ro("summary", &Result::summary, "flexsim's summary paragraph")
      .def_ro("run_time", &Result::run_time, "[s] wall clock of the C++ plant build and simulation (a Python controller's calls included)")
      .def("write_csv", [](const Result& r, const std::string& path) { write_csv(r.result.table, path); }, "path"_a,
           "writes the table as flexsim does (atomically, shortest round-trip numbers)");

  m.def("_simulate", [](const Scenario& s, nb::object controller) {
    std::unique_ptr<PythonController> c;
    if (!controller.is_none()) c = std::make_unique<PythonController>(controller);
    auto out = std::make_unique<Result>();
    {
      nb::gil_scoped_release unlocked;
      const auto start = std::chrono::steady_clock::now();
      const std::unique_ptr<Plant> plant = scenario_plant(s);
      out->result = c ? simulate(*plant, s, c.get()) : simulate(*plant, s);
      out->run_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      out->summary = simulation_summary(*plant, s, out->result, "");
      out->q = out->result.q();
      out->qd = out->result.qd();
      out->u = out->result.u();
      out->contact_forces = out->result.contact_forces();
    }
    return out;
  }, "scenario"_a, "controller"_a.none() = nb::none());
}

}  // namespace flexlink::python
