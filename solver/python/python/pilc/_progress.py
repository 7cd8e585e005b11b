"""The progress bar of ``pilc.run(progress=True)``: tqdm's (``tqdm.auto``: a text bar in a
terminal, a widget in Jupyter) when tqdm is installed, else one line on stderr rewritten in
place."""

from __future__ import annotations

import sys
import time

# typing is imported only by type checkers (it costs `import pilc` a third of its time).
TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any, Callable, Optional

    Progress = Callable[[int, int], None]


class _Line:
    """``trial 3/20 1.2 s`` on stderr, rewritten after every trial."""

    def __init__(self) -> None:
        self._start = time.monotonic()

    def __call__(self, done: int, total: int) -> None:
        elapsed = time.monotonic() - self._start
        end = "\n" if done >= total else ""
        sys.stderr.write(f"\rtrial {done}/{total} {elapsed:.1f} s{end}")
        sys.stderr.flush()

    def close(self) -> None:
        """Ends the line."""
        sys.stderr.write("\n")


class _Tqdm:
    def __init__(self, tqdm: Any) -> None:
        self._tqdm = tqdm
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = self._tqdm(total=total, unit="trial", desc="pilc", leave=True)
        self._bar.update(done - self._bar.n)
        if done >= total:
            self.close()

    def close(self) -> None:
        """Closes the bar (tqdm prints its last state)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


class Bar:
    """A progress callback (done, total) that can be closed early (an interrupt)."""

    def __init__(self) -> None:
        import importlib

        try:
            tqdm = importlib.import_module("tqdm.auto").tqdm
        except ImportError:
            self._impl: Any = _Line()
        else:
            self._impl = _Tqdm(tqdm)
        self._open = True

    def __call__(self, done: int, total: int) -> None:
        self._impl(done, total)
        if done >= total:
            self._open = False

    def close(self) -> None:
        """Closes the bar unless the last trial did already."""
        if self._open:
            self._open = False
            self._impl.close()


def bar(enabled: bool) -> Optional[Bar]:
    """A progress bar when ``enabled``."""
    return Bar() if enabled else None
