#pragma once
// Internal (truth plants): the exact curvature's bending energy U_4 = ½∫EI w''²w'² of one link's Hermite elements
// and its force, by 5-point Gauss per element (exact: degree 6). Shared by the one- and two-link truth.

#include <Eigen/Core>
#include <vector>

#include "truth/detail/truth_gauss.hpp"

namespace flexlink::detail {

//! f += ∂U_4/∂a over `h.size()` elements (lengths h, rigidities ei); dof(e, k) the coordinate of element e's local
//! dof k in a (−1: clamped), hermite(e, ξ, N, N', N'') its shapes. Returns U_4.
template <class Dof, class Hermite>
double add_curvature_force(const std::vector<double>& h, const std::vector<double>& ei, Dof dof, Hermite hermite,
                           const Eigen::Ref<const Eigen::VectorXd>& a, Eigen::Ref<Eigen::VectorXd> f) {
  double u = 0.0;
  Eigen::Vector4d N, dN, ddN, ae;
  for (int e = 0; e < static_cast<int>(h.size()); ++e) {
    for (int k = 0; k < 4; ++k) ae(k) = dof(e, k) >= 0 ? a(dof(e, k)) : 0.0;
    for (int g = 0; g < 5; ++g) {
      hermite(e, 0.5 * (1.0 + kG5x[g]), N, dN, ddN);
      const double wt = 0.5 * kG5w[g] * h[e] * ei[e], wp = dN.dot(ae), wpp = ddN.dot(ae);
      u += 0.5 * wt * wpp * wpp * wp * wp;
      const double c2 = wt * wpp * wp * wp, c1 = wt * wpp * wpp * wp;
      for (int k = 0; k < 4; ++k)
        if (dof(e, k) >= 0) f(dof(e, k)) += c2 * ddN(k) + c1 * dN(k);
    }
  }
  return u;
}

}  // namespace flexlink::detail
