"""Contact of an ``.osim`` file as elastic-foundation pairs (JAM's and OpenSim's own).

:func:`import_contacts` maps every ``Smith2018ArticularContactForce`` between two
``Smith2018ContactMesh`` components to a ``method: elastic_foundation`` pair of a ligsim
model document (:mod:`ligsim.contact.ef_pairs`):

* the force's casting mesh is surface A (its faces carry the springs), the target mesh
  surface B; proximity by rays along each casting face's inward normal (``proximity: ray``)
  between the force's ``min_proximity`` and ``max_proximity``;
* each mesh's ``elastic_modulus``, ``poissons_ratio`` and ``thickness`` become the pair's
  ``layer`` (casting) and ``target_layer`` (target); ``use_variable_thickness`` becomes
  ``thickness_from: {file: mesh_back_file, min_thickness, max_thickness}``, which ligsim
  measures as ``Smith2018ContactMesh`` does;
* ``elastic_foundation_formulation`` is the ``law``; ``use_lumped_contact_model`` chooses
  ``layers: lumped`` or ``series``.

Mesh files are looked for as OpenSim does: beside the ``.osim``, in its ``Geometry/``
folder, then in the extra ``geometry_dirs``. A pair whose mesh files are not found is
reported as not mapped, naming the file. The document holds absolute paths; a caller that
writes it to a file makes them relative (:func:`relative_mesh_files`).

``ElasticFoundationForce`` (Simbody's linear springs, stiffness k in N/m³ per unit depth
on each face of a ``ContactMesh``, depth to the closest point of the other geometry) maps
to ``proximity: nearest`` with a layer of modulus k, ν = 0 and thickness 1 m (so that
``K/h = k``); between two meshes both carry springs and each side counts half
(``two_sided``), as Simbody does. Dissipation and friction are dropped (quasi-static) and
reported.

Not mapped (reported): a mesh with an offset ``location``/``orientation`` or unequal
``scale_factors``, a disabled force, and a negative ``min_proximity`` (ligsim's rays do not
look behind a face). Assumed (reported): a ray takes the first target face it leaves, where
JAM takes the first face it hits; the two are the same face for a ray that starts inside a
closed target mesh, which is how a penetrating face's ray starts.
"""

from __future__ import annotations

import copy
import itertools
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ligsim.io.mesh import layer_meshes, mesh_surfaces

__all__ = ["CONTACT_ASSUMPTION", "import_contacts", "relative_mesh_files"]

CONTACT_ASSUMPTION = (
    "Smith2018ArticularContactForce -> elastic_foundation (ray): each casting face's ray "
    "takes the first target face it leaves (JAM: the first face it hits; the same face "
    "for a ray that starts inside a closed target mesh, as a penetrating face's does)")


def _text(node: ET.Element, tag: str, default: str = "") -> str:
    child = node.find(tag)
    return default if child is None or child.text is None else child.text.strip()


def _number(node: ET.Element, tag: str, default: float) -> float:
    text = _text(node, tag)
    return float(text) if text else default


def _located(name: str | None, file: str, dirs: list[Path], problems: list[str]) -> Path | None:
    """The first ``dir / file`` that exists (an absolute ``file`` as it is), else None."""
    for d in dirs:
        if (d / file).is_file():
            return (d / file).resolve()
    problems.append(f"contact mesh {name}: mesh file {file} not found (searched "
                    f"{', '.join(str(d) for d in dirs)})")
    return None


def _body_of(node: ET.Element, frames: Any, problems: list[str]) -> str | None:
    """The body a contact mesh sits on, or None where it is offset from the body's frame."""
    body, rot, origin = frames.resolve(_text(node, "socket_frame"))
    placed = [float(v) for v in _text(node, "location", "0 0 0").split()
              + _text(node, "orientation", "0 0 0").split()]
    if np.abs(rot - np.eye(3)).max() > 0 or np.abs(origin).max() > 0 or any(placed):
        problems.append(f"contact mesh {node.get('name')}: its frame or location/orientation "
                        f"is offset from body {body} (ligsim meshes sit in their body's "
                        f"frame)")
        return None
    return body


