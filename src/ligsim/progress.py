"""Progress of long work on a terminal; silent with ``quiet`` or when stderr is no terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable

__all__ = ["progress_reporter"]


def progress_reporter(label: str, *, quiet: bool = False) -> tuple[Callable[[int, int, str], None],
                                                                   Callable[[], None]]:
    """A ``progress(done, total, text)`` callback and a ``close()`` for it.

    Uses tqdm on an interactive terminal; does nothing when ``quiet`` or when standard
    error is redirected (CI logs, pipes).
    """
    if quiet or not sys.stderr.isatty():
        return (lambda done, total, text: None), (lambda: None)
    from tqdm import tqdm

    bar = tqdm(total=None, desc=label, file=sys.stderr, leave=False)

    def update(done: int, total: int, text: str) -> None:
        bar.total = total
        bar.n = done
        bar.set_postfix_str(text, refresh=True)

    return update, bar.close
