"""The girder builder's work grows linearly with the number of spans, and what it builds is the
girder its docstring describes.

The work is counted, not timed: the number of Python lines the package executes while
``Bridge.girder`` builds N spans (``sys.settrace`` line events), which a loaded machine cannot
change. A builder that re-checks every earlier node for each new one (the former
``add_track_line``, which summed all node blocks per node) executes ~N² lines.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import InputError

SEC = tb.Section(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.65, rho=2500.0, polar_inertia=2.4e5,
                 name="box")
PACKAGE = str(Path(tb.__file__).parent)


def lines_executed(build) -> int:
    """Python lines executed inside the trainbridge package while ``build()`` runs."""
    count = 0

    def local(frame, event, arg):
        nonlocal count
        if event == "line":
            count += 1
        return local

    def tracer(frame, event, arg):
        return local if frame.f_code.co_filename.startswith(PACKAGE) else None

    sys.settrace(tracer)
    try:
        build()
    finally:
        sys.settrace(None)
    return count


@pytest.mark.parametrize("options", [
    {},                                                     # simply supported chain
    {"continuous": True},                                   # one continuous girder
    {"pier_stiffness": {"ux": 1e8, "uy": 1e8, "uz": 1e10},  # interior supports on sprung pier tops
     "bearing_stiffness": {"uz": 2e9}},
])
def test_girder_work_is_linear_in_the_spans(options):
    small, large = 40, 160
    work = [lines_executed(lambda n=n: tb.Bridge.girder([20.0] * n, section=SEC, **options)) for n in (small, large)]
    ratio = work[1] / work[0]
    # 4x the spans: linear work is at most 4x (the fixed part only lowers the ratio); the former
    # builder gave ~16x here (quadratic). 4.4 leaves 10 % for per-call bookkeeping.
    assert ratio <= 4.4, f"girder of {large} spans executed {ratio:.1f}x the lines of {small} spans: {work}"


def test_long_girder_is_the_girder_described():
    """A 2 000-span chain of simply supported 20 m spans, 20 elements each: node positions, elements,
    supports (pinned start, roller end, fork restraint of the twist: 7 fixed DOFs a span), the one track
    line through every node in order and the number of free DOFs, all counted by hand."""
    n_spans, ne, length = 2000, 20, 20.0
    bridge = tb.Bridge.girder([length] * n_spans, elements_per_span=ne, section=SEC)
    assert bridge.n_nodes == n_spans * (ne + 1) and bridge.n_elements == n_spans * ne
    span, j = np.divmod(np.arange(bridge.n_nodes), ne + 1)
    np.testing.assert_allclose(bridge.node_coordinates[:, 0], span * length + j * length / ne, rtol=0, atol=1e-9)
    assert not bridge.node_coordinates[:, 1:].any()
    (line,) = bridge.track_lines
    assert line.nodes == tuple(range(bridge.n_nodes)) and line.start_abscissa == 0.0
    assert bridge.n_dofs == 6 * bridge.n_nodes - 7 * n_spans


def test_girder_equals_the_same_model_built_element_by_element():
    """``Bridge.girder`` (blocks of nodes and elements per span) against the same two-span continuous
    girder built one node, one element and one restraint at a time with the primitive methods:
    identical stiffness and mass matrices."""
    spans, ne = [12.0, 16.0], 4
    girder = tb.Bridge.girder(spans, elements_per_span=ne, section=SEC, continuous=True)
    by_hand = tb.Bridge("by hand")
    x = np.concatenate([[0.0], np.linspace(0, 12, ne + 1)[1:], 12 + np.linspace(0, 16, ne + 1)[1:]])
    nodes = [by_hand.add_node(float(xi)) for xi in x]
    for a, b in zip(nodes[:-1], nodes[1:]):
        by_hand.add_beam(a, b, SEC)
    for node, dofs in ((nodes[0], ["rx", "uy", "uz", "ux"]), (nodes[ne], ["rx", "uy", "uz"]),
                       (nodes[-1], ["rx", "uy", "uz"])):
        by_hand.fix(node, dofs)
    by_hand.add_track_line(nodes)
    for matrix in ("stiffness_matrix", "mass_matrix"):
        difference = getattr(girder, matrix)() - getattr(by_hand, matrix)()
        assert abs(difference).max() == 0.0, matrix
    assert girder.track_lines[0].nodes == tuple(nodes)


def test_track_line_nodes_are_checked_all_at_once():
    bridge = tb.Bridge.girder([10.0], elements_per_span=4, section=SEC)
    with pytest.raises(InputError, match=r"track line extra: node index must be an integer in \[0, 5\), "
                                         r"got 7 \(list entry 3, counting from 1\)"):
        bridge.add_track_line([0, 1, 7, 2], name="extra")
    with pytest.raises(InputError, match="track line extra: node indices must be integers"):
        bridge.add_track_line([0, 1.5], name="extra")
    assert bridge.add_track_line(np.array([0.0, 1.0, 2.0]), name="integral floats") == 1
    assert bridge.track_lines[1].nodes == (0, 1, 2)


def test_node_count_follows_blocks_replaced_and_added():
    """The node and element counts are kept incrementally; a block list replaced wholesale (as
    ``Bridge.from_matrices`` does) is counted afresh."""
    bridge = tb.Bridge()
    bridge.add_nodes(np.zeros((3, 3)) + np.arange(3)[:, None])
    assert bridge.n_nodes == 3
    bridge.add_node(5.0)
    assert bridge.n_nodes == 4 and len(bridge.node_coordinates) == 4
    bridge._nodes = [np.zeros((2, 3))]
    assert bridge.n_nodes == 2
    bridge.add_node(1.0)
    assert bridge.n_nodes == 3
