"""OpenSim 4 models (``.osim``) in: plain XML, no ``opensim`` package needed.

:func:`import_osim` reads the XML with :mod:`xml.etree` (no ``opensim`` package needed) and
returns a ligsim model document in SI units plus an :class:`ImportReport` that lists every
part it could not map exactly: nothing is dropped silently. :func:`export_osim` builds the
model with the ``opensim`` Python API (extra ``[osim]``) and writes a file OpenSim 4.6 loads.

Conventions (checked numerically against OpenSim 4.6 in ``tests/test_opensim_crosscheck.py``):

* An OpenSim ``CustomJoint`` places its child exactly as a ligsim joint does: parent frame,
  then translations along the (normalised) ``translation1..3`` axes of the parent frame, then
  body-fixed rotations about ``rotation1``, ``rotation2``, ``rotation3`` in that order, then
  the inverse child frame. ``PhysicalOffsetFrame`` orientations are body-fixed X-Y-Z, as
  ligsim's frame orientations. Pin, Slider, Universal, Gimbal, Ball, Planar and Free joints
  are the same with fixed axes (``_FIXED_AXIS_JOINTS``).
* A ``TransformAxis`` driven by anything but its own coordinate (slope +-1, no intercept),
  e.g. a ``SimmSpline`` of the knee angle, is frozen at its default-pose value as a locked
  coordinate and reported; constant offsets become locked coordinates exactly.
* ``Blankevoort1991Ligament.transition_strain`` is ``2 * eps_l``; ``linear_stiffness`` is
  N per unit strain in both.
* ``PathSpring(stiffness, resting_length)`` is ``LinearTensionSpring`` (N/m) exactly.
* ``Thelen2003Muscle`` maps to ``Thelen2003PassiveMuscle`` with ``max_force =
  max_isometric_force``, ``shape = KshapePassive``, ``eps0 = FmaxMuscleStrain`` and neutral
  length ``optimal_fiber_length + tendon_slack_length``: an ASSUMPTION (rigid tendon, no
  pennation), stated in every report.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, overload

import numpy as np
from scipy.spatial.transform import Rotation

from ligsim._errors import ModelError
from ligsim._validate import format_problem
from ligsim.io.osim_contact import CONTACT_ASSUMPTION, import_contacts
from ligsim.io.text import check_readable

__all__ = ["ExportReport", "ImportReport", "import_osim", "keep_bodies"]

_AXES = {"x": [1.0, 0.0, 0.0], "y": [0.0, 1.0, 0.0], "z": [0.0, 0.0, 1.0]}
#: Joints with fixed axes, coordinates in file order: r/t (rotation, translation) + axis.
#: Each checked against OpenSim 4.6 body transforms (body-fixed rotations in this order,
#: translations along the parent frame's axes).
_FIXED_AXIS_JOINTS = {
    "PinJoint": ("rz",), "SliderJoint": ("tx",), "UniversalJoint": ("rx", "ry"),
    "GimbalJoint": ("rx", "ry", "rz"), "BallJoint": ("rx", "ry", "rz"),
    "PlanarJoint": ("rz", "tx", "ty"), "FreeJoint": ("rx", "ry", "rz", "tx", "ty", "tz"),
}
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


@overload
def _text(node: ET.Element | None, tag: str, default: str) -> str: ...
@overload
def _text(node: ET.Element | None, tag: str, default: None = None) -> str | None: ...
def _text(node: ET.Element | None, tag: str, default: str | None = None) -> str | None:
    child = None if node is None else node.find(tag)
    if child is None or child.text is None or not child.text.strip():
        return default
    return child.text.strip()


class _BadValue(Exception):
    """A number in the file that is no number, or the wrong count of them."""


def _floats(node: ET.Element | None, tag: str, default: Any = None, count: int | None = None) \
        -> Any:
    """The numbers of ``node/tag``, a single one as a float.

    ``count`` (how many there must be) defaults to the default's length, 1 for a scalar
    default, and to any count without a default.
    """
    text = _text(node, tag)
    if text is None:
        return default
    assert node is not None  # _text found the tag in it
    if count is None and default is not None:
        count = len(default) if isinstance(default, list) else 1
    where = f"{node.tag}[{node.get('name')}]/{tag}" if node.get("name") else f"{node.tag}/{tag}"
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        raise _BadValue(where, "must be numbers" if (count or 0) > 1 else "must be a number",
                        text[:60]) from None
    if not all(np.isfinite(values)):
        raise _BadValue(where, "must be finite", text[:60])
    if count is not None and len(values) != count:
        raise _BadValue(where, f"must be {count} number{'s' if count > 1 else ''}", text[:60])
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

    def _lookup(self, name: str, local: dict[str, ET.Element] | None) -> ET.Element | None:
        # An element without children is falsy, so test for None explicitly.
        frame = (local or {}).get(name)
        return self.offsets.get(name) if frame is None else frame

    def resolve(self, ref: str, local: dict[str, ET.Element] | None = None,
                depth: int = 0) -> tuple[str, np.ndarray, np.ndarray]:
        name = _leaf(ref)
        frame = self._lookup(name, local)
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
        frame = self._lookup(name, local)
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
    rng = _floats(node, "range", count=2)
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
        self.referenced: set[str] = set()

    def __call__(self, node: ET.Element) -> dict[str, Any]:
        name, kind = node.get("name", ""), node.tag
        local = {f.get("name", ""): f for f in node.findall("frames/PhysicalOffsetFrame")}
        parent, pframe = self.frames.frame_spec(_text(node, "socket_parent_frame", ""), local)
        child, cframe = self.frames.frame_spec(_text(node, "socket_child_frame", ""), local)
        coords = {c.get("name", ""): c for c in node.findall("coordinates/Coordinate")}
        joint: dict[str, Any] = {"parent": parent, "child": child, "parent_frame": pframe,
                 "child_frame": cframe, "coordinates": {}}
        if kind == "CustomJoint":
            self._custom(name, node, coords, joint["coordinates"])
        elif kind in _FIXED_AXIS_JOINTS and len(coords) == len(_FIXED_AXIS_JOINTS[kind]):
            for (cname, cnode), code in zip(coords.items(), _FIXED_AXIS_JOINTS[kind],
                                            strict=True):
                ctype = "rotation" if code[0] == "r" else "translation"
                joint["coordinates"][cname] = _coordinate_spec(cnode, ctype, _AXES[code[1]])
                self.used.add(cname)
        elif kind != "WeldJoint":
            self.report.unmapped.append(
                f"joint {name}: {kind} is not mapped; child {child} welded at the default pose")
            return joint
        self.report.count("joints")
        for cname in coords:
            if cname not in self.used | self.referenced:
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
        if func is not None and func.tag == "function":  # older files wrap the function
            func = next(iter(func), None)
        if not names:
            value = 0.0 if func is None else _function_value(func, 0.0)
            if value != 0.0:
                # A constant offset is exact as a locked coordinate.
                out[f"{jname}_{axis_name}"] = {"type": kind, "axis": axis.tolist(),
                                               "mode": "locked", "value": value}
            return
        self.referenced.update(names)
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
    return points


def _path_wraps(node: ET.Element, wraps: dict[str, dict], report: ImportReport,
                owner: str) -> list[dict]:
    """A ``GeometryPath``'s ``PathWrap`` list (wrap order kept) as ligsim path wraps."""
    out = []
    for w in node.findall("GeometryPath/PathWrapSet/objects/PathWrap"):
        surface = _leaf(_text(w, "wrap_object", ""))
        if surface not in wraps:
            report.unmapped.append(f"{owner}: wraps over {surface}, which did not map; "
                                   "that wrap is left out")
            continue
        method = (_text(w, "method") or "hybrid").strip()
        if method != "hybrid" and wraps[surface]["type"] == "ellipsoid":
            report.lossy.append(f"{owner}: PathWrap method {method} over {surface} computed "
                                "with OpenSim's default 'hybrid' plane")
        entry: dict[str, Any] = {"surface": surface}
        first, last = (int(x) for x in (_text(w, "range") or "-1 -1").split())
        if first >= 1 or last >= 1:
            entry["range"] = [max(first, 1), last if last >= 1 else -1]
        out.append(entry)
        report.count("path wraps")
    return out


