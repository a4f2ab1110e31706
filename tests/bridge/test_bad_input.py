"""Bad input to the bridge layer: a clear error of the package's own type, never a crash."""

import math
import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import InputError, SolverError, TrainbridgeWarning
from tolerances import ROUND_OFF

SEC = tb.Section(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.65, rho=2500.0, name="box")


def simple_beam(n=4):
    b = tb.Bridge("test")
    ids = b.add_nodes(np.column_stack([np.linspace(0, 10, n + 1), np.zeros(n + 1), np.zeros(n + 1)]))
    b.add_beams(np.column_stack([ids[:-1], ids[1:]]), SEC)
    return b, ids


def test_unsupported_structure_names_the_free_dofs():
    b, ids = simple_beam()
    with pytest.raises(SolverError, match="mechanism") as err:
        b.model
    text = str(err.value)
    # all six rigid-body motions of a free beam, named by DOF
    for dof in ("ux", "uy", "uz", "rx"):
        assert dof in text
    assert "zero-energy mode 6" in text


def test_under_supported_structure_names_the_missing_restraint():
    """Vertically pinned at both ends but nothing restrains the axial drift or the twist."""
    b, ids = simple_beam()
    for node in (ids[0], ids[-1]):
        b.fix(int(node), ["uy", "uz"])
    with pytest.raises(SolverError) as err:
        b.frequencies(3)
    text = str(err.value)
    assert "2 free rigid-body/mechanism mode(s)" in text
    assert "ux of nodes 0,1,2,3,4" in text and "rx of nodes 0,1,2,3,4" in text


@pytest.mark.parametrize("field, value", [("E", -1.0), ("A", 0.0), ("J", math.nan), ("Iy", math.inf)])
def test_non_positive_section_property(field, value):
    kwargs = dict(E=3e10, nu=0.2, A=1.0, Iy=1.0, Iz=1.0, J=1.0, rho=2500.0, name="bad")
    kwargs[field] = value
    with pytest.raises(InputError, match=f"section 'bad': {field} must be a positive finite number"):
        tb.Section(**kwargs)


def test_zero_length_element():
    b = tb.Bridge()
    n0, n1 = b.add_node(1.0), b.add_node(1.0)
    b.add_beam(n0, n1, SEC)
    b.fix(n0)
    with pytest.raises(InputError, match=r"element 0: zero length \(nodes 0 and 1 coincide\)"):
        b.model


def test_node_index_out_of_range_and_nan_coordinates():
    b, _ = simple_beam()
    with pytest.raises(InputError, match=r"node index out of range \[0, 5\)"):
        b.add_beams([[0, 7]], SEC)
    with pytest.raises(InputError, match="row 1 is not finite"):
        b.add_nodes([[0, 0, 0], [math.nan, 0, 0]])
    with pytest.raises(InputError, match="unknown DOF 'uw'"):
        b.fix(0, "uw")


def test_track_line_that_leaves_the_mesh():
    b, ids = simple_beam()
    b.fix(0)
    far = b.add_node(20.0)
    b.add_track_line([int(ids[-1]), far], name="main")
    with pytest.raises(InputError, match="track line 'main': nodes 4 and 5 are not joined by a beam element"):
        b.model


def test_up_vector_along_the_element_axis():
    b = tb.Bridge()
    n0, n1 = b.add_node(0.0), b.add_node(5.0)
    b.add_beam(n0, n1, SEC, up=[1.0, 0.0, 0.0])
    b.fix(n0)
    with pytest.raises(InputError, match="element 0: element up vector is parallel to the element axis"):
        b.model


