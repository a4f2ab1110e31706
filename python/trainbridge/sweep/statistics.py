"""Statistics of an index over the irregularity samples of a sweep: mean, standard deviation and a
characteristic value, per (train, speed).

The characteristic value is, by default, the upper 95 % fractile estimated from the samples as in
EN 1990 Annex D.7.2 (the characteristic value of a property from n tests, coefficient of variation
unknown): ``mean + k_n s`` with ``k_n = t_{0.95, n-1} sqrt(1 + 1/n)`` (Student's t; the values of
EN 1990 Table D1, "V_X unknown": n = 3: 3.37, 5: 2.33, 10: 1.92, 30: 1.73, infinity: 1.64). It is
the EN's own rule for turning a few random outcomes into a characteristic value with the sample
size accounted for, and it tends to the 95 % fractile of a normal distribution (mean + 1.645
sigma) when n is large; a fixed mean + 2 sigma is less cautious than it for up to 8 samples
(k_8 = 2.01) and more cautious from 9 on (k_9 = 1.96). The rules ``"mean + K std"`` (a fixed K) and ``"quantile Q"``
(the empirical Q quantile, linear interpolation as numpy's default) may be chosen instead.

With one sample the standard deviation is not defined (NaN, and so is the characteristic value,
except for the quantile rule); a deterministic sweep (a smooth track or a measured profile: no
seed) has standard deviation 0 and the characteristic value is the value itself.
"""

from __future__ import annotations

import math
import re

import numpy as np

from trainbridge.errors import InputError

#: The default rule (see the module docstring).
DEFAULT_RULE = "en1990"

_MEAN_K = re.compile(r"^\s*mean\s*\+\s*([0-9.eE+-]+)\s*(std|sigma|s)\s*$")
_QUANTILE = re.compile(r"^\s*quantile\s+([0-9.eE+-]+)\s*$")


def parse_rule(rule: str | None) -> tuple[str, float]:
    """("en1990", 0.95) | ("mean_k", K) | ("quantile", Q) of a rule text; InputError otherwise."""
    text = DEFAULT_RULE if rule is None else str(rule)
    if text.strip().lower() in ("en1990", "en 1990", "en1990 d.7.2"):
        return "en1990", 0.95
    what = "'en1990' (EN 1990 D.7.2: mean + k_n std, 95 %), 'mean + K std' or 'quantile Q' with 0 < Q < 1"
    m = _MEAN_K.match(text.lower())
    if m:
        try:
            k = float(m.group(1))
        except ValueError:
            raise InputError(f"characteristic {rule!r}: expected {what}") from None
        if not (math.isfinite(k) and k >= 0):
            raise InputError(f"characteristic {rule!r}: K must be a finite number >= 0")
        return "mean_k", k
    m = _QUANTILE.match(text.lower())
    if m:
        try:
            q = float(m.group(1))
        except ValueError:
            raise InputError(f"characteristic {rule!r}: expected {what}") from None
        if not (0 < q < 1):
            raise InputError(f"characteristic {rule!r}: Q must lie in (0, 1)")
        return "quantile", q
    raise InputError(f"characteristic {rule!r}: expected {what}")


def rule_text(rule: str | None) -> str:
    """The rule as the dataset's attribute ``rule`` states it."""
    kind, value = parse_rule(rule)
    if kind == "en1990":
        return "mean + k_n std, k_n = t(0.95, n-1) sqrt(1 + 1/n) (EN 1990 D.7.2, V_X unknown)"
    if kind == "mean_k":
        return f"mean + {value:g} std"
    return f"quantile {value:g}"


def en1990_kn(n: int) -> float:
    """k_n of EN 1990 Table D1 (95 % fractile, V_X unknown) for n samples; NaN for n < 2."""
    if n < 2:
        return math.nan
    from scipy.stats import t

    return float(t.ppf(0.95, n - 1) * math.sqrt(1.0 + 1.0 / n))


def sample_statistics(values: np.ndarray, rule: str | None = None, deterministic: bool = False):
    """(mean, std, characteristic) over the last axis (the samples) of ``values``, NaN-aware (a
    failed or missing sample is left out and n counts the others). ``std`` with n - 1 (the sample
    standard deviation). ``deterministic``: the samples are one run of a smooth track (std 0)."""
    values = np.asarray(values, dtype=float)
    kind, parameter = parse_rule(rule)
    finite = np.isfinite(values)
    n = finite.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        total = np.where(finite, values, 0.0).sum(axis=-1)
        mean = np.where(n > 0, total / np.maximum(n, 1), np.nan)
        squares = np.where(finite, (values - mean[..., None]) ** 2, 0.0).sum(axis=-1)
        std = np.where(n > 1, np.sqrt(squares / np.maximum(n - 1, 1)), np.nan)
    if deterministic:
        std = np.where(n > 0, 0.0, np.nan)
        return mean, std, mean.copy()
    if kind == "quantile":
        characteristic = np.full(mean.shape, np.nan)
        flat_values = values.reshape(-1, values.shape[-1])
        flat = characteristic.reshape(-1)
        for k, row in enumerate(flat_values):
            row = row[np.isfinite(row)]
            if row.size:
                flat[k] = np.quantile(row, parameter)
        return mean, std, characteristic
    if kind == "mean_k":
        return mean, std, mean + parameter * std
    kn = np.vectorize(en1990_kn, otypes=[float])(n) if n.size else np.zeros(n.shape)
    return mean, std, mean + kn * std


__all__ = ["DEFAULT_RULE", "en1990_kn", "parse_rule", "rule_text", "sample_statistics"]