_QUADRANT_NAMES = {"all": "all", "unassigned": "all", "x": "+x", "+x": "+x", "-x": "-x",
                   "y": "+y", "+y": "+y", "-y": "-y", "z": "+z", "+z": "+z", "-z": "-z"}


def _wrap_object(w: ET.Element, body: str, report: ImportReport) -> dict | None:
    """A ``WrapSphere``/``WrapCylinder``/``WrapEllipsoid`` as a ligsim wrap surface."""
    name = w.get("name")
    if w.tag not in ("WrapSphere", "WrapCylinder", "WrapEllipsoid"):
        report.unmapped.append(f"wrap object {name}: {w.tag} has no ligsim counterpart")
        return None
    if (_text(w, "active") or "true").strip().lower() == "false":
        report.unmapped.append(f"wrap object {name}: inactive in the file; left out")
        return None
    quadrant = _QUADRANT_NAMES.get((_text(w, "quadrant") or "all").strip().lower())
    kind = w.tag[4:].lower()
    if quadrant is None or (quadrant != "all" and kind != "cylinder"):
        report.unmapped.append(f"wrap object {name}: quadrant {_text(w, 'quadrant')!r} on a "
                               f"{kind} is not supported; left out")
        return None
    spec: dict[str, Any] = {
        "type": kind, "body": body,
        "frame": {"origin": list(_floats(w, "translation", [0.0, 0.0, 0.0])),
                  "orientation": list(_floats(w, "xyz_body_rotation", [0.0, 0.0, 0.0]))},
    }
    if kind == "ellipsoid":
        spec["radii"] = list(_floats(w, "dimensions", count=3))
        spec["discretization"] = "opensim"
    else:
        spec["radius"] = _floats(w, "radius", count=1)
        if kind == "cylinder":
            spec["length"] = _floats(w, "length", count=1)
            spec["quadrant"] = quadrant
    report.count("wrap surfaces")
    return spec


