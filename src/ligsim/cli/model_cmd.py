"""``ligsim model list|show|check|import|export``."""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from ligsim._errors import InputError
from ligsim.io.output import output_file
from ligsim.io.yaml_model import bundled_models, load_model

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``model`` command group."""
    model = sub.add_parser("model", help="list, show and check model files")
    group = model.add_subparsers(dest="model_command", required=True)
    group.add_parser("list", help="list the bundled models").set_defaults(handler=_list)
    show = group.add_parser("show", help="print a model (bundled name or file) as YAML")
    show.add_argument("model")
    show.set_defaults(handler=_show)
    check = group.add_parser("check", help="validate a model file and summarise it")
    check.add_argument("file")
    check.set_defaults(handler=_check)
    imp = group.add_parser("import", help="import an OpenSim .osim model; print what mapped")
    imp.add_argument("file", help="OpenSim 4 model file (.osim)")
    imp.add_argument("--out", help="write the ligsim model here (YAML)")
    imp.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    imp.add_argument("--keep-bodies", help="comma-separated bodies to keep (e.g. a knee out of "
                     "a whole-body model); elements and wraps on other bodies are dropped")
    imp.add_argument("--geometry", action="append", metavar="DIR",
                     help="a folder to look for contact mesh files in (after the file's own "
                     "folder and its Geometry/); repeatable")
    imp.add_argument("--substitute", action="append", metavar="NAME=FILE",
                     help="read mesh FILE where the .osim names NAME (a stand-in; reported); "
                     "repeatable")
    imp.set_defaults(handler=_import)
    exp = group.add_parser("export", help="export a model (bundled name or file) to OpenSim")
    exp.add_argument("model")
    exp.add_argument("--format", choices=["osim"], default="osim")
    exp.add_argument("--out", required=True, help="output file (.osim)")
    exp.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    exp.set_defaults(handler=_export)


#: Width of ``model list`` lines (characters).
LIST_WIDTH = 100


def _list(args: argparse.Namespace) -> int:
    print(f"{'name':20s} {'free DOF':>8s} {'elements':>8s}  description "
          "(in full: ligsim model show NAME)")
    for name in bundled_models():
        model = load_model(name)
        s = model.structure
        variant = str(model.spec.metadata.get("variant", "")).split(":")[0]
        tail = f" (variant {variant})" if variant else ""
        prefix = f"{name:20s} {len(s.indices('free')):8d} {len(s.element_names):8d}  "
        first = " ".join(model.spec.description.split()).split(". ")[0]
        room = LIST_WIDTH - len(prefix) - len(tail)
        print(prefix + (first if len(first) <= room else first[:room - 1] + "…") + tail)
    return 0


def _show(args: argparse.Namespace) -> int:
    print(yaml.safe_dump(load_model(args.model).to_dict(), sort_keys=False), end="")
    return 0


def _check(args: argparse.Namespace) -> int:
    model = load_model(args.file)
    s = model.structure
    counts = {mode: len(s.indices(mode)) for mode in ("free", "prescribed", "locked")}
    print(f"{args.file}: ok: model {model.name!r}, {len(s.body_names) - 1} bodies, "
          f"{len(s.joint_names)} joints, {len(s.coordinate_names)} coordinates "
          f"({counts['free']} free, {counts['prescribed']} prescribed, "
          f"{counts['locked']} locked), {len(s.element_names)} line elements, "
          f"{len(s.bushing_names)} bushings, {len(s.load_names)} loads")
    return 0


def _substitution(text: str) -> tuple[str, str]:
    name, sep, file = text.partition("=")
    if not (sep and name and file):
        raise InputError(f"--substitute: must be NAME=FILE (a mesh file name of the .osim and "
                         f"the file to read instead); got {text!r}")
    return name, file


def _import(args: argparse.Namespace) -> int:
    from ligsim.io.mesh import read_meshes
    from ligsim.io.osim import import_osim
    from ligsim.io.osim_contact import relative_mesh_files
    from ligsim.io.yaml_model import save_model
    from ligsim.model import Model

    substitutes = dict(_substitution(s) for s in args.substitute or ())

    def read():
        doc, report = import_osim(args.file, geometry_dirs=tuple(args.geometry or ()),
                                  mesh_substitutes=substitutes)
        if getattr(args, "keep_bodies", None):
            from ligsim.io.osim_import import keep_bodies

            doc = keep_bodies(doc, args.keep_bodies.split(","), report)
        return doc, report

    if args.out is None:
        doc, report = read()
        Model.from_spec(doc, meshes=read_meshes(doc, source=args.file), source=args.file)
        print(report)
        return 0
    with output_file(args.out, force=args.force) as partial:
        doc, report = read()
        folder = Path(args.out).resolve().parent
        doc = relative_mesh_files(doc, folder)  # mesh files relative to the written model
        model = Model.from_spec(doc, meshes=read_meshes(doc, base_dir=folder,
                                                        source=args.file), source=args.file)
        save_model(model, partial, overwrite=True)
    print(report)
    print(f"wrote {args.out}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from ligsim.io.osim import export_osim

    model = load_model(args.model)
    with output_file(args.out, force=args.force) as partial:
        report = export_osim(model, partial, overwrite=True)
    print(report)
    print(f"wrote {args.out}")
    return 0
