#!/usr/bin/env python3
"""The De Luca-Panzer arm in Exudyn (ANCF Cable2D), the peer of flexlink's one-link simulation.

A rigid hub (J_h = 1.95e-3 kg m^2) turns about the origin, the 0.7 m link (rho 2.975 kg/m, EI 2.4507 N m^2,
EA 1e7 N) is clamped to it at the axis, a 0.117 kg point mass sits at the tip, no gravity, no damping; the hub
torque is +M on [0, 1) s, -M on [1, 2) s, 0 after (M = 0.006274 N m: the linear regime). Generalised-alpha
without numerical damping, fixed step. Prints one line:
  exudyn elements=E dt=H t_end=T wall=W  (W the solve's wall time in s)
and writes t, theta_hub, w_tip (w = -x sin(theta) + y cos(theta), the tip normal to the hub frame) at 1 ms
to the CSV given. Written for scripts/bench_peers.sh; not part of flexlink.
"""
import argparse
import time

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (NodeRigidBody2D, ObjectRigidBody2D, MarkerBodyRigid, MarkerBodyPosition,
                                  MarkerNodePosition, ObjectJointRevolute2D, ObjectJointGeneric, NodePoint2D,
                                  ObjectMassPoint2D, LoadTorqueVector, ObjectGround, SensorNode, Cable2D)
from exudyn.beams import GenerateStraightLineANCFCable2D

p = argparse.ArgumentParser()
p.add_argument("--elements", type=int, default=16)
p.add_argument("--step", type=float, default=2.5e-4)
p.add_argument("--end", type=float, default=30.0)
p.add_argument("--torque", type=float, default=0.006274)
p.add_argument("--out", default="")
a = p.parse_args()

L, rho, EI, EA, J_hub, m_tip = 0.7, 2.975, 2.4507, 1.0e7, 1.95e-3, 0.117

SC = exu.SystemContainer()
mbs = SC.AddSystem()
ground = mbs.AddObject(ObjectGround(referencePosition=[0, 0, 0]))
n_hub = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0, 0, 0], initialVelocities=[0, 0, 0]))
o_hub = mbs.AddObject(ObjectRigidBody2D(physicsMass=1.0, physicsInertia=J_hub, nodeNumber=n_hub))
m_ground = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0, 0, 0]))
m_hub_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=o_hub, localPosition=[0, 0, 0]))
mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[m_ground, m_hub_pos]))

cable = Cable2D(physicsMassPerLength=rho, physicsBendingStiffness=EI, physicsAxialStiffness=EA, useReducedOrderIntegration=0)
nodes, elements, _, _, _ = GenerateStraightLineANCFCable2D(mbs, [0, 0, 0], [L, 0, 0], a.elements, cable)
# the link clamped to the hub: position and slope of its first node follow the hub (x, y and the z rotation)
m_hub_rigid = mbs.AddMarker(MarkerBodyRigid(bodyNumber=o_hub, localPosition=[0, 0, 0]))
m_cable0 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=elements[0], localPosition=[0, 0, 0]))
mbs.AddObject(ObjectJointGeneric(markerNumbers=[m_hub_rigid, m_cable0], constrainedAxes=[1, 1, 0, 0, 0, 1]))
# the tip mass, pinned to the last node
n_tip = mbs.AddNode(NodePoint2D(referenceCoordinates=[L, 0]))
o_tip = mbs.AddObject(ObjectMassPoint2D(physicsMass=m_tip, nodeNumber=n_tip))
m_tip_mass = mbs.AddMarker(MarkerBodyPosition(bodyNumber=o_tip, localPosition=[0, 0, 0]))
m_cable_end = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[-1]))
mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[m_cable_end, m_tip_mass]))


def torque(mbs, t, load):
    return [0, 0, a.torque if t < 1.0 else (-a.torque if t < 2.0 else 0.0)]


mbs.AddLoad(LoadTorqueVector(markerNumber=m_hub_rigid, loadVector=[0, 0, 1], loadVectorUserFunction=torque))
s_hub = mbs.AddSensor(SensorNode(nodeNumber=n_hub, outputVariableType=exu.OutputVariableType.Coordinates,
                                 storeInternal=True, writeToFile=False))
s_tip = mbs.AddSensor(SensorNode(nodeNumber=n_tip, outputVariableType=exu.OutputVariableType.Position,
                                 storeInternal=True, writeToFile=False))
mbs.Assemble()

settings = exu.SimulationSettings()
settings.timeIntegration.endTime = a.end
settings.timeIntegration.numberOfSteps = int(round(a.end / a.step))
settings.timeIntegration.generalizedAlpha.spectralRadius = 1.0
settings.timeIntegration.newton.relativeTolerance = 1e-6
settings.timeIntegration.newton.absoluteTolerance = 1e-7  # N: above the round-off floor of EA = 1e7 N (~5e-8)
settings.timeIntegration.verboseMode = 0
settings.solutionSettings.writeSolutionToFile = False
settings.solutionSettings.sensorsWritePeriod = 1e-3
settings.displayStatistics = False
settings.displayComputationTime = False

t0 = time.perf_counter()
mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
wall = time.perf_counter() - t0
print(f"exudyn elements={a.elements} dt={a.step:g} t_end={a.end:g} wall={wall:.4f}")

if a.out:
    hub = mbs.GetSensorStoredData(s_hub)  # t, x, y, phi
    tip = mbs.GetSensorStoredData(s_tip)  # t, x, y, z
    th = hub[:, 3]
    w = -tip[:, 1] * np.sin(th) + tip[:, 2] * np.cos(th)
    np.savetxt(a.out, np.column_stack([hub[:, 0], th, w]), delimiter=",", header="t,theta_hub,w_tip", comments="")
