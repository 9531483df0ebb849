#pragma once
/// \file motor.hpp
/// A DC motor driving a joint through a gearbox, as real rigs are driven: by a current (a current amplifier, with an
/// optional first-order current-loop lag) or by a voltage (armature circuit L di/dt = v − R i − K_e N θ̇). The joint
/// receives τ = η N K_t i; the rotor turns with the hub, so its inertia reflected through the gear, N² J_r, adds to
/// the hub's (with_rotor_inertia()). With L = 0 a voltage drive is the current (v − K_e N θ̇)/R: a torque
/// η N K_t v/R and the back-EMF damping η N² K_t K_e/R on the joint rate.

namespace flexlink {

enum class MotorCommand {
  Current,  ///< the joint's command (input + controller) is the armature current [A]
  Voltage,  ///< the joint's command is the armature voltage [V]
};

struct MotorSpec {
  double torque_constant = 0.0;  //!< K_t [N m/A]; 0 = no motor (the command is the joint torque)
  double back_emf = 0.0;         //!< K_e [V s/rad] (SI: equal to K_t for an ideal motor)
  double resistance = 0.0;       //!< R [Ω] (voltage drives)
  double inductance = 0.0;       //!< L [H] (voltage drives; 0 = the current follows the voltage at once)
  double gear_ratio = 1.0;       //!< N: motor angle = N × joint angle
  double efficiency = 1.0;       //!< η ∈ (0, 1] of the gearbox (the same both ways)
  double rotor_inertia = 0.0;    //!< J_r [kg m²] on the motor shaft
  double current_limit = 0.0;    //!< |i| ≤ limit [A] (0 = none): the amplifier's saturation
  double voltage_limit = 0.0;    //!< |v| ≤ limit [V] (0 = none)
  double current_lag = 0.0;      //!< T_i [s] of a current drive's loop, T_i i̇ = i_c − i (0 = none)
  MotorCommand command = MotorCommand::Current;
  bool active() const { return torque_constant > 0.0; }
  //! η N K_t: joint torque per ampere [N m/A].
  double joint_torque_per_ampere() const { return efficiency * gear_ratio * torque_constant; }
  //! The back-EMF damping of a voltage drive without inductance, η N² K_t K_e / R [N m s/rad] (0 for current drives).
  double back_emf_damping() const {
    return command == MotorCommand::Voltage && resistance > 0.0
               ? efficiency * gear_ratio * gear_ratio * torque_constant * back_emf / resistance
               : 0.0;
  }
};

}  // namespace flexlink
