#include "flexlink/io/make_controller.hpp"

#include <algorithm>
#include <cmath>

#include "flexlink/control/force_position.hpp"
#include "flexlink/control/inversion.hpp"
#include "flexlink/control/joint_pd.hpp"
#include "flexlink/control/nested_loop.hpp"
#include "flexlink/control/rig_feedback.hpp"
#include "flexlink/io/csv.hpp"
#include "flexlink/control/nonlinear_regulator.hpp"
#include "flexlink/control/state_feedback.hpp"
#include "flexlink/control/tip_regulation.hpp"
#include "flexlink/control/two_time_scale.hpp"
#include "flexlink/error.hpp"
#include "flexlink/sim/nominal.hpp"
#include "flexlink/sim/sensors.hpp"
#include "flexlink/traj/frequency_inversion.hpp"
#include "flexlink/traj/wiener_feedforward.hpp"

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
  return [sensors, pick, width = channels.size()](const Plant& plant, PlantWorkspace& ws, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                                  const Eigen::VectorXd& qdd, Eigen::Ref<Eigen::VectorXd> y) {
    Eigen::VectorXd encoder(plant.joints());
    for (int j = 0; j < plant.joints(); ++j) encoder(j) = plant.joint_angle(j, q);
    std::vector<double> all(width);
    read_sensors(plant, ws, sensors, q, qd, encoder, qdd, all.data());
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

// The exosystem of the section: its Fourier terms, or the periodic go-and-return of a smoothstep move (the move at
// `start`, the way back half a period later), fitted by fourier_fit().
Exosystem exosystem_of(const ControllerSpec& spec, int joints) {
  if (spec.go_and_return) {
    std::vector<OutputTrajectory> moves;
    for (double d : spec.move_displacement) moves.push_back(smooth_rest_to_rest(d, spec.move_duration, spec.move_order));
    const double P = spec.exo_period, t0 = spec.move_start;
    const auto y = [&](double t, Eigen::Ref<Eigen::VectorXd> v) {
      for (int j = 0; j < joints; ++j) {
        const OutputTrajectory& m = moves[static_cast<std::size_t>(j)];
        const double tau = (t - t0) - P * std::floor((t - t0) / P);  // time since the last go move
        v(j) = (m.value(tau) - m.value(0.0)) - (m.value(tau - 0.5 * P) - m.value(0.0));
      }
    };
    return fourier_fit(y, joints, P, spec.harmonics);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(spec.exo_cos.size());
  Eigen::MatrixXd a(n, joints), b(n, joints);
  for (Eigen::Index k = 0; k < n; ++k)
    for (int j = 0; j < joints; ++j) {
      a(k, j) = spec.exo_cos[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)];
      b(k, j) = spec.exo_sin[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)];
    }
  return Exosystem(spec.exo_period, Eigen::Map<const Eigen::VectorXd>(spec.exo_offset.data(), joints), a, b);
}

// Feliu's nested loop: its references on the arm's model (with the tip mass set to `payload` for the feedforward, (37)),
// tabulated at the inner rate over the simulation; or the inner loop alone with a motor step.
std::unique_ptr<Controller> make_nested_loop(const ControllerSpec& spec, const Plant* plant) {
  const std::string who = "controller 'nested_loop': ";
  const auto* one = dynamic_cast<const OneLinkPlant*>(plant);
  if (!one) throw InputError(who + "its references are computed on the arm's one-link model (make_controller's plant)");
  NestedLoopGains g;
  const double duration = std::max(spec.nominal_duration, 1.0 / spec.rate);
  if (spec.motor_step) {
    auto r = std::make_shared<NestedLoopReference>();
    r->rate = spec.rate;
    r->motor = Eigen::VectorXd::Constant(1, spec.motor_step_size);
    r->motor_rate = Eigen::VectorXd::Zero(1);
    r->angle = r->angle_rate = Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(spec.masses.size()));
    g.reference = r;
    g.outer_loop = false;
  } else {
    ArmSpec arm = one->arm();
    if (spec.payload > 0.0) {
      if (arm.links[0].point_masses.empty()) throw InputError(who + "payload tunes the tip mass of a lumped arm: it has no point masses");
      arm.links[0].point_masses.back().mass = spec.payload;
    }
    const OneLinkPlant model(arm);
    const OutputTrajectory profile = quasi_parabolic_profile(spec.profile_displacement, spec.profile_acceleration,
                                                             spec.profile_snap, spec.profile_from);
    g.reference = std::make_shared<const NestedLoopReference>(nested_loop_reference(model, profile, spec.rate, duration));
  }
  g.outer_every = spec.outer_every;
  g.bandwidth = spec.bandwidth;
  g.damping = spec.damping;
  g.coulomb = spec.coulomb;
  g.coulomb_velocity = spec.coulomb_velocity;
  g.coupling = spec.coupling;
  g.rate_from_encoder = spec.rate_from_encoder;
  g.feedforward = spec.feedforward;
  g.q_weight = Eigen::Map<const Eigen::VectorXd>(spec.q_weight.data(), static_cast<Eigen::Index>(spec.q_weight.size()));
  g.r_weight = spec.r_weight.empty() ? 1.0 : spec.r_weight[0];
  g.masses = spec.masses;
  return std::make_unique<NestedLoop>(std::move(g));
}

