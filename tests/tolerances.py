"""Named tolerances of the test suite, each with the reason it has the size it has.

Use a name where its reason is the reason of the comparison; a tolerance with another reason stays
a number with its own reason beside it (a discretisation error, an iteration tolerance, the digits
of a published value, ...). ``tests/`` is on ``sys.path`` (tests/conftest.py)::

    from tolerances import ROUND_OFF

    assert value == pytest.approx(expected, rel=ROUND_OFF)
    np.testing.assert_allclose(got, ref, rtol=0, atol=ROUND_OFF * np.abs(ref).max())
"""

#: The same arithmetic in another order (a loop against its vectorised form, another summation
#: order or factorisation of the same matrix, a unit conversion, a %.17g file round trip, the
#: same closed form rearranged, a value against the few operations that define it): each
#: operation rounds by at most 1.1e-16 of its value, and the few to some thousands of operations
#: of these comparisons stay well below 1e-12 of the scale, while a wrong term, index or sign
#: differs by far more.
ROUND_OFF = 1e-12
