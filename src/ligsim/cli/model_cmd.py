"""``ligsim model list|show|check``."""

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
