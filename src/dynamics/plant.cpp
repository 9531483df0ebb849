#include "flexlink/dynamics/plant.hpp"

#include "flexlink/dynamics/multilink.hpp"
#include "flexlink/dynamics/one_link.hpp"
#include "flexlink/error.hpp"

namespace flexlink {

void Plant::throw_foreign_workspace() const {
  throw InputError("plant: the workspace was made by another plant (make_workspace() of the plant it evaluates)");
}

std::unique_ptr<Plant> make_plant(const ArmSpec& arm) {
  if (arm.links.empty()) throw InputError("arm: needs at least one link");
  // One link with the nonlinear options goes to the general model; otherwise the linear model (6.47)/(6.52).
  if (arm.links.size() == 1 && !arm.geometric_stiffening && arm.inertia_approximation == InertiaApproximation::Exact)
    return std::make_unique<OneLinkPlant>(arm);
  return std::make_unique<MultilinkPlant>(arm);  // (6.55)-(6.78)
}

}  // namespace flexlink
