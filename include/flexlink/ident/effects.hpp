#pragma once
/// \file effects.hpp
/// The library of physics extensions the diagnosis fits (DESIGN.md "Diagnosis", step 3). Every effect is a
/// small parameterised change of a Scenario that the model really simulates — a scenario key, so that the
/// fitted scenario (fitted.yaml) reproduces the fit in flexsim — never a label.

#include <string>
#include <vector>

#include "flexlink/io/scenario.hpp"

namespace flexlink {

//! One fitted parameter of an effect, with the bounds of its search.
struct EffectParameter {
  std::string name;  //!< e.g. "torque", "ratio", "time_constant"
  std::string unit;  //!< SI unit as text ("N m", "s", "" for a ratio)
  double lower = 0.0, upper = 0.0;
  double guess = 0.0;  //!< a typical value, the default start of the fit
  bool log_scale = false;  //!< searched in log(value) (time constants, stiffnesses spanning decades)
  double null = 0.0;   //!< the value at which the effect is absent (or nearly: a bound), where screening starts
};

//! Which effect (the vocabulary of DESIGN.md, snake_case).
enum class EffectKind {
  CoulombFriction, ViscousFriction, StructuralDamping, PayloadMass, Gravity, ActuatorLag, TimeDelay,
  UnmodelledMode, JointCompliance, CentrifugalStiffening, StiffnessError, SensorGain, SensorBias, Backlash,
  DeadZone, Stiction,
};

//! A candidate extension of a nominal scenario. `sensor` names the channel of SensorGain / SensorBias.
struct Effect {
  EffectKind kind = EffectKind::CoulombFriction;
  std::string sensor;                   //!< SensorGain, SensorBias: the sensor's name
  std::vector<EffectParameter> params;  //!< what is fitted (may be empty: UnmodelledMode, CentrifugalStiffening)

  //! Vocabulary name ("coulomb_friction", ...).
  std::string name() const;
  //! Adds the effect with parameter values `p` (size params.size()) to `s` (joint 1 / the last link /
  //! the named sensor). Throws InputError when `p` is out of its bounds.
  void apply(Scenario& s, const std::vector<double>& p) const;
  //! One line saying what the effect is in the model (the scenario key it sets).
  std::string describe() const;
};

const char* to_string(EffectKind kind);

//! The candidates for a nominal scenario: every vocabulary effect that makes sense for it (no time_delay
//! with a controller in the loop, no unmodelled_mode beyond the basis, one sensor_gain/sensor_bias per
//! sensor, ...). The bounds are set from the nominal arm (e.g. payload up to the link mass).
std::vector<Effect> candidate_effects(const Scenario& nominal);

}  // namespace flexlink
