#include "flexlink/io/make_controller.hpp"

#include <algorithm>

#include "flexlink/control/inversion.hpp"
#include "flexlink/control/joint_pd.hpp"
#include "flexlink/control/state_feedback.hpp"
#include "flexlink/control/tip_regulation.hpp"
#include "flexlink/control/two_time_scale.hpp"
#include "flexlink/error.hpp"
#include "flexlink/sim/nominal.hpp"
#include "flexlink/sim/sensors.hpp"

namespace flexlink {
namespace {

std::unique_ptr<Controller> make_joint_pd(const ControllerSpec& spec) {
  JointPdGains g;
  g.kp = spec.kp;
  g.kd = spec.kd;
  g.setpoint = spec.setpoint;
  g.rate = spec.rate;
  g.gravity_compensation = spec.gravity_compensation;
  g.backward_difference = spec.rate_from_encoder;
  g.reference = spec.reference;
  return std::make_unique<JointPd>(std::move(g));
}

Eigen::VectorXcd complex_vector(const std::vector<std::complex<double>>& v) {
  return Eigen::Map<const Eigen::VectorXcd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// The observer's channels read off a state by the scenario's sensors (encoders at the hub angles).
OutputMap sensor_output_map(const std::vector<SensorSpec>& sensors, const std::vector<std::string>& outputs) {
  const std::vector<std::string> channels = sensor_columns(sensors);
  std::vector<std::size_t> pick;
  for (const std::string& name : outputs) {
    const auto at = std::find(channels.begin(), channels.end(), name);
    if (at == channels.end()) throw InputError("controller 'state_feedback': observer output '" + name + "' is not a sensor channel");
    pick.push_back(static_cast<std::size_t>(at - channels.begin()));
  }
  return [sensors, pick, width = channels.size()](const Plant& plant, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                                  const Eigen::VectorXd& qdd, Eigen::Ref<Eigen::VectorXd> y) {
    Eigen::VectorXd encoder(plant.joints());
    for (int j = 0; j < plant.joints(); ++j) encoder(j) = plant.joint_angle(j, q);
    std::vector<double> all(width);
    read_sensors(plant, sensors, q, qd, encoder, qdd, all.data());
    for (std::size_t i = 0; i < pick.size(); ++i) y(static_cast<Eigen::Index>(i)) = all[pick[i]];
  };
}

std::unique_ptr<Controller> make_state_feedback(const ControllerSpec& spec, const std::vector<SensorSpec>& sensors) {
  StateFeedbackDesign d;
  d.setpoint = spec.setpoint;
  d.method = spec.design;
  d.q_weight = Eigen::Map<const Eigen::VectorXd>(spec.q_weight.data(), static_cast<Eigen::Index>(spec.q_weight.size()));
  d.r_weight = Eigen::Map<const Eigen::VectorXd>(spec.r_weight.data(), static_cast<Eigen::Index>(spec.r_weight.size()));
  d.poles = complex_vector(spec.poles);
  d.pure_damping = spec.pure_damping;
  d.decentralised = spec.decentralised;
  d.rate = spec.rate;
  d.outputs = spec.observer_outputs;
  if (!d.outputs.empty()) d.output_map = sensor_output_map(sensors, d.outputs);
  d.observer_poles = complex_vector(spec.observer_poles);
  d.observer_speed = spec.observer_speed;
  d.observer_warmup = spec.observer_warmup;
  return std::make_unique<StateFeedback>(std::move(d));
}

JointReference quintic_of(const ControllerSpec& spec) {
  const auto vec = [](const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())); };
  return quintic_reference(vec(spec.reference_from), vec(spec.reference_to), spec.reference_start, spec.reference_duration);
}

std::unique_ptr<Controller> make_inversion(const ControllerSpec& spec) {
  InversionGains g;
  g.kp = spec.kp;
  g.kd = spec.kd;
  g.setpoint = spec.setpoint;
  if (spec.quintic) g.reference = quintic_of(spec);
  g.output = spec.output;
  g.rate = spec.rate;
  return std::make_unique<Inversion>(std::move(g));
}

std::unique_ptr<Controller> make_inversion_feedforward(const ControllerSpec& spec, const Plant* plant) {
  if (!plant) throw InputError("controller 'inversion_feedforward': its nominal needs the arm's model (make_controller's plant)");
  if (!spec.quintic) throw InputError("controller 'inversion_feedforward': needs a reference");
  InversionFeedforwardGains g;
  g.kp = spec.kp;
  g.kd = spec.kd;
  g.scheduled = spec.scheduled_gains;
  g.nominal = inversion_nominal(*plant, quintic_of(spec), spec.nominal_duration, spec.rate);
  return std::make_unique<InversionFeedforward>(std::move(g));
}

}  // namespace

std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, const std::vector<SensorSpec>& sensors,
                                            const Plant* plant) {
  switch (spec.kind) {
    case ControllerKind::None: return nullptr;
    case ControllerKind::JointPd: return make_joint_pd(spec);
    case ControllerKind::StateFeedback: return make_state_feedback(spec, sensors);
    case ControllerKind::Inversion: return make_inversion(spec);
    case ControllerKind::InversionFeedforward: return make_inversion_feedforward(spec, plant);
    case ControllerKind::TwoTimeScale: {
      TwoTimeScaleGains g;
      g.kp = spec.kp;
      g.kd = spec.kd;
      g.setpoint = spec.setpoint;
      if (spec.quintic) g.reference = quintic_of(spec);
      g.fast_poles = complex_vector(spec.fast_poles);
      g.fast_damping = spec.fast_damping;
      g.fast_rate_from_deflection = spec.fast_rate_from_deflection;
      g.rate = spec.rate;
      return std::make_unique<TwoTimeScale>(std::move(g));
    }
    case ControllerKind::TipRegulation: {
      TipRegulationGains g;
      g.tip = Eigen::Vector2d(spec.tip.at(0), spec.tip.at(1));
      g.kp = spec.kp;
      g.kd = spec.kd;
      g.rate = spec.rate;
      g.elbow_positive = spec.elbow_positive;
      return std::make_unique<TipRegulation>(std::move(g));
    }
  }
  return nullptr;
}

}  // namespace flexlink
