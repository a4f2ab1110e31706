"""A live OpenSeesPy model as the bridge subsystem of the inter-system iteration.

The user's script (a ``.py`` file run as ``__main__``, or a callable) builds the model with
``openseespy.opensees`` calls, including its damping (``rayleigh``); the user names the deck track
lines by OpenSees node tags. Every pass applies the wheel forces as nodal load histories (one Path
time series per loaded node and DOF, the consistent loads of
:class:`trainbridge.bridge_import.DeckGeometry`), integrates OpenSees' transient analysis with
Newmark average acceleration on the pass's grid, and reads back the deck nodes' displacement,
velocity and acceleration (docs/external-bridges.md, "OpenSees").

OpenSees has one domain per process: a second :class:`OpenSeesBridge` in the same process rebuilds
its model (runs the script again) when it is next used.
"""

from __future__ import annotations

import math
import os
import runpy
import tempfile
import warnings
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from trainbridge.bridge import BridgeResponse, TrackLine
from trainbridge.errors import InputError, SubsystemError, TrainbridgeWarning
from trainbridge.external._deck import ExternalDeckBridge, check_track_lines, deck_node_labels
from trainbridge.subsystems import BridgeLoad, RunPlan

#: OpenSees linear systems tried for a pass, by name: BandSPD is the fastest on a girder chain
#: (bench/README.md, "External bridges"); UmfPack for models whose band is wide.
SYSTEMS = ("BandSPD", "UmfPack", "BandGeneral", "ProfileSPD", "SparseSYM")

_domain_owner: list = [None]  # the OpenSeesBridge whose model is in OpenSees' one domain


def _opensees():
    try:
        import openseespy.opensees as ops
    except ImportError as err:  # pragma: no cover - the extra is a test dependency
        raise InputError("trainbridge.external.OpenSeesBridge needs OpenSeesPy: pip install 'trainbridge[opensees]'",
                         extra="opensees") from err
    return ops