def _mesh(node: ET.Element, frames: Any, dirs: list[Path], substitutes: Mapping[str, str],
          problems: list[str], assumptions: list[str]) -> dict[str, Any] | None:
    """Body, mesh file and layer of one Smith2018ContactMesh, or None (problem recorded)."""
    name = node.get("name")
    body = _body_of(node, frames, problems)
    if body is None:
        return None
    scale = {float(v) for v in _text(node, "scale_factors", "1 1 1").split()}
    if len(scale) != 1:
        problems.append(f"contact mesh {name}: unequal scale_factors {sorted(scale)}")
        return None
    files = {"mesh_file": _text(node, "mesh_file")}
    variable = _text(node, "use_variable_thickness").lower() == "true"
    if variable:
        files["mesh_back_file"] = _text(node, "mesh_back_file")
    for key, file in list(files.items()):
        if file in substitutes:
            files[key] = substitutes[file]
            assumptions.append(f"contact mesh {name}: {key} {file} replaced by "
                               f"{substitutes[file]} (mesh substitutes)")
    found = {}
    for key, file in files.items():
        found[key] = _located(name, file, dirs, problems)
        if found[key] is None:
            return None
    layer: dict[str, Any] = {"elastic_modulus": _number(node, "elastic_modulus", 1e6),
                             "poissons_ratio": _number(node, "poissons_ratio", 0.5)}
    if variable:
        layer["thickness_from"] = {"file": str(found["mesh_back_file"]),
                                   "min_thickness": _number(node, "min_thickness", 0.001),
                                   "max_thickness": _number(node, "max_thickness", 0.01)}
    else:
        layer["thickness"] = _number(node, "thickness", 0.005)
    surface: dict[str, Any] = {"type": "mesh", "file": str(found["mesh_file"])}
    if scale != {1.0}:
        surface["scale"] = scale.pop()
    return {"body": body, "surface": surface, "layer": layer}


def import_contacts(model: ET.Element, frames: Any, osim_dir: Path,
                    geometry_dirs: Iterable[str | Path] = (),
                    substitutes: Mapping[str, str] | None = None,
                    ) -> tuple[dict, list[str], list[str], set[str]]:
    """EF pairs of the file's Smith 2018 contact forces.

    Parameters
    ----------
    model : Element
        The ``Model`` element.
    frames
        The importer's frame resolver (``resolve(ref) -> (body, R, origin)``).
    osim_dir : Path
        The ``.osim`` file's folder.
    geometry_dirs : iterable of paths
        Further folders to look for mesh files in, after ``osim_dir`` and its ``Geometry/``.
    substitutes : mapping of str to str, optional
        ``{file named in the .osim: file to read instead}``, e.g. a stand-in for a mesh the
        user lacks; each use is reported as an assumption.

    Returns
    -------
    contacts : dict
        ``{force name: contact pair}`` for the document's ``contacts``.
    problems : list of str
        One line per force or mesh not mapped, and why.
    assumptions : list of str
        One line per substituted mesh file.
    meshes : set of str
        Names of the Smith2018ContactMesh components that some pair uses.
    """
    dirs = [osim_dir, osim_dir / "Geometry", *(Path(d) for d in geometry_dirs)]
    problems: list[str] = []
    assumptions: list[str] = []
    nodes = {c.get("name", ""): c for c in model.iterfind("ContactGeometrySet/objects/*")
             if c.tag == "Smith2018ContactMesh"}
    meshes = {n: _mesh(c, frames, dirs, substitutes or {}, problems, assumptions)
              for n, c in nodes.items()}
    contacts, used = _elastic_foundation(model, frames, dirs, problems, assumptions)
    for force in model.iterfind("ForceSet/objects/Smith2018ArticularContactForce"):
        name = force.get("name", "")
        if _text(force, "appliesForce", "true").lower() == "false":
            problems.append(f"force {name}: Smith2018ArticularContactForce disabled in the "
                            f"file; left out")
            continue
        refs = [os.path.basename(_text(force, f"socket_{s}_mesh")) for s in ("casting",
                                                                              "target")]
        cast, target = (meshes.get(r) for r in refs)
        if cast is None or target is None:
            bad = refs[0] if cast is None else refs[1]
            problems.append(f"force {name}: Smith2018ArticularContactForce not mapped: its "
                            f"mesh {bad} did not map")
            continue
        min_p = _number(force, "min_proximity", 0.0)
        if min_p < 0:
            problems.append(f"force {name}: min_proximity {min_p} < 0 (rays behind a face) "
                            f"has no ligsim counterpart; left out")
            continue
        lumped = _text(force, "use_lumped_contact_model", "true").lower() == "true"
        contacts[name] = {
            "body_a": cast["body"], "body_b": target["body"],
            "surface_a": cast["surface"], "surface_b": target["surface"],
            "method": "elastic_foundation", "layer": cast["layer"],
            "target_layer": target["layer"],
            "options": {"layers": "lumped" if lumped else "series",
                        "law": _text(force, "elastic_foundation_formulation", "linear"),
                        "proximity": "ray", "min_proximity": min_p,
                        "max_proximity": _number(force, "max_proximity", 0.01)}}
        used.update(refs)
    return contacts, problems, assumptions, used


