#include "flexlink/modes/make_basis.hpp"

#include "flexlink/error.hpp"
#include "flexlink/modes/beam_modes.hpp"
#include "flexlink/modes/fem_modes.hpp"
#include "flexlink/modes/lumped_modes.hpp"
#include "flexlink/modes/polynomial_modes.hpp"

namespace flexlink {

TipLoad tip_load(const ArmSpec& arm, int i) {
  TipLoad load;
  const int n = static_cast<int>(arm.links.size());
  double x0 = 0.0;  // distance of the current distal joint from link i's tip
  for (int k = i + 1; k < n; ++k) {
    const LinkSpec& l = arm.links[k];
    double m = l.hub.mass, s = 0.0, J = l.hub.inertia;  // about the joint of link k
    if (l.sections.empty()) {
      m += l.linear_density * l.length;
      s += l.linear_density * l.length * l.length / 2.0;
      J += l.linear_density * l.length * l.length * l.length / 3.0;
    } else {
      for (const LinkSection& sec : l.sections) {
        const double a = sec.start, b = sec.end, r = sec.linear_density;
        m += r * (b - a);
        s += r * (b * b - a * a) / 2.0;
        J += r * (b * b * b - a * a * a) / 3.0;
      }
    }
    for (const PointMass& pm : l.point_masses) {
      m += pm.mass;
      s += pm.mass * pm.position;
      J += pm.mass * pm.position * pm.position;
    }
    // shift from link k's joint (at x0 beyond link i's tip) to link i's tip
    load.mass += m;
    load.first_moment += s + m * x0;
    load.inertia += J + 2.0 * x0 * s + m * x0 * x0;
    x0 += l.length;
  }
  const double mp = arm.payload.mass;
  load.mass += mp;
  load.first_moment += mp * x0;
  load.inertia += arm.payload.inertia + mp * x0 * x0;
  return load;
}

std::unique_ptr<ModalBasis> make_basis(const LinkSpec& link, const TipLoad& load) {
  BeamParameters p;
  p.length = link.length;
  p.linear_density = link.linear_density;
  p.flexural_rigidity = link.flexural_rigidity;
  p.hub_inertia = link.hub.inertia;
  p.tip_mass = load.mass;
  p.tip_first_moment = load.first_moment;
  p.tip_inertia = load.inertia;
  const int n = link.modes.count;
  switch (link.modes.basis) {
    case BasisKind::Constrained: p.base = BeamBase::Clamped; return std::make_unique<BeamModes>(p, n);
    case BasisKind::Unconstrained: p.base = BeamBase::Hub; return std::make_unique<BeamModes>(p, n);
    case BasisKind::PinnedFree: p.base = BeamBase::Pinned; return std::make_unique<BeamModes>(p, n);
    case BasisKind::PinnedPinned:
      // Rocco-Book: the chord frame; the tip is on the chord, so the load only adds rotary inertia.
      p.base = BeamBase::Pinned;
      p.tip = BeamTip::Pinned;
      p.tip_mass = p.tip_first_moment = 0.0;
      return std::make_unique<BeamModes>(p, n);
    case BasisKind::Polynomial:
      p.base = BeamBase::Clamped;
      return std::make_unique<PolynomialModes>(p, link.sections, n, link.functions);
    case BasisKind::Fem: {
      p.base = BeamBase::Clamped;
      FemParameters f;
      f.beam = p;
      f.sections = link.sections;
      if (link.elements > 0) f.elements = link.elements;
      return std::make_unique<FemModes>(f, n);
    }

    case BasisKind::Lumped:
      if (load.mass != 0.0 || load.inertia != 0.0)
        throw InputError("lumped basis: give the payload (or the rest of the arm) as a point mass at the tip");
      return std::make_unique<LumpedModes>(link.length, link.flexural_rigidity, link.point_masses);
  }
  throw InputError("unknown basis");
}

}  // namespace flexlink