def _wrap_objects(model: ET.Element, report: ImportReport) -> dict[str, dict]:
    """Every wrap surface on a body or ground, by name."""
    wraps = {}
    owners = [*_objects(model, "BodySet"), *model.findall("Ground")]
    for owner in owners:
        body = "ground" if owner.tag == "Ground" else owner.get("name", "")
        for w in owner.findall("WrapObjectSet/objects/*"):
            spec = _wrap_object(w, body, report)
            if spec is not None:
                wraps[w.get("name", "")] = spec
    return wraps


def _element(node: ET.Element, frames: _Frames, report: ImportReport,
             wraps: dict[str, dict] | None = None) -> dict | None:
    """Map an OpenSim path force to a ligsim line element, or None if it does not map."""
    name, tag = node.get("name"), node.tag
    law: dict[str, Any]
    if tag == "Blankevoort1991Ligament":
        law = {"type": "Blankevoort1991", "stiffness": _floats(node, "linear_stiffness", count=1),
               "eps_l": _floats(node, "transition_strain", 0.06) / 2.0}
        slack, kind = _floats(node, "slack_length", count=1), "ligament"
        report.assume("Blankevoort1991Ligament: eps_l = transition_strain / 2; damping "
                      "ignored (quasi-static)")
    elif tag == "PathSpring":
        law = {"type": "LinearTensionSpring", "stiffness": _floats(node, "stiffness", count=1)}
        slack, kind = _floats(node, "resting_length", count=1), "other"
    elif tag == "Thelen2003Muscle":
        law = {"type": "Thelen2003PassiveMuscle",
               "max_force": _floats(node, "max_isometric_force", count=1),
               "shape": _floats(node, "KshapePassive", 4.0),
               "eps0": _floats(node, "FmaxMuscleStrain", 0.6)}
        slack = _floats(node, "optimal_fiber_length", 0.0) + _floats(
            node, "tendon_slack_length", 0.0)
        kind = "muscle"
        report.assume(_THELEN_ASSUMPTION)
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
    out = {"kind": kind, "path": path, "law": law, "slack_length": slack}
    path_wraps = _path_wraps(node, wraps or {}, report, f"{tag} {name}")
    for pw in path_wraps:
        if "range" in pw and pw["range"][1] < 1:
            pw["range"][1] = len(path)
    if path_wraps:
        out["wraps"] = path_wraps
    return out


