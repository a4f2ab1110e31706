"""Checked arrays of a moving-contact pass (the FE, modal and imported bridges share them)."""

from __future__ import annotations

import numpy as np

from trainbridge.errors import InputError


def checked_coordinates(coordinates, what: str = "coordinates") -> np.ndarray:
    """(n, 3) finite node coordinates [m] as floats; InputError naming ``what`` and the row otherwise."""
    xyz = np.asarray(coordinates, dtype=float)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise InputError(f"{what}: expected shape (n, 3), got {xyz.shape}")
    if not np.all(np.isfinite(xyz)):
        row = int(np.argwhere(~np.isfinite(xyz))[0, 0])
        raise InputError(f"{what}: row {row} is not finite: {xyz[row].tolist()}")
    return xyz


def contact_inputs(dt, position, forces, speed=None, acceleration=None, track_line=0):
    """Checked, C-contiguous arrays of a moving-contact pass: position (n_samples, n_contacts),
    forces (n_samples, n_contacts, 4), speed and acceleration broadcast to (n_samples, n_contacts)
    (speed by central differences of position when not given; acceleration may stay None), and the
    track line of every contact."""
    position = np.ascontiguousarray(position, dtype=float)
    if position.ndim != 2:
        raise InputError(f"position: expected shape (n_samples, n_contacts), got {position.shape}")
    ns, nc = position.shape
    forces = np.ascontiguousarray(forces, dtype=float)
    if forces.shape != (ns, nc, 4):
        raise InputError(f"forces: expected shape ({ns}, {nc}, 4), got {forces.shape}")
    if speed is None:
        speed = np.gradient(position, dt, axis=0) if ns > 1 else np.zeros_like(position)
    speed = np.ascontiguousarray(np.broadcast_to(speed, (ns, nc)), dtype=float)
    if acceleration is not None:
        acceleration = np.ascontiguousarray(np.broadcast_to(acceleration, (ns, nc)), dtype=float)
    lines = np.ascontiguousarray(np.broadcast_to(np.asarray(track_line, dtype=np.int32), (nc,)))
    return position, forces, speed, acceleration, lines


def contact_channel_mass(contact_mass, half_gauge) -> np.ndarray:
    """The moving-mass matrices of the modal pass, (n_contacts, 3, 3) C-contiguous, from
    ``contact_mass`` (n_contacts, 4, 3): per contact the change of its wheel forces (P_left,
    P_right, H_left, H_right) per unit deck acceleration (z'', roll'', y''); ``half_gauge``
    (n_contacts,) b0 of each contact's track line.

    The deck-channel inertia G with (f_z, f_roll, f_y) = -G (z'', roll'', y'') follows from the
    wheel forces' distribution f_z = -(P_L + P_R), f_roll = -b0 (P_L - P_R), f_y = H_L + H_R."""
    b0 = np.asarray(half_gauge, dtype=float).reshape(-1)
    nc = b0.size
    mass = np.asarray(contact_mass, dtype=float)
    if mass.shape != (nc, 4, 3) or not np.all(np.isfinite(mass)):
        raise InputError(f"contact_mass: expected finite values of shape ({nc}, 4, 3), got {mass.shape}")
    q = np.zeros((nc, 3, 4))
    q[:, 0, :2] = -1.0
    q[:, 1, 0], q[:, 1, 1] = -b0, b0
    q[:, 2, 2:] = 1.0
    return np.ascontiguousarray(-np.einsum("cij,cjk->cik", q, mass))
