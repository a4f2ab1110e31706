"""
sweeps over the exchanged histories of the inter-system iteration
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['combine_rows', 'deck_change', 'force_residual']
def combine_rows(rows: numpy.ndarray, coefficients: numpy.ndarray, reference_row: typing.SupportsInt | typing.SupportsIndex, out: numpy.ndarray) -> float:
    """
    out = coefficients @ rows (written in place, any shape of n values) in one sweep; returns sum (out - rows[reference_row])^2.
    """
def deck_change(deck: numpy.ndarray, before: numpy.ndarray | None) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
    """
    Per deck channel (sum (deck - before)^2, sum deck^2) over (n_samples, n_contacts, 9) C-contiguous float64 arrays, each (9,); before None: zero.
    """
def force_residual(target: numpy.ndarray, input: numpy.ndarray, forces: numpy.ndarray, static_forces: numpy.ndarray, residual: numpy.ndarray) -> tuple[float, float]:
    """
    residual = target - input (written in place; may be target or input) in one sweep; returns (sum residual^2, sum (forces - static_forces)^2), static_forces (n_wheelsets, channels) per row.
    """
