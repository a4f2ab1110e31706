"""The scenario key of an error raised while a scenario is built or run is read from the error's
context (docs/conventions.md, "Errors and their context"), not from its message: the producers
state what the input is (``subject``: the track or a train), which file a reader was reading
(``file``) or which parameter is wrong (``key``), and the scenario's classifiers read those. The
expected keys are the inputs each case gives; each case's message would, read as text, name
another key or none, so that a classifier that parsed the text would fail here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.errors import InputError
from trainbridge.scenario import load_scenario

#: a scenario of one train (no [[trains]] tables): Biggs' sprung mass on his beam
SCENARIO = Path(__file__).resolve().parents[2] / "examples" / "scenarios" / "biggs_sprung_mass.toml"


def test_the_simulation_key_is_the_subject_of_the_error():
    """Scenario.run's InputError of the simulation goes to the table its ``subject`` names ("track":
    [track]; "train": [[trains]], or [analysis] without those tables), whatever its message says; an error
    without a subject by what its message names first."""
    scenario = load_scenario(SCENARIO)
    key = scenario._simulation_key
    assert key(InputError("the irregularity profile is too short", subject="track")) == "track"
    assert key(InputError("track_line 3 of train 'x' does not exist", subject="train")) == "analysis"
    assert key(InputError("track: a mapping of track line index")) == "track"  # no subject: the text
    assert key(InputError("dt must be a positive number")) == "analysis"
    meeting = load_scenario(Path(__file__).resolve().parents[1] / "meeting" / "data" / "meeting_double_track.toml")
    assert meeting._simulation_key(InputError("speed must be a positive number", subject="train")) == "trains"


def test_the_simulation_producers_state_their_subject(biggs_case):
    bridge, train = biggs_case
    profile = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=50.0, dx=0.25, seed=3)
    with pytest.raises(InputError) as err:
        tb.simulate(bridge, train, 30.0, track=profile)
    assert err.value.context["subject"] == "track"
    with pytest.raises(InputError) as err:
        tb.simulate(bridge, [tb.TrainRun(train, speed=30.0)], None, track={"0": profile})  # a key not an index
    assert err.value.context["subject"] == "track"
    with pytest.raises(InputError) as err:
        tb.TrainRun(train, speed=30.0, direction=2)
    assert err.value.context["subject"] == "train"
    with pytest.raises(InputError) as err:
        tb.simulate(bridge, [tb.TrainRun(train, speed=30.0, track_line=4)], None)
    assert err.value.context["subject"] == "train" and str(err.value).startswith("train 1 ")


@pytest.fixture
def biggs_case():
    from trainbridge.samples import biggs_beam, biggs_sprung_mass

    return biggs_beam(), biggs_sprung_mass()


def test_a_reader_names_the_file_it_was_reading(tmp_path):
    """read_matrices of a K and an M file of different sizes: the message names both files (K
    first, as the reference), the context the M file, which the scenario's bridge.matrices.M names."""
    from trainbridge.interop import export_bridge, read_matrices
    from trainbridge.samples import biggs_beam

    small, large = tmp_path / "small", tmp_path / "large"
    export_bridge(biggs_beam(elements=4), small, "matrix_market")
    export_bridge(biggs_beam(elements=6), large, "matrix_market")
    with pytest.raises(InputError) as err:
        read_matrices({"K": small / "K.mtx", "M": large / "M.mtx"}, dof_map=small / "dofs.csv")
    assert err.value.context["file"] == str(large / "M.mtx")
    assert str(small / "K.mtx") in str(err.value)


def test_relabel_reads_the_file_and_the_parameter(tmp_path):
    """bridge.<kind> relabelling: the file of the context (or the directory holding it), then the
    parameter of the context, then (no context) the first fragment the message names."""
    from trainbridge.scenario.external_bridges import _Context

    ctx = _Context(tmp_path / "s.toml", "matrices")
    k, m, folder = str(tmp_path / "K.mtx"), str(tmp_path / "M.mtx"), str(tmp_path / "set")
    files = {k: "K", m: "M"}
    assert ctx.relabel(InputError(f"{m}: 5 equations but K ({k}) has 6", file=m), files, "K", "").key == \
        "bridge.matrices.M"
    assert ctx.relabel(InputError(f"{m}: 5 equations but K ({k}) has 6"), files, "K", "").key == \
        "bridge.matrices.K"  # without context: the first file the message names, K
    inside = InputError("not a Matrix Market file", file=str(Path(folder) / "K.mtx"))
    assert ctx.relabel(inside, {folder: "path"}, "K", "").key == "bridge.matrices.path"
    fixed = InputError("fixed row 0: (7, 2) is not an equation; a track line ...", key="fixed")
    assert ctx.relabel(fixed, {"track line": "track_lines", "fixed": "fixed"}, "K", "").key == "bridge.matrices.fixed"


def test_the_external_bridge_producers_name_their_parameter(tmp_path):
    from trainbridge.bridge import TrackLine
    from trainbridge.external import BatchBridge
    from trainbridge.interop import bridge_matrix_set
    from trainbridge.samples import biggs_beam

    line = TrackLine(nodes=(1, 2))
    with pytest.raises(InputError) as err:
        BatchBridge(" ", node_labels=[1, 2], coordinates=np.zeros((2, 3)), track_lines=[line], work_dir=tmp_path)
    assert err.value.context["key"] == "command"
    with pytest.raises(InputError) as err:
        BatchBridge("true", node_labels=[1, 2], coordinates=np.zeros((2, 3)), track_lines=[line], work_dir=tmp_path,
                    timeout=0)
    assert err.value.context["key"] == "timeout"
    with pytest.raises(InputError) as err:
        BatchBridge("true", node_labels=[1, 2], coordinates=np.zeros((3, 3)), track_lines=[line], work_dir=tmp_path)
    assert err.value.context["key"] == "coordinates"
    with pytest.raises(InputError) as err:
        BatchBridge("true", node_labels=[1, 2], coordinates=np.zeros((2, 3)), track_lines=[TrackLine(nodes=(1, 9))],
                    work_dir=tmp_path)
    assert err.value.context["key"] == "track_lines"
    s = bridge_matrix_set(biggs_beam(elements=4))
    labels = np.asarray(s.node_labels)
    with pytest.raises(InputError) as err:
        tb.Bridge.from_matrices(s.K, s.M, dofs=s.dofs, nodes=s.coordinates, node_labels=labels,
                                track_lines=list(s.track_lines), fixed=[(10_000, 2)])
    assert err.value.context["key"] == "fixed"
    with pytest.raises(InputError) as err:
        tb.Bridge.from_matrices(s.K, s.M, dofs=s.dofs, nodes=s.coordinates, node_labels=labels,
                                track_lines=[TrackLine(nodes=(int(labels[0]), 10_000))])
    assert err.value.context["key"] == "track_lines"
