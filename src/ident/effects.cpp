#include "flexlink/ident/effects.hpp"

#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/dynamics/plant.hpp"
#include "flexlink/format.hpp"

namespace flexlink {

namespace {
constexpr double kStandardGravity = 9.81;
// The smoothing velocity the diagnosis gives a fitted Coulomb law: small against typical joint rates,
// large enough that the integrator does not crawl through every reversal.
constexpr double kFittedCoulombVelocity = 0.01;
}  // namespace

const char* to_string(EffectKind kind) {
  switch (kind) {
    case EffectKind::CoulombFriction: return "coulomb_friction";
    case EffectKind::ViscousFriction: return "viscous_friction";
    case EffectKind::StructuralDamping: return "structural_damping";
    case EffectKind::PayloadMass: return "payload_mass";
    case EffectKind::Gravity: return "gravity";
    case EffectKind::ActuatorLag: return "actuator_lag";
    case EffectKind::TimeDelay: return "time_delay";
    case EffectKind::UnmodelledMode: return "unmodelled_mode";
    case EffectKind::JointCompliance: return "joint_compliance";
    case EffectKind::CentrifugalStiffening: return "centrifugal_stiffening";
    case EffectKind::StiffnessError: return "stiffness_error";
    case EffectKind::SensorGain: return "sensor_gain";
    case EffectKind::SensorBias: return "sensor_bias";
    case EffectKind::Backlash: return "backlash";
    case EffectKind::DeadZone: return "dead_zone";
    case EffectKind::Stiction: return "stiction";
  }
  return "?";
}

std::string Effect::name() const { return to_string(kind); }

std::string Effect::describe() const {
  switch (kind) {
    case EffectKind::CoulombFriction: return "joint Coulomb friction F_c tanh(θ̇/0.01) (joints[0].friction.coulomb)";
    case EffectKind::ViscousFriction: return "joint viscous friction b θ̇ (joints[0].friction.viscous)";
    case EffectKind::StructuralDamping:
      return "Kelvin-Voigt structural damping D = (2ζ_1/ω_1c) K, ω_1c the first clamped frequency: ζ_j = ζ_1 ω_j/ω_1c added to every mode (modes.damping_ratio)";
    case EffectKind::PayloadMass: return "extra tip payload mass (payload.mass)";
    case EffectKind::Gravity: return "gravity in a plane tilted from the horizontal, g = (0, −9.81 sin tilt) (gravity)";
    case EffectKind::ActuatorLag:
      return "first-order actuator lag T_a τ̇ = u − τ (joints[0].actuator.lag; on a motor joint the current loop's lag motor.current_lag, "
             "or a voltage drive's L/R through motor.inductance)";
    case EffectKind::TimeDelay: return "pure delay of the applied torque (joints[0].actuator.delay)";
    case EffectKind::UnmodelledMode: return "one more mode of the last link's basis (modes.count + 1)";
    case EffectKind::JointCompliance:
      return "gearbox spring k to a motor inertia J_m, encoder on the motor (joints[0].actuator.joint_stiffness, motor_inertia)";
    case EffectKind::CentrifugalStiffening:
      return "axial foreshortening kept in the kinematics (dynamics.geometric_stiffening)";
    case EffectKind::StiffnessError: return "flexural rigidity EI scaled by a factor (links[].flexural_rigidity)";
    case EffectKind::SensorGain:
      return "calibration gain of sensor '" + sensor + "', negative when it reads with the opposite sign (sensors[].gain)";
    case EffectKind::SensorBias: return "offset of sensor '" + sensor + "' (sensors[].bias)";
    case EffectKind::Backlash: return "gearbox backlash (dead band) in a stiff gear spring (joints[0].actuator.backlash)";
    case EffectKind::DeadZone:
      return "actuator dead zone (joints[0].actuator.dead_zone); on a motor joint the amplifier's dead band on the command";
    case EffectKind::Stiction: return "Coulomb friction with a Stribeck breakaway excess (joints[0].friction.coulomb, stiction)";
  }
  return "";
}

void Effect::apply(Scenario& s, const std::vector<double>& p) const {
  if (p.size() != params.size())
    throw InputError(name() + ": " + std::to_string(p.size()) + " parameter values for " + std::to_string(params.size()));
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(p[i] >= params[i].lower && p[i] <= params[i].upper))
      throw InputError(name() + "." + params[i].name + " = " + format_number(p[i]) + " outside [" +
                       format_number(params[i].lower) + ", " + format_number(params[i].upper) + "]");
  ArmSpec& arm = s.arm;
  JointSpec& joint = arm.joints.at(0);
  LinkSpec& last = arm.links.back();
  auto sensor_spec = [&]() -> SensorSpec& {
    for (SensorSpec& x : s.sensors)
      if (x.name == sensor) return x;
    throw InputError(name() + ": no sensor named '" + sensor + "'");
  };
  switch (kind) {
    case EffectKind::CoulombFriction:
      joint.friction.coulomb += p[0];
      joint.friction.coulomb_velocity = kFittedCoulombVelocity;
      break;
    case EffectKind::ViscousFriction: joint.friction.viscous += p[0]; break;
    case EffectKind::StructuralDamping: {
      // Kelvin-Voigt: D = β K with β = 2ζ_1/ω_1c, ω_1c the link's first clamped (cantilever, with payload)
      // frequency, so each mode of the model's basis gets ζ_j = ζ_1 ω_j/ω_1c on top of its nominal ζ.
      const auto plant = make_plant(arm);
      for (std::size_t i = 0; i < arm.links.size(); ++i) {
        ArmSpec clamped = arm;
        clamped.links[i].modes.basis = BasisKind::Constrained;
        clamped.links[i].modes.count = 1;
        clamped.links[i].modes.damping_ratio.assign(1, 0.0);
        const double w1c = make_plant(clamped)->basis(static_cast<int>(i)).omega(0);
        const ModalBasis& b = plant->basis(static_cast<int>(i));
        ModesSpec& m = arm.links[i].modes;
        m.damping_ratio.resize(static_cast<std::size_t>(m.count), 0.0);
        for (int j = 0; j < m.count; ++j) m.damping_ratio[j] += p[0] * b.omega(j) / w1c;
      }
      break;
    }
    case EffectKind::PayloadMass: arm.payload.mass += p[0]; break;
    case EffectKind::Gravity: arm.gravity = Eigen::Vector2d(0.0, -kStandardGravity * std::sin(p[0])); break;
    case EffectKind::ActuatorLag:
      // on a DC-motor joint the drive's own lag: a current drive's loop lag, a voltage drive's armature L/R
      if (!joint.motor.active()) joint.actuator.lag = p[0];
      else if (joint.motor.command == MotorCommand::Current) joint.motor.current_lag = p[0];
      else joint.motor.inductance = p[0] * joint.motor.resistance;
      break;
    case EffectKind::TimeDelay: joint.actuator.delay = p[0]; break;
    case EffectKind::UnmodelledMode: {
      ModesSpec& m = last.modes;
      ++m.count;
      if (!m.damping_ratio.empty()) m.damping_ratio.push_back(m.damping_ratio.back());
      break;
    }
    case EffectKind::JointCompliance:
      joint.actuator.joint_stiffness = p[0];
      joint.actuator.motor_inertia = p[1];
      break;
    case EffectKind::CentrifugalStiffening: arm.geometric_stiffening = true; break;
    case EffectKind::StiffnessError:
      for (LinkSpec& l : arm.links) {
        l.flexural_rigidity *= p[0];
        for (LinkSection& sec : l.sections) sec.flexural_rigidity *= p[0];
      }
      break;
    case EffectKind::SensorGain: sensor_spec().gain *= p[0]; break;
    case EffectKind::SensorBias: sensor_spec().bias += p[0]; break;
    case EffectKind::Backlash: {
      // A stiff gear spring (motor-hub resonance 10× the first flexible mode, J_m = 10 % of the hub) whose
      // dead band is fitted.
      const auto plant = make_plant(arm);
      const double w1 = plant->basis(0).size() > 0 ? plant->basis(0).omega(0) : 10.0;
      const double Jm = 0.1 * std::max(arm.links[0].hub.inertia, 1e-6);
      joint.actuator.motor_inertia = Jm;
      joint.actuator.joint_stiffness = Jm * (10.0 * w1) * (10.0 * w1);
      joint.actuator.backlash = p[0];
      break;
    }
    case EffectKind::DeadZone: joint.actuator.dead_zone = p[0]; break;
    case EffectKind::Stiction:
      joint.friction.coulomb += p[0];
      joint.friction.coulomb_velocity = kFittedCoulombVelocity;
      joint.friction.stiction = p[1];
      break;
  }
}

