"""``ligsim model list|show|check|import|export``."""

from __future__ import annotations

import argparse

import yaml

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
    imp.set_defaults(handler=_import)
    exp = group.add_parser("export", help="export a model (bundled name or file) to OpenSim")
    exp.add_argument("model")
    exp.add_argument("--format", choices=["osim"], default="osim")
    exp.add_argument("--out", required=True, help="output file (.osim)")
    exp.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    exp.set_defaults(handler=_export)


def _list(args: argparse.Namespace) -> int:
    for name in bundled_models():
        model = load_model(name)
        first = model.spec.description.strip().split(". ")[0]
        print(f"{name:24s} {first}")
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


def _import(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ligsim.io.osim import import_osim
    from ligsim.io.yaml_model import save_model
    from ligsim.model import Model

    if args.out and Path(args.out).exists() and not args.force:
        raise FileExistsError(f"{args.out}: exists; pass --force to replace it")
    doc, report = import_osim(args.file)
    model = Model.from_spec(doc, source=args.file)
    print(report)
    if args.out:
        save_model(model, args.out, overwrite=args.force)
        print(f"wrote {args.out}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from ligsim.io.osim import export_osim

    report = export_osim(load_model(args.model), args.out, overwrite=args.force)
    print(report)
    print(f"wrote {args.out}")
    return 0
