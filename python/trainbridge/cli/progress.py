"""Progress bars on standard error (tqdm): ISI passes of one run, cases of a sweep."""

from __future__ import annotations

import sys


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