std::vector<Effect> candidate_effects(const Scenario& nominal) {
  const ArmSpec& arm = nominal.arm;
  const auto plant = make_plant(arm);
  double link_mass = 0.0, hub = 0.0;
  for (const LinkSpec& l : arm.links) {
    link_mass += l.linear_density * l.length;
    for (const PointMass& pm : l.point_masses) link_mass += pm.mass;
    hub += l.hub.inertia;
  }
  const double w1 = plant->basis(0).size() > 0 ? plant->basis(0).omega(0) : 10.0;  // [rad/s]
  const double torque_scale = 1.0;  // [N m] search range of friction-like torques
  const bool closed_loop = nominal.controller.kind != ControllerKind::None;
  std::vector<Effect> out;
  auto add = [&](EffectKind k, std::vector<EffectParameter> p, std::string sensor = {}) {
    Effect e;
    e.kind = k;
    e.params = std::move(p);
    e.sensor = std::move(sensor);
    out.push_back(std::move(e));
  };
  add(EffectKind::CoulombFriction, {{"torque", "N m", 0.0, torque_scale, 0.01}});
  // null values (the effect absent) default to 0 (EffectParameter::null); the others are set below
  add(EffectKind::ViscousFriction, {{"coefficient", "N m s/rad", 0.0, 1.0, 1e-3}});
  add(EffectKind::StructuralDamping, {{"ratio", "", 0.0, 0.3, 0.01}});
  add(EffectKind::PayloadMass, {{"mass", "kg", -arm.payload.mass, std::max(link_mass, arm.payload.mass), 0.05 * link_mass}});
  add(EffectKind::Gravity, {{"tilt", "rad", -1.5, 1.5, 0.05}});
  add(EffectKind::ActuatorLag, {{"time_constant", "s", 1e-4, 0.3, 5e-3, true, 1e-4}});
  if (!closed_loop) add(EffectKind::TimeDelay, {{"delay", "s", 0.0, 0.1, 2e-3}});
  if (arm.links.back().modes.basis != BasisKind::Lumped) add(EffectKind::UnmodelledMode, {});
  add(EffectKind::JointCompliance, {{"stiffness", "N m/rad", 0.01 * hub * w1 * w1, 1e4 * hub * w1 * w1, hub * w1 * w1, true, 1e4 * hub * w1 * w1},
                                    {"motor_inertia", "kg m^2", 1e-3 * hub, 10.0 * hub, 0.3 * hub, true, 1e-3 * hub}});
  add(EffectKind::CentrifugalStiffening, {});
  add(EffectKind::StiffnessError, {{"factor", "", 0.5, 1.5, 1.0, false, 1.0}});
  for (const SensorSpec& sen : nominal.sensors) {
    if (sen.kind == SensorKind::TipPosition) continue;  // two columns; gain/bias per column not modelled
    // negative gains too: a channel logged with the opposite sign convention (a strain gauge wired the other
    // way round) is the most common calibration mismatch of real rigs
    add(EffectKind::SensorGain, {{"gain", "", -1.5, 1.5, 1.0, false, 1.0}}, sen.name);
    add(EffectKind::SensorBias, {{"bias", "", -1.0, 1.0, 0.0}}, sen.name);  // bounds set from the recording
  }
  add(EffectKind::Backlash, {{"gap", "rad", 1e-5, 0.05, 1e-3, true, 1e-5}});
  // on a DC-motor joint the dead band of the amplifier, in the command's unit
  const MotorSpec& motor = arm.joints.at(0).motor;
  // (symmetric: a width on each side was tried on the SRV02 run and ended at (0.208, 0) V, held-out NRMSE 0.852 against
  // the symmetric band's 0.707 — its only negative step lies in a held-out block, so the training data barely see
  // the band below zero; scenarios can state an asymmetric band, dead_zone: [above, below])
  add(EffectKind::DeadZone, {{"width", !motor.active() ? "N m" : motor.command == MotorCommand::Voltage ? "V" : "A", 0.0, torque_scale, 0.01}});
  add(EffectKind::Stiction, {{"coulomb", "N m", 0.0, torque_scale, 0.01}, {"breakaway", "N m", 0.0, torque_scale, 0.01}});
  return out;
}

}  // namespace flexlink
