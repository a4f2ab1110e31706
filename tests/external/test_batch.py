"""BatchBridge: the OpenSeesPy box girder as a batch job in its own process
(examples/external/opensees_batch_job.py) against the live OpenSeesBridge, and every error path
of the exchange (docs/external-bridges.md, "Batch programs")."""

import json
import sys

import numpy as np
import pytest
import xarray as xr
from opensees_helpers import BATCH_JOB, opensees_bridge, track_line

from trainbridge.errors import InputError, SubsystemError
from trainbridge.external import BatchBridge
from trainbridge.subsystems import BridgeLoad, RunPlan

ELEMENTS = 4  # per span: the exchange is under test here, not the mesh; keeps the job short


def crossing(bridge, record_nodes=(), dt=2e-3, tail=0.05, label="ISI pass 1"):
    """Two wheelsets (P_left 80 kN, P_right 60 kN, H 5 kN each rail) at 300 km/h: every deck
    channel (vertical, roll, lateral) is excited."""
    plan = RunPlan.for_crossing(bridge.track_line_extent(0), [0.0, 2.5], 300 / 3.6, dt, approach=1.0, tail=tail)
    forces = np.zeros((plan.n_samples, 2, 4))
    forces[..., :] = (8e4, 6e4, 5e3, 5e3)
    return BridgeLoad.build(plan.dt, plan.positions, forces, speed=np.full(plan.positions.shape, plan.speed),
                            record_nodes=record_nodes, label=label)


