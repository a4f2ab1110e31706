"""
bridge FE model, solvers and integrators
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import scipy.sparse
import typing
__all__: list[str] = ['BridgeIntegrator', 'BridgeModel', 'ModalBridgeIntegrator', 'PointMassSpec', 'SectionProperties', 'SpringSpec', 'StiffnessSolver', 'TrackLineSpec', 'check_supported', 'compute_modes', 'contact_load_triplets', 'contact_motion_from_histories', 'exact_step', 'moving_force_cases', 'static_influence_peaks', 'zero_phase_filter']
class SectionProperties:
    name: str
    def __init__(self) -> None:
        ...
    @property
    def A(self) -> float:
        ...
    @A.setter
    def A(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def E(self) -> float:
        ...
    @E.setter
    def E(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def G(self) -> float:
        ...
    @G.setter
    def G(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def Iy(self) -> float:
        ...
    @Iy.setter
    def Iy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def Iz(self) -> float:
        ...
    @Iz.setter
    def Iz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J(self) -> float:
        ...
    @J.setter
    def J(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def added_mass(self) -> float:
        ...
    @added_mass.setter
    def added_mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def added_polar_inertia(self) -> float:
        ...
    @added_polar_inertia.setter
    def added_polar_inertia(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def polar_inertia(self) -> float:
        ...
    @polar_inertia.setter
    def polar_inertia(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rho(self) -> float:
        ...
    @rho.setter
    def rho(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shear_area_y(self) -> float:
        ...
    @shear_area_y.setter
    def shear_area_y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shear_area_z(self) -> float:
        ...
    @shear_area_z.setter
    def shear_area_z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SpringSpec:
    name: str
    def __init__(self) -> None:
        ...
    @property
    def damping(self) -> typing.Annotated[list[float], "FixedSize(6)"]:
        ...
    @damping.setter
    def damping(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(6)"]) -> None:
        ...
    @property
    def node_i(self) -> int:
        ...
    @node_i.setter
    def node_i(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def node_j(self) -> int:
        ...
    @node_j.setter
    def node_j(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stiffness(self) -> typing.Annotated[list[float], "FixedSize(6)"]:
        ...
    @stiffness.setter
    def stiffness(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(6)"]) -> None:
        ...
class PointMassSpec:
    def __init__(self) -> None:
        ...
    @property
    def mass(self) -> float:
        ...
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def node(self) -> int:
        ...
    @node.setter
    def node(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rotary_inertia(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        ...
    @rotary_inertia.setter
    def rotary_inertia(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]) -> None:
        ...
class TrackLineSpec:
    name: str
    def __init__(self) -> None:
        ...
    @property
    def eccentricity(self) -> float:
        ...
    @eccentricity.setter
    def eccentricity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def half_gauge(self) -> float:
        ...
    @half_gauge.setter
    def half_gauge(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def interpolation(self) -> str:
        """
        'hermite' (beam shape functions, needs ry, rz at the nodes) or 'linear' (chord; no rotations needed)
        """
    @interpolation.setter
    def interpolation(self, arg1: str) -> None:
        ...
    @property
    def nodes(self) -> list[int]:
        ...
    @nodes.setter
    def nodes(self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def start_abscissa(self) -> float:
        ...
    @start_abscissa.setter
    def start_abscissa(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BridgeModel:
    def __init__(self, nodes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], sections: collections.abc.Sequence[SectionProperties], elements: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], element_up: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], springs: collections.abc.Sequence[SpringSpec], masses: collections.abc.Sequence[PointMassSpec], fixed: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], track_lines: collections.abc.Sequence[TrackLineSpec], rayleigh_mass: typing.SupportsFloat | typing.SupportsIndex, rayleigh_stiffness: typing.SupportsFloat | typing.SupportsIndex, lumped_mass: bool, imported_stiffness: scipy.sparse.csc_matrix | None, imported_mass: scipy.sparse.csc_matrix | None, imported_damping: scipy.sparse.csc_matrix | None, node_labels: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] | None) -> None:
        """
        Assemble from nodes (n,3), elements (e,3: node_i, node_j, section; section -1 is a deck segment: geometry only), element_up (e,3), fixed (f,2). imported_*: global matrices (6n, 6n) in the full DOF numbering 6*node+component, added before the fixed DOFs are eliminated (damping joins the dashpots); node_labels (n,): node numbers used in messages.
        """
    def describe_free_dof(self, free: typing.SupportsInt | typing.SupportsIndex) -> str:
        ...
    def stiffness_residual(self, b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        b - (K + remainder) x for b, x (n_free, m): K with the rounding remainder of its assembly, every entry accumulated in about twice double precision (the residual of a refinement step at fine meshes).
        """
    def track_line_extent(self, line: typing.SupportsInt | typing.SupportsIndex) -> tuple[float, float]:
        ...
    def with_modal_damping(self, shapes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], coefficients: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> BridgeModel:
        """
        A copy with modal damping (M Phi) diag(c) (M Phi)^T: shapes Phi (n_free, r) mass-normalised, coefficients c (r,) = 2 zeta omega.
        """
    @property
    def damping(self) -> scipy.sparse.csc_matrix:
        """
        sparse C = a_m M + a_k K + dashpots (without the modal damping part)
        """
    @property
    def discrete_damping(self) -> scipy.sparse.csc_matrix:
        """
        dashpots and imported damping over the free DOFs (without Rayleigh)
        """
    @property
    def dof_map(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        free DOF number of each full DOF 6*node+component, -1 where fixed
        """
    @property
    def has_modal_damping(self) -> bool:
        ...
    @property
    def mass(self) -> scipy.sparse.csc_matrix:
        ...
    @property
    def modal_damping_coefficients(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def modal_damping_shapes(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def n_free(self) -> int:
        ...
    @property
    def n_nodes(self) -> int:
        ...
    @property
    def n_track_lines(self) -> int:
        ...
    @property
    def node_labels(self) -> list[int]:
        """
        label of every node (the indices where none were given)
        """
    @property
    def stiffness(self) -> scipy.sparse.csc_matrix:
        ...
    @property
    def total_mass(self) -> float:
        ...
class BridgeIntegrator:
    def __init__(self, model: BridgeModel, dt: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex, gamma: typing.SupportsFloat | typing.SupportsIndex, alpha: typing.SupportsFloat | typing.SupportsIndex, solver: str) -> None:
        ...
    def initialize(self, load: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    def reset(self) -> None:
        ...
    def run_pass(self, track_line: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], speed: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], record_nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], record_velocity: bool, reaction_nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], longitudinal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None) -> dict:
        """
        Whole run from rest. position/speed/acceleration (n_samples, n_contacts), forces (n_samples, n_contacts, 4), longitudinal (n_samples, n_contacts) or None: the longitudinal force on the rails along +s at the rail head. Returns contact_motion (n_samples, n_contacts, 9), node histories (n_samples, n_record, 6), reactions (n_samples, n_reaction, 6).
        """
    def set_state(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    def solve(self, rhs: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        x = S^{-1} rhs with the factorised iteration matrix.
        """
    def step(self, load_current: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], load_next: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        """
        One step under nodal loads (n_free,) at t_n and t_{n+1}.
        """
    @property
    def a(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def dt(self) -> float:
        ...
    @property
    def iteration_matrix(self) -> scipy.sparse.csc_matrix:
        ...
    @property
    def modal_damping_rank(self) -> int:
        """
        modes in the low-rank (Woodbury) part of S; 0 without modal damping
        """
    @property
    def modal_damping_sparse(self) -> bool:
        """
        whether the low-rank part is held sparse (modes each on one part of the structure)
        """
    @property
    def t(self) -> float:
        ...
    @property
    def u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def v(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class ModalBridgeIntegrator:
    def __init__(self, model: BridgeModel, omega_squared: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], shapes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], damping_ratio: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], dt: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex, gamma: typing.SupportsFloat | typing.SupportsIndex, alpha: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def run_pass(self, track_line: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], speed: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], record_nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], record_velocity: bool, reaction_nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], moving_masses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, longitudinal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None) -> dict:
        """
        As BridgeIntegrator.run_pass, by modal superposition; moving_masses (n_contacts, 3, 3) adds inertia moving with the deck on the channels (z, roll, lateral).
        """
    @property
    def n_modes(self) -> int:
        ...
