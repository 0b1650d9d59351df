"""Mesh files of contact surfaces: read once (trimesh), kept beside the model as arrays.

The numerical core (:mod:`ligsim.contact`) never opens a file. A model document names its
mesh surfaces by file (``{type: mesh, file: part.stl, ...}``); :func:`read_meshes` reads
every such file of a document into :class:`~ligsim.contact.surfaces.MeshArrays` keyed by
the ``file`` string as written, and :func:`ligsim.load_model` passes them to the compiler.
The compiled :class:`~ligsim.Model` keeps them (``Model.meshes``), so ``with_values`` and
``replace`` rebuild the model from the same arrays without reading the files again.

A file is read once per process while its modification time is unchanged (an in-memory
cache keyed by absolute path and mtime).
"""

from __future__ import annotations

import functools
import itertools
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, cast

import numpy as np

from ligsim._errors import ModelError
from ligsim.contact.surfaces import MeshArrays

__all__ = ["MeshArrays", "layer_meshes", "mesh_surfaces", "read_mesh", "read_meshes"]


def _fail(source: str, path: str, rule: str, got: Any) -> ModelError:
    return ModelError(f"{source}: {path}: {rule}; got {got!r}")


@functools.lru_cache(maxsize=32)
def _read_cached(file: str, mtime: float) -> MeshArrays:
    try:
        import trimesh
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "mesh contact surfaces need trimesh: pip install 'ligsim[mesh]'"
        ) from exc
    mesh = cast("trimesh.Trimesh", trimesh.load(file, force="mesh"))  # force: one Trimesh
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    for a in (vertices, faces):
        a.setflags(write=False)
    return MeshArrays(vertices, faces)


def read_mesh(file: str | Path, *, source: str = "<model>", path: str = "file") -> MeshArrays:
    """Vertices (n, 3), in the file's own length unit, and faces (m, 3) of a mesh file.

    Parameters
    ----------
    file : str or Path
        An STL (or any format trimesh reads) file.
    source, path : str
        The model file and the field naming ``file``, for error messages.

    Raises
    ------
    ModelError
        ``source: path: mesh file not found; got 'file'`` or ``...: mesh has no triangles``.
    ImportError
        When trimesh is not installed (``pip install 'ligsim[mesh]'``).
    """
    file = str(file)
    if not os.path.isfile(file):
        raise _fail(source, path, "mesh file not found", file)
    arrays = _read_cached(os.path.abspath(file), os.path.getmtime(file))
    if len(arrays.faces) == 0:
        raise _fail(source, path, "mesh has no triangles", file)
    return arrays


def _field(obj: Any, name: str) -> Any:
    return obj.get(name) if isinstance(obj, Mapping) else getattr(obj, name, None)


def _walk(surface: Any, path: str) -> Iterator[tuple[str, Mapping[str, Any]]]:
    if not isinstance(surface, Mapping):
        return
    if surface.get("type") == "mesh":
        yield path, surface
    for i, part in enumerate(surface.get("parts") or ()):
        yield from _walk(part, f"{path}.parts.{i}")


def mesh_surfaces(spec: Any) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """``(dotted path, surface mapping)`` of every mesh surface of a model document.

    ``spec`` is a :class:`~ligsim.model.spec.ModelSpec` or the plain document mapping.
    """
    for name, pair in (_field(spec, "contacts") or {}).items():
        for side in ("surface_a", "surface_b"):
            yield from _walk(_field(pair, side), f"contacts.{name}.{side}")


def layer_meshes(spec: Any) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """``(dotted path, thickness_from mapping)`` of every elastic layer measured to a bone mesh."""
    for name, pair in (_field(spec, "contacts") or {}).items():
        for side in ("layer", "target_layer"):
            back = (_field(pair, side) or {}).get("thickness_from")
            if isinstance(back, Mapping):
                yield f"contacts.{name}.{side}.thickness_from", back


def read_meshes(spec: Any, *, base_dir: str | Path | None = None,
                source: str = "<model>") -> dict[str, MeshArrays]:
    """Read every mesh file a model document names (surfaces and layers' bone meshes).

    Parameters
    ----------
    spec : ModelSpec or mapping
        The model document.
    base_dir : str or Path, optional
        Directory that relative ``file`` paths are read from (the model file's directory;
        default: the working directory).
    source : str
        The model file, for error messages.

    Returns
    -------
    dict
        ``{file as written in the document: MeshArrays}``, for
        ``Model.from_spec(spec, meshes=...)``. Empty when the document has no mesh surface.
    """
    meshes: dict[str, MeshArrays] = {}
    for path, surface in itertools.chain(mesh_surfaces(spec), layer_meshes(spec)):
        file = surface.get("file")
        if not isinstance(file, str):
            raise _fail(source, f"{path}.file", "must be the path of an STL file", file)
        if file not in meshes:
            full = file if base_dir is None else os.path.join(base_dir, file)
            meshes[file] = read_mesh(full, source=source, path=f"{path}.file")
    return meshes
