#include "flexlink/sim/sensors.hpp"

#include <cmath>

#include "flexlink/error.hpp"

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

double strain_deflection(const SensorSpec& s, double length, double curvature) {
  // a static tip load bends the link as w = F x²(3ℓ − x)/(6EI): w(ℓ)/ℓ = ℓ w''(0)/3, so ℓ/(3h) rad per unit strain
  const double c = s.calibration > 0.0 ? s.calibration : length / (3.0 * s.half_thickness);
  const double angle = c * s.half_thickness * curvature;
  return s.deflection_metres ? length * angle : angle;
}

EncoderCalibration::EncoderCalibration(const std::vector<SensorSpec>& sensors, int joints)
    : gain_(static_cast<std::size_t>(joints), 1.0), bias_(static_cast<std::size_t>(joints), 0.0) {
  for (const SensorSpec& sen : sensors) {
    const int index = sen.kind == SensorKind::JointAngle ? sen.joint : sen.link;
    if (index < 1 || index > joints) throw InputError("sensor '" + sen.name + "': joint/link " + std::to_string(index) + " out of range");
    if (sen.kind == SensorKind::JointAngle) gain_[static_cast<std::size_t>(index - 1)] = sen.gain, bias_[static_cast<std::size_t>(index - 1)] = sen.bias;
  }
}

double point_angle(const Plant& plant, PlantWorkspace& ws, int link, double x, const VecRef& q) {
  // the link's base frame: the same arm with this link's deflection removed (its own δ do not move its base)
  thread_local Eigen::VectorXd rigid;
  rigid = q;
  int at = plant.joints();
  for (int i = 0; i < link; ++i) at += plant.basis(i).size();
  rigid.segment(at, plant.basis(link).size()).setZero();
  const Eigen::Vector2d base = plant.point_position(ws, link, 0.0, q);
  const Eigen::Vector2d chord = plant.point_position(ws, link, x, rigid) - plant.point_position(ws, link, 0.0, rigid);
  const Eigen::Vector2d d = plant.point_position(ws, link, x, q) - base;
  const Eigen::Vector2d normal(-chord.y(), chord.x());
  return std::atan2(chord.y(), chord.x()) + d.dot(normal) / chord.squaredNorm();  // α + w(x)/x
}

void read_sensors(const Plant& plant, PlantWorkspace& ws, const std::vector<SensorSpec>& sensors, const VecRef& q, const VecRef& qd,
                  const VecRef& encoder_angle, const VecRef& qdd, double* out) {
  std::size_t c = 0;
  for (const SensorSpec& sen : sensors) {
    auto put = [&](double value) {
      const double v = sen.gain * value + sen.bias;
      out[c++] = sen.resolution > 0.0 ? sen.resolution * std::round(v / sen.resolution) : v;
    };
    switch (sen.kind) {
      case SensorKind::JointAngle: put(encoder_angle(sen.joint - 1)); break;
      case SensorKind::Strain: put(0.0 - sen.half_thickness * plant.curvature(ws, sen.link - 1, sen.position, q)); break;
      case SensorKind::TipAcceleration: put(plant.tip_normal_acceleration(ws, sen.link - 1, q, qd, qdd)); break;
      case SensorKind::TipPosition: {
        const Eigen::Vector2d p = plant.point_position(ws, sen.link - 1, plant.basis(sen.link - 1).length(), q);
        put(p.x());
        put(p.y());
        break;
      }
      case SensorKind::PointAngle: put(point_angle(plant, ws, sen.link - 1, sen.position, q)); break;
      case SensorKind::Deflection: put(strain_deflection(sen, plant.basis(sen.link - 1).length(), plant.curvature(ws, sen.link - 1, sen.position, q))); break;
    }
  }
}

}  // namespace flexlink