def test_coarse_time_step_warns():
    """A dt that cannot resolve the EN 1990 A2 cut-off (≥ 30 Hz) with 20 steps per period warns."""
    bridge = tb.Bridge.girder([32.0], 10, SEC)
    with pytest.warns(TrainbridgeWarning, match="resolves frequencies only up to"):
        bridge.run_moving_forces([1e5], [0.0], speed=80.0, dt=5e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        bridge.run_moving_forces([1e5], [0.0], speed=80.0, dt=1e-3)


def test_nan_and_wrong_shapes_in_a_pass():
    bridge = tb.Bridge.girder([32.0], 10, SEC)
    ns = 50
    pos = np.linspace(0, 10, ns)[:, None]
    forces = np.zeros((ns, 1, 4))
    forces[20, 0, 1] = math.nan
    with pytest.raises(InputError, match=r"non-finite position, speed or force of contact 0 at step 20 \(t = 0.02 s\)"):
        bridge.run_moving_loads(1e-3, pos, forces, check_dt=False)
    with pytest.raises(InputError, match=r"forces: expected shape \(50, 1, 4\), got \(50, 1, 3\)"):
        bridge.run_moving_loads(1e-3, pos, np.zeros((ns, 1, 3)), check_dt=False)
    with pytest.raises(InputError, match="refers to track line 3 but the model has 1"):
        bridge.run_moving_loads(1e-3, pos, np.zeros((ns, 1, 4)), track_line=3, check_dt=False)
    with pytest.raises(InputError, match="time step dt must be a positive number"):
        bridge.run_moving_loads(-1e-3, pos, np.zeros((ns, 1, 4)), check_dt=False)


def test_bad_newmark_and_damping_parameters():
    bridge = tb.Bridge.girder([32.0], 10, SEC)
    with pytest.raises(InputError, match="HHT alpha must lie in"):
        tb.bridge.Newmark.hht(-0.5)
    with pytest.raises(InputError, match="Newmark gamma must be >= 1/2"):
        bridge.integrator(1e-3, tb.bridge.Newmark(beta=0.25, gamma=0.4))
    with pytest.raises(InputError, match="two distinct positive frequencies"):
        bridge.set_rayleigh_damping((5.0, 0.02), (5.0, 0.02))
    with pytest.raises(InputError, match="damping ratio must lie in"):
        bridge.set_rayleigh_damping(ratio=1.5)


def test_node_without_any_element_or_spring_is_a_mechanism():
    """A dangling node carries neither stiffness nor mass: reported as a mechanism with its DOFs."""
    b, ids = simple_beam()
    b.fix(int(ids[0]))
    b.add_node(3.0, 2.0, 0.0)
    with pytest.raises(SolverError, match=r"no stiffness at all .* node 5: ux,uy,uz,rx,ry,rz;"):
        b.model


def test_hht_alpha_needs_its_own_beta_and_gamma():
    """HHT-α with the average-acceleration β = 1/4, γ = 1/2 is unstable (Hilber, Hughes & Taylor
    1977 require γ = 1/2 − α, β = (1 − α)²/4); it is rejected with the values to use."""
    bridge = tb.Bridge.girder([32.0], 10, SEC)
    with pytest.raises(InputError, match=r"HHT alpha = -0.1 needs beta = \(1 - alpha\)\^2/4 = 0.3025"):
        bridge.integrator(1e-3, tb.Newmark(alpha=-0.1))
    bridge.integrator(1e-3, tb.Newmark.hht(-0.1))


# --- absurd sections and girders: an InputError naming the parameter and the value ------------------
GOOD = dict(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.65, rho=2500.0, polar_inertia=2.4e5)


@pytest.mark.parametrize("field, value, message", [
    # zero, negative, NaN and infinite values of the properties that must be positive
    ("A", 0.0, "A must be a positive finite number, got 0.0"),
    ("A", -8.0, "A must be a positive finite number, got -8.0"),
    ("Iy", 0.0, "Iy must be a positive finite number, got 0.0"),
    ("Iz", -1.0, "Iz must be a positive finite number, got -1.0"),
    ("J", math.inf, "J must be a positive finite number, got inf"),
    ("E", 0.0, "E must be a positive finite number, got 0.0"),
    ("E", -math.inf, "E must be a positive finite number, got -inf"),
    ("G", math.nan, "G must be a positive finite number, got nan"),
    # properties that may be zero but not negative or non-finite
    ("rho", -2500.0, "rho must be >= 0 and finite, got -2500.0"),
    ("rho", math.nan, "rho must be >= 0 and finite, got nan"),
    ("added_mass", math.inf, "added_mass must be >= 0 and finite, got inf"),
    ("polar_inertia", -1.0, "polar_inertia must be >= 0 and finite, got -1.0"),
    ("shear_area_z", math.nan, "shear_area_z must be >= 0 and finite, got nan"),
    # finite and positive but absurd: these reached the eigen solver as a bare RuntimeError
    # ("TridiagEigen: eigen decomposition failed") before
    ("E", 1e300, r"E = 1e\+300 Pa is outside the plausible range \[1000, 1e\+13\] Pa"),
    ("Iy", 1e-300, r"Iy = 1e-300 m⁴ is outside the plausible range \[1e-16, 100000\] m⁴"),
    ("rho", 1e-300, r"rho = 1e-300 kg/m³ is outside the plausible range"),
    ("added_mass", 1e300, r"added_mass = 1e\+300 kg/m is outside the plausible range"),
    ("shear_area_y", 1e-300, r"shear_area_y = 1e-300 m² is outside the plausible range"),
    ("G", 1e-300, r"G = 1e-300 Pa is outside the plausible range"),
    # not numbers at all: these were a TypeError from the arithmetic before
    ("E", "34.5 GPa", "E must be a number, got '34.5 GPa'"),
    ("nu", "0.2", "nu must be a number, got '0.2'"),
    ("polar_inertia", "5", "polar_inertia must be a number, got '5'"),
    ("A", True, "A must be a number, got True"),
    ("Iz", None, "Iz must be a number, got None"),
])
def test_absurd_section_property_names_the_property_and_the_value(field, value, message):
    kwargs = dict(GOOD, name="deck")
    kwargs[field] = value
    if field == "G":
        kwargs.pop("nu")
    with pytest.raises(InputError, match=f"section 'deck': {message}"):
        tb.Section(**kwargs)


def test_section_without_mass_or_torsional_inertia():
    with pytest.raises(InputError, match=r"section 'deck': mass per length rho\*A \+ added_mass must be > 0, got "
                                         r"rho = 0 kg/m³, A = 8.8889 m², added_mass = 0 kg/m"):
        tb.Section(**dict(GOOD, rho=0.0), name="deck")
    # all mass superimposed, none of it with a torsional inertia: the C++ core refused this as "section 0"
    with pytest.raises(InputError, match=r"section 'deck': the torsional mass inertia per length must be > 0, got "
                                         r"derived rho \(Iy \+ Iz\) with rho = 0 kg/m³"):
        tb.Section(**dict(GOOD, rho=0.0, polar_inertia=None, added_mass=1.2e4), name="deck")


def test_numpy_scalars_are_numbers():
    section = tb.Section(E=np.float32(3.45e10), nu=0.2, A=np.int64(8), Iy=np.float64(10.947), Iz=86.216, J=22.65,
                         rho=np.float32(2500.0), polar_inertia=np.int64(240000))
    assert isinstance(section.A, float) and section.A == 8.0 and section.polar_inertia == 2.4e5


@pytest.mark.parametrize("kwargs, message", [
    ({"spans": [0.0]}, r"spans: expected positive lengths \[m\], got \[0.0\]"),
    ({"spans": [20.0, -5.0]}, r"spans: expected positive lengths \[m\], got \[20.0, -5.0\]"),
    ({"spans": [math.nan]}, r"spans: expected positive lengths \[m\], got \[nan\]"),
    ({"spans": [math.inf]}, r"spans: expected positive lengths \[m\], got \[inf\]"),
    ({"spans": []}, r"spans: expected positive lengths \[m\], got \[\]"),
    ({"spans": None}, r"spans: expected a list of span lengths \[m\], got None"),
    ({"spans": [[20.0, 20.0]]}, r"spans: expected a list of span lengths \[m\], got \[\[20.0, 20.0\]\]"),
    ({"spans": ["20 m"]}, r"spans: expected a list of span lengths \[m\], got \['20 m'\]"),
    ({"elements_per_span": 0}, "elements_per_span: expected a positive integer, got 0"),
    ({"elements_per_span": True}, "elements_per_span: expected a positive integer, got True"),
    ({"elements_per_span": 2.5}, "elements_per_span: expected a positive integer, got 2.5"),
    ({"x0": math.nan}, r"girder x0: expected a finite number \[m\], got nan"),
    ({"half_gauge": "0.75"}, r"girder half_gauge: expected a finite number \[m\], got '0.75'"),
    ({"track_height": math.inf}, r"girder track_height: expected a finite number \[m\], got inf"),
    ({"bearing_stiffness": {"uz": 0.0}}, r"girder bearing_stiffness\['uz'\]: expected a positive finite stiffness "
                                         r"\[N/m\], got 0.0"),
    ({"bearing_stiffness": {"uz": "stiff"}}, r"girder bearing_stiffness\['uz'\]: .* got 'stiff'"),
    ({"pier_stiffness": {"ux": -1e8}}, r"girder pier_stiffness\['ux'\]: .* got -100000000.0"),
    ({"pier_stiffness": {"uz": math.nan}}, r"girder pier_stiffness\['uz'\]: .* got nan"),
    ({"damping": "0.02"}, r"girder damping: expected a ratio or two \(frequency \[Hz\], ratio\) pairs, got '0.02'"),
    ({"damping": math.nan},
     r"girder damping: the damping ratio must lie in \[0, 1\) \(a fraction: 0\.02 for 2 %\), got nan"),
    ({"damping": ((math.inf, 0.02), (5.0, 0.02))}, r"Rayleigh damping: expected two \(frequency \[Hz\], ratio\) "
                                                   r"pairs of finite numbers"),
    ({"section": None}, "girder: a section is required"),
    ({"section": "box"}, "section: expected a trainbridge.Section, got str"),
])
def test_absurd_girder_names_the_parameter_and_the_value(kwargs, message):
    arguments = dict(spans=[20.0, 20.0, 20.0], elements_per_span=4, section=tb.Section(**GOOD))
    arguments.update(kwargs)
    with pytest.raises(InputError, match=message):
        tb.Bridge.girder(**arguments)


@pytest.mark.parametrize("kwargs, message", [
    ({"duration": -1.0}, r"duration: expected a finite time >= 0 \[s\], got -1.0"),
    ({"duration": math.nan}, r"duration: expected a finite time >= 0 \[s\], got nan"),
    ({"axle_offsets": [math.nan]}, "axle_loads and axle_offsets: expected finite values"),
    ({"start": math.inf}, r"start: expected a finite track abscissa \[m\], got inf"),
    ({"dt": 0.0}, "time step dt must be a positive number, got 0.0"),
])
def test_absurd_moving_forces(kwargs, message):
    """These were a bare ValueError / OverflowError from the sample count before."""
    bridge = tb.Bridge.girder([20.0], 4, tb.Section(**GOOD))
    arguments = dict(axle_loads=[1e5], axle_offsets=[0.0], speed=50.0, dt=1e-3, check_dt=False)
    arguments.update(kwargs)
    with pytest.raises(InputError, match=message):
        bridge.run_moving_forces(**arguments)


def test_eigen_failure_is_a_solver_error_that_says_what_to_check():
    """A point mass of 1e300 kg (no range applies to point masses) breaks the eigen solver; the error
    is the package's SolverError (CLI exit 3), not the solver's bare RuntimeError."""
    bridge = tb.Bridge.girder([20.0], 4, tb.Section(**GOOD))
    bridge.add_mass(2, 1e300)
    with pytest.raises(SolverError, match="eigen solution of the bridge failed .* check the section properties, "
                                          "springs and point masses"):
        bridge.frequencies(2)


# --- the torsional mass inertia: given, or derived with a warning that says how -----------------------
def test_derived_torsional_inertia_warns_with_the_value_and_how():
    """rho (Iy + Iz) = 2500 x (10.947 + 86.216) = 242 907.5 kg m²/m, worked by hand; the added mass
    without an added polar inertia is named too. The warning is a UserWarning (TrainbridgeWarning)."""
    section = tb.Section(**dict(GOOD, polar_inertia=None, added_mass=1.2e4), name="box")
    assert section.polar_inertia_per_length == pytest.approx(242907.5, rel=ROUND_OFF)
    with pytest.warns(UserWarning) as caught:
        tb.Bridge.girder([20.0, 20.0], 4, section, name="viaduct")
    (warning,) = [w for w in caught if "polar_inertia" in str(w.message)]  # once per section and bridge
    assert issubclass(warning.category, TrainbridgeWarning)
    text = str(warning.message)
    assert text.startswith("bridge 'viaduct': section 'box': polar_inertia not given")
    assert "rho (Iy + Iz) = 2500 kg/m³ × (10.947 + 86.216) m⁴ = 2.429e+05 kg m²/m" in text
    assert "the added mass 12000 kg/m carries no torsional inertia" in text
    assert warning.filename == __file__  # points at the caller's line, not into the package


def test_given_torsional_inertia_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        bridge = tb.Bridge.girder([20.0], 4, tb.Section(**GOOD))
    assert tb.Section(**GOOD).polar_inertia_note is None
    # the value given is the value the model uses: the rx rotary mass of an element is Ip L / 3 at
    # each end (consistent mass of a bar in torsion), so the rx-rx entry of an inner node is 2 Ip L / 3
    node, L = 2, 5.0
    rx = bridge.free_dof(node, "rx")
    assert bridge.mass_matrix()[rx, rx] == pytest.approx(2 * 2.4e5 * L / 3, rel=ROUND_OFF)