def _bushing(node: ET.Element, frames: _Frames) -> dict[str, Any]:
    local = {f.get("name", ""): f for f in node.findall("frames/PhysicalOffsetFrame")}
    body_a, frame_a = frames.frame_spec(_text(node, "socket_frame1", ""), local)
    body_b, frame_b = frames.frame_spec(_text(node, "socket_frame2", ""), local)
    return {"body_a": body_a, "body_b": body_b, "frame_a": frame_a, "frame_b": frame_b,
            "translational_stiffness": _floats(node, "translational_stiffness", [0, 0, 0]),
            "rotational_stiffness": _floats(node, "rotational_stiffness", [0, 0, 0])}


def _forces(model: ET.Element, frames: _Frames, doc: dict, report: ImportReport) -> None:
    coords = {n: c for j in doc["joints"].values() for n, c in j["coordinates"].items()}
    for node in _objects(model, "ForceSet"):
        name, tag = node.get("name"), node.tag
        element = _element(node, frames, report, doc.get("wraps"))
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
        elif tag not in ("Blankevoort1991Ligament", "PathSpring", "Thelen2003Muscle",
                         "Smith2018ArticularContactForce",  # contacts: osim_contact
                         "ElasticFoundationForce"):
            report.unmapped.append(f"force {name}: {tag} has no ligsim counterpart")


def _unmapped_parts(model: ET.Element, report: ImportReport,
                    mapped_geometry: Collection[str] = ()) -> None:
    """List constraints, contact geometry no pair uses, controllers, probes, components."""
    for tag in ("ConstraintSet", "ContactGeometrySet", "ControllerSet", "ProbeSet"):
        for c in _objects(model, tag):
            if tag == "ContactGeometrySet" and c.get("name") in mapped_geometry:
                continue
            func = next((f.tag for f in c.iter() if f.tag in _SPLINES), "")
            detail = f" driven by {func}" if func else ""
            report.unmapped.append(f"{tag[:-3].lower()} {c.get('name')}: {c.tag}{detail}")
    for c in model.findall("components/*"):
        if c.tag != "PhysicalOffsetFrame":
            report.unmapped.append(f"component {c.get('name')}: {c.tag}")


def keep_bodies(doc: dict[str, Any], bodies: list[str] | tuple[str, ...],
                report: ImportReport | None = None) -> dict[str, Any]:
    """The part of an imported document on ``bodies``: a knee out of a whole-body model.

    Joints whose child is kept stay; a kept joint whose parent is not kept is attached to
    ground with its own coordinates (their default values place it). Elements, wraps and
    landmarks on other bodies are dropped, each counted in ``report``.
    """
    keep = set(bodies)
    missing = sorted(keep - set(doc["bodies"]))
    if missing:
        raise ModelError(f"{doc['name']}: keep bodies: must name bodies of the model "
                         f"({', '.join(doc['bodies'])}); got {missing[0]!r}")
    out = dict(doc)
    out["bodies"] = [b for b in doc["bodies"] if b in keep]
    joints = {}
    for jn, j in doc["joints"].items():
        if j["child"] in keep:
            j = dict(j)
            if j["parent"] not in keep | {"ground"}:
                j["parent"] = "ground"
                j["parent_frame"] = {"origin": [0.0, 0.0, 0.0], "orientation": [0.0, 0.0, 0.0]}
            joints[jn] = j
    out["joints"] = joints
    on = keep | {"ground"}
    out["elements"] = {n: e for n, e in doc["elements"].items()
                       if all(p["body"] in on for p in e["path"])}
    used = {pw["surface"] for e in out["elements"].values() for pw in e.get("wraps", [])}
    out["wraps"] = {n: w for n, w in doc.get("wraps", {}).items()
                    if w["body"] in on and n in used}
    out["landmarks"] = {n: m for n, m in doc.get("landmarks", {}).items() if m["body"] in on}
    out["bushings"] = {n: b for n, b in doc.get("bushings", {}).items()
                       if b["body_a"] in on and b["body_b"] in on}
    out["contacts"] = {n: c for n, c in doc.get("contacts", {}).items()
                       if c["body_a"] in on and c["body_b"] in on}
    if report is not None:
        dropped = {k: sorted(set(doc.get(k, {})) - set(out[k]))
                   for k in ("elements", "wraps", "landmarks", "bushings", "contacts",
                             "joints")}
        kinds: dict[str, int] = {}
        for n in dropped["elements"]:
            kinds[doc["elements"][n]["kind"]] = kinds.get(doc["elements"][n]["kind"], 0) + 1
        report.assume(
            f"kept bodies {', '.join(out['bodies'])} (a joint whose parent is dropped is "
            f"attached to ground); dropped {len(doc['bodies']) - len(out['bodies'])} other "
            f"bodies, {len(dropped['joints'])} joints, "
            + (", ".join(f"{v} {k}s" for k, v in sorted(kinds.items())) or "no elements")
            + f" spanning them, {len(dropped['wraps'])} wrap surfaces on them or unused")
    return out


