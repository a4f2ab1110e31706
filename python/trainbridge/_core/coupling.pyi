"""
monolithic and interface-coupled train-bridge solvers
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import trainbridge._core.bridge
import trainbridge._core.vehicle
import typing
__all__: list[str] = ['ElementSolveCache', 'default_cache_bytes', 'run_coupled', 'run_moving_mass_pass', 'wheelset_contact_mass']
class ElementSolveCache:
    """
    Solves S^-1 at the node DOFs of some track lines for one BridgeIntegrator, kept across runs.
    It refers to the integrator without keeping it alive: keep both together (trainbridge.coupled does).
    """
    def __init__(self, bridge: trainbridge._core.bridge.BridgeIntegrator, track_lines: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], cache_bytes: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        bridge: the BridgeIntegrator whose factor is used; track_lines: the lines covered; cache_bytes: cap.
        """
    @property
    def bytes(self) -> int:
        ...
    @property
    def cached_nodes(self) -> int:
        ...
    @property
    def capacity(self) -> int:
        """
        nodes it can hold
        """
def run_coupled(bridge: trainbridge._core.bridge.BridgeIntegrator, vehicles: collections.abc.Sequence[trainbridge._core.vehicle.VehicleIntegrator], labels: collections.abc.Sequence[str], position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], track_line: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], irregularity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], initial: str, record_nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], record_velocity: bool, keep_dofs: bool, cache_bytes: typing.SupportsInt | typing.SupportsIndex, cache: ElementSolveCache, check_wheel_loads: bool, speed: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, longitudinal_inertia: bool, longitudinal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None) -> dict:
    """
    Fully coupled train-bridge run (vehicles and bridge solved together every step, GIL released).
    bridge: BridgeIntegrator (its dt and Newmark parameters are used; its state is overwritten);
    vehicles: list of VehicleIntegrator (same dt, Newmark parameters and one speed) in train order;
    labels: one per vehicle, for errors; position: (n_samples, n_wheelsets_total) track abscissa of every
    wheelset [m], advancing by speed x dt per step; track_line: (n_wheelsets_total,) int;
    irregularity: (n_samples, n_wheelsets_total, 9) rail excitation of the track itself;
    initial: 'static' | 'rest' (vehicle initial state, as VehicleIntegrator.run); cache_bytes: cap of
    the element-solve cache, or cache: an ElementSolveCache of this integrator kept across runs (or None);
    speed, acceleration: (n_samples, n_wheelsets_total) a speed that changes (None: the vehicles' one speed),
    longitudinal_inertia: the pitch moments -m h a of the bodies; longitudinal: (n_samples, n_wheelsets_total)
    the longitudinal force of each wheelset on the rails along +s (a known bridge load) or None.  Returns a dict: forces (n_samples, n_wheelsets_total, 4) [P_left, P_right,
    H_left, H_right]; contact_motion (n_samples, n_wheelsets_total, 9) deck part of the excitation;
    vehicle_u/v/a: lists (per vehicle) of (n_samples, n_dofs) when keep_dofs; node_displacement,
    node_acceleration (and node_velocity) (n_samples, n_record, 6); timing dict [s]; cached_nodes;
    fallback_solves.
    """
def run_moving_mass_pass(bridge: trainbridge._core.bridge.BridgeIntegrator, track_line: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], speed: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, forces: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], contact_mass: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, contact_damping: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, contact_stiffness: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, record_nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], record_velocity: bool, cache_bytes: typing.SupportsInt | typing.SupportsIndex, cache: ElementSolveCache, longitudinal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None) -> dict:
    """
    Bridge pass from rest (as BridgeIntegrator.run_pass) with forces linear in the deck motion at each contact:
    F = forces + contact_mass d'' + contact_damping d' + contact_stiffness d, d = (z, theta, y) there.
    position, speed, acceleration (or None): (n_samples, n_contacts); forces: (n_samples, n_contacts, 4);
    contact_*: (n_contacts, 4, 3) or None (zero); cache: ElementSolveCache or None; longitudinal:
    (n_samples, n_contacts) the longitudinal forces on the rails or None.  Returns a dict: contact_motion (n_samples, n_contacts, 9),
    total_forces (n_samples, n_contacts, 4), node_displacement, node_acceleration (and node_velocity)
    (n_samples, n_record, 6), timing dict [s].  GIL released.
    """
def wheelset_contact_mass(vehicle: trainbridge._core.vehicle.VehicleIntegrator) -> numpy.typing.NDArray[numpy.float64]:
    """
    (n_wheelsets, 4, 3): per wheelset the wheel-force change per unit deck acceleration (z'', theta'', y'')
    of its own contact, taken from the vehicle's force map F_e: the wheelset inertia that the moving-mass
    pass carries.
    """
default_cache_bytes: int = 536870912