class StiffnessSolver:
    """
    K of a model factorised once by CHOLMOD, for static solves.
    """
    def __init__(self, model: BridgeModel) -> None:
        ...
    def solve(self, rhs: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        X = K^{-1} rhs for rhs (n_free, m), column by column.
        """
def check_supported(model: BridgeModel) -> None:
    """
    Raise SolverError naming the free DOFs if the stiffness matrix is singular.
    """
def compute_modes(model: BridgeModel, n_modes: typing.SupportsInt | typing.SupportsIndex, shift: typing.SupportsFloat | typing.SupportsIndex, tolerance: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
    """
    Lowest modes: (omega^2 (m,), shapes (n_free, m) mass-normalised, energy share per component (m, 6)).
    """
def contact_load_triplets(model: BridgeModel, track_line: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], longitudinal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None) -> tuple:
    """
    Nodal loads of wheel forces (n_samples, n_contacts, 4) (and longitudinal forces (n_samples, n_contacts) or None) at positions (n_samples, n_contacts) as triplets (free DOF, sample, value), distributed as in a pass.
    """
def contact_motion_from_histories(model: BridgeModel, track_line: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], speed: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    Deck motion (n_samples, n_contacts, 9) under moving contacts from node histories u, v, a (n_samples, n_nodes, 6) of a bridge solved elsewhere, exactly as a pass reports it (total time derivatives); fixed DOFs read as zero.
    """
def exact_step(omega: typing.SupportsFloat | typing.SupportsIndex, zeta: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float, float, float, float, float, float, float]:
    """
    Coefficients (a, b, c, d, ad, bd, cd, dd) of the exact step of q'' + 2 zeta omega q' + omega^2 q = p, p linear over the step: q1 = a q0 + b v0 + c p0 + d p1, v1 = ad q0 + bd v0 + cd p0 + dd p1.
    """
def moving_force_cases(model: BridgeModel, track_line: typing.SupportsInt | typing.SupportsIndex, shapes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], omega: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], zeta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], displacement_rows: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], displacement_group: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], n_groups: typing.SupportsInt | typing.SupportsIndex, acceleration_rows: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], acceleration_filter: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], filters: collections.abc.Sequence[tuple], twist_rows: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], train_first: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], axle_offset: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], axle_channel: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], speed: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], dt: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], front_at_t0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], n_samples: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], history_cases: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], threads: typing.SupportsInt | typing.SupportsIndex, displacement_residual: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None, twist_residual: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None, acceleration_group: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> dict:
    """
    Modal moving-force response of every train at every speed by the exact per-mode propagator: peaks (displacement per group, filtered acceleration, twist) with their row and sample, and for history_cases the modal q (n_samples, m) and filtered q'' (n_filters, n_samples, m). displacement_residual (n_free, n_d) / twist_residual (n_free, n_t): residual influence vectors of the modes left out, added quasi-statically to those read-outs.
    """
def static_influence_peaks(model: BridgeModel, track_line: typing.SupportsInt | typing.SupportsIndex, influence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], group: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], n_groups: typing.SupportsInt | typing.SupportsIndex, train_first: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], axle_offset: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], axle_channel: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], front_start: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], spacing: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], n_positions: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.int64]]:
    """
    Quasi-static pass of the trains' axle loads: the largest influence read-out per group over the train front positions front_start + j spacing (j < n_positions), per train: (peak, row, position) (n_trains, n_groups).
    """
def zero_phase_filter(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], sos: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], zi: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], padlen: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    The kernel's zero-phase filter on one signal (as scipy.signal.sosfiltfilt with padtype='odd').
    """