def batch_bridge(model, work_dir, command=None, **kwargs):
    labels = model.deck_nodes(ELEMENTS)
    x = np.array([32.0 * (t // 100 - 1) + 32.0 * (t % 100) / ELEMENTS for t in labels])
    coordinates = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    if command is None:
        command = [sys.executable, str(BATCH_JOB), "{pass_dir}", "--elements-per-span", str(ELEMENTS)]
    return BatchBridge(command, node_labels=labels, coordinates=coordinates, track_lines=[track_line(model, ELEMENTS)],
                       work_dir=work_dir, name="batch box girder", **kwargs)


@pytest.fixture(scope="module")
def live_response(girder_model):
    bridge = opensees_bridge(girder_model, ELEMENTS)
    try:
        load = crossing(bridge, record_nodes=(102, 202))
        return load, bridge.run_pass(load)
    finally:
        bridge.close()


# the NetCDF job imports xarray and h5netcdf in a new process: ~10 s on a loaded 2-core machine
@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("formats", [pytest.param(("netcdf", "netcdf"), marks=pytest.mark.slow), ("csv", "csv")])
def test_batch_job_gives_the_live_result(girder_model, live_response, tmp_path, formats):
    """The same OpenSees model and analysis in a separate process, fed by loads.nc or loads.csv and
    answering by response.nc or the three CSV files: equal to the live adapter's pass to the last
    bit. NetCDF stores doubles, and %.17g text with the C parser's round-trip conversion
    reproduces every double, so the exchange files lose nothing (tolerance 0)."""
    load, live = live_response
    bridge = batch_bridge(girder_model, tmp_path, [sys.executable, str(BATCH_JOB), "{pass_dir}", "--input",
                                                   formats[0], "--output", formats[1], "--elements-per-span",
                                                   str(ELEMENTS)])
    response = bridge.run_pass(load)
    assert np.array_equal(response.contact_motion, live.contact_motion)
    assert np.array_equal(response.node_displacement, live.node_displacement)
    assert np.array_equal(response.node_acceleration, live.node_acceleration)
    assert np.abs(live.contact_motion[:, :, 0]).max() > 1e-4  # the pass does load the deck (0.1 mm and more)
    pass_dir = tmp_path / "pass_1"
    request = json.loads((pass_dir / "request.json").read_text())
    assert request["n_samples"] == load.n_samples and request["dt"] == load.dt
    header = (pass_dir / "loads.csv").read_text().split("\n", 1)[0].split(",")
    assert header[0] == "time" and header[1:] == request["loads"]["columns"]
    loads = xr.load_dataset(pass_dir / "loads.nc", engine="h5netcdf")
    assert loads["load"].dims == ("time", "load") and loads.sizes["time"] == load.n_samples
    # the nodal loads balance the wheel loads: sum of vertical nodal loads = -(sum of P) on the deck
    uz = np.asarray(loads["dof"]) == "uz"
    on_deck = (load.position > 0.0) & (load.position < 96.0)
    clear = np.all(np.abs(load.position[:, :, None] - [0.0, 96.0]) > 1e-6, axis=(1, 2))  # no wheel at an end
    total_p = ((load.forces[:, :, 0] + load.forces[:, :, 1]) * on_deck).sum(axis=1)
    np.testing.assert_allclose(np.asarray(loads["load"])[clear][:, uz].sum(axis=1), -total_p[clear], rtol=0,
                               atol=1e-6)  # 1e-6 N: rounding of sums of 1e5 N
    assert bridge.timings[-1]["run"] > 0


def _job(tmp_path, body):
    script = tmp_path / "job.py"
    script.write_text(body)
    return [sys.executable, str(script), "{pass_dir}"]


def _write_response(kind):
    """Source of a job that answers with a (possibly broken) response: kind short | nan | column."""
    return f"""
import json, sys, numpy as np
from pathlib import Path
d = Path(sys.argv[1]); r = json.loads((d / 'request.json').read_text())
n = r['n_samples'] - (1 if '{kind}' == 'short' else 0)
t = np.arange(n) * r['dt']
cols = [f'{{node}}:{{dof}}' for node in r['return']['nodes'] for dof in r['return']['dofs']]
if '{kind}' == 'column':
    cols = cols[:-1]
for q in r['return']['quantities']:
    v = np.zeros((n, len(cols)))
    if '{kind}' == 'nan' and q == 'velocity':
        v[3, 2] = np.nan
    np.savetxt(d / f'{{q}}.csv', np.column_stack([t, v]), delimiter=',', header=','.join(['time'] + cols), comments='')
"""


@pytest.mark.parametrize("kind, message", [
    ("short", r"displacement\.csv: \d+ time samples, expected \d+"),
    ("nan", r"velocity\.csv: velocity of node 100 uz is nan at time row 3"),
    ("column", r"displacement\.csv: 1 of the \d+ columns <node>:<dof> are missing, e\.g\. \['304:rz'\]"),
])
def test_bad_output_is_named(girder_model, tmp_path, kind, message):
    bridge = batch_bridge(girder_model, tmp_path / "work", _job(tmp_path, _write_response(kind)))
    with pytest.raises(InputError, match=r"ISI pass 1 \(.*pass_1\).*" + message):
        bridge.run_pass(crossing(bridge, dt=5e-3))


def test_no_output_nonzero_exit_timeout_and_missing_command(girder_model, tmp_path):
    load_bridge = batch_bridge(girder_model, tmp_path / "a", _job(tmp_path, "pass\n"))
    load = crossing(load_bridge, dt=5e-3)
    with pytest.raises(InputError, match=r"the job wrote no response: expected response\.nc, or displacement\.csv"):
        load_bridge.run_pass(load)
    failing = batch_bridge(girder_model, tmp_path / "b", _job(tmp_path, "import sys\nsys.stderr.write('licence "
                                                                        "server not found\\n')\nsys.exit(3)\n"))
    with pytest.raises(SubsystemError, match=r"(?s)ISI pass 1 .*exited with status 3.*licence server not found"):
        failing.run_pass(load)
    slow = batch_bridge(girder_model, tmp_path / "c", "sleep 30", timeout=0.5)
    with pytest.raises(SubsystemError, match=r"did not finish within the time-out of 0\.5 s"):
        slow.run_pass(load)
    absent = batch_bridge(girder_model, tmp_path / "d", ["/nonexistent/fe-program", "{pass_dir}"])
    with pytest.raises(InputError, match=r"cannot start the command"):
        absent.run_pass(load)
    # every pass directory is kept, numbered per work directory
    assert (tmp_path / "b" / "pass_1" / "stderr.txt").read_text().strip() == "licence server not found"
    assert batch_bridge(girder_model, tmp_path / "b")._passes == 1


def test_netcdf_response_checks(girder_model, tmp_path):
    """A response.nc without a quantity, or with a node missing, names the file and what is missing."""
    body = """
import json, sys, numpy as np, xarray as xr
from pathlib import Path
d = Path(sys.argv[1]); r = json.loads((d / 'request.json').read_text())
t = np.arange(r['n_samples']) * r['dt']
nodes = r['return']['nodes'][1:]
z = np.zeros((t.size, len(nodes), 6))
xr.Dataset({q: (('time', 'node', 'dof'), z) for q in r['return']['quantities']},
           coords={'time': t, 'node': nodes, 'dof': r['return']['dofs']}).to_netcdf(d / 'response.nc',
                                                                             engine='h5netcdf')
"""
    bridge = batch_bridge(girder_model, tmp_path / "w", _job(tmp_path, body))
    with pytest.raises(InputError, match=r"response\.nc: missing nodes \[100\]"):
        bridge.run_pass(crossing(bridge, dt=5e-3))


def test_bad_construction(girder_model, tmp_path):
    with pytest.raises(InputError, match=r"command is empty"):
        batch_bridge(girder_model, tmp_path, " ")
    with pytest.raises(InputError, match=r"timeout must be a positive number"):
        batch_bridge(girder_model, tmp_path, "true", timeout=0)
    line = track_line(girder_model, ELEMENTS)
    with pytest.raises(InputError, match=r"node_labels\[0\] is .a,b.; expected an integer node number"):
        BatchBridge("true", node_labels=["a,b"], coordinates=[[0, 0, 0]], track_lines=[line], work_dir=tmp_path)
    with pytest.raises(InputError, match=r"coordinates: expected finite values of shape \(2, 3\)"):
        BatchBridge("true", node_labels=[1, 2], coordinates=[[0, 0, 0]], track_lines=[line], work_dir=tmp_path)
    with pytest.raises(InputError, match=r"the track lines name nodes \[100, 101"):
        BatchBridge("true", node_labels=[1, 2], coordinates=np.zeros((2, 3)), track_lines=[line], work_dir=tmp_path)
