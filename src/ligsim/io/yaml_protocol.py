"""Protocol documents in YAML: load by path or bundled name."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml
from pydantic import ValidationError

from ligsim._errors import ProtocolError
from ligsim._validate import format_problem, pydantic_problems
from ligsim.protocols.spec import ProtocolSpec

__all__ = ["bundled_protocols", "load_protocol"]


def bundled_protocols() -> dict[str, Path]:
    """Names and paths of the protocols shipped with ligsim."""
    library = resources.files("ligsim.protocols") / "library"
    return {p.name.removesuffix(".yaml"): Path(str(p)) for p in sorted(
        library.iterdir(), key=lambda p: p.name) if p.name.endswith(".yaml")}


def load_protocol(name_or_path: str | Path) -> ProtocolSpec:
    """Load and validate a protocol from a YAML file or a bundled name."""
    path = Path(name_or_path)
    known = bundled_protocols()
    if not path.exists():
        if str(name_or_path) not in known:
            raise ProtocolError(format_problem(str(name_or_path), "(file)",
                                f"is neither a file nor a bundled protocol ({', '.join(known)})",
                                str(name_or_path)))
        path = known[str(name_or_path)]
    try:
        return ProtocolSpec.model_validate(yaml.safe_load(path.read_text()))
    except ValidationError as exc:
        lines = [format_problem(str(name_or_path), *p) for p in pydantic_problems(exc)]
        raise ProtocolError("\n".join(lines)) from None
