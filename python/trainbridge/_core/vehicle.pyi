"""
rail vehicle models and their integrator
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['CarParameters', 'MovingForceParameters', 'SprungMassParameters', 'TwoAxleCarParameters', 'VehicleIntegrator', 'VehicleModel', 'WheelsetParameters', 'four_axle_car', 'lift_off_message', 'moving_forces', 'run_train', 'run_train_on_track', 'single_wheelset', 'six_axle_car', 'sprung_masses', 'two_axle_car', 'vehicle_from_matrices']
class CarParameters:
    """
    Parameters of a 4- or 6-axle car (see car_models.hpp).
    """
    lateral: bool
    name: str
    wheelset_yaw: bool
    def __init__(self) -> None:
        ...
    @property
    def J_cx(self) -> float:
        ...
    @J_cx.setter
    def J_cx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_cy(self) -> float:
        ...
    @J_cy.setter
    def J_cy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_cz(self) -> float:
        ...
    @J_cz.setter
    def J_cz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_tx(self) -> float:
        ...
    @J_tx.setter
    def J_tx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_ty(self) -> float:
        ...
    @J_ty.setter
    def J_ty(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_tz(self) -> float:
        ...
    @J_tz.setter
    def J_tz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_wx(self) -> float:
        ...
    @J_wx.setter
    def J_wx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_wz(self) -> float:
        ...
    @J_wz.setter
    def J_wz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b0(self) -> float:
        ...
    @b0.setter
    def b0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b1(self) -> float:
        ...
    @b1.setter
    def b1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b2(self) -> float:
        ...
    @b2.setter
    def b2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c1x(self) -> float:
        ...
    @c1x.setter
    def c1x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c1y(self) -> float:
        ...
    @c1y.setter
    def c1y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c1z(self) -> float:
        ...
    @c1z.setter
    def c1z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c2x(self) -> float:
        ...
    @c2x.setter
    def c2x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c2y(self) -> float:
        ...
    @c2y.setter
    def c2y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c2z(self) -> float:
        ...
    @c2z.setter
    def c2z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def conicity(self) -> float:
        ...
    @conicity.setter
    def conicity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def f11(self) -> float:
        ...
    @f11.setter
    def f11(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def f22(self) -> float:
        ...
    @f22.setter
    def f22(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def floor_height(self) -> float:
        ...
    @floor_height.setter
    def floor_height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def front_overhang(self) -> float:
        ...
    @front_overhang.setter
    def front_overhang(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity(self) -> float:
        ...
    @gravity.setter
    def gravity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def h1(self) -> float:
        ...
    @h1.setter
    def h1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def h2(self) -> float:
        ...
    @h2.setter
    def h2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def h3(self) -> float:
        ...
    @h3.setter
    def h3(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k1x(self) -> float:
        ...
    @k1x.setter
    def k1x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k1y(self) -> float:
        ...
    @k1y.setter
    def k1y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k1z(self) -> float:
        ...
    @k1z.setter
    def k1z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k2x(self) -> float:
        ...
    @k2x.setter
    def k2x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k2y(self) -> float:
        ...
    @k2y.setter
    def k2y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k2z(self) -> float:
        ...
    @k2z.setter
    def k2z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k_gy(self) -> float:
        ...
    @k_gy.setter
    def k_gy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l_c(self) -> float:
        ...
    @l_c.setter
    def l_c(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l_t(self) -> float:
        ...
    @l_t.setter
    def l_t(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def m_c(self) -> float:
        ...
    @m_c.setter
    def m_c(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def m_t(self) -> float:
        ...
    @m_t.setter
    def m_t(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def m_w(self) -> float:
        ...
    @m_w.setter
    def m_w(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def r0(self) -> float:
        ...
    @r0.setter
    def r0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SprungMassParameters:
    """
    One sprung mass per axle (lists, one entry per axle).
    """
    name: str
    def __init__(self) -> None:
        ...
    @property
    def b0(self) -> float:
        ...
    @b0.setter
    def b0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def damping(self) -> list[float]:
        ...
    @damping.setter
    def damping(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def gravity(self) -> float:
        ...
    @gravity.setter
    def gravity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def offsets(self) -> list[float]:
        ...
    @offsets.setter
    def offsets(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def r0(self) -> float:
        ...
    @r0.setter
    def r0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sprung_mass(self) -> list[float]:
        ...
    @sprung_mass.setter
    def sprung_mass(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def stiffness(self) -> list[float]:
        ...
    @stiffness.setter
    def stiffness(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def unsprung_mass(self) -> list[float]:
        ...
    @unsprung_mass.setter
    def unsprung_mass(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class TwoAxleCarParameters:
    """
    Two-axle car in the vertical plane (half car).
    """
    name: str
    def __init__(self) -> None:
        ...
    @property
    def J_cy(self) -> float:
        ...
    @J_cy.setter
    def J_cy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b0(self) -> float:
        ...
    @b0.setter
    def b0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c(self) -> float:
        ...
    @c.setter
    def c(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def front_overhang(self) -> float:
        ...
    @front_overhang.setter
    def front_overhang(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity(self) -> float:
        ...
    @gravity.setter
    def gravity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k(self) -> float:
        ...
    @k.setter
    def k(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l(self) -> float:
        ...
    @l.setter
    def l(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def m_c(self) -> float:
        ...
    @m_c.setter
    def m_c(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def m_w(self) -> float:
        ...
    @m_w.setter
    def m_w(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def r0(self) -> float:
        ...
    @r0.setter
    def r0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MovingForceParameters:
    """
    Axle loads at fixed offsets (no DOFs).
    """
    name: str
    def __init__(self) -> None:
        ...
    @property
    def axle_loads(self) -> list[float]:
        ...
    @axle_loads.setter
    def axle_loads(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def b0(self) -> float:
        ...
    @b0.setter
    def b0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def offsets(self) -> list[float]:
        ...
    @offsets.setter
    def offsets(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def r0(self) -> float:
        ...
    @r0.setter
    def r0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class WheelsetParameters:
    """
    A single wheelset held to a rigid moving frame.
    """
    name: str
    wheelset_yaw: bool
    def __init__(self) -> None:
        ...
    @property
    def J_wx(self) -> float:
        ...
    @J_wx.setter
    def J_wx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def J_wz(self) -> float:
        ...
    @J_wz.setter
    def J_wz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def axle_load(self) -> float:
        ...
    @axle_load.setter
    def axle_load(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b0(self) -> float:
        ...
    @b0.setter
    def b0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c_y(self) -> float:
        ...
    @c_y.setter
    def c_y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c_yaw(self) -> float:
        ...
    @c_yaw.setter
    def c_yaw(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def conicity(self) -> float:
        ...
    @conicity.setter
    def conicity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def f11(self) -> float:
        ...
    @f11.setter
    def f11(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def f22(self) -> float:
        ...
    @f22.setter
    def f22(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity(self) -> float:
        ...
    @gravity.setter
    def gravity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k_gy(self) -> float:
        ...
    @k_gy.setter
    def k_gy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k_y(self) -> float:
        ...
    @k_y.setter
    def k_y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k_yaw(self) -> float:
        ...
    @k_yaw.setter
    def k_yaw(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def m_w(self) -> float:
        ...
    @m_w.setter
    def m_w(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def r0(self) -> float:
        ...
    @r0.setter
    def r0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class VehicleModel:
    """
    Immutable vehicle: constant matrices and wheel-rail maps.
    """
    def floor_acceleration_map(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        (2 k, n_dofs): rows [lateral, vertical] of each floor point (x, y) from the DOF accelerations, the map a pass applies for its floor accelerations
        """
    def full_matrices(self, speed: typing.SupportsFloat | typing.SupportsIndex) -> dict:
        """
        The matrices before the rail-following DOFs are eliminated, at a speed (the creep damping 2 f22 / V acts against a massless rail-lateral DOF per wheelset): a dict with M, C, K (n, n), dof_labels, rail_dofs (per wheelset [z, roll, y] indices, -1 absent) and car_body ([Y, Z, U, V, W] indices, -1 absent).
        """
    def speed_terms(self, speed: typing.SupportsFloat | typing.SupportsIndex) -> dict:
        """
        Speed-dependent terms as a dict: C, K (n, n) with creep; X (n, 9 n_wheelsets) and X_yaw (n, n_wheelsets) forcing maps; F_u, F_v (4 n_wheelsets, n), F_e (4 n_wheelsets, 9 n_wheelsets), F_yaw (4 n_wheelsets, n_wheelsets) wheel-force maps and P0 (4 n_wheelsets,) static forces.
        """
    @property
    def C(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (n_dofs, n_dofs) suspension damping matrix (no creep)
        """
    @property
    def K(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (n_dofs, n_dofs) suspension stiffness matrix (no creep)
        """
    @property
    def M(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (n_dofs, n_dofs) mass matrix [kg, kg m^2]
        """
    @property
    def bodies(self) -> list:
        """
        bodies as dicts: name, mass, inertia (Jx, Jy, Jz), offset, height, dofs (Y,Z,U,V,W kinds), wheelset
        """
    @property
    def dof_labels(self) -> list[str]:
        ...
    @property
    def floor_height(self) -> float:
        ...
    @property
    def half_contact_distance(self) -> float:
        ...
    @property
    def has_car_body(self) -> bool:
        ...
    @property
    def has_creep(self) -> bool:
        ...
    @property
    def has_wheelset_yaw(self) -> bool:
        ...
    @property
    def kind(self) -> str:
        ...
    @property
    def length(self) -> float:
        ...
    @property
    def n_dofs(self) -> int:
        ...
    @property
    def n_wheelsets(self) -> int:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def static_wheel_loads(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (n_wheelsets, 2) static [P_left, P_right] [N]
        """
    @property
    def total_mass(self) -> float:
        ...
    @property
    def wheel_radius(self) -> float:
        ...
    @property
    def wheelset_offsets(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (n_wheelsets,) axle offsets behind the leading reference point [m]
        """
class VehicleIntegrator:
    """
    Newmark/HHT integrator of one vehicle for a speed and time step (factorised once).
    """
    def __init__(self, model: VehicleModel, speed: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex, gamma: typing.SupportsFloat | typing.SupportsIndex, alpha: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def run(self, excitation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], rail_yaw: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, initial: str, u0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None, v0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None, keep_dofs: bool, floor_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None, check_wheel_loads: bool, label: str, speeds: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None, accelerations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None, longitudinal_inertia: bool) -> dict:
        """
        One whole-run pass.  speeds, accelerations: (n_steps+1,) a speed that changes [m/s, m/s^2] (None: the integrator's constant speed); longitudinal_inertia: the pitch moments -m h a.  excitation: (n_steps+1, n_wheelsets, 9) float64 [z, dz, ddz, theta, dtheta, ddtheta, y, dy, ddy]; rail_yaw: (n_steps+1, n_wheelsets) or None; floor_points: (k, 2) or None. Returns a dict: forces (n_steps+1, n_wheelsets, 4) [P_left, P_right, H_left, H_right]; u, v, a (n_steps+1, n_dofs) when keep_dofs; floor_accelerations (n_steps+1, k, 2) [lateral, vertical].
        """
    @property
    def dt(self) -> float:
        ...
    @property
    def model(self) -> VehicleModel:
        ...
    @property
    def pitch_inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (n_dofs,) pitch moment per unit train acceleration, -m h at each body's pitch DOF [N m s^2/m]
        """
    @property
    def speed(self) -> float:
        ...
def four_axle_car(p: CarParameters) -> VehicleModel:
    """
    4-axle car: 19 DOFs (+4 wheelset yaw, or 6 planar).
    """
def lift_off_message(who: str, wheelset: typing.SupportsInt | typing.SupportsIndex, side: typing.SupportsInt | typing.SupportsIndex, load: typing.SupportsFloat | typing.SupportsIndex, time: typing.SupportsFloat | typing.SupportsIndex, step: typing.SupportsInt | typing.SupportsIndex) -> str:
    """
    The report of a wheel that lifts off, as the vehicle integrator and the coupled solver raise it: wheelset
    from 0 (reported from 1), side 0 left / 1 right, load P [N] at time [s] of step.
    """
def moving_forces(p: MovingForceParameters) -> VehicleModel:
    """
    Constant axle loads: no DOF.
    """
def run_train(integrators: collections.abc.Sequence[VehicleIntegrator], excitations: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64]], rail_yaw: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None], labels: collections.abc.Sequence[str], initial: str, u0: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None], v0: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None], keep_dofs: bool, floor_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None, check_wheel_loads: bool, n_threads: typing.SupportsInt | typing.SupportsIndex) -> list:
    """
    Runs many vehicles (lists of equal length), in parallel over vehicles with the GIL released; n_threads 1 = serial in the calling thread, 0 = all cores.  Results (one dict per vehicle, as VehicleIntegrator.run) are identical whatever the thread count.  floor_points apply to every vehicle with a car body.
    """