#: ``nearest`` depths into a target mesh are searched this deep (Simbody's elastic
#: foundation has no limit; ligsim's candidate grid needs one). ASSUMPTION, reported.
EF_MESH_REACH = 0.01  # m


def _geometry(node: ET.Element, frames: Any, dirs: list[Path],
              problems: list[str]) -> dict[str, Any] | None:
    """Body and surface of one ContactMesh or ContactSphere, or None (problem recorded)."""
    if node.tag == "ContactSphere":
        body, rot, origin = frames.resolve(_text(node, "socket_frame"))
        location = np.asarray([float(v) for v in _text(node, "location", "0 0 0").split()])
        return {"body": body, "surface": {"type": "sphere",
                                          "center": (rot @ location + origin).tolist(),
                                          "radius": _number(node, "radius", 0.0)}}
    body = _body_of(node, frames, problems)
    if body is None:
        return None
    found = _located(node.get("name"), _text(node, "filename"), dirs, problems)
    if found is None:
        return None
    return {"body": body, "surface": {"type": "mesh", "file": str(found)}}


def _elastic_foundation(model: ET.Element, frames: Any, dirs: list[Path],
                        problems: list[str], assumptions: list[str]) -> tuple[dict, set[str]]:
    """OpenSim's ElasticFoundationForce pairs (see the module docstring).

    Linear springs k (N/m³) on the mesh faces, depth to the closest point (Simbody); both
    sides of two meshes weighed 1/2.
    """
    nodes = {c.get("name", ""): c for c in model.iterfind("ContactGeometrySet/objects/*")
             if c.tag in ("ContactMesh", "ContactSphere")}
    contacts: dict[str, dict] = {}
    used: set[str] = set()
    for force in model.iterfind("ForceSet/objects/ElasticFoundationForce"):
        sets = force.findall(".//ElasticFoundationForce__ContactParameters")
        for i, params in enumerate(sets):
            name = force.get("name", "") + (f"_{i}" if len(sets) > 1 else "")
            names = _text(params, "geometry").split()
            found = [_geometry(nodes[n], frames, dirs, problems) if n in nodes else None
                     for n in names]
            parts = [p for p in found if p is not None]
            if len(names) != 2 or len(parts) != 2:
                problems.append(f"force {name}: ElasticFoundationForce on {names} not mapped "
                                f"(needs two mapped ContactMesh/ContactSphere geometries)")
                continue
            parts.sort(key=lambda p: p["surface"]["type"] != "mesh")  # springs on a mesh
            a, b = parts
            if a["surface"]["type"] != "mesh":
                problems.append(f"force {name}: ElasticFoundationForce between two spheres "
                                f"has no springs (Simbody needs a mesh); left out")
                continue
            lossy = [k for k in ("dissipation", "static_friction", "dynamic_friction",
                                 "viscous_friction") if _number(params, k, 0.0) != 0.0]
            if lossy:
                assumptions.append(f"force {name}: {', '.join(lossy)} dropped (quasi-static)")
            two_meshes = b["surface"]["type"] == "mesh"
            options = {"proximity": "nearest", "two_sided": two_meshes}
            if two_meshes:
                options["max_proximity"] = EF_MESH_REACH
                assumptions.append(f"force {name}: depths searched to {EF_MESH_REACH} m "
                                   f"(Simbody sets no limit)")
            contacts[name] = {
                "body_a": a["body"], "body_b": b["body"], "surface_a": a["surface"],
                "surface_b": b["surface"], "method": "elastic_foundation",
                # K/h = stiffness: E = k with nu = 0 and a 1 m layer
                "layer": {"elastic_modulus": _number(params, "stiffness", 1e6),
                          "poissons_ratio": 0.0, "thickness": 1.0},
                "options": options}
            used.update(names)
    return contacts, used


def relative_mesh_files(doc: Mapping[str, Any], base: str | Path) -> dict[str, Any]:
    """A copy of ``doc`` whose mesh files (surfaces and layers' bones) are relative to ``base``."""
    out = copy.deepcopy(dict(doc))
    # a surface two pairs share (one target mesh) is one object, and is rewritten once
    entries = {id(e): e for _, e in itertools.chain(mesh_surfaces(out), layer_meshes(out))}
    for entry in entries.values():
        entry["file"] = os.path.relpath(entry["file"], base)  # type: ignore[index]
    return out
