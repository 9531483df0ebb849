// Spellings of enums as the scenario contract writes them.
#include "flexlink/model/arm.hpp"

namespace flexlink {

const char* to_string(BasisKind kind) {
  switch (kind) {
    case BasisKind::Constrained: return "constrained";
    case BasisKind::Unconstrained: return "unconstrained";
    case BasisKind::PinnedPinned: return "pinned_pinned";
    case BasisKind::PinnedFree: return "pinned_free";
    case BasisKind::Polynomial: return "polynomial";
    case BasisKind::Fem: return "fem";
    case BasisKind::Lumped: return "lumped";
  }
  return "?";
}

}  // namespace flexlink
