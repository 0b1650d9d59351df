"""BENCHMARKS.md is shared: each benchmark replaces its own ``## `` section only."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "BENCHMARKS.md"


def write_section(section: str, text: str, path: Path = BENCHMARKS) -> Path:
    """Replace the section headed ``section`` with ``text`` (which starts with that heading),
    or append it; every other section is left as it is."""
    old = path.read_text() if path.exists() else "# Benchmarks\n"
    pattern = re.compile(rf"^{re.escape(section)}\n.*?(?=^## |\Z)", re.S | re.M)
    block = text.rstrip("\n") + "\n"
    if pattern.search(old):
        new = pattern.sub(lambda _: block + "\n", old)
    else:
        new = old.rstrip("\n") + "\n\n" + block
    path.write_text(new.rstrip("\n") + "\n")
    return path
