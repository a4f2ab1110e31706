"""Figures: every figure of a small run and of a synthetic sweep envelope renders to a PNG that is
not blank, and holds the artists it promises (a line per record node, the static wheel loads, the
tolerance, the limits and resonance speeds of the envelope) at the data's values."""

import io
import math

import numpy as np
import pytest
import xarray as xr

from results.result_case import RECORD_NODES, two_car_run
from trainbridge import plots
from trainbridge.errors import InputError
from tolerances import ROUND_OFF

matplotlib = pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def run():
    return two_car_run()


def envelope(line_speed=300 / 3.6):
    """A synthetic envelope of the layout of trainbridge.indices.sweep_envelope: dimension speed [m/s], coordinate
    speed_kmh, variables with limit/unit/standard attrs, resonance_speeds and speed_margin."""
    speeds = np.arange(160.0, 421.0, 10.0) / 3.6
    resonance = [3.0 * 24.0 / i for i in range(1, 5)]
    acc = 1.0 + 4.0 * np.exp(-((speeds - resonance[0]) / 6.0) ** 2)
    attrs = {"resonance_speeds": resonance, "speed_margin": 0.2, "train": "ICE3 8-car", "bridge": "24 m girder"}
    if line_speed is not None:
        attrs["line_speed"] = line_speed
    return xr.Dataset(
        {"deck_acceleration": ("speed", acc, {"limit": 3.5, "unit": "m/s2", "standard": "EN 1990 A2.4.4.2.1"}),
         "deck_displacement": ("speed", 4e-3 + 2e-3 * np.sin(speeds / 20.0),
                               {"limit": 24.0 / 600.0, "unit": "m", "standard": "EN 1990 A2.4.4.2.3"}),
         "dynamic_amplification": ("speed", 1.0 + 0.2 * np.exp(-((speeds - 72.0) / 8.0) ** 2),
                                   {"limit": math.nan, "unit": "1", "standard": "EN 1991-2 6.4.5"})},
        coords={"speed": speeds, "speed_kmh": ("speed", speeds * 3.6)}, attrs=attrs)


def rendered(fig) -> np.ndarray:
    """The figure as an RGB(A) array, through a real PNG encode and decode."""
    import matplotlib.image as mpimg

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=60)
    assert buf.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"
    buf.seek(0)
    return mpimg.imread(buf, format="png")


def assert_not_blank(fig):
    """Drawn lines and text make the pixels vary; an empty white canvas has variance 0. The
    threshold 1e-3 is far below a figure with axes and lines (measured > 1e-2) and far above 0."""
    pixels = rendered(fig)[..., :3]
    assert pixels.var() > 1e-3


def lines(fig, prefix):
    return [line for ax in fig.axes for line in ax.get_lines() if (line.get_gid() or "").startswith(prefix)]


def test_deck_histories(run):
    """A line per record node in both top panels, each holding that node's history (mm and m/s²),
    the quasi-static line, and the front/last wheelset lines under the wheels."""
    fig = plots.deck_histories(run)
    assert_not_blank(fig)
    for gid, data, scale in (("node_displacement", run.node_displacement, 1e3),
                             ("node_acceleration", run.node_acceleration, 1.0)):
        drawn = lines(fig, gid + ":")
        assert [line.get_gid() for line in drawn] == [f"{gid}:{n}" for n in RECORD_NODES]
        for k, line in enumerate(drawn):
            np.testing.assert_array_equal(line.get_ydata(), scale * data[:, k, 2])
    assert len(lines(fig, "static_displacement")) == 1
    assert len(lines(fig, "wheel_z:")) == 2 and len(lines(fig, "wheel_z_ddot:")) == 2
    assert "250 km/h" in fig.get_suptitle() and "ICE3 motor + trailer" in fig.get_suptitle()
    assert "24 m, 12 t/m" in fig.get_suptitle()
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "vertical displacement uz [mm]" in labels and "vertical acceleration [m/s²]" in labels


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_deck_histories_with_many_record_nodes_use_a_colour_scale(run):
    """More than LEGEND_LINES record nodes: still a line each, coloured by x with a colour bar
    instead of an unreadable legend."""
    from dataclasses import replace

    n = plots.LEGEND_LINES + 3
    many = replace(run, record_nodes=list(range(n)),
                   node_displacement=np.repeat(run.node_displacement[:, :1], n, axis=1),
                   node_acceleration=np.repeat(run.node_acceleration[:, :1], n, axis=1),
                   static_node_displacement=None,
                   metadata={**run.metadata, "bridge_info": {"record_node_x": [1.5 * k for k in range(n)]}})
    fig = plots.deck_histories(many)
    assert len(lines(fig, "node_displacement:")) == n
    assert fig.axes[0].get_legend() is None
    assert any(ax.get_ylabel() == "node x [m]" for ax in fig.axes)  # the colour bar
    assert_not_blank(fig)


def test_wheel_forces(run):
    """Every wheel drawn, the static loads of the highlighted wheelset as horizontal lines at
    the run's static_forces, and the Prud'homme lines at ±(10 kN + P0/3)."""
    fig = plots.wheel_forces(run)
    assert_not_blank(fig)
    assert len(lines(fig, "P:")) == 2 * run.n_wheelsets and len(lines(fig, "H:")) == run.n_wheelsets
    drawn = lines(fig, "static:")
    # left and right static loads: one line when equal (this symmetric train), else one per side
    static = [line.get_ydata()[0] for line in drawn] * (2 if [d.get_gid() for d in drawn] == ["static:both"] else 1)
    assert len(static) == 2
    assert any(np.allclose(static, 1e-3 * run.static_forces[w, :2], rtol=ROUND_OFF) for w in range(run.n_wheelsets))
    (limit,) = [line.get_ydata()[0] for line in lines(fig, "prudhomme:+1")]
    axle_loads = run.static_forces[:, :2].sum(axis=1)
    assert any(limit == pytest.approx(1e-3 * (10e3 + p0 / 3)) for p0 in axle_loads)
    assert "[kN]" in fig.axes[0].get_ylabel()


