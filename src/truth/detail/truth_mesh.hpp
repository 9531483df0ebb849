#pragma once
/// \file truth_mesh.hpp
/// The truth plants' element mesh of one link (internal, shared by the one- and two-link truth): the link's
/// sections (uniform = one) with `elements` Hermite elements shared out greedily to the longest, every section
/// end a node (as FemModes).

#include <string>
#include <vector>

#include "flexlink/model/arm.hpp"

namespace flexlink::detail {

struct ElementMesh {
  std::vector<double> nodes;  //!< elements + 1, from 0 to `length`
  std::vector<double> rho;    //!< per element [kg/m]
  std::vector<double> ei;     //!< per element, × the stiffness factor [N m²]
  std::vector<double> h;      //!< element lengths [m]
};

//! InputError "PREFIXlinear density must be > 0 …", "PREFIXEI must be > 0 …", "PREFIXsection S has no length".
ElementMesh element_mesh(const LinkSpec& link, double length, int elements, double ei_factor, const std::string& prefix);

}  // namespace flexlink::detail
