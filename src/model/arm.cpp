#include "flexlink/model/arm.hpp"

namespace flexlink {

ArmSpec with_rotor_inertia(const ArmSpec& arm) {
  ArmSpec out = arm;
  for (std::size_t j = 0; j < out.joints.size() && j < out.links.size(); ++j) {
    MotorSpec& m = out.joints[j].motor;
    if (!m.active()) continue;
    out.links[j].hub.inertia += m.gear_ratio * m.gear_ratio * m.rotor_inertia;
    m.rotor_inertia = 0.0;  // now in the hub: folding twice adds nothing
  }
  return out;
}

}  // namespace flexlink