class OpenSeesBridge(ExternalDeckBridge):
    """The bridge subsystem of a live OpenSeesPy model.

    - ``model``: the path of a Python script that builds the model when run as ``__main__``, or a
      callable that builds it (``model()``); either uses ``openseespy.opensees`` (3D, 6 DOFs per deck
      node) and may call ``rayleigh`` for damping. The domain is wiped before it runs.
    - ``track_lines``: :class:`trainbridge.bridge.TrackLine` objects whose ``nodes`` are OpenSees
      node tags in the direction of travel, with ``eccentricity``, ``height``, ``half_gauge``;
      coordinates are read with ``nodeCoord``.
    - ``interpolation``: ``"hermite"`` (cubic in bending, as our beam) or ``"linear"`` between the
      deck nodes (DeckGeometry) for every track line; None (default): each line's own
      ``TrackLine.interpolation``.
    - ``system``: OpenSees' linear system (:data:`SYSTEMS`); ``constraints``: ``"Plain"`` (fix
      commands only) or ``"Transformation"`` (equalDOF, rigidLink); ``numberer`` ``"RCM"``.
    - ``log_file``: where OpenSees writes its messages (default a temporary file); the tail is
      quoted in errors.
    """

    def __init__(self, model: "str | os.PathLike | Callable[[], object]",
                 track_lines: "TrackLine | Sequence[TrackLine]",
                 *, name: str = "opensees", interpolation: str | None = None, system: str = "BandSPD",
                 constraints: str = "Plain", numberer: str = "RCM", log_file: "str | os.PathLike | None" = None):
        self.name = name if "opensees" in name.lower() else f"opensees: {name}"
        if system not in SYSTEMS:
            raise InputError(f"{self.name}: system {system!r} unknown; expected one of {SYSTEMS}")
        if constraints not in ("Plain", "Transformation"):
            raise InputError(f"{self.name}: constraints {constraints!r} unknown; expected 'Plain' or 'Transformation'")
        if isinstance(model, (str, os.PathLike)):
            path = Path(model)
            if not path.is_file():
                raise InputError(f"{self.name}: model script {str(path)!r} does not exist")
            self.model_source = f"model script {str(path)!r}"
        elif callable(model):
            self.model_source = f"model function {getattr(model, '__qualname__', repr(model))!r}"
        else:
            raise InputError(f"{self.name}: model: expected the path of an OpenSeesPy script or a callable, got "
                             f"{type(model).__name__}")
        self._model = model
        self.system, self.constraints, self.numberer = system, constraints, numberer
        self.track_lines = check_track_lines(track_lines, self.name)
        if log_file is None:
            handle, log_file = tempfile.mkstemp(prefix="trainbridge-opensees-", suffix=".log")
            os.close(handle)
        self.log_file = Path(log_file)
        self._series: list[int] = []
        self._passes = 0
        self.build()
        labels = deck_node_labels(self.track_lines)
        self._make_geometry(labels, self.coordinates(labels), self.track_lines, interpolation)

    # ------------------------------------------------------------------ the model
    def build(self) -> None:
        """(Re)build the model in OpenSees' domain: wipe it and run the user's script."""
        ops = _opensees()
        ops.wipe()
        ops.logFile(str(self.log_file), "-noEcho")
        try:
            if callable(self._model):
                self._model()
            else:
                runpy.run_path(str(self._model), run_name="__main__")
        except Exception as err:  # the user's code: any exception is a bad model
            raise InputError(f"{self.name}: the {self.model_source} raised {type(err).__name__}: {err}"
                             f"{self._log_tail()}") from err
        _domain_owner[0] = self
        self._series = []
        tags = set(int(t) for t in ops.getNodeTags())
        for k, line in enumerate(self.track_lines):
            for n in line.nodes:
                if not isinstance(n, (int, np.integer)) or int(n) not in tags:
                    raise InputError(f"{self.name}: track_lines[{k}] names node {n!r}, which the {self.model_source} "
                                     f"does not define ({len(tags)} nodes, tags {min(tags, default=0)} ... "
                                     f"{max(tags, default=0)})",
                                     node=int(n) if isinstance(n, (int, np.integer)) else None, key=f"track_lines[{k}]")
                ndf = len(ops.nodeDisp(int(n)))
                if ndf != 6:
                    raise InputError(f"{self.name}: deck node {n} has {ndf} DOFs, expected 6 (model 'basic' -ndm 3 "
                                     f"-ndf 6) in the {self.model_source}", node=int(n), key=f"track_lines[{k}]")

    def _ensure_domain(self):
        ops = _opensees()
        if _domain_owner[0] is not self:
            self.build()
        return ops

    def _log_tail(self, n_chars: int = 600) -> str:
        try:
            text = self.log_file.read_text(errors="replace").strip()
        except OSError:
            return ""
        return f"; OpenSees said: ...{text[-n_chars:]}" if text else ""

    def coordinates(self, labels) -> np.ndarray:
        """(n, 3) coordinates of the nodes with OpenSees tags ``labels`` [m]."""
        ops = self._ensure_domain()
        return np.array([ops.nodeCoord(int(n)) for n in labels], dtype=float).reshape(-1, 3)

    def frequencies(self, n: int, solver: str = "-genBandArpack") -> np.ndarray:
        """The ``n`` lowest natural frequencies [Hz] by ``ops.eigen``."""
        if isinstance(n, bool) or not (isinstance(n, (int, np.integer)) and n >= 1):
            raise InputError(f"{self.name}: number of frequencies must be a positive integer, got {n!r}")
        ops = self._ensure_domain()
        ops.wipeAnalysis()
        try:
            eigenvalues = ops.eigen(solver, int(n))
        except Exception as err:
            raise SubsystemError(f"{self.name}: eigen({solver}, {n}) failed{self._log_tail()}",
                                 subsystem=self.name) from err
        return np.sqrt(np.maximum(np.asarray(eigenvalues, dtype=float), 0.0)) / (2 * math.pi)

    def check_time_step(self, dt: float) -> None:
        """Warn if ``dt`` gives fewer than 20 steps per period of the EN 1990 A2 cut-off
        max(30 Hz, 1.5 f1, f3) (the rule of :meth:`trainbridge.Bridge.check_time_step`)."""
        f = self.frequencies(3)
        cutoff = max(30.0, 1.5 * f[0], f[-1])
        if dt > 1.0 / (20.0 * cutoff):
            warnings.warn(f"{self.name}: time step {dt:g} s resolves frequencies only up to {1 / (20 * dt):.3g} Hz "
                          f"with 20 steps per period; the model's cut-off is {cutoff:.3g} Hz", TrainbridgeWarning,
                          stacklevel=2)

    def deck(self):
        """The deck as the indices read it: the track lines, spans between the deck nodes whose uz
        the model fixes, node ids the OpenSees tags; the lowest modes with their kinds (vertical,
        lateral, torsional) and each simply supported span's vertical frequencies, which the
        EN 1990 A2 deck-acceleration cut-off max(30 Hz, 1.5 f1, f3) needs, from the model's own
        matrices as OpenSees assembles them (:meth:`export_matrices` on our engine: its frequencies
        equal ``ops.eigen``'s to 1e-9, tests/external), since ``eigen`` alone does not tell a
        vertical mode from a torsional one."""
        from dataclasses import replace

        from trainbridge.interop.bridges import load_bridge

        ops = self._ensure_domain()
        supported = [int(n) for n in ops.getFixedNodes() if 3 in list(ops.getFixedDOFs(int(n)))]
        base = self.describe_deck(supported=supported)
        facts = load_bridge(self.export_matrices()).deck_description(spans=base.spans)
        return replace(base, frequencies=facts.frequencies, mode_kinds=facts.mode_kinds,
                       span_frequencies=facts.span_frequencies, n_dofs=facts.n_dofs, total_mass=facts.total_mass)

    def export_matrices(self):
        """K, M and C of the model as OpenSees assembles them (``system FullGeneral``,
        ``integrator GimmeMCK m c k``, one ``analyze``, ``printA``), with each equation's node and DOF
        from ``nodeDOFs``, every node's coordinates and the track lines: a
        :class:`trainbridge.interop.matrices.MatrixSet` (equations by (node tag, component)), which
        :func:`trainbridge.interop.bridges.load_bridge` turns into our own FE model
        (``Bridge.from_matrices``) and :func:`trainbridge.interop.formats.write_matrices` writes."""
        import scipy.sparse as sparse

        from trainbridge.interop.matrices import MatrixSet

        ops = self._ensure_domain()
        labels = [int(t) for t in ops.getNodeTags()]
        matrices = []
        try:
            for m, c, k in ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)):
                ops.wipeAnalysis()
                ops.constraints(self.constraints)
                ops.numberer("Plain")
                ops.system("FullGeneral")
                ops.algorithm("Linear")
                ops.integrator("GimmeMCK", m, c, k)
                ops.analysis("Transient")
                if ops.analyze(1, 1.0) != 0:
                    raise SubsystemError(f"{self.name}: assembling the matrices failed{self._log_tail()}",
                                         subsystem=self.name)
                # printA('-ret') hands the full matrix over in memory, to the last bit (no file)
                flat = np.asarray(ops.printA("-ret"), dtype=float)
                n_eq = math.isqrt(flat.size)
                matrices.append(sparse.csr_matrix(flat.reshape(n_eq, n_eq)))
            # equation numbers exist while an analysis does (the Plain numberer: the same each time)
            numbering = [list(ops.nodeDOFs(tag)) for tag in labels]
        finally:
            ops.wipeAnalysis()
            ops.reset()
            ops.setTime(0.0)
        n_eq = matrices[0].shape[0]
        dofs = np.full((n_eq, 2), -1, dtype=np.int64)
        numbered = np.zeros(n_eq, dtype=bool)
        for tag, numbers in zip(labels, numbering):
            for component, eq in enumerate(numbers[:6]):
                if eq >= 0:  # a constrained DOF (fix) has no equation: it is absent from the matrices
                    dofs[eq] = (tag, component)
                    numbered[eq] = True
        if not np.all(numbered):
            raise SubsystemError(f"{self.name}: {int(np.sum(~numbered))} of {n_eq} equations belong to no node "
                                 f"DOF (constraints {self.constraints!r}: use 'Plain' for fix-only models)",
                                 subsystem=self.name)
        return MatrixSet(K=matrices[0], M=matrices[1], C=matrices[2], dofs=dofs, node_labels=np.asarray(labels),
                         coordinates=self.coordinates(labels), track_lines=tuple(self.track_lines),
                         source=f"{self.name} ({self.model_source})")

    # ------------------------------------------------------------------ passes
    def prepare(self, plan: RunPlan) -> None:
        self._ensure_domain()

    def _clear_loads(self, ops) -> None:
        """Remove the previous pass's load patterns and time series and return the domain to rest."""
        for tag in self._series:
            ops.remove("loadPattern", tag)
            ops.remove("timeSeries", tag)
        self._series = []
        ops.wipeAnalysis()
        ops.setTime(0.0)
        ops.reset()

    def run_pass(self, load: BridgeLoad) -> BridgeResponse:
        if load.contact_mass is not None:
            raise InputError(f"{self.name}, {load.label or 'bridge pass'}: moving masses are not supported by an "
                             f"OpenSees bridge (ISIOptions.moving_masses=False)")
        ops = self._ensure_domain()
        self._passes += 1
        label = load.label or f"pass {self._passes}"
        labels, components, values = self.nodal_loads(load)
        extra = [int(n) for n in load.record_nodes if n not in self._deck_index]
        known = set(int(t) for t in ops.getNodeTags())
        for n in extra:
            if n not in known:
                raise InputError(f"{self.name}, {label}: record node {n} does not exist in the {self.model_source}")
        self._clear_loads(ops)
        dt, ns = float(load.dt), load.n_samples
        # Path series: load factor values[n] at t_n = n dt, linear in between (the grid's own points)
        for j, (node, component) in enumerate(zip(labels, components)):
            tag = j + 1
            ops.timeSeries("Path", tag, "-dt", dt, "-values", *values[:, j].tolist())
            ops.pattern("Plain", tag, tag)
            unit = [0.0] * 6
            unit[int(component)] = 1.0
            ops.load(int(node), *unit)
            self._series.append(tag)
        ops.constraints(self.constraints)
        ops.numberer(self.numberer)
        ops.system(self.system)
        ops.algorithm("Linear", "-factorOnce")
        ops.integrator("Newmark", 0.5, 0.25)
        ops.analysis("Transient")
        nodes = [int(n) for n in self.deck_labels] + extra
        histories = np.zeros((3, ns, len(nodes), 6))
        node_disp, node_vel, node_accel = ops.nodeDisp, ops.nodeVel, ops.nodeAccel
        # stepping with nodeDisp/nodeVel/nodeAccel per step beats recorders to a file and their
        # parsing (bench/README.md, "External bridges") and keeps every bit
        for n in range(1, ns):
            try:
                status = ops.analyze(1, dt)
            except Exception:  # OpenSeesPy raises OpenSeesError on some failures instead of returning
                status = "an OpenSees error"
            if status != 0:
                self._clear_loads(ops)
                raise SubsystemError(f"{self.name}, {label}: OpenSees' analyze failed (status {status}) at step {n}, "
                                     f"t = {n * dt:g} s{self._log_tail()}", subsystem=self.name, label=label)
            histories[0, n] = [node_disp(g) for g in nodes]
            histories[1, n] = [node_vel(g) for g in nodes]
            histories[2, n] = [node_accel(g) for g in nodes]
        self._clear_loads(ops)
        nd = len(self.deck_labels)
        deck = {key: histories[k, :, :nd] for k, key in enumerate(("displacement", "velocity", "acceleration"))}
        extra_rows = {n: tuple(histories[k, :, nd + i] for k in range(3)) for i, n in enumerate(extra)}
        return self.response(load, deck, extra_rows)

    def at_rest(self) -> bool:
        """Whether every node's displacement, velocity and acceleration is zero and the time 0."""
        ops = self._ensure_domain()
        values = [ops.nodeDisp(t) + ops.nodeVel(t) + ops.nodeAccel(t) for t in ops.getNodeTags()]
        return bool(ops.getTime() == 0.0 and not np.any(np.asarray(values)))

    def close(self) -> None:
        if _domain_owner[0] is self:
            _opensees().wipe()
            _domain_owner[0] = None


__all__ = ["OpenSeesBridge", "SYSTEMS"]
