#include "flexlink/sim/sensors.hpp"

namespace flexlink {

std::vector<std::string> sensor_columns(const std::vector<SensorSpec>& sensors) {
  std::vector<std::string> names;
  for (const SensorSpec& s : sensors) {
    if (s.kind == SensorKind::TipPosition) {
      names.push_back(s.name + "_x");
      names.push_back(s.name + "_y");
    } else {
      names.push_back(s.name);
    }
  }
  return names;
}

bool reads_acceleration(const std::vector<SensorSpec>& sensors) {
  for (const SensorSpec& s : sensors)
    if (s.kind == SensorKind::TipAcceleration) return true;
  return false;
}

void read_sensors(const Plant& plant, const std::vector<SensorSpec>& sensors, const VecRef& q, const VecRef& qd,
                  const VecRef& encoder_angle, const VecRef& qdd, double* out) {
  std::size_t c = 0;
  for (const SensorSpec& sen : sensors) {
    auto put = [&](double value) { out[c++] = sen.gain * value + sen.bias; };
    switch (sen.kind) {
      case SensorKind::JointAngle: put(encoder_angle(sen.joint - 1)); break;
      case SensorKind::Strain: put(0.0 - sen.half_thickness * plant.curvature(sen.link - 1, sen.position, q)); break;
      case SensorKind::TipAcceleration: put(plant.tip_normal_acceleration(sen.link - 1, q, qd, qdd)); break;
      case SensorKind::TipPosition: {
        const Eigen::Vector2d p = plant.point_position(sen.link - 1, plant.basis(sen.link - 1).length(), q);
        put(p.x());
        put(p.y());
        break;
      }
    }
  }
}

}  // namespace flexlink
