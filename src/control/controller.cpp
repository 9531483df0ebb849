#include "flexlink/control/controller.hpp"

#include <algorithm>
#include <cmath>

#include "flexlink/error.hpp"

namespace flexlink {

void check_controller(const Controller& c, const std::vector<std::string>& measured_channels, bool full_state_available,
                      int contact_surfaces) {
  const std::string who = "controller '" + c.name() + "': ";
  const double rate = c.rate();
  if (!std::isfinite(rate) || rate < 0.0)
    throw InputError(who + "a sampled controller needs a rate > 0 Hz (0 for a continuous law), got " + std::to_string(rate));
  const ControllerReads r = c.reads();
  if (r.full_state && !full_state_available)
    throw InputError(who + "reads the full model state, which this arm does not measure");
  if (r.contact_forces && contact_surfaces <= 0)
    throw InputError(who + "reads contact forces, but there is no contact surface (add a contact section)");
  for (const std::string& s : r.sensors)
    if (std::find(measured_channels.begin(), measured_channels.end(), s) == measured_channels.end()) {
      std::string list;
      for (const std::string& m : measured_channels) list += (list.empty() ? "" : ", ") + m;
      throw InputError(who + "reads sensor '" + s + "', which the scenario does not measure (sensors: " +
                       (list.empty() ? "none" : list) + ")");
    }
}

void size_measurement(const Controller& c, const Plant& plant, Measurement& m) {
  const int n = plant.joints(), nq = plant.dofs();
  m.joint_angle = Eigen::VectorXd::Zero(n);
  m.joint_rate = Eigen::VectorXd::Zero(n);
  m.sensors = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.reads().sensors.size()));
  m.q = Eigen::VectorXd::Zero(nq);
  m.qd = Eigen::VectorXd::Zero(nq);
}

}  // namespace flexlink
