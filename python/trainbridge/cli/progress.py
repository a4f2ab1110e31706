"""Progress bars on standard error (tqdm): ISI passes of one run, cases of a sweep (the sweep's
own, :mod:`trainbridge.sweep.progress`, importable from here too)."""

from __future__ import annotations

import sys

from trainbridge.sweep.progress import CaseProgress


class ISIProgress:
    """A bar over the passes of one run showing the residuals; ``update`` is the simulate callback."""

    def __init__(self, label: str, quiet: bool = False):
        self.label = label
        self.quiet = quiet
        self._bar = None

    def __enter__(self):
        if not self.quiet:
            from tqdm import tqdm

            self._bar = tqdm(desc=self.label, unit="pass", file=sys.stderr, leave=True, dynamic_ncols=True,
                             disable=None,
                             bar_format="{desc}: {n_fmt} passes [{elapsed}] {postfix}")
        return self

    def update(self, pass_number: int, force_residual: float, deck_residual: float) -> None:
        if self._bar is not None:
            self._bar.set_postfix_str(f"force residual {force_residual:.2e}, deck residual {deck_residual:.2e}",
                                      refresh=False)
            self._bar.update(max(0, int(pass_number) - self._bar.n))

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.close()
        return False


__all__ = ["CaseProgress", "ISIProgress"]
