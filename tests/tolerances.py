"""Named tolerances of the test suite, each with the reason it has the size it has.

Use a name where its reason is the reason of the comparison; a tolerance with another reason stays
a number with its own reason beside it (a discretisation error, an iteration tolerance, the digits
of a published value, ...). ``tests/`` is on ``sys.path`` (tests/conftest.py)::

    from tolerances import ROUND_OFF, assert_close

    assert value == pytest.approx(expected, rel=ROUND_OFF)
    assert_close(got, ref, of_peak=ROUND_OFF, why="the same pass, summed in another order")
"""

from __future__ import annotations

import numpy as np

#: The same arithmetic in another order (a loop against its vectorised form, another summation
#: order or factorisation of the same matrix, a unit conversion, a %.17g file round trip, the
#: same closed form rearranged): each operation rounds by at most 1.1e-16 of its value, and the
#: few to some thousands of operations of these comparisons stay well below 1e-12 of the scale,
#: while a wrong term, index or sign differs by far more.
ROUND_OFF = 1e-12


def assert_close(actual, expected, *, rtol: float = 0.0, atol: float = 0.0, of_peak: float = 0.0, why: str) -> None:
    """``np.testing.assert_allclose`` with the bound given as the sum of ``rtol`` of each expected
    value, ``atol`` and ``of_peak`` times the largest |expected|; ``why`` is the tolerance's reason
    (required: it is printed when the comparison fails)."""
    expected = np.asarray(expected)
    bound = atol + (of_peak * float(np.max(np.abs(expected))) if of_peak and expected.size else 0.0)
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=bound, err_msg=why)
