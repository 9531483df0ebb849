#pragma once
/// \file setup.hpp
/// What a simulation starts from and records besides the plant and the controller: the initial state, an
/// open-loop input and the sensors (plain structs; the scenario's sections of the same names are these).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "flexlink/model/surface.hpp"

namespace flexlink {

//! Initial state; every vector is optional and defaults to zeros of the right size.
struct InitialSpec {
  std::vector<double> theta;      //!< θ_i(0) [rad], one per joint
  std::vector<double> theta_dot;  //!< θ̇_i(0) [rad/s]
  std::vector<double> delta;      //!< δ(0) in the order of q (link 1's modes, then link 2's ...)
  std::vector<double> delta_dot;  //!< δ̇(0)
};

enum class InputKind {
  None,      ///< no open-loop torque
  Function,  ///< a function of time set from C++ (e.g. a planned trajectory's torque)
  Step,   ///< u = amplitude for t ≥ start
  Pulse,  ///< u = amplitude for start ≤ t < start + duration
  File,   ///< replayed samples (`times`, `samples`), zero-order hold or linear interpolation between them
};
enum class Interpolation { Zoh, Linear };

//! Open-loop joint torque (added to the controller's output when both are given).
struct InputSpec {
  InputKind kind = InputKind::None;
  std::vector<double> amplitude;  //!< [N m], one per joint (Step, Pulse)
  double start = 0.0;             //!< [s] (Step, Pulse)
  double duration = 0.0;          //!< [s] (Pulse)
  std::string file;               //!< CSV path, resolved relative to the scenario's folder (File)
  std::vector<std::string> columns;  //!< one column per joint (File; `column:` in YAML, string or list)
  //! File: the sample times and one vector per joint; io/run.hpp's read_input_file() fills them from `file`
  //! (simulation_setup() does), or set them directly.
  std::vector<double> times;
  std::vector<std::vector<double>> samples;
  Interpolation interpolation = Interpolation::Zoh;
  std::function<void(double, Eigen::Ref<Eigen::VectorXd>)> function;  //!< u(t) (Function)
  std::vector<double> function_breakpoints;  //!< times where `function` is not smooth (Function)
  bool function_piecewise_constant = false;  //!< `function` is constant between its breakpoints (a held sample)
};

enum class SensorKind {
  JointAngle,       ///< θ_j (the hub angle)
  Strain,           ///< bending strain on the link's +y surface, ε = −h w''(x)
  TipAcceleration,  ///< absolute tip acceleration along the link normal at the tip (no gravity pick-up)
  TipPosition,      ///< tip position, columns NAME_x and NAME_y
  PointAngle,       ///< angle of the point at `position` on a link about its joint (a camera on a marker)
  Deflection,       ///< the tip's deflection angle from a strain gauge at `position`: calibration · h w''(x) [rad]
                    ///< (Quanser FLEXGAGE style), or the tip deflection ℓ · that [m] (`deflection_metres`)
};

struct SensorSpec {
  std::string name;  //!< also its CSV column (or column prefix for tip_position)
  SensorKind kind = SensorKind::JointAngle;
  int joint = 1;                 //!< 1-based (JointAngle)
  int link = 1;                  //!< 1-based (Strain, TipAcceleration, TipPosition, PointAngle)
  double position = 0.0;         //!< x along the link [m] (Strain, PointAngle)
  double half_thickness = 0.0;   //!< h [m] (Strain)
  double gain = 1.0;             //!< the sensor reads gain · value + bias (a calibration error)
  double bias = 0.0;             //!< [the sensor's unit]
  double calibration = 0.0;      //!< Deflection: rad per unit strain (the static cantilever's ℓ/(3h) when 0)
  bool deflection_metres = false;  //!< Deflection: the tip deflection [m] instead of its angle
  double resolution = 0.0;       //!< readings rounded to a multiple of it (a logger's decimals, an ADC step); 0 = none
};

//! How constrained motion is integrated (sim/simulate.hpp, "Contact").
enum class ContactMethod {
  Partitioned,  ///< the reduced ODE (9) in z = (q_r2, q_f) on CVODE, q_r1 = Ω(z) by Newton at every evaluation
  Dae,          ///< the stabilised index-2 DAE (GGL) of (4) on IDA: (q, v, λ, μ) with Φ = 0 and A v = 0
};

//! A surface and whether the run starts with the tip on it.
struct ContactSurface {
  Surface surface;
  bool in_contact = false;  //!< the tip starts on it (InputError with the gap when it is farther than `tolerance`)
  int dependent = 0;        //!< the joint q_r1 (1-based) solved from Φ = 0 while on it; 0: the best-conditioned one
  bool bilateral = false;   //!< the surface holds the tip both ways (a slot or rail): contact never breaks
};

//! The `contact` section: surfaces the tip may touch, make and break by root finding (Rocco-Book (3)-(10)).
struct ContactSpec {
  std::vector<ContactSurface> surfaces;  //!< empty: free motion only
  ContactMethod method = ContactMethod::Partitioned;
  double restitution = 0.0;     //!< Newton's impact law v_n⁺ = −e v_n⁻; 0 is plastic (the tip stays on)
  double tolerance = 1e-6;      //!< [m] a tip starting `in_contact` this close is moved onto the surface
  bool active() const { return !surfaces.empty(); }
};

}  // namespace flexlink
