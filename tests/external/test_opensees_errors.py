"""Bad OpenSees models and failing analyses give clear errors naming the script, the node or the
pass (the house rule on bad input; docs/external-bridges.md, "OpenSees")."""

import numpy as np
import pytest
from opensees_helpers import opensees_bridge, track_line

from trainbridge.bridge import TrackLine
from trainbridge.errors import InputError, SubsystemError
from trainbridge.external import OpenSeesBridge


def test_script_that_raises_names_the_script(tmp_path):
    script = tmp_path / "broken_model.py"
    script.write_text("import openseespy.opensees as ops\nops.model('basic', '-ndm', 3, '-ndf', 6)\n"
                      "raise RuntimeError('section table missing')\n")
    with pytest.raises(InputError, match=r"broken_model\.py.*RuntimeError: section table missing"):
        OpenSeesBridge(script, [TrackLine(nodes=(1, 2))])


def test_opensees_command_failing_in_the_script_quotes_opensees(tmp_path):
    """An OpenSees command that fails inside the script: the message quotes OpenSees' own words
    from its log (OpenSeesPy's exception says only 'See log file')."""
    script = tmp_path / "bad_element.py"
    script.write_text("import openseespy.opensees as ops\nops.model('basic', '-ndm', 3, '-ndf', 6)\n"
                      "ops.node(1, 0, 0, 0)\nops.element('elasticBeamColumn', 1, 1, 2, 1.0, 1.0, 1.0, 1.0, 1.0, "
                      "1.0, 7)\n")
    with pytest.raises(InputError, match=r"bad_element\.py.*OpenSees said"):
        OpenSeesBridge(script, [TrackLine(nodes=(1, 2))])


def test_missing_script_and_missing_deck_node(tmp_path, girder_model):
    with pytest.raises(InputError, match=r"model script .*nowhere\.py.* does not exist"):
        OpenSeesBridge(tmp_path / "nowhere.py", [TrackLine(nodes=(1, 2))])
    line = track_line(girder_model, 4)
    bad = TrackLine(nodes=line.nodes[:3] + (999,) + line.nodes[3:], eccentricity=2.5)
    with pytest.raises(InputError, match=r"track_lines\[0\] names node 999, which the model function"):
        OpenSeesBridge(lambda: girder_model.build(4), [bad])


def test_two_dimensional_deck_nodes_are_refused():
    import openseespy.opensees as ops

    def planar():
        ops.model("basic", "-ndm", 2, "-ndf", 3)
        ops.node(1, 0.0, 0.0)
        ops.node(2, 1.0, 0.0)

    with pytest.raises(InputError, match=r"deck node 1 has 3 DOFs, expected 6"):
        OpenSeesBridge(planar, [TrackLine(nodes=(1, 2))])


def test_failing_analysis_names_the_pass_and_the_step():
    """A massless, unsupported beam: K, and with it OpenSees' Newmark matrix, is singular, BandSPD
    cannot factorise it and analyze returns non-zero. The error names the pass and the step; the
    next pass starts from rest again (the loads of the failed one removed)."""
    import openseespy.opensees as ops

    from trainbridge.subsystems import BridgeLoad

    def mechanism():
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        for k in range(5):
            ops.node(k + 1, 2.0 * k, 0.0, 0.0)
        ops.geomTransf("Linear", 1, 0.0, 0.0, 1.0)
        for k in range(4):
            ops.element("elasticBeamColumn", k + 1, k + 1, k + 2, 1.0, 1e9, 4e8, 1.0, 1.0, 1.0, 1)

    bridge = OpenSeesBridge(mechanism, [TrackLine(nodes=(1, 2, 3, 4, 5))], name="mechanism")
    try:
        ns = 5
        position = np.full((ns, 1), 4.0)
        forces = np.zeros((ns, 1, 4))
        forces[:, 0, :2] = 1e4
        load = BridgeLoad.build(1e-3, position, forces, speed=np.zeros((ns, 1)), label="ISI pass 2")
        with pytest.raises(SubsystemError, match=r"opensees: mechanism, ISI pass 2: OpenSees' analyze failed "
                                                 r"\(status -?\d+\) at step 1"):
            bridge.run_pass(load)
        assert bridge.at_rest()
    finally:
        bridge.close()


def test_unknown_record_node_and_moving_masses_are_refused(girder_model):
    from trainbridge.subsystems import BridgeLoad

    bridge = opensees_bridge(girder_model, 2)
    try:
        position = np.full((3, 1), 10.0)
        forces = np.zeros((3, 1, 4))
        load = BridgeLoad.build(1e-3, position, forces, speed=np.zeros((3, 1)), record_nodes=(999,),
                                label="ISI pass 4")
        with pytest.raises(InputError, match=r"ISI pass 4: record node 999 does not exist in the model function"):
            bridge.run_pass(load)
        moving = BridgeLoad.build(1e-3, position, forces, speed=np.zeros((3, 1)), contact_mass=np.zeros((1, 4, 3)),
                                  label="ISI pass 1")
        with pytest.raises(InputError, match=r"moving masses are not supported"):
            bridge.run_pass(moving)
    finally:
        bridge.close()
