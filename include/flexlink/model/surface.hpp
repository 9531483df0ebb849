#pragma once
/// \file surface.hpp
/// A straight surface in the arm's plane (a wall seen edge-on) the tip can touch, Rocco-Book sect. 2.2 and 5.

#include <Eigen/Core>
#include <string>

namespace flexlink {

struct Surface {
  std::string name;                                   //!< in messages, the summary and nowhere else
  Eigen::Vector2d point = Eigen::Vector2d::Zero();    //!< a point of the surface [m]
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();  //!< towards the free side (normalised where it is used)
};

}  // namespace flexlink