def run_train_on_track(integrators: collections.abc.Sequence[VehicleIntegrator], first_wheelset: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], irregularity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], deck: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, forces: numpy.ndarray, labels: collections.abc.Sequence[str], initial: str, keep_dofs: bool, floor_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None, check_wheel_loads: bool, n_threads: typing.SupportsInt | typing.SupportsIndex, speeds: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None, accelerations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None, longitudinal_inertia: bool) -> list:
    """
    A train pass over whole-train arrays, read and written in place: irregularity and deck (or None) (n_samples, n_wheelsets, 9), vehicle k on wheelsets first_wheelset[k] onwards, its excitation irregularity + deck added block by block; the wheel forces are written to forces (n_samples, n_wheelsets, 4).  Otherwise as run_train; the dicts carry u, v, a, floor_accelerations, no forces.  speeds, accelerations (n_samples,): the train's speed history (every vehicle), as VehicleIntegrator.run.
    """
def single_wheelset(p: WheelsetParameters) -> VehicleModel:
    """
    One wheelset with lateral (and yaw) DOFs.
    """
def six_axle_car(p: CarParameters) -> VehicleModel:
    """
    6-axle car: 21 DOFs (+6 wheelset yaw, or 6 planar).
    """
def sprung_masses(p: SprungMassParameters) -> VehicleModel:
    """
    One sprung mass per axle: one DOF per axle.
    """
def two_axle_car(p: TwoAxleCarParameters) -> VehicleModel:
    """
    Two-axle half car: bounce and pitch.
    """
def vehicle_from_matrices(name: str, M: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], dof_labels: collections.abc.Sequence[str], offsets: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], z: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], roll: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], y: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], static_wheel_loads: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None, gravity: typing.SupportsFloat | typing.SupportsIndex, half_contact_distance: typing.SupportsFloat | typing.SupportsIndex, wheel_radius: typing.SupportsFloat | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex, car_body: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(5)"], floor_height: typing.SupportsFloat | typing.SupportsIndex) -> VehicleModel:
    """
    A vehicle (kind 'matrices') from full M, C, K (n, n); per wheelset its offset and the 0-based DOF indices that follow the rail (z required; roll, y -1 when absent); static_wheel_loads (n_wheelsets, 2) or None (from gravity); car_body: [Y, Z, U, V, W] DOF indices (-1 absent).
    """
