#pragma once
// Arms from the seeds, built in code for the tests.
#include "flexlink/model/arm.hpp"
#include "flexlink/modes/beam_modes.hpp"

namespace flexlink::test {

//! De Luca-Panzer arm (seed 003 sect. 5): ℓ = 0.7 m, ρ = 2.975 kg/m, EI = 2.4507 N m², J_0 = 1.95e-3 kg m²,
//! M_p = 0.117 kg, J_p = 0.
inline ArmSpec deluca_panzer(int modes = 3, BasisKind basis = BasisKind::Unconstrained, double zeta = 0.0) {
  ArmSpec arm;
  LinkSpec l;
  l.length = 0.7;
  l.linear_density = 2.975;
  l.flexural_rigidity = 2.4507;
  l.hub.inertia = 1.95e-3;
  l.modes.basis = basis;
  l.modes.count = modes;
  l.modes.damping_ratio.assign(modes, zeta);
  arm.links.push_back(l);
  arm.joints.resize(1);
  arm.payload.mass = 0.117;
  return arm;
}

//! The same arm as the modal solver's parameters (hub base, or clamped), with a tip inertia J_p.
inline BeamParameters deluca_panzer_beam(bool clamped = false, double Jp = 0.0) {
  BeamParameters p;
  p.length = 0.7;
  p.linear_density = 2.975;
  p.flexural_rigidity = 2.4507;
  p.hub_inertia = 1.95e-3;
  p.tip_mass = 0.117;
  p.tip_inertia = Jp;
  p.base = clamped ? BeamBase::Clamped : BeamBase::Hub;
  return p;
}

//! A unit beam (ℓ = ρ = EI = 1) with the given ends.
inline BeamParameters unit_beam(BeamBase base, BeamTip tip = BeamTip::Loaded) {
  BeamParameters p;
  p.length = 1.0;
  p.linear_density = 1.0;
  p.flexural_rigidity = 1.0;
  p.base = base;
  p.tip = tip;
  return p;
}

//! A uniform link with a hub and `modes` modes of `kind`, each damped by ζ.
inline LinkSpec make_link(double l, double rho, double EI, double hub_mass, double hub_inertia, BasisKind kind, int modes,
                          double zeta = 0.0) {
  LinkSpec s;
  s.length = l;
  s.linear_density = rho;
  s.flexural_rigidity = EI;
  s.hub.mass = hub_mass;
  s.hub.inertia = hub_inertia;
  s.modes.basis = kind;
  s.modes.count = modes;
  s.modes.damping_ratio.assign(modes, zeta);
  return s;
}

//! A two-link arm in a vertical plane: 0.5 m and 0.4 m links (EI 8 and 5 N m², scaled by ei_scale), hubs, a 0.2 kg
//! payload.
inline ArmSpec two_link(BasisKind kind = BasisKind::Unconstrained, int modes = 2, double zeta = 0.0, double ei_scale = 1.0) {
  ArmSpec arm;
  arm.links.push_back(make_link(0.5, 1.2, 8.0 * ei_scale, 0.5, 0.01, kind, modes, zeta));
  arm.links.push_back(make_link(0.4, 0.8, 5.0 * ei_scale, 0.3, 0.002, kind, modes, zeta));
  arm.joints.resize(2);
  arm.payload.mass = 0.2;
  arm.payload.inertia = 0.001;
  arm.gravity = {0.0, -9.81};
  return arm;
}

//! Three links with three bases (pinned-free has φ'(0) ≠ 0: hub angle and input map differ), tilted gravity.
inline ArmSpec three_link() {
  ArmSpec arm;
  arm.links.push_back(make_link(0.6, 1.5, 12.0, 0.4, 0.02, BasisKind::Unconstrained, 2));
  arm.links.push_back(make_link(0.45, 1.0, 6.0, 0.25, 0.004, BasisKind::PinnedFree, 2));
  arm.links.push_back(make_link(0.3, 0.6, 3.0, 0.15, 0.001, BasisKind::Constrained, 1));
  arm.joints.resize(3);
  arm.payload.mass = 0.1;
  arm.payload.inertia = 5e-4;
  arm.gravity = {2.0, -9.5};
  return arm;
}

}  // namespace flexlink::test