#: OpenSim writes nested class names as tags (``ElasticFoundationForce::ContactParameters``),
#: which XML parsers refuse; they are read as ``ElasticFoundationForce__ContactParameters``.
_SCOPED_TAG = re.compile(r"(</?[A-Za-z_][\w.]*)::")


def import_osim(path: str | Path, *, geometry_dirs: tuple[str | Path, ...] = (),
                mesh_substitutes: dict[str, str] | None = None,
                ) -> tuple[dict[str, Any], ImportReport]:
    """Read an OpenSim 4 model file into a ligsim model document (SI units).

    Parameters
    ----------
    path : str or Path
        An ``.osim`` file (OpenSim 4 format, ``PhysicalOffsetFrame`` joint frames).
    geometry_dirs : tuple of paths
        Folders to look for contact mesh files in, after the file's own folder and its
        ``Geometry/`` (OpenSim's search order; :mod:`ligsim.io.osim_contact`).
    mesh_substitutes : dict of str to str, optional
        Contact mesh files to read in place of those the file names (reported).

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
    try:
        return _import(Path(path), geometry_dirs, mesh_substitutes)
    except _BadValue as exc:
        raise ModelError(format_problem(str(path), *exc.args)) from None


def _import(path: Path, geometry_dirs: tuple[str | Path, ...] = (),
            mesh_substitutes: dict[str, str] | None = None,
            ) -> tuple[dict[str, Any], ImportReport]:
    check_readable(path, error=ModelError)
    try:
        root = ET.fromstring(_SCOPED_TAG.sub(r"\1__", path.read_text()))
    except (ET.ParseError, OSError, UnicodeDecodeError) as exc:
        raise ModelError(f"{path}: (document): is not a readable .osim file; got {exc}") from None
    model = root.find("Model") if root.tag == "OpenSimDocument" else root
    if model is None or model.tag != "Model":
        raise ModelError(f"{path}: (document): needs an OpenSimDocument/Model element")
    if model.find("JointSet") is None and model.find("BodySet/objects/Body/Joint") is not None:
        raise ModelError(f"{path}: (document): OpenSim 3 format; open and re-save it in "
                         "OpenSim 4 first")
    report = ImportReport(str(path))
    bodies = [b.get("name", "") for b in _objects(model, "BodySet")]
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
    doc["wraps"] = _wrap_objects(model, report)
    _forces(model, frames, doc, report)
    muscles = [n for n, e in doc["elements"].items() if e["kind"] == "muscle"]
    if muscles:
        report.lossy.append(f"{len(muscles)} Thelen2003Muscle: passive fibre force only, "
                            f"active force dropped ({', '.join(muscles)})")
    for m in _objects(model, "MarkerSet"):
        body, rot, origin = frames.resolve(_text(m, "socket_parent_frame", ""))
        loc = rot @ np.asarray(_floats(m, "location", [0, 0, 0]), float) + origin
        doc["landmarks"][m.get("name")] = {"body": body, "position": loc.tolist()}
        report.count("landmarks")
    doc["contacts"], problems, assumed, used = import_contacts(
        model, frames, path.parent, geometry_dirs, mesh_substitutes)
    report.unmapped += problems
    for line in assumed:
        report.assume(line)
    for _ in doc["contacts"]:
        report.count("contact pairs")
    if doc["contacts"]:
        report.assume(CONTACT_ASSUMPTION)
    _unmapped_parts(model, report, used)
    doc["metadata"] = {"imported_from": str(path), "import_report": {
        "lossy": report.lossy, "unmapped": report.unmapped, "assumptions": report.assumptions}}
    return doc, report


# ---------------------------------------------------------------------------------------
# export
# ---------------------------------------------------------------------------------------
