"""OpenSim 4.6 twin of the robot-driven ankle: the reference for ligsim's torques (issue 3).

Tests check and benchmarks time ligsim against it. The twin has the same bodies, joint,
points and laws as an ``ankle-robot-3dof`` model: tibia welded to ground, foot on a
``CustomJoint`` with the model's rotation axes in its order, every element an
``ExpressionBasedPointToPointForce`` with the same force law (linear tension-only spring or
Thelen 2003 passive muscle). Torques are the generalized forces from OpenSim's
``InverseDynamicsSolver`` at zero speed and acceleration with gravity off (``Q = -tau``).
Requires the ``opensim`` package (extra ``osim``).
"""

from __future__ import annotations

from typing import Any

import jax.numpy as jnp
import numpy as np
from numpy.typing import NDArray

from ligsim.model.kinematics import slack_lengths
from ligsim.model.model import Model
from ligsim.studies.ankle_torque import DOFS

__all__ = ["OpenSimTorque", "build_opensim"]


def _force_expression(model: Model, e: int, slack: float) -> str:
    """The element's tension (N) as an OpenSim expression of its length ``d`` (m)."""
    prm = model.params
    if model.structure.element_laws[e] == "LinearTensionSpring":
        return f"{float(prm['law_stiffness'][e])!r}*max(0,d-{slack!r})"
    shape, eps0 = float(prm["law_shape"][e]), float(prm["law_eps0"][e])
    scale = float(prm["law_max_force"][e] / np.expm1(shape))
    return f"{scale!r}*(exp({shape!r}*max(0,d/{slack!r}-1)/{eps0!r})-1)"


def build_opensim(model: Model) -> Any:
    """An ``opensim.Model`` with the same bodies, joint, points and laws as ``model``."""
    import opensim as osim

    st, prm = model.structure, model.params
    slack = np.asarray(slack_lengths(st, {k: jnp.asarray(v) for k, v in prm.items()}))
    om = osim.Model()
    om.setName(model.name)
    om.setGravity(osim.Vec3(0, 0, 0))
    bodies = {n: osim.Body(n, 1.0, osim.Vec3(0), osim.Inertia(0.01, 0.01, 0.01))
              for n in ("tibia", "foot")}
    for body in bodies.values():
        om.addBody(body)
    om.addJoint(osim.WeldJoint("tibia_weld", om.getGround(), bodies["tibia"]))
    transform = osim.SpatialTransform()
    ankle = st.joint_names.index("ankle")
    for k, c in enumerate(st.joint_coordinates[ankle]):  # aa, ie, dp: body-fixed sequence
        axis = transform.updTransformAxis(k)
        axis.setCoordinateNames(osim.ArrayStr(st.coordinate_names[c], 1))
        axis.setAxis(osim.Vec3(*prm["coordinate_axis"][c]))
        axis.set_function(osim.LinearFunction())
    for k in (3, 4, 5):
        transform.updTransformAxis(k).set_function(osim.Constant(0.0))
    origin = osim.Vec3(*prm["joint_parent_p"][ankle])
    om.addJoint(osim.CustomJoint("ankle", bodies["tibia"], origin, osim.Vec3(0),
                                 bodies["foot"], osim.Vec3(0), osim.Vec3(0), transform))
    pts = prm["point_position"]
    for e, name in enumerate(st.element_names):
        i = st.element_point_start[e]
        force = osim.ExpressionBasedPointToPointForce(
            "tibia", osim.Vec3(*pts[i]), "foot", osim.Vec3(*pts[i + 1]),
            _force_expression(model, e, float(slack[e])))
        force.setName(name)  # a positive expression is a tension (pulls the points together)
        om.addForce(force)
    om.finalizeConnections()
    return om


class OpenSimTorque:
    """Generalized passive torques [dp, ie, aa] (N·m) of the OpenSim twin, one pose per call."""

    def __init__(self, model: Model) -> None:
        import opensim as osim

        self.om = build_opensim(model)
        self.state = self.om.initSystem()
        self.coords = [self.om.getCoordinateSet().get(d) for d in DOFS]
        self.solver = osim.InverseDynamicsSolver(self.om)
        self.udot = osim.Vector(3, 0.0)
        names = [self.om.getCoordinateSet().get(i).getName() for i in range(3)]
        self.order = [names.index(d) for d in DOFS]

    def __call__(self, dp: float, ie: float, aa: float) -> NDArray[np.float64]:
        """Torques at angles in rad; ``tau`` of inverse dynamics at rest is ``-Q``."""
        for c, v in zip(self.coords, (dp, ie, aa), strict=True):
            c.setValue(self.state, float(v), False)
        tau = self.solver.solve(self.state, self.udot)
        return -np.array([tau.get(i) for i in self.order])
