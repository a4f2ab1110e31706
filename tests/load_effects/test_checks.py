"""The load-effect indices in trainbridge.check_result (plumbing: φ'_dyn, φ'' and Φ2 themselves are
verified in test_dynamic_factors.py and test_moving_force.py).

EN 1991-2 6.4.6.5(3): (1 + φ'_dyn + φ''/2) against Φ2 of Lφ = the span (Table 6.2, simply
supported main girder), φ'' (Annex C) with n0 the span's first vertical frequency.
"""

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import dynamic_factors as df
from trainbridge.indices import check_result
from tolerances import ROUND_OFF


@pytest.fixture(scope="module")
def runs():
    section = tb.Section(E=3.45e10, nu=0.2, A=4.8, Iy=0.42, Iz=8.4, J=0.42, rho=2500.0, polar_inertia=2.2e4)
    bridge = tb.Bridge.girder([24.0], 16, section, name="24 m")
    train = tb.Train([tb.Vehicle.from_library("ice3_motor")] * 3).as_moving_forces()
    speed = 250 / 3.6
    with_effects = tb.simulate(bridge, train, speed, approach=2.0, tail=0.1, sections=["midspans", "reactions"])
    without = tb.simulate(bridge, train, speed, approach=2.0, tail=0.1)
    return bridge, with_effects, without


def test_dynamic_factor_row_against_phi2(runs):
    bridge, run, _ = runs
    report = check_result(run)
    rows = {r.name: r for r in report.rows}
    assert "dynamic_factor" in rows
    row = rows["dynamic_factor"]
    f1 = bridge.frequencies(1)[0]
    phi2 = 1.44 / (math.sqrt(24.0) - 0.2) + 0.82  # eq. 6.4, within its bounds at 24 m
    assert row.limit == pytest.approx(phi2, rel=ROUND_OFF)
    phi_dyn = run.load_effects.dynamic_enhancement()
    best = np.nanmax(1 + phi_dyn + df.phi_second(24.0, f1, run.speed) / 2 - phi2)
    assert row.value - phi2 == pytest.approx(best, rel=1e-9, abs=ROUND_OFF)
    assert ("dynamic analysis governs" in row.where) == (row.value > phi2)
    from trainbridge.indices.registry import index

    assert index("dynamic_factor").limit_for(run) == pytest.approx(phi2, rel=ROUND_OFF)  # a sweep's reference


def test_indices_not_applicable_without_load_effects(runs):
    _, _, without = runs
    report = check_result(without)
    assert "dynamic_factor" in report.not_applicable
    assert "sections" in report.not_applicable["dynamic_factor"]
    assert "dynamic_factor" not in report.skipped


def test_enhancement_indices(runs):
    from trainbridge.indices.registry import index

    _, run, _ = runs
    ev = index("dynamic_enhancement_bending_moment").evaluate(run)
    phi = run.load_effects.dynamic_enhancement()[:, 0]
    assert ev.value == pytest.approx(np.nanmax(phi)) and "span 1 midspan" in ev.where
    assert math.isnan(ev.limit)


def test_the_dynamic_factor_row_is_advisory(runs):
    """EN 1991-2 6.4.6.5(3) says which analysis governs the design, not whether the bridge passes:
    a factor above its limit (here a limit of 0.5, below any factor >= 1) is an INFO row and the
    report's verdict is that of the other rows."""
    _, run, _ = runs
    reference = check_result(run)
    report = check_result(run, limits={"dynamic_factor": 0.5})
    row = report["dynamic_factor"]
    assert row.value > row.limit == 0.5 and not row.passed
    assert row.advisory and row.result == "INFO"
    assert report.verdict == reference.verdict and report.failed == reference.failed
    assert "INFO" in report.table()
    assert next(r for r in report.as_dict()["rows"] if r["name"] == "dynamic_factor")["result"] == "INFO"