def test_car_body_accelerations(run):
    """Two cars with two floor points each: four lines per direction with the floor data."""
    fig = plots.car_body_accelerations(run)
    assert_not_blank(fig)
    vertical = lines(fig, "floor:vertical:")
    assert len(vertical) == 4 and len(lines(fig, "floor:lateral:")) == 4
    np.testing.assert_array_equal(vertical[-1].get_ydata(), run.vehicles[1].floor_accelerations[:, 1, 1])
    assert fig.axes[0].get_ylabel() == "vertical acceleration [m/s²]"


def test_iteration_residuals(run):
    """Both residual lines at the recorded values on a log axis, the tolerance line."""
    fig = plots.iteration_residuals(run)
    assert_not_blank(fig)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    (force,) = lines(fig, "force_residual")
    np.testing.assert_array_equal(force.get_ydata(), run.iteration.force_residual)
    np.testing.assert_array_equal(lines(fig, "deck_residual")[0].get_ydata(), run.iteration.deck_residual)
    (tol,) = lines(fig, "tolerance")
    assert tol.get_ydata()[0] == run.iteration.tolerance
    assert f"converged in {run.iteration.passes} passes" in fig.get_suptitle()


def test_sweep_envelope():
    """One panel per variable; limit lines where the limit is finite, points above it marked, the
    resonance speeds inside the range as vertical lines at v·3.6 km/h, the ±20 % band around the
    line speed."""
    ds = envelope()
    fig = plots.sweep_envelope(ds)
    assert_not_blank(fig)
    assert len(lines(fig, "peak:")) == 3
    # deflections are read in mm, as the check table shows them
    assert [line.get_ydata()[0] for line in lines(fig, "limit:")] == [3.5, pytest.approx(1e3 * 24.0 / 600.0)]
    np.testing.assert_allclose(lines(fig, "peak:deck_displacement")[0].get_ydata(),
                               1e3 * ds.deck_displacement.values, rtol=ROUND_OFF)
    assert fig.axes[1].get_ylabel() == "deck displacement [mm]"
    assert len(lines(fig, "exceeds:deck_acceleration")) == 1
    np.testing.assert_allclose(lines(fig, "peak:deck_acceleration")[0].get_xdata(), ds.speed_kmh.values)
    inside = [3.6 * v for v in ds.attrs["resonance_speeds"] if 160 <= 3.6 * v <= 420]
    res = sorted({line.get_xdata()[0] for line in lines(fig, "resonance:")})
    np.testing.assert_allclose(res, sorted(inside))
    bands = [p for ax in fig.axes for p in ax.patches if p.get_gid() == "margin"]
    assert len(bands) == 3
    x0, x1 = bands[0].get_x(), bands[0].get_x() + bands[0].get_width()  # axvspan: a Rectangle in x data units
    assert (x0, x1) == pytest.approx((0.8 * 300.0, 1.2 * 300.0))
    assert fig.axes[0].get_xlabel() == "" and "speed [km/h]" in [ax.get_xlabel() for ax in fig.axes]
    assert fig.axes[0].get_ylabel() == "deck acceleration [m/s²]"  # the unit attr, shown with a superscript
    unevaluated = ds.assign(deck_twist=("speed", np.full(ds.speed.size, np.nan), {"limit": 1.5e-3, "unit": "m"}))
    texts = [t.get_gid() for ax in plots.sweep_envelope(unevaluated).axes for t in ax.texts]
    assert "no_data:deck_twist" in texts and "no_data:deck_acceleration" not in texts
    one = plots.sweep_envelope(envelope(line_speed=None), variables=["deck_acceleration"])
    assert len(lines(one, "peak:")) == 1 and not lines(one, "line_speed")
    with pytest.raises(InputError, match="no variable 'nothing'"):
        plots.sweep_envelope(ds, variables=["nothing"])


@pytest.mark.slow  # 17 s in the full suite on the loaded 2-core machine (load ~7)
def test_save_figures(tmp_path, run):
    """A result gives four figures, an envelope one, in every format asked for, nothing else."""
    written = plots.save_figures(run, tmp_path / "run", formats=("png", "pdf"))
    names = sorted(p.name for p in written)
    assert names == sorted(f"{n}.{f}" for n in ("deck_histories", "wheel_forces", "car_body_accelerations",
                                               "iteration_residuals") for f in ("png", "pdf"))
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == names
    assert all(p.read_bytes()[:4] in (b"\x89PNG", b"%PDF") for p in written)
    (env,) = plots.save_figures(envelope(), tmp_path / "sweep")
    assert env.name == "sweep_envelope.png"
    with pytest.raises(InputError, match="expected some of"):
        plots.save_figures(run, tmp_path, formats=("gif",))
    with pytest.raises(InputError, match="expected a trainbridge Result"):
        plots.save_figures([1, 2], tmp_path)


def test_import_trainbridge_does_not_import_matplotlib():
    """matplotlib is imported lazily: a fresh interpreter importing trainbridge (and its results
    module) has no matplotlib in sys.modules."""
    import subprocess
    import sys

    code = "import sys, trainbridge, trainbridge.results, trainbridge.plots; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
