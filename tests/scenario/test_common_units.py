"""The table of common units (read without pint) against pint itself, the independent reference:
every entry's factor to SI and dimension, and the same value through ``parse_quantity`` for the
units in and out of the table."""

import subprocess
import sys

import pytest

from trainbridge.scenario import common_units, units

pint = pytest.importorskip("pint", reason="pint (a dependency of scenario files) is not installed")
REGISTRY = pint.UnitRegistry()


def _pint(unit_text: str):
    quantity = REGISTRY.Quantity(1.0, REGISTRY.parse_units(unit_text.replace("^", "**")))
    dims = {k: int(v) for k, v in dict(quantity.dimensionality).items()}
    return float(quantity.to_base_units().magnitude), dims


@pytest.mark.parametrize("unit_text", sorted(common_units.table()))
def test_table_entry_equals_pint(unit_text):
    factor, dims = common_units.table()[unit_text]
    pint_factor, pint_dims = _pint(unit_text)
    assert dims == pint_dims
    # pint multiplies its definitions' factors in its own order: equal to the last bit or two
    assert factor == pytest.approx(pint_factor, rel=4e-16)


@pytest.mark.parametrize("text, dimension", [
    ("300 km/h", units.SPEED), ("34.5 GPa", units.PRESSURE), ("12 t/m", units.MASS_PER_LENGTH),
    ("2.4e5 kg·m²/m", units.INERTIA_PER_LENGTH), ("0.5 kN*m/rad", units.ROTATIONAL_STIFFNESS),
    ("8.8889 m^2", units.AREA), ("1e9 N / m", units.STIFFNESS), ("20 ms", units.TIME),
    # not in the table: pint as before
    ("1 furlong", units.LENGTH), ("3 lbf", units.FORCE), ("60 mph", units.SPEED), ("2 dm^4", units.SECOND_MOMENT),
])
def test_parse_quantity_gives_pints_value(text, dimension):
    number, unit_text = text.split(" ", 1)
    expected = float(number) * _pint(unit_text.replace("·", "*").replace("²", "^2"))[0]
    assert units.parse_quantity(text, dimension) == pytest.approx(expected, rel=4e-16)


def test_wrong_dimension_is_named_as_before():
    with pytest.raises(ValueError, match=r"'300 km/h' is a speed; expected a length"):
        units.parse_quantity("300 km/h", units.LENGTH)
    # the same message from pint's path (a unit not in the table)
    with pytest.raises(ValueError, match=r"'5 parsec/fortnight' is a speed; expected a length"):
        units.parse_quantity("5 parsec/fortnight", units.LENGTH)


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_scenario_in_common_units_loads_without_pint():
    """The bundled HSLM scenario writes its values as '34 GPa', '6.3 t/m', ...: loading it does not
    import pint (about 1-3 s of start-up)."""
    code = ("import sys; from pathlib import Path; import trainbridge as tb; "
            "tb.load_scenario(Path(tb.__file__).parents[2] / 'examples' / 'scenarios' / 'hslm_15m.toml'); "
            "print('pint' in sys.modules)")
    run = subprocess.run([sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "False"