// A rig's state feedback; its reference, when given, the recording's columns held from each sample (zero-order hold,
// the first value before the recording, the last after it).
std::unique_ptr<Controller> make_rig_feedback(const ControllerSpec& spec) {
  RigFeedbackGains g;
  for (const std::vector<double>& k : spec.rig_gains) g.K.emplace_back(k[0], k[1], k[2], k[3]);
  g.deflection = spec.deflection_channels;
  g.filter_frequency = spec.filter_frequency;
  g.filter_damping = spec.filter_damping;
  g.rate = spec.rate;
  g.setpoint = spec.setpoint;
  if (!spec.reference_file.empty()) {
    const CsvTable table = read_csv(spec.reference_file);
    const std::string origin = "controller 'rig_feedback': reference file '" + spec.reference_file + "'";
    auto t = std::make_shared<const std::vector<double>>(table.column("t", origin));
    if (t->empty()) throw InputError(origin + " has no rows");
    std::vector<std::vector<double>> cols;
    for (const std::string& c : spec.reference_columns) cols.push_back(table.column(c, origin));
    auto values = std::make_shared<const std::vector<std::vector<double>>>(std::move(cols));
    g.reference = [t, values](double time, Eigen::Ref<Eigen::VectorXd> th, Eigen::Ref<Eigen::VectorXd> thd, Eigen::Ref<Eigen::VectorXd> thdd) {
      // the recording's own time: t − t_0 of the simulation is t of the file minus its first time
      const double at = time + t->front();
      const auto it = std::upper_bound(t->begin(), t->end(), at + 1e-9);
      const std::size_t k = it == t->begin() ? 0 : static_cast<std::size_t>(it - t->begin()) - 1;
      for (Eigen::Index j = 0; j < th.size(); ++j) th(j) = (*values)[static_cast<std::size_t>(j)][k];
      thd.setZero();
      thdd.setZero();
    };
  }
  return std::make_unique<RigFeedback>(std::move(g));
}

std::unique_ptr<Controller> make_force_position(const ControllerSpec& spec) {
  ForcePositionGains g;
  g.kp = spec.kp;
  g.kd = spec.kd;
  g.position_bandwidth = spec.bandwidth;
  g.position_damping = spec.damping;
  g.setpoint = spec.setpoint;
  g.surfaces = spec.force_surfaces;
  g.force_setpoint = spec.force_setpoint;
  g.force_gain = spec.force_gain;
  g.force_start = spec.force_start;
  g.fast = spec.fast_control;
  g.fast_damping = spec.fast_damping;
  g.filter_frequency = spec.fast_filter;
  g.design_in_contact = !spec.fast_design_free;
  g.chord_angles = spec.chord_angles;
  if (spec.fast_under_slow_loop) g.fast_model = ForcePositionGains::FastModel::SlowLoopClosed;
  g.rate = spec.rate;
  return std::make_unique<ForcePosition>(std::move(g));
}

std::unique_ptr<Controller> make_regulator(const ControllerSpec& spec, const Plant* plant) {
  if (!plant) throw InputError("controller 'nonlinear_regulator': π of (6.147) is solved on the arm's model (make_controller's plant)");
  NonlinearRegulatorGains g;
  g.reference = std::make_shared<const RegulatorReference>(*plant, exosystem_of(spec, plant->joints()), spec.regulator_output,
                                                           spec.degree);
  g.feedback = spec.regulator_feedback;
  g.kp = spec.kp;
  g.kd = spec.kd;
  g.q_weight = Eigen::Map<const Eigen::VectorXd>(spec.q_weight.data(), static_cast<Eigen::Index>(spec.q_weight.size()));
  g.r_weight = Eigen::Map<const Eigen::VectorXd>(spec.r_weight.data(), static_cast<Eigen::Index>(spec.r_weight.size()));
  g.rate = spec.rate;
  return std::make_unique<NonlinearRegulator>(std::move(g));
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
    case ControllerKind::NonlinearRegulator: return make_regulator(spec, plant);
    case ControllerKind::NestedLoop: return make_nested_loop(spec, plant);
    case ControllerKind::RigFeedback: return make_rig_feedback(spec);
    case ControllerKind::ForcePosition: return make_force_position(spec);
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
