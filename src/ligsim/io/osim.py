"""OpenSim 4 models (``.osim``) in and out.

:func:`import_osim` reads the XML with :mod:`xml.etree` (no ``opensim`` package needed) and
returns a ligsim model document in SI units plus an :class:`ImportReport` that lists every
part it could not map exactly: nothing is dropped silently. :func:`export_osim` builds the
model with the ``opensim`` Python API (extra ``[osim]``) and writes a file OpenSim 4.6 loads.

Conventions (checked numerically against OpenSim 4.6 in ``tests/test_opensim_crosscheck.py``):

* An OpenSim ``CustomJoint`` places its child exactly as a ligsim joint does: parent frame,
  then translations along the (normalised) ``translation1..3`` axes of the parent frame, then
  body-fixed rotations about ``rotation1``, ``rotation2``, ``rotation3`` in that order, then
  the inverse child frame. ``PhysicalOffsetFrame`` orientations are body-fixed X-Y-Z, as
  ligsim's frame orientations.
* ``Blankevoort1991Ligament.transition_strain`` is ``2 * eps_l``; ``linear_stiffness`` is
  N per unit strain in both.
* ``PathSpring(stiffness, resting_length)`` is ``LinearTensionSpring`` (N/m) exactly.
* ``Thelen2003Muscle`` maps to ``Thelen2003PassiveMuscle`` with ``max_force =
  max_isometric_force``, ``shape = KshapePassive``, ``eps0 = FmaxMuscleStrain`` and neutral
  length ``optimal_fiber_length + tendon_slack_length``: an ASSUMPTION (rigid tendon, no
  pennation), stated in every report.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from ligsim._errors import LigError, ModelError
from ligsim.model.model import Model

__all__ = ["ExportReport", "ImportReport", "export_osim", "import_osim"]

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
#: Share of a passive muscle's neutral length written as tendon slack length on export.
_THELEN_TENDON_FRACTION = 1e-3
_SPLINES = ("SimmSpline", "NaturalCubicSpline", "PiecewiseLinearFunction", "GCVSpline")
_THELEN_ASSUMPTION = (
    "Thelen2003Muscle -> Thelen2003PassiveMuscle: neutral length = optimal_fiber_length + "
    "tendon_slack_length (ASSUMPTION: rigid tendon, no pennation; active force ignored)"
)


@dataclass
class _Report:
    """What a conversion mapped exactly, what it approximated and what it left out."""

    source: str
    mapped: dict[str, int] = field(default_factory=dict)
    lossy: list[str] = field(default_factory=list)
    unmapped: list[str] = field(default_factory=list)
    assumptions: list[str] = field(default_factory=list)

    def count(self, kind: str) -> None:
        """Count one exactly mapped part of ``kind``."""
        self.mapped[kind] = self.mapped.get(kind, 0) + 1

    def assume(self, text: str) -> None:
        """Record an assumption once."""
        if text not in self.assumptions:
            self.assumptions.append(text)

    @property
    def exact(self) -> bool:
        """Whether everything was mapped exactly."""
        return not (self.lossy or self.unmapped)

    def __str__(self) -> str:
        lines = [f"{type(self).__name__} for {self.source}"]
        done = ", ".join(f"{n} {k}" for k, n in self.mapped.items()) or "nothing"
        lines.append(f"  mapped exactly: {done}")
        for title, items in (("approximated", self.lossy), ("not mapped", self.unmapped),
                             ("assumptions", self.assumptions)):
            lines.append(f"  {title}: {len(items) if items else 'none'}")
            lines += [f"    - {item}" for item in items]
        return "\n".join(lines)


class ImportReport(_Report):
    """Report of :func:`import_osim`."""


class ExportReport(_Report):
    """Report of :func:`export_osim`."""


# ---------------------------------------------------------------------------------------
# import
# ---------------------------------------------------------------------------------------


def _text(node: ET.Element | None, tag: str, default: str | None = None) -> str | None:
    child = None if node is None else node.find(tag)
    if child is None or child.text is None or not child.text.strip():
        return default
    return child.text.strip()


def _floats(node: ET.Element | None, tag: str, default: Any = None) -> Any:
    text = _text(node, tag)
    if text is None:
        return default
    values = [float(v) for v in text.split()]
    return values[0] if len(values) == 1 else values


def _bool(node: ET.Element | None, tag: str) -> bool:
    return (_text(node, tag, "false") or "false").lower() == "true"


def _leaf(ref: str) -> str:
    """Last component of an OpenSim component path (``/bodyset/femur`` → ``femur``)."""
    return ref.strip().rstrip("/").split("/")[-1]


def _objects(model: ET.Element, set_tag: str) -> list[ET.Element]:
    node = model.find(f"{set_tag}/objects")
    return [] if node is None else list(node)


class _Frames:
    """Resolves OpenSim frame references to (body, rotation, origin) of ligsim."""

    def __init__(self, model: ET.Element, bodies: set[str]) -> None:
        self.bodies = bodies
        self.offsets = {f.get("name"): f for f in model.iter("PhysicalOffsetFrame")}

    def resolve(self, ref: str, local: dict[str, ET.Element] | None = None,
                depth: int = 0) -> tuple[str, np.ndarray, np.ndarray]:
        name = _leaf(ref)
        frame = (local or {}).get(name) or self.offsets.get(name)
        if name == "ground" or (name in self.bodies and frame is None):
            return name, np.eye(3), np.zeros(3)
        if frame is None or depth > 20:
            raise ModelError(f"osim: frame {ref!r}: is neither a body nor an offset frame")
        body, r_parent, p_parent = self.resolve(_text(frame, "socket_parent", ""), local,
                                                depth + 1)
        rot = Rotation.from_euler("XYZ", _floats(frame, "orientation", [0, 0, 0])).as_matrix()
        origin = np.asarray(_floats(frame, "translation", [0, 0, 0]), float)
        return body, r_parent @ rot, p_parent + r_parent @ origin

    def frame_spec(self, ref: str, local: dict[str, ET.Element]) -> tuple[str, dict]:
        """Body name and ligsim frame (origin, XYZ orientation in rad) of ``ref``."""
        name = _leaf(ref)
        frame = local.get(name) or self.offsets.get(name)
        if frame is not None and _leaf(_text(frame, "socket_parent", "")) in self.bodies | {
                "ground"}:
            # One offset on a body: copy the numbers, no round trip through a matrix.
            return _leaf(_text(frame, "socket_parent", "")), {
                "origin": list(_floats(frame, "translation", [0.0, 0.0, 0.0])),
                "orientation": list(_floats(frame, "orientation", [0.0, 0.0, 0.0]))}
        body, rot, origin = self.resolve(ref, local)
        angles = Rotation.from_matrix(rot).as_euler("XYZ")
        return body, {"origin": origin.tolist(), "orientation": angles.tolist()}


def _coordinate_spec(node: ET.Element, kind: str, axis: list[float]) -> dict[str, Any]:
    """Map an OpenSim ``Coordinate`` element to a ligsim coordinate."""
    mode = "locked" if _bool(node, "locked") else (
        "prescribed" if _bool(node, "prescribed") else "free")
    spec: dict[str, Any] = {"type": kind, "axis": axis, "mode": mode,
                            "value": float(_floats(node, "default_value", 0.0))}
    rng = _floats(node, "range")
    if _bool(node, "clamped") and isinstance(rng, list) and len(rng) == 2:
        spec["range"] = rng
    return spec


def _function_value(func: ET.Element, x: float) -> float:
    """Value of a spline-like OpenSim function by linear interpolation of its knots."""
    if func.tag == "Constant":
        return float(_floats(func, "value", 0.0))
    if func.tag == "LinearFunction":
        a, b = _floats(func, "coefficients", [1.0, 0.0])
        return a * x + b
    xs, ys = _floats(func, "x"), _floats(func, "y")
    if isinstance(xs, list) and isinstance(ys, list):
        return float(np.interp(x, xs, ys))
    return 0.0


class _JointImporter:
    """Maps one OpenSim joint to a ligsim joint, noting what it cannot map exactly."""

    def __init__(self, frames: _Frames, report: ImportReport, used: set[str]) -> None:
        self.frames, self.report, self.used = frames, report, used

    def __call__(self, node: ET.Element) -> dict[str, Any]:
        name, kind = node.get("name"), node.tag
        local = {f.get("name"): f for f in node.findall("frames/PhysicalOffsetFrame")}
        parent, pframe = self.frames.frame_spec(_text(node, "socket_parent_frame", ""), local)
        child, cframe = self.frames.frame_spec(_text(node, "socket_child_frame", ""), local)
        coords = {c.get("name"): c for c in node.findall("coordinates/Coordinate")}
        joint = {"parent": parent, "child": child, "parent_frame": pframe,
                 "child_frame": cframe, "coordinates": {}}
        if kind == "CustomJoint":
            self._custom(name, node, coords, joint["coordinates"])
        elif kind in ("PinJoint", "SliderJoint") and len(coords) == 1:
            (cname, cnode), = coords.items()
            ctype = "rotation" if kind == "PinJoint" else "translation"
            axis = [0.0, 0.0, 1.0] if kind == "PinJoint" else [1.0, 0.0, 0.0]
            joint["coordinates"][cname] = _coordinate_spec(cnode, ctype, axis)
            self.used.add(cname)
        elif kind != "WeldJoint":
            self.report.unmapped.append(
                f"joint {name}: {kind} is not mapped; child {child} welded at the default pose")
            return joint
        self.report.count("joints")
        for cname in coords:
            if cname not in self.used:
                self.report.unmapped.append(f"joint {name}: coordinate {cname} drives no axis")
        return joint

    def _custom(self, jname: str, node: ET.Element, coords: dict[str, ET.Element],
                out: dict[str, Any]) -> None:
        axes = {a.get("name"): a for a in node.findall("SpatialTransform/TransformAxis")}
        for axis_name in ("rotation1", "rotation2", "rotation3",
                          "translation1", "translation2", "translation3"):
            ta = axes.get(axis_name)
            if ta is not None:
                self._axis(jname, axis_name, ta, coords, out)

    def _axis(self, jname: str, axis_name: str, ta: ET.Element, coords: dict[str, ET.Element],
              out: dict[str, Any]) -> None:
        kind = "rotation" if axis_name.startswith("rotation") else "translation"
        axis = np.asarray(_floats(ta, "axis", [1.0, 0.0, 0.0]), float)
        names = (_text(ta, "coordinates", "") or "").split()
        func = next((c for c in ta if c.tag not in ("coordinates", "axis")), None)
        if not names:
            value = 0.0 if func is None else _function_value(func, 0.0)
            if value != 0.0:
                # A constant offset is exact as a locked coordinate.
                out[f"{jname}_{axis_name}"] = {"type": kind, "axis": axis.tolist(),
                                               "mode": "locked", "value": value}
            return
        slope, intercept = 1.0, 0.0
        if func is not None and func.tag == "LinearFunction":
            slope, intercept = _floats(func, "coefficients", [1.0, 0.0])
        identity = func is None or (func.tag == "LinearFunction" and abs(slope) == 1.0
                                    and intercept == 0.0)
        cname = names[0]
        if identity and len(names) == 1 and cname not in self.used and cname in coords:
            out[cname] = _coordinate_spec(coords[cname], kind, (slope * axis).tolist())
            self.used.add(cname)
            return
        # Coupled or nonlinear: freeze the axis at its value at the default pose.
        default = float(_floats(coords.get(cname), "default_value", 0.0))
        value = _function_value(func, default) if func is not None else default
        out[f"{jname}_{axis_name}"] = {"type": kind, "axis": axis.tolist(), "mode": "locked",
                                       "value": value}
        how = "linear interpolation of its knots" if func is not None and func.tag not in (
            "LinearFunction", "Constant") else "exactly"
        self.report.lossy.append(
            f"joint {jname}: {axis_name} is {func.tag if func is not None else 'coupled'}"
            f"({', '.join(names)}); frozen as locked coordinate {jname}_{axis_name} = "
            f"{value:.6g} at the default pose (evaluated {how})")


def _path(node: ET.Element, frames: _Frames, report: ImportReport, owner: str) -> list[dict]:
    """Path points of a ``GeometryPath``; wraps, conditional and moving points reported."""
    points = []
    gp = node.find("GeometryPath")
    listed = None if gp is None else gp.find("PathPointSet/objects")
    for p in [] if listed is None else list(listed):
        if p.tag != "PathPoint":
            report.unmapped.append(f"{owner}: {p.tag} {p.get('name')} left out of the path")
            continue
        body, rot, origin = frames.resolve(_text(p, "socket_parent_frame", ""))
        loc = rot @ np.asarray(_floats(p, "location", [0, 0, 0]), float) + origin
        points.append({"body": body, "position": loc.tolist()})
    for w in [] if gp is None else gp.findall("PathWrapSet/objects/PathWrap"):
        report.unmapped.append(
            f"{owner}: wraps over {_text(w, 'wrap_object')}; ligsim uses the straight path")
    return points


def _element(node: ET.Element, frames: _Frames, report: ImportReport) -> dict | None:
    """Map an OpenSim path force to a ligsim line element, or None if it does not map."""
    name, tag = node.get("name"), node.tag
    law: dict[str, Any]
    if tag == "Blankevoort1991Ligament":
        law = {"type": "Blankevoort1991", "stiffness": _floats(node, "linear_stiffness"),
               "eps_l": _floats(node, "transition_strain", 0.06) / 2.0}
        slack, kind = _floats(node, "slack_length"), "ligament"
        report.assume("Blankevoort1991Ligament: eps_l = transition_strain / 2; damping "
                      "ignored (quasi-static)")
    elif tag == "PathSpring":
        law = {"type": "LinearTensionSpring", "stiffness": _floats(node, "stiffness")}
        slack, kind = _floats(node, "resting_length"), "other"
    elif tag == "Thelen2003Muscle":
        law = {"type": "Thelen2003PassiveMuscle",
               "max_force": _floats(node, "max_isometric_force"),
               "shape": _floats(node, "KshapePassive", 4.0),
               "eps0": _floats(node, "FmaxMuscleStrain", 0.6)}
        slack = _floats(node, "optimal_fiber_length", 0.0) + _floats(
            node, "tendon_slack_length", 0.0)
        kind = "muscle"
        report.assume(_THELEN_ASSUMPTION)
        report.lossy.append(f"muscle {name}: passive fibre force only (see assumptions)")
    else:
        return None
    if any(v is None for v in law.values()) or not slack:
        report.unmapped.append(f"{tag} {name}: missing stiffness or slack length")
        return None
    path = _path(node, frames, report, f"{tag} {name}")
    if len(path) < 2:
        report.unmapped.append(f"{tag} {name}: fewer than 2 fixed path points")
        return None
    report.count(f"{kind}s" if kind != "other" else "springs")
    return {"kind": kind, "path": path, "law": law, "slack_length": slack}


def _bushing(node: ET.Element, frames: _Frames) -> dict[str, Any]:
    local = {f.get("name"): f for f in node.findall("frames/PhysicalOffsetFrame")}
    body_a, frame_a = frames.frame_spec(_text(node, "socket_frame1", ""), local)
    body_b, frame_b = frames.frame_spec(_text(node, "socket_frame2", ""), local)
    return {"body_a": body_a, "body_b": body_b, "frame_a": frame_a, "frame_b": frame_b,
            "translational_stiffness": _floats(node, "translational_stiffness", [0, 0, 0]),
            "rotational_stiffness": _floats(node, "rotational_stiffness", [0, 0, 0])}


def _forces(model: ET.Element, frames: _Frames, doc: dict, report: ImportReport) -> None:
    coords = {n: c for j in doc["joints"].values() for n, c in j["coordinates"].items()}
    for node in _objects(model, "ForceSet"):
        name, tag = node.get("name"), node.tag
        element = _element(node, frames, report)
        if element is not None:
            doc["elements"][name] = element
        elif tag == "BushingForce":
            doc["bushings"][name] = _bushing(node, frames)
            report.count("bushings")
        elif tag == "SpringGeneralizedForce" and _text(node, "coordinate") in coords:
            coords[_text(node, "coordinate")]["stiffness"] = {
                "law": "linear", "stiffness": _floats(node, "stiffness", 0.0),
                "neutral": _floats(node, "rest_length", 0.0)}
            report.count("coordinate springs")
        elif tag not in ("Blankevoort1991Ligament", "PathSpring", "Thelen2003Muscle"):
            report.unmapped.append(f"force {name}: {tag} has no ligsim counterpart")


def _unmapped_parts(model: ET.Element, report: ImportReport) -> None:
    """List wrap objects, constraints, contact geometry and other components."""
    for wrap_set in model.iter("WrapObjectSet"):
        for w in wrap_set.findall("objects/*"):
            report.unmapped.append(f"wrap object {w.get('name')}: {w.tag} (no wrapping yet)")
    for tag in ("ConstraintSet", "ContactGeometrySet", "ControllerSet", "ProbeSet"):
        for c in _objects(model, tag):
            func = next((f.tag for f in c.iter() if f.tag in _SPLINES), "")
            detail = f" driven by {func}" if func else ""
            report.unmapped.append(f"{tag[:-3].lower()} {c.get('name')}: {c.tag}{detail}")
    for c in model.findall("components/*"):
        if c.tag != "PhysicalOffsetFrame":
            report.unmapped.append(f"component {c.get('name')}: {c.tag}")


def import_osim(path: str | Path) -> tuple[dict[str, Any], ImportReport]:
    """Read an OpenSim 4 model file into a ligsim model document (SI units).

    Parameters
    ----------
    path : str or Path
        An ``.osim`` file (OpenSim 4 format, ``PhysicalOffsetFrame`` joint frames).

    Returns
    -------
    document : dict
        A document for :meth:`ligsim.Model.from_spec`, in m, rad, N.
    report : ImportReport
        What was mapped, approximated or left out, and the assumptions made.

    Examples
    --------
    >>> from ligsim.io.osim import import_osim
    >>> doc, report = import_osim("tests/data/lenhart2015_knee_ligaments.osim")  # doctest: +SKIP
    """
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ModelError(f"{path}: (document): is not a readable .osim file; got {exc}") from None
    model = root.find("Model") if root.tag == "OpenSimDocument" else root
    if model is None or model.tag != "Model":
        raise ModelError(f"{path}: (document): needs an OpenSimDocument/Model element")
    if model.find("JointSet") is None and model.find("BodySet/objects/Body/Joint") is not None:
        raise ModelError(f"{path}: (document): OpenSim 3 format; open and re-save it in "
                         "OpenSim 4 first")
    report = ImportReport(str(path))
    bodies = [b.get("name") for b in _objects(model, "BodySet")]
    frames = _Frames(model, set(bodies))
    doc: dict[str, Any] = {
        "name": model.get("name") or path.stem, "units": {"length": "m", "angle": "rad"},
        "description": f"Imported from {path.name} by ligsim.io.osim.import_osim.",
        "bodies": bodies, "joints": {}, "landmarks": {}, "elements": {}, "bushings": {},
    }
    report.mapped["bodies"] = len(bodies)
    joint = _JointImporter(frames, report, set())
    for node in _objects(model, "JointSet"):
        doc["joints"][node.get("name")] = joint(node)
    _forces(model, frames, doc, report)
    for m in _objects(model, "MarkerSet"):
        body, rot, origin = frames.resolve(_text(m, "socket_parent_frame", ""))
        loc = rot @ np.asarray(_floats(m, "location", [0, 0, 0]), float) + origin
        doc["landmarks"][m.get("name")] = {"body": body, "position": loc.tolist()}
        report.count("landmarks")
    _unmapped_parts(model, report)
    doc["metadata"] = {"imported_from": str(path), "import_report": {
        "lossy": report.lossy, "unmapped": report.unmapped, "assumptions": report.assumptions}}
    return doc, report


# ---------------------------------------------------------------------------------------
# export
# ---------------------------------------------------------------------------------------


def _opensim() -> Any:
    try:
        import opensim
    except ImportError:  # pragma: no cover - depends on the environment
        raise LigError("export_osim: needs the opensim package; pip install ligsim[osim]"
                       ) from None
    return opensim


def _fill_axes(axes: list[np.ndarray]) -> list[np.ndarray]:
    """Complete up to three axes to three independent ones (OpenSim needs all three)."""
    out = [a / np.linalg.norm(a) for a in axes]
    for candidate in np.eye(3):
        if len(out) == 3:
            break
        trial = np.array([*out, candidate])
        if np.linalg.matrix_rank(trial, tol=1e-6) == len(trial):
            out.append(candidate)
    if len(out) == 2:
        out.append(np.cross(out[0], out[1]))
    return out


class _Exporter:
    """Builds an ``opensim.Model`` from a compiled ligsim model."""

    def __init__(self, model: Model, report: ExportReport) -> None:
        import jax

        from ligsim.model.kinematics import slack_lengths
        from ligsim.units import ANGLE_UNITS, LENGTH_UNITS

        self.osim = _opensim()
        self.model, self.report = model, report
        self.length = LENGTH_UNITS[model.spec.units.length]
        self.angle = ANGLE_UNITS[model.spec.units.angle]
        params = {k: np.asarray(v) for k, v in model.params.items()}
        self.params = params
        # Compiled: op-by-op evaluation of the reference poses is several times slower.
        slack = jax.jit(slack_lengths, static_argnums=0)(model.structure, params)
        self.slack = np.asarray(slack)
        self.om = self.osim.Model()
        self.om.setName(model.name)
        self.om.setGravity(self.vec([0.0, 0.0, 0.0]))
        self.frames: dict[str, Any] = {"ground": self.om.getGround()}

    def vec(self, values: Any) -> Any:
        return self.osim.Vec3(*(float(v) for v in values))

    def bodies(self) -> None:
        for name in self.model.spec.bodies:
            body = self.osim.Body(name, 1.0, self.vec([0, 0, 0]), self.osim.Inertia(1e-3))
            self.om.addBody(body)
            self.frames[name] = body
        self.report.mapped["bodies"] = len(self.model.spec.bodies)
        self.report.assume("every body gets mass 1 kg and inertia 1e-3 kg*m^2 and gravity is "
                           "zero: ligsim is quasi-static and has no inertia")

    def _frame(self, frame: Any) -> tuple[Any, Any]:
        return (self.vec(np.asarray(frame.origin) * self.length),
                self.vec(np.asarray(frame.orientation) * self.angle))

    def _transform_of(self, frame: Any) -> Any:
        origin, orientation = self._frame(frame)
        rot = self.osim.Rotation()
        rot.setRotationToBodyFixedXYZ(orientation)
        return self.osim.Transform(rot, origin)

    def joints(self) -> None:
        s = self.model.structure
        for j, name in enumerate(s.joint_names):
            spec = self.model.spec.joints[name]
            args = (self.frames[spec.parent], *self._frame(spec.parent_frame),
                    self.frames[spec.child], *self._frame(spec.child_frame))
            coords = s.joint_coordinates[j]
            if not coords:
                self.om.addJoint(self.osim.WeldJoint(name, *args))
            else:
                joint = self.osim.CustomJoint(name, args[0], args[1], args[2], args[3],
                                              args[4], args[5], self._transform(coords))
                self.om.addJoint(joint)
                for c in coords:
                    self._coordinate(joint, c)
            self.report.count("joints")

    def _transform(self, coords: tuple[int, ...]) -> Any:
        s, axes = self.model.structure, self.params["coordinate_axis"]
        st = self.osim.SpatialTransform()
        for offset, kind in ((0, "rotation"), (3, "translation")):
            mine = [c for c in coords if s.coordinate_types[c] == kind]
            filled = _fill_axes([axes[c] for c in mine])
            for i in range(3):
                ta = st.getTransformAxis(offset + i)
                ta.setAxis(self.vec(filled[i]))
                if i < len(mine):
                    ta.append_coordinates(s.coordinate_names[mine[i]])
                    ta.set_function(self.osim.LinearFunction(1.0, 0.0))
                else:
                    ta.set_function(self.osim.Constant(0.0))
        return st

    def _coordinate(self, joint: Any, c: int) -> None:
        s, p = self.model.structure, self.params
        name = s.coordinate_names[c]
        coord = next(joint.get_coordinates(i) for i in range(joint.numCoordinates())
                     if joint.get_coordinates(i).getName() == name)
        value = float(p["coordinate_value"][c])
        span = 2 * math.pi if s.coordinate_types[c] == "rotation" else 1.0
        lo, hi = float(p["coordinate_lower"][c]), float(p["coordinate_upper"][c])
        coord.setRangeMin(lo if math.isfinite(lo) else min(-span, value - span))
        coord.setRangeMax(hi if math.isfinite(hi) else max(span, value + span))
        coord.setDefaultValue(value)
        coord.setDefaultClamped(False)
        coord.setDefaultLocked(s.coordinate_modes[c] == "locked")
        if s.coordinate_modes[c] == "prescribed":
            self.report.assume("prescribed coordinates are written unlocked at their value "
                               "(ligsim protocols set prescribed values per step)")
        if s.coordinate_stiffness[c] != "none":
            self._coordinate_spring(c)

    def _coordinate_spring(self, c: int) -> None:
        name, p = self.model.structure.coordinate_names[c], self.params
        k, k2 = float(p["coordinate_stiffness"][c]), float(p["coordinate_quadratic"][c])
        q0 = float(p["coordinate_neutral"][c])
        if k2 == 0.0:
            spring = self.osim.SpringGeneralizedForce(name)
            spring.setName(f"{name}_stiffness")
            spring.setStiffness(k)
            spring.setRestLength(q0)
            spring.setViscosity(0.0)
        else:
            d = f"(q-({q0!r}))"
            spring = self.osim.ExpressionBasedCoordinateForce(
                name, f"-({k!r}*{d}+{k2!r}*{d}*abs({d}))")
            spring.setName(f"{name}_stiffness")
        self.om.addForce(spring)
        self.report.count("coordinate springs")

    def _points(self, e: int) -> list[tuple[Any, Any]]:
        s = self.model.structure
        start, stop = s.element_point_start[e], s.element_point_start[e + 1]
        return [(self.frames[s.body_names[s.point_bodies[k]]],
                 self.vec(self.params["point_position"][k])) for k in range(start, stop)]

    def elements(self) -> None:
        s, p = self.model.structure, self.params
        for e, name in enumerate(s.element_names):
            law, points = s.element_laws[e], self._points(e)
            if law == "Blankevoort1991":
                force = self.osim.Blankevoort1991Ligament()
                force.set_linear_stiffness(float(p["law_stiffness"][e]))
                force.set_transition_strain(2.0 * float(p["law_eps_l"][e]))
                force.set_slack_length(float(self.slack[e]))
                force.set_damping_coefficient(0.0)
            elif law == "LinearTensionSpring":
                force = self.osim.PathSpring()
                force.setStiffness(float(p["law_stiffness"][e]))
                force.setRestingLength(float(self.slack[e]))
                force.setDissipation(0.0)
            elif len(points) == 2:
                force = self._expression_force(e, points)
            elif law == "Thelen2003PassiveMuscle":
                force = self._thelen_muscle(e)
            else:
                self.report.unmapped.append(f"element {name}: {law} on a path of {len(points)}"
                                            " points has no exact OpenSim counterpart")
                continue
            force.setName(name)
            if law in ("Blankevoort1991", "LinearTensionSpring") or len(points) > 2:
                path = force.updGeometryPath()
                for k, (frame, loc) in enumerate(points):
                    path.appendNewPathPoint(f"{name}-P{k + 1}", frame, loc)
            self.om.addForce(force)
            if law != "Thelen2003PassiveMuscle" or len(points) == 2:
                self.report.count("line elements")
            if s.element_uses_reference[e]:
                self.report.assume("reference strains are written as the slack lengths they "
                                   "give at the reference pose")

    def _thelen_muscle(self, e: int) -> Any:
        """Write a passive muscle on a multi-point path as ``Thelen2003Muscle`` (lossy)."""
        p, name = self.params, self.model.structure.element_names[e]
        slack = float(self.slack[e])
        tendon = _THELEN_TENDON_FRACTION * slack
        muscle = self.osim.Thelen2003Muscle()
        muscle.set_max_isometric_force(float(p["law_max_force"][e]))
        muscle.set_optimal_fiber_length(slack - tendon)
        muscle.set_tendon_slack_length(tendon)
        muscle.set_pennation_angle_at_optimal(0.0)
        muscle.set_KshapePassive(float(p["law_shape"][e]))
        muscle.set_FmaxMuscleStrain(float(p["law_eps0"][e]))
        muscle.set_ignore_tendon_compliance(True)
        muscle.set_ignore_activation_dynamics(True)
        self.report.lossy.append(
            f"element {name}: Thelen2003PassiveMuscle on a multi-point path written as "
            f"Thelen2003Muscle (rigid tendon {_THELEN_TENDON_FRACTION:g} of the neutral "
            "length, no pennation): OpenSim adds active force at its minimum activation and "
            "normalises by the fibre length, so its forces differ from ligsim's")
        self.report.assume(_THELEN_ASSUMPTION)
        return muscle

    def _expression_force(self, e: int, points: list[tuple[Any, Any]]) -> Any:
        """Write a straight two-point element as ``ExpressionBasedPointToPointForce``."""
        s, p = self.model.structure, self.params
        if s.element_laws[e] == "ConstantForce":
            expression = repr(float(p["law_force"][e]))
        else:
            fmax, shape = float(p["law_max_force"][e]), float(p["law_shape"][e])
            eps0, slack = float(p["law_eps0"][e]), float(self.slack[e])
            stretch = f"max(d/{slack!r}-1,0)"
            expression = f"{fmax!r}*(exp({shape!r}*{stretch}/{eps0!r})-1)/(exp({shape!r})-1)"
        (frame_a, loc_a), (frame_b, loc_b) = points
        force = self.osim.ExpressionBasedPointToPointForce()
        force.setBody1Name(frame_a.getName())
        force.setBody2Name(frame_b.getName())
        force.setPoint1(loc_a)
        force.setPoint2(loc_b)
        force.setExpression(expression)
        return force

    def others(self) -> None:
        spec, L = self.model.spec, self.length
        for name, mark in spec.landmarks.items():
            loc = self.vec(np.asarray(mark.position) * L)
            self.om.addMarker(self.osim.Marker(name, self.frames[mark.body], loc))
            self.report.count("markers")
        for name, b in spec.bushings.items():
            kt = np.asarray(b.translational_stiffness) / L
            kr = np.asarray(b.rotational_stiffness) * self.model.parameters[
                f"bushings.{name}.rotational_stiffness"].scale
            bushing = self.osim.BushingForce(
                name, self.frames[b.body_a], self._transform_of(b.frame_a),
                self.frames[b.body_b], self._transform_of(b.frame_b), self.vec(kt),
                self.vec(kr), self.vec([0, 0, 0]), self.vec([0, 0, 0]))
            self.om.addForce(bushing)
            self.report.count("bushings")
        for name in spec.loads:
            self.report.unmapped.append(f"load {name}: protocol input, not written")
        for name in spec.contacts:
            self.report.unmapped.append(f"contact {name}: not written (no contact export yet)")


def export_osim(model: Model, path: str | Path, *, overwrite: bool = False) -> ExportReport:
    """Write ``model`` as an OpenSim 4 model that OpenSim 4.6 loads and initialises.

    Joints become ``CustomJoint`` (or ``WeldJoint`` without coordinates), Blankevoort
    ligaments ``Blankevoort1991Ligament`` (``transition_strain = 2 eps_l``), linear springs
    ``PathSpring``, straight two-point passive-muscle and constant-force elements
    ``ExpressionBasedPointToPointForce``, coordinate springs ``SpringGeneralizedForce``
    (linear) or ``ExpressionBasedCoordinateForce`` (quadratic), bushings ``BushingForce``
    and landmarks ``Marker``. Loads and contacts are listed in the report, not written.

    Parameters
    ----------
    model : Model
    path : str or Path
        Output ``.osim`` file.
    overwrite : bool
        Replace an existing file.

    Returns
    -------
    ExportReport
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path}: exists; pass overwrite=True to replace it")
    report = ExportReport(model.source)
    build = _Exporter(model, report)
    build.bodies()
    build.joints()
    build.elements()
    build.others()
    build.om.finalizeConnections()
    build.om.initSystem()
    build.om.printToXML(str(path))
    return report
