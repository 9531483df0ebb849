// 01 — the modes of an arm: the De Luca-Panzer link (seed 003) built in code, its first three frequencies
// (4.05, 12.34, 22.87 Hz) and the mode shapes' tip values.
#include <cmath>
#include <cstdio>
#include <flexlink/flexlink.hpp>

int main() {
  flexlink::LinkSpec link;
  link.length = 0.7;                // m
  link.linear_density = 2.975;      // kg/m
  link.flexural_rigidity = 2.4507;  // N m²
  link.hub.inertia = 1.95e-3;       // kg m²
  link.modes.basis = flexlink::BasisKind::Unconstrained;
  link.modes.count = 3;
  flexlink::ArmSpec arm;
  arm.links = {link};
  arm.joints.resize(1);
  arm.payload.mass = 0.117;  // kg
  const auto plant = flexlink::make_plant(arm);
  const flexlink::ModalBasis& basis = plant->basis(0);
  for (int j = 0; j < basis.size(); ++j)
    std::printf("mode %d: %.4f Hz, phi(l) = %.4f\n", j + 1, basis.omega(j) / (2 * M_PI), basis.shape(link.length)(j));
  return std::abs(basis.omega(0) / (2 * M_PI) - 4.05) < 0.01 ? 0 : 1;
}
