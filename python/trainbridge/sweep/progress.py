"""The progress bar over the cases of a sweep, on standard error (tqdm).

The sweep draws it (:func:`trainbridge.sweep.cases.run_sweep`), so it lives with the sweep; the
command line's own bar over the passes of one run is :class:`trainbridge.cli.progress.ISIProgress`.
"""

from __future__ import annotations

import sys


class CaseProgress:
    """A bar over the cases of a sweep; ``done(label, ok)`` after each."""

    def __init__(self, total: int, initial: int = 0, quiet: bool = False):
        self._bar = None
        if not quiet:
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=initial, desc="sweep", unit="case", file=sys.stderr, disable=None,
                             dynamic_ncols=True)
        self.failed = 0

    def done(self, label: str, ok: bool) -> None:
        self.failed += 0 if ok else 1
        if self._bar is not None:
            self._bar.set_postfix_str(f"last {label}" + (f", {self.failed} failed" if self.failed else ""),
                                      refresh=False)
            self._bar.update(1)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


__all__ = ["CaseProgress"]
