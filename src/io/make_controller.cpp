#include "flexlink/io/make_controller.hpp"

#include "flexlink/control/joint_pd.hpp"

namespace flexlink {

std::unique_ptr<Controller> make_controller(const ControllerSpec& spec) {
  if (spec.kind == ControllerKind::None) return nullptr;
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

}  // namespace flexlink
