"""Figures of a :class:`~trainbridge.Result` and of a speed-sweep envelope (matplotlib, Agg).

Every function returns a :class:`matplotlib.figure.Figure` drawn on an Agg canvas, made without
``pyplot``: nothing here switches the caller's backend or keeps figures alive in pyplot's list, so
the functions are safe in scripts, in worker processes and in Jupyter (a returned figure displays
there as usual). matplotlib is imported only when a figure is made, so ``import trainbridge``
does not need it (it is the ``plot`` extra).

A figure shows the quantity its check evaluates, computed by the same index function, with the
check's limit and its peak marked with its value (the report of :func:`check_report`, which is
what ``trainbridge run --check`` prints):

- :func:`deck_histories`: deck displacement at the record nodes and, as the deck-acceleration
  check has it, the acceleration at the track centre low-pass filtered to the EN 1990 A2 cut-off;
  the deck motion under the wheels.
- :func:`wheel_forces`: vertical wheel loads and lateral wheelset forces, the wheelsets that
  govern the wheel-unloading and Prud'homme checks highlighted with those checks' limits and
  points (not for a train of moving forces, whose loads are constant).
- :func:`car_body_accelerations`: the car-body floor accelerations, the governing vehicle's inside
  its on-bridge window, as the car-body checks take them.
- :func:`iteration_residuals`: the ISI residuals per pass against the tolerance.
- :func:`sweep_envelope`: peak values against speed with limits, resonance speeds, the line
  speed's ±20 % margin, the governing train at each speed and the statistics over samples;
  indices that do not apply are left out and named.
- :func:`save_figures`: all the figures that apply to a result or an envelope, written to files.

Titles name the train, the speed and the bridge (from the result's metadata, see the contract of
:mod:`trainbridge.results`); axes carry their units; people's counts start at 1 ("wheelset 1",
"vehicle 1", docs/conventions.md). Displacements are drawn in mm and forces in kN for
readability; the data stay SI.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path
from typing import Sequence

import numpy as np

from trainbridge.deck import DeckDescription
from trainbridge.errors import InputError
from trainbridge._files import write_atomic
from trainbridge.results import FLOOR_DIRECTIONS, NODE_COMPONENTS, Result

#: at most this many record nodes get a legend entry each; more are coloured by their position
LEGEND_LINES = 6
FIGURE_FORMATS = ("png", "pdf", "svg")
NODE_UZ = NODE_COMPONENTS.index("uz")
_DPI = 110


# ---------------------------------------------------------------------------------- helpers
def _figure(rows: int, cols: int, width: float = 11.0, height: float | None = None, **kw):
    """A Figure on its own Agg canvas (no pyplot) with a grid of axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height or 2.6 * rows + 0.9), layout="constrained", dpi=_DPI)
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False, **kw)
    return fig, axes


def _deck(result: Result) -> DeckDescription | None:
    """The deck the result's metadata describes; None when it is malformed (a figure still draws,
    without node positions or spans; the checks report the bad key)."""
    try:
        return DeckDescription.from_metadata(result.metadata, result.record_nodes)
    except InputError:
        return None


def _names(result: Result) -> tuple[str, str]:
    meta = result.metadata or {}
    train = (meta.get("train_info") or {}).get("name") or meta.get("train") or "train"
    deck = _deck(result)
    bridge = (deck.name if deck is not None else None) or meta.get("bridge") or "bridge"
    return str(train), str(bridge)


def _title(result: Result, what: str) -> str:
    train, bridge = _names(result)
    return f"{what}\n{train} at {result.speed * 3.6:.4g} km/h ({result.speed:.4g} m/s) on {bridge}"


def _record_node_x(result: Result) -> np.ndarray | None:
    """x [m] of every record node (NaN where unknown), None when the metadata places none."""
    deck = _deck(result)
    return None if deck is None else deck.record_node_x(result.record_nodes)


def _node_labels(result: Result) -> list[str]:
    xs = _record_node_x(result)
    labels = []
    for k, node in enumerate(result.record_nodes):
        x = xs[k] if xs is not None and math.isfinite(xs[k]) else None
        labels.append(f"node {node}" + (f" (x = {x:.4g} m)" if x is not None else ""))
    return labels


def _bridge_extent(result: Result) -> tuple[float, float] | None:
    deck = _deck(result)
    spans = (deck.spans if deck is not None else None) or ()
    if not spans:
        return None
    return float(min(s[0] for s in spans)), float(max(s[1] for s in spans))


def _shade_on_bridge(ax, result: Result, wheelset: int) -> None:
    """Shade the time the given wheelset spends on the bridge (when the spans are known)."""
    extent = _bridge_extent(result)
    if extent is None:
        return
    pos = result.wheelset_position[:, wheelset]
    on = np.flatnonzero((pos >= extent[0]) & (pos <= extent[1]))
    if on.size:
        ax.axvspan(result.time[on[0]], result.time[on[-1]], color="0.93", zorder=0,
                   label=f"wheelset {wheelset + 1} on the bridge", gid="on_bridge")


def _lines_with_gid(ax, gid: str) -> list:
    return [line for line in ax.get_lines() if line.get_gid() == gid]


def _no_data(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.4")
    ax.set_yticks([])
    ax.tick_params(axis="x", bottom=False, labelbottom=False)  # not set_xticks: the x axis may be shared


def _node_lines(fig, ax, result: Result, values: np.ndarray, scale: float, gid: str,
                columns: np.ndarray | None = None) -> None:
    """One line per column of ``values``, the record nodes ``columns`` (default: all, in order): a
    legend entry each when few, coloured by position when many."""
    columns = np.arange(values.shape[1]) if columns is None else np.asarray(columns, dtype=int)
    all_labels = _node_labels(result)
    labels = [all_labels[c] for c in columns]
    nodes = [result.record_nodes[c] for c in columns]
    n = values.shape[1]
    if n <= LEGEND_LINES:
        for k in range(n):
            ax.plot(result.time, scale * values[:, k], lw=1.0, label=labels[k], gid=f"{gid}:{nodes[k]}")
        return
    import matplotlib as mpl

    all_x = _record_node_x(result)
    xs = all_x[columns] if all_x is not None else None
    placed = xs is not None and xs.size == n and bool(np.all(np.isfinite(xs)))
    key = xs if placed else np.arange(n, dtype=float)
    norm = mpl.colors.Normalize(key.min(), key.max() if key.max() > key.min() else key.min() + 1)
    cmap = mpl.colormaps["viridis"]
    for k in range(n):
        ax.plot(result.time, scale * values[:, k], lw=0.7, color=cmap(norm(key[k])), label=labels[k],
                gid=f"{gid}:{nodes[k]}")
    bar = fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, pad=0.01)
    bar.set_label("node x [m]" if placed else "record node (order)")


def check_report(result: Result):
    """The :func:`trainbridge.indices.check_result` report of ``result`` with the code, limits and
    line speed its metadata stores (what ``trainbridge run --check`` prints): the figures draw the
    values and limits of its rows. None when the metadata's check settings are malformed (the
    figures then draw without limits; ``check`` names the bad key)."""
    from trainbridge.indices.checks import check_result

    try:
        return check_result(result)
    except InputError:
        return None


def _check_row(report, name: str):
    """The row ``name`` of ``report``, None when the report lacks it (not evaluated, not applicable,
    not in the code's set)."""
    if report is None:
        return None
    try:
        return report[name]
    except KeyError:
        return None


def _check_reason(report, name: str) -> str:
    """Why the report has no row ``name`` (for the figure's note)."""
    if report is None:
        return "the result's check settings are malformed"
    for table in (report.skipped, report.not_applicable):
        if name in table:
            return table[name]
    return f"not in the {report.code} set of checks"


def _not_applicable_to(result: Result, name: str) -> str | None:
    """Why the index ``name`` cannot be produced by ``result``'s models (moving forces, planar
    vehicles, no car body), None when it can: the index registry's definition, which the checks
    and envelopes use (docs/conventions.md: not applicable is not 0)."""
    from trainbridge.indices.registry import index

    try:
        return index(name).applicable(result)
    except (InputError, KeyError):
        return None


def _not_applicable_panel(ax, reason: str, gid: str) -> None:
    """A panel that says why its quantity does not apply instead of drawing zeros."""
    ax.text(0.5, 0.5, "\n".join(textwrap.wrap(f"not applicable: {reason}", 70)), transform=ax.transAxes,
            ha="center", va="center", color="0.4", gid=gid)
    ax.set_yticks([])


def _limit_lines(ax, limit: float, gid: str, label: str, unit: str) -> None:
    """±limit as red dashed lines (the checks compare a magnitude), named at the right end."""
    for sign in (1, -1):
        ax.axhline(sign * limit, color="tab:red", ls="--", lw=1.1, gid=f"{gid}:{sign:+d}",
                   label=f"{label} ±{limit:.4g} {unit}" if sign > 0 else "_nolegend_")
    ax.annotate(f"{label} ±{limit:.4g} {unit}", xy=(1.0, limit), xycoords=("axes fraction", "data"), ha="right",
                va="bottom", fontsize="x-small", color="tab:red", xytext=(-2, 1), textcoords="offset points")


def _mark_peak(ax, t: float, value: float, gid: str, text: str) -> None:
    """A red dot at the peak, its value in the panel's upper left corner (in red, as the dot)."""
    ax.plot(t, value, "o", color="tab:red", ms=5, zorder=5, gid=gid, label=text)
    note = ax.text(0.01, 0.97, text, transform=ax.transAxes, ha="left", va="top", fontsize="x-small",
                   color="tab:red", gid=f"{gid}:text", zorder=6,
                   bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})
    note.set_in_layout(False)  # inside the axes; a long text must not push the colour bar away


# ---------------------------------------------------------------------------------- result figures
def deck_histories(result: Result, report=None):
    """Deck vertical displacement [mm] and acceleration [m/s²]: at the record nodes (top row, one
    line per node; no such row without record nodes) and under the wheels (bottom row: the front
    and the last wheelset, and the range over all wheelsets).

    The acceleration at the nodes is the quantity the deck-acceleration check evaluates
    (:func:`trainbridge.indices.deck_acceleration`: at the track centre, low-pass filtered to the
    EN 1990 A2.4.4.2.1 cut-off), with the check's limit as ±lines and its peak marked with its
    value; ``report`` is the :func:`check_report` of ``result`` (computed when not given). When the
    check cannot evaluate it (no frequencies in the metadata), the unfiltered beam-axis record is
    drawn and the panel says so. The displacement panel has the quasi-static line (dashed) where
    the result has the static pass."""
    nodes = bool(result.record_nodes) and result.node_displacement is not None
    wheels = result.deck_motion is not None  # None: a results file written without the contact group
    if not (nodes or wheels):
        why = result.missing_history("deck") or "the result has no record nodes"
        raise InputError(f"deck_histories: no deck history to draw: {why}, and "
                         f"{result.missing_history('contact') or 'no deck motion under the wheels'}")
    fig, axes = _figure(int(nodes) + int(wheels), 2, height=6.6 if nodes and wheels else 3.8, sharex=True)
    uz = NODE_UZ
    if nodes:
        ax_u, ax_a = axes[0]
        _node_lines(fig, ax_u, result, result.node_displacement[:, :, uz], 1e3, "node_displacement")
        if result.static_node_displacement is not None:
            static = result.static_node_displacement[:, :, uz]
            worst = int(np.nanargmax(np.nanmax(-result.node_displacement[:, :, uz], axis=0)))
            ax_u.plot(result.time, 1e3 * static[:, worst], "k--", lw=1.0, gid="static_displacement",
                      label=f"quasi-static, {_node_labels(result)[worst]}")
        if len(result.record_nodes) <= LEGEND_LINES:  # the same nodes in both panels: one legend
            fig.legend(*ax_u.get_legend_handles_labels(), loc="outside right upper", fontsize="small",
                       title="record nodes")
        ax_u.set_ylabel("vertical displacement uz [mm]")
        title = "record nodes, beam axis"
        if len(result.record_nodes) > LEGEND_LINES and result.static_node_displacement is not None:
            # nodes by colour bar, no legend: the title says what the dashes are (a legend would hide data)
            title += f"\n(dashed: quasi-static, {_node_labels(result)[worst]})"
        ax_u.set_title(title, fontsize="medium")
        report = check_report(result) if report is None else report
        _checked_deflection(ax_u, result, report)
        if result.node_acceleration is not None:
            _checked_deck_acceleration(fig, ax_a, result, report)
        else:
            _no_data(ax_a, "no record-node accelerations")
    if wheels:
        _under_the_wheels(fig, *axes[-1], result)
    for ax in axes.ravel():
        ax.grid(True, lw=0.3)
    fig.suptitle(_title(result, "Deck response"))
    return fig


def _under_the_wheels(fig, ax_wu, ax_wa, result: Result) -> None:
    """The deck displacement and acceleration under the wheels: the range over all wheelsets,
    the front and the last wheelset."""
    n_ws = result.n_wheelsets
    for ax, channel, scale, unit, what in ((ax_wu, "z", 1e3, "mm", "displacement"),
                                           (ax_wa, "z_ddot", 1.0, "m/s²", "acceleration")):
        values = scale * result.deck(channel)
        ax.fill_between(result.time, values.min(axis=1), values.max(axis=1), color="0.85",
                        label=f"all {n_ws} wheelsets (range)", gid=f"wheel_{channel}_range")
        ax.plot(result.time, values[:, 0], lw=1.0, label="wheelset 1 (front)", gid=f"wheel_{channel}:first")
        if n_ws > 1:
            ax.plot(result.time, values[:, -1], lw=1.0, label=f"wheelset {n_ws} (last)", gid=f"wheel_{channel}:last")
        ax.set_ylabel(f"deck {what} under wheels [{unit}]")
        ax.set_xlabel("time [s]")
    fig.legend(*ax_wu.get_legend_handles_labels(), loc="outside right lower", fontsize="small",
               title="under the wheels")
    ax_wu.set_title("under the wheels (track centre)", fontsize="medium")
    ax_wa.set_title("under the wheels (track centre, unfiltered)", fontsize="medium")


def _checked_deflection(ax, result: Result, report) -> None:
    """The deflection check's point on the displacement panel (uz = −deflection), its span and
    limit; the limit line where it is in the panel's range, else said to be off scale."""
    from trainbridge.indices import deck as deck_indices

    row = _check_row(report, "deck_displacement")
    if row is None:
        return
    try:
        entries = deck_indices.span_deflections(result)
    except InputError:
        return
    match = [e for e in entries if e["deflection"] == row.value]  # the same function: the same number
    if not match:
        return
    entry = match[0]
    span = f", span {entry['span'] + 1}" if entry["span"] >= 0 else ""
    limit = row.limit
    shown = math.isfinite(limit) and limit <= 4 * row.value  # L/600 under a real train is usually far below
    text = f"checked: deflection {1e3 * row.value:.3g} mm{span}"
    if math.isfinite(limit):
        text += f"\nlimit {1e3 * limit:.3g} mm" + ("" if shown else " (off scale)")
    _mark_peak(ax, entry["time"], -1e3 * row.value, "deflection_peak", text)
    if shown:
        ax.axhline(-1e3 * limit, color="tab:red", ls="--", lw=1.1, gid="deflection_limit",
                   label=f"deflection limit {1e3 * limit:.4g} mm")


def _cutoff_text(cutoffs: np.ndarray) -> str:
    lo, hi = float(np.min(cutoffs)), float(np.max(cutoffs))
    return f"{lo:.3g} Hz" if math.isclose(lo, hi, rel_tol=1e-9) else f"{lo:.3g}–{hi:.3g} Hz (per span)"


def _checked_deck_acceleration(fig, ax, result: Result, report) -> None:
    """The deck-acceleration panel: the check's quantity at the deck nodes, its limit and peak;
    the unfiltered record when the check cannot evaluate it."""
    from trainbridge.indices import deck as deck_indices

    try:
        checked = deck_indices.deck_acceleration(result)
        cutoffs = deck_indices.deck_acceleration_cutoffs(result)
        columns = deck_indices.deck_node_columns(result)
    except InputError as err:
        _node_lines(fig, ax, result, result.node_acceleration[:, :, NODE_UZ], 1.0, "node_acceleration")
        ax.set_ylabel("vertical acceleration [m/s²]")
        ax.set_title("record nodes, beam axis, unfiltered: NOT the checked quantity", fontsize="medium")
        ax.annotate("\n".join(textwrap.wrap(f"deck-acceleration check not evaluated: {err}", 60)), xy=(0.01, 0.02),
                    xycoords="axes fraction", fontsize="x-small", color="0.3", gid="deck_acceleration_not_checked")
        return
    if checked.shape[1] == 0:
        _no_data(ax, "no deck node among the record nodes")
        return
    _node_lines(fig, ax, result, checked, 1.0, "deck_acceleration", columns=columns)
    magnitude = np.abs(checked)
    k, j = np.unravel_index(int(np.nanargmax(magnitude)), magnitude.shape)
    node = result.record_nodes[columns[j]]
    _mark_peak(ax, float(result.time[k]), float(checked[k, j]), "deck_acceleration_peak",
               f"peak |a| = {magnitude[k, j]:.3g} m/s² (node {node}, t = {result.time[k]:.3g} s)")
    row = _check_row(report, "deck_acceleration")
    if row is not None:
        _limit_lines(ax, row.limit, "deck_acceleration_limit", "limit", "m/s²")
        ax.set_ylim(-1.12 * max(row.limit, magnitude[k, j]), 1.12 * max(row.limit, magnitude[k, j]))
    else:
        ax.annotate(f"no limit: {_check_reason(report, 'deck_acceleration')}", xy=(0.01, 0.02),
                    xycoords="axes fraction", fontsize="x-small", color="0.3")
    if len(columns) <= LEGEND_LINES and list(columns) != list(range(len(result.record_nodes))):
        # the deck nodes are not the record nodes of the figure's legend: their own entries here
        ax.legend(handles=[line for line in ax.get_lines() if (line.get_gid() or "").startswith("deck_acceleration:")],
                  fontsize="x-small", loc="lower right")
    ax.set_ylabel("vertical acceleration [m/s²]")
    ax.set_title(f"deck nodes, track centre, low-pass {_cutoff_text(cutoffs)}\n(as checked: EN 1990 A2.4.4.2.1)",
                 fontsize="medium")


def _safety_settings(result) -> tuple[dict, dict, str, float]:
    """How the running-safety checks of ``result`` evaluate the wheel forces (its check settings,
    :func:`trainbridge.indices.checks.run_settings`): the keyword options of the safety indices
    for the wheel loads and for ΣY (EN 14363 processing: 20 Hz low-pass, 2 m sliding mean of ΣY),
    a text, and the Prud'homme factor α."""
    from trainbridge.indices import safety
    from trainbridge.indices.checks import run_settings

    try:
        settings = run_settings(result)
    except InputError:
        settings = {"processing": "raw", "limits": {}}
    alpha = settings["limits"].get("prudhomme_alpha")
    alpha = 1.0 if alpha is None else float(alpha)
    if settings["processing"] != "EN14363":
        return {}, {}, "unfiltered", alpha
    loads = {"lowpass": safety.EN14363_CUTOFF}
    text = f"EN 14363 processing ({safety.EN14363_CUTOFF:g} Hz, {safety.EN14363_SLIDING_LENGTH:g} m mean of ΣY)"
    return loads, {**loads, "sliding_mean_length": safety.EN14363_SLIDING_LENGTH}, text, alpha


def wheel_forces(result: Result, report=None):
    """Vertical wheel loads P [kN] (top) and lateral wheelset forces H_left + H_right [kN]
    (bottom), every wheel thin and grey, with what the running-safety checks evaluate: the wheel
    that governs the wheel-unloading check (largest ΔP/P̄ while its wheelset is on the bridge,
    :func:`trainbridge.indices.wheel_unloading`) highlighted with its static load and the load at
    the check's limit, P̄ (1 − limit), its checked point marked; the wheelset that governs the
    Prud'homme check (largest |ΣY| / limit on the bridge) highlighted with the check's limit
    ±α (10 kN + P0/3) and its checked point marked. The on-bridge window of each highlighted
    wheelset is shaded. ``report``: the :func:`check_report` of ``result`` (computed when not given).

    A train of moving forces has no wheel–rail forces to show (its loads are the static ones,
    constant): InputError."""
    from trainbridge.indices import safety
    from trainbridge.indices.checks import is_moving_force_run

    if is_moving_force_run(result):
        raise InputError("wheel_forces: the train runs as moving forces; its wheel loads are the static loads at "
                         "every instant, so there is no wheel-rail force history to plot")
    result.require_history("wheel_forces", "wheel_forces")
    report = check_report(result) if report is None else report
    load_options, lateral_options, processing, alpha = _safety_settings(result)
    fig, axes = _figure(2, 1, height=6.8, sharex=True)
    ax_p, ax_h = axes[:, 0]
    t = result.time
    loads = result.forces[:, :, :2]
    static = result.static_forces[:, :2]
    for w in range(result.n_wheelsets):
        for side in (0, 1):
            ax_p.plot(t, 1e-3 * loads[:, w, side], color="0.75", lw=0.5, zorder=1,
                      label="all wheels" if w == 0 and side == 0 else "_nolegend_", gid=f"P:{w}:{side}")
    unloading = safety.wheel_unloading(result, **load_options)
    if np.isfinite(unloading).any():
        k, worst, side_u = np.unravel_index(int(np.nanargmax(unloading)), unloading.shape)
    else:  # no wheelset on the bridge: the smallest load of the run
        ratio = np.where(static > 0, loads / np.where(static > 0, static, 1.0), np.inf)
        k, worst, side_u = None, int(np.unravel_index(np.argmin(np.min(ratio, axis=0)), static.shape)[0]), 0
    worst = int(worst)
    car = f"vehicle {int(result.wheelset_vehicle[worst]) + 1}"
    for side, name in ((0, "left"), (1, "right")):
        ax_p.plot(t, 1e-3 * loads[:, worst, side], lw=1.1, zorder=3, gid=f"P_highlight:{name}",
                  label=f"wheelset {worst + 1} ({car}), {name} wheel")
    if math.isclose(static[worst, 0], static[worst, 1], rel_tol=1e-9):
        ax_p.axhline(1e-3 * static[worst, 0], color="k", ls="--", lw=1.0, zorder=4, gid="static:both",
                     label=f"static P0 = {1e-3 * static[worst, 0]:.4g} kN")
    else:
        for side, style in ((0, "--"), (1, ":")):
            ax_p.axhline(1e-3 * static[worst, side], color="k", ls=style, lw=1.0, zorder=4, gid=f"static:{side}",
                         label=f"static P0 {'left' if side == 0 else 'right'} = {1e-3 * static[worst, side]:.4g} kN")
    mean_static = 0.5 * float(static[worst].sum())
    row = _check_row(report, "wheel_unloading")
    if row is not None:  # the check's limit as the load it allows: P = P̄ (1 − limit)
        allowed = 1e-3 * mean_static * (1 - row.limit)
        ax_p.axhline(allowed, color="tab:red", ls="--", lw=1.1, gid="unloading_limit",
                     label=f"wheel-unloading limit ΔP/P̄ = {row.limit:.3g}: {allowed:.4g} kN")
    if k is not None:
        value = float(unloading[k, worst, side_u])
        _mark_peak(ax_p, float(t[k]), 1e-3 * mean_static * (1 - value), "unloading_peak",
                   f"checked: ΔP/P̄ = {value:.3g} at t = {t[k]:.3g} s ({processing})")
    _shade_on_bridge(ax_p, result, worst)
    ax_p.set_ylabel("vertical wheel load P [kN]")
    ax_p.set_title("vertical wheel–rail forces (+ pressing on the rail)", fontsize="medium")
    ax_p.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))

    reason = _not_applicable_to(result, "wheelset_lateral_force")
    if reason is not None:  # planar models: no lateral force at all, which is not a force of 0
        _not_applicable_panel(ax_h, reason, "not_applicable:lateral")
        ax_h.set_title("lateral forces", fontsize="medium")
        ax_h.set_xlabel("time [s]")
        ax_p.grid(True, lw=0.3)
        fig.suptitle(_title(result, "Wheel–rail forces"))
        return fig
    lateral = result.forces[:, :, 2] + result.forces[:, :, 3]
    for w in range(result.n_wheelsets):
        ax_h.plot(t, 1e-3 * lateral[:, w], color="0.75", lw=0.5, zorder=1,
                  label="all wheelsets" if w == 0 else "_nolegend_", gid=f"H:{w}")
    limits = safety.wheelset_lateral_limit(result, alpha)
    checked = safety.wheelset_lateral_force(result, **lateral_options)
    utilisation = np.abs(checked) / limits[None, :]
    k = None
    if np.isfinite(utilisation).any():
        k, worst_h = np.unravel_index(int(np.nanargmax(utilisation)), utilisation.shape)
        worst_h = int(worst_h)
    else:
        worst_h = int(np.argmax(np.max(np.abs(lateral), axis=0)))
    ax_h.plot(t, 1e-3 * lateral[:, worst_h], lw=1.1, zorder=3, gid="H_highlight",
              label=f"wheelset {worst_h + 1} (vehicle {int(result.wheelset_vehicle[worst_h]) + 1})")
    if lateral_options:  # the check evaluates the processed force: draw it too
        ax_h.plot(t, 1e-3 * checked[:, worst_h], lw=1.1, zorder=3, gid="H_checked", label=f"as checked ({processing})")
    limit = float(limits[worst_h])
    for sign in (1, -1):
        ax_h.axhline(sign * 1e-3 * limit, color="tab:red", ls="--", lw=1.0, gid=f"prudhomme:{sign:+d}",
                     label=f"Prud'homme ±{1e-3 * limit:.4g} kN (α = {alpha:.3g})" if sign > 0 else "_nolegend_")
    if k is not None:
        force = 1e-3 * float(checked[k, worst_h])
        _mark_peak(ax_h, float(t[k]), force, "lateral_peak",
                   f"checked: |ΣY| = {abs(force):.4g} kN at t = {t[k]:.3g} s ({processing})")
    _shade_on_bridge(ax_h, result, worst_h)
    ax_h.axhline(0.0, color="k", lw=0.6, gid="static_lateral", label="static (0)")
    # the limit is usually far above the forces: keep the forces readable, and say where it is
    peak = 1e-3 * float(np.max(np.abs(lateral)))
    if peak == 0.0:
        ax_h.annotate("no lateral forces in this run", xy=(0.5, 0.55), xycoords="axes fraction", ha="center",
                      color="0.4")
    elif 1e-3 * limit > 4 * peak:
        ax_h.set_ylim(-1.6 * peak, 1.6 * peak)
        ax_h.annotate(f"Prud'homme limit ±{1e-3 * limit:.4g} kN off scale", xy=(0.01, 0.04),
                      xycoords="axes fraction", fontsize="small", color="tab:red")
    ax_h.set_ylabel("wheelset lateral force ΣH [kN]")
    ax_h.set_xlabel("time [s]")
    ax_h.set_title("lateral forces (+ to the left)", fontsize="medium")
    ax_h.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))
    for ax in (ax_p, ax_h):
        ax.grid(True, lw=0.3)
    fig.suptitle(_title(result, "Wheel–rail forces"))
    return fig


#: the check of each car-body direction (its row name in the check report)
CAR_BODY_CHECKS = {"vertical": "car_body_acceleration_vertical", "lateral": "car_body_acceleration_lateral"}


def _car_body_processing() -> str:
    """How the car-body acceleration check processes the floor record: the default low-pass of
    :func:`trainbridge.indices.car_body_acceleration`, which the check calls with its defaults
    (read from the function, so this text follows the index's definition)."""
    import inspect

    from trainbridge.indices import comfort

    lowpass = inspect.signature(comfort.car_body_acceleration).parameters["lowpass"].default
    return "unweighted, unfiltered" if lowpass is None else f"unweighted, low-pass {lowpass:g} Hz"


def _governing_floor_point(checked: list) -> tuple[float, int, int, int] | None:
    """(|a| peak, vehicle, floor point, sample) of the largest magnitude over the vehicles' checked
    accelerations (n_samples, k) (NaN outside their windows): the first vehicle in train order on a
    tie, as the check takes it. None when nothing is finite."""
    best = None
    for v, values in enumerate(checked):
        if values is None or not np.isfinite(values).any():
            continue
        magnitude = np.abs(values)
        n, p = np.unravel_index(int(np.nanargmax(magnitude)), magnitude.shape)
        if best is None or magnitude[n, p] > best[0]:
            best = (float(magnitude[n, p]), v, int(p), int(n))
    return best


def car_body_accelerations(result: Result, report=None):
    """Car-body floor accelerations [m/s²], vertical (top) and lateral (bottom), as the car-body
    acceleration checks evaluate them (:func:`trainbridge.indices.car_body_acceleration`: each
    vehicle while any of its wheelsets is on the bridge).

    Every floor point's whole record is drawn thin and grey; the floor point that governs the
    check (largest magnitude inside its vehicle's window, over all vehicles) is highlighted inside
    that window, which is shaded, with its peak marked with its value and the check's limit as
    ±lines (from ``report``, the :func:`check_report` of ``result``, computed when not given; a
    direction the code sets no limit for says so)."""
    from trainbridge.indices import comfort
    from trainbridge.indices._common import vehicle_window

    fig, axes = _figure(2, 1, height=6.6, sharex=True)
    title = f"Car-body floor accelerations ({_car_body_processing()}, as checked)"
    rows = [(k, vh) for k, vh in enumerate(result.vehicles) if vh.floor_accelerations is not None
            and vh.floor_accelerations.shape[1] > 0]
    if not rows:
        for ax in axes[:, 0]:
            _no_data(ax, "no car-body floor points recorded")
        fig.suptitle(_title(result, title))
        return fig
    report = check_report(result) if report is None else report

    def label(k, p):
        vh = result.vehicles[k]
        x, y = vh.floor_points[p] if vh.floor_points is not None else (math.nan, math.nan)
        return f"vehicle {k + 1} ({vh.name}), floor point {p + 1} (x = {x:.3g} m, y = {y:.3g} m)"

    n_points = sum(vh.floor_accelerations.shape[1] for _, vh in rows)
    t = result.time
    for ax, direction in zip(axes[:, 0], ("vertical", "lateral")):
        d = FLOOR_DIRECTIONS.index(direction)
        reason = _not_applicable_to(result, CAR_BODY_CHECKS[direction])
        if reason is not None:  # e.g. planar models: their lateral record is 0, which is not a value
            _not_applicable_panel(ax, reason, f"not_applicable:{direction}")
            ax.set_title(f"car-body floor, {direction}", fontsize="medium")
            continue
        for k, vh in rows:
            for p in range(vh.floor_accelerations.shape[1]):
                ax.plot(t, vh.floor_accelerations[:, p, d], color="0.8", lw=0.5, zorder=1,
                        gid=f"floor:{direction}:{k}:{p}",
                        label=f"all {n_points} floor points, {len(rows)} vehicles, whole run"
                        if (k, p) == (rows[0][0], 0) else "_nolegend_")
        checked = comfort.car_body_acceleration(result, direction)
        governing = _governing_floor_point(checked)
        if governing is not None:
            peak, v, p, n = governing
            mask, window = vehicle_window(result, v)
            on = np.flatnonzero(mask)
            ax.axvspan(t[on[0]], t[on[-1]], color="tab:blue", alpha=0.08, zorder=0, gid=f"window:{direction}",
                       label=f"window of vehicle {v + 1}: {window}")
            ax.plot(t, checked[v][:, p], lw=1.1, zorder=3, color="tab:blue", gid=f"floor_checked:{direction}",
                    label=label(v, p) + ", governing")
            _mark_peak(ax, float(t[n]), float(checked[v][n, p]), f"floor_peak:{direction}",
                       f"peak |a| = {peak:.3g} m/s² at t = {t[n]:.3g} s")
            row = _check_row(report, CAR_BODY_CHECKS[direction])
            if row is not None:
                _limit_lines(ax, row.limit, f"limit:{direction}", "limit", "m/s²")
            else:
                ax.annotate("\n".join(textwrap.wrap(
                    f"no limit: {_check_reason(report, CAR_BODY_CHECKS[direction])}", 90)), xy=(0.01, 0.03),
                    xycoords="axes fraction", fontsize="x-small", color="0.3", gid=f"no_limit:{direction}")
        else:
            ax.annotate("no floor point inside its vehicle's window", xy=(0.5, 0.5), xycoords="axes fraction",
                        ha="center", color="0.4")
        ax.set_ylabel(f"{direction} acceleration [m/s²]")
        ax.set_title(f"car-body floor, {direction}", fontsize="medium")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(_title(result, title))
    return fig


def _has_residuals(result: Result) -> bool:
    """True when the iteration record has a positive residual to draw (not so for moving forces,
    which are exact after one pass)."""
    it = result.iteration
    return it is not None and any(float(v) > 0 for v in list(it.force_residual) + list(it.deck_residual))


def iteration_residuals(result: Result):
    """The ISI residuals per pass (relative change of the dynamic wheel forces and of the deck
    motion under the wheels), log scale, with the tolerance."""
    from matplotlib.ticker import MaxNLocator

    fig, axes = _figure(1, 1, width=7.5, height=4.6)
    ax = axes[0, 0]
    it = result.iteration
    if it is None or not _has_residuals(result):
        # nothing to draw on a log scale (e.g. moving forces: exact after one pass, residual 0)
        why = "no iteration record" if it is None else (it.message or "no positive residual in the record")
        _no_data(ax, "\n".join(textwrap.wrap(why, 60)))
        fig.suptitle(_title(result, "ISI residuals"))
        return fig
    passes = np.arange(1, len(it.force_residual) + 1)

    def positive(values):  # a residual of exactly 0 (an exact pass) has no place on a log axis
        values = np.asarray(values, dtype=float)
        return np.where(values > 0, values, np.nan)

    ax.semilogy(passes, positive(it.force_residual), "o-", label="wheel forces", gid="force_residual")
    ax.semilogy(passes, positive(it.deck_residual), "s--", label="deck motion under the wheels", gid="deck_residual")
    if it.tolerance > 0:
        ax.axhline(it.tolerance, color="tab:red", ls=":", lw=1.2, label=f"tolerance {it.tolerance:g}", gid="tolerance")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("ISI pass")
    ax.set_ylabel("relative change per pass [–]")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize="small")
    state = "converged" if it.converged else "NOT converged"
    fig.suptitle(_title(result, f"ISI residuals: {state} in {it.passes} passes ({it.scheme})"))
    return fig


# ---------------------------------------------------------------------------------- sweep envelope
#: suffixes of the companions of an index in a sweep dataset (docs/sweeps.md), not panels of their own
COMPANION_SUFFIXES = ("_x", "_time", "_limit", "_mean", "_std", "_characteristic", "_envelope", "_governing_train")
NOT_APPLICABLE = "not applicable"


def _is_companion(ds, name: str) -> bool:
    return any(name.endswith(s) and name[: -len(s)] in ds.data_vars for s in COMPANION_SUFFIXES)


def _is_index(ds, name: str) -> bool:
    """An index of the sweep (a panel): numbers with a ``unit`` attribute (docs/sweeps.md), not the
    companion of another index; a case's bookkeeping (status, passes, method) has no unit."""
    var = ds[name]
    return var.dtype.kind in "fiub" and "unit" in var.attrs and not _is_companion(ds, name)


def _envelope_variables(ds, variables):
    if variables is None:
        return [name for name, var in ds.data_vars.items() if var.dims == ("speed",) and _is_index(ds, name)]
    missing = [v for v in variables if v not in ds.data_vars]
    if missing:
        raise InputError(f"sweep envelope: no variable {missing[0]!r}; it has {sorted(ds.data_vars)}")
    return list(variables)


def _finite(value) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _not_applicable(envelope, name: str) -> str | None:
    """Why the index ``name`` is not applicable to the sweep's runs (None when it is): the
    variable's ``status`` attribute "not applicable" (with its ``reason``), or an index of the
    vehicles in a sweep of moving forces (attribute ``moving_forces``), whose values are NaN."""
    var = envelope[name]
    status = str(var.attrs.get("status", "")).strip().lower()
    values = np.asarray(var.values, dtype=float)
    if status == NOT_APPLICABLE:
        return str(var.attrs.get("reason") or var.attrs.get("not_applicable") or NOT_APPLICABLE)
    if int(_finite(envelope.attrs.get("moving_forces")) or 0) and not np.isfinite(values).any():
        from trainbridge.indices.sweep import VEHICLE_PEAKS

        if name in VEHICLE_PEAKS:
            return "the trains run as moving forces (no vehicle model)"
    return None


def _envelope_over_trains(ds):
    """A dataset with a ``train`` dimension (per-train peaks, e.g. ``sweep.nc``: indices on
    (train, speed[, sample])) as an envelope on ``speed``: the maximum over trains (and samples)
    per index, with ``<index>_governing_train`` the train of that maximum ("" where none is
    finite). A dataset without ``train`` is returned as it is."""
    import xarray as xr

    if "train" not in ds.dims:
        return ds
    trains = [str(t) for t in np.atleast_1d(ds["train"].values)] if "train" in ds.coords else \
        [f"train {k + 1}" for k in range(ds.sizes["train"])]
    out = {}
    for name, var in ds.data_vars.items():
        if "speed" not in var.dims or not _is_index(ds, name):
            continue
        other = [d for d in var.dims if d not in ("train", "speed")]
        values = var.max(dim=other, skipna=True) if other else var  # samples: their largest
        values = np.asarray(values.transpose("train", "speed").values, dtype=float)
        finite = np.isfinite(values).any(axis=0)
        peak = np.full(values.shape[1], np.nan)
        governing = np.full(values.shape[1], "", dtype=object)
        if finite.any():
            best = np.nanargmax(np.where(np.isfinite(values[:, finite]), values[:, finite], -np.inf), axis=0)
            peak[finite] = values[best, np.flatnonzero(finite)]
            governing[finite] = [trains[b] for b in best]
        out[name] = xr.DataArray(peak, dims=("speed",), attrs=dict(var.attrs))
        out[f"{name}_governing_train"] = xr.DataArray(governing.astype(str), dims=("speed",))
    coords = {"speed": ds["speed"].values}
    if "speed_kmh" in ds.coords:
        coords["speed_kmh"] = ("speed", np.asarray(ds["speed_kmh"].values))
    attrs = {k: v for k, v in ds.attrs.items() if k != "train"}  # a per-train attribute has no meaning here
    attrs.setdefault("trains", trains)
    return xr.Dataset(out, coords=coords, attrs=attrs)


def _governing_trains(envelope, name: str, n: int) -> list[str] | None:
    """The train that governs ``name`` at each speed: the variable ``<name>_governing_train``, or
    the attribute ``governing_train`` of a combined envelope; None when neither is there or the
    sweep has one train (attribute ``trains``, else the distinct names)."""
    if f"{name}_governing_train" in envelope.data_vars:
        values = [str(v) for v in np.atleast_1d(envelope[f"{name}_governing_train"].values)]
    else:
        values = [str(v) for v in np.atleast_1d(envelope[name].attrs.get("governing_train", []))]
    if len(values) != n or not any(values):
        return None
    trains = np.atleast_1d(envelope.attrs.get("trains", []))
    several = len(trains) > 1 if len(trains) else len({v for v in values if v}) > 1
    return values if several else None  # a sweep of one train: nothing to tell apart


def _train_colours(envelope, names: list[str]) -> dict[str, object]:
    """One colour per train, the same in every panel (in the order of the attribute ``trains``)."""
    import matplotlib as mpl

    order = [str(t) for t in np.atleast_1d(envelope.attrs.get("trains", []))]
    seen = list(dict.fromkeys(order + sorted({t for t in names if t and t not in order})))
    cmap = mpl.colormaps["tab10" if len(seen) <= 10 else "tab20"]
    return {t: cmap(k % cmap.N) for k, t in enumerate(seen)}


def _over_samples(envelope, name: str) -> bool:
    """True when the envelope's statistics of ``name`` are over more than one sample (attribute
    ``samples``, else a positive std somewhere): with one sample they repeat the peak."""
    samples = _finite(envelope.attrs.get("samples"))
    if samples is not None:
        return samples > 1
    if f"{name}_std" not in envelope.data_vars:
        return f"{name}_mean" in envelope.data_vars or f"{name}_characteristic" in envelope.data_vars
    std = np.asarray(envelope[f"{name}_std"].values, dtype=float)
    return bool(np.any(std[np.isfinite(std)] > 0))


def _statistics(ax, envelope, name: str, kmh: np.ndarray, order: np.ndarray, scale: float = 1.0) -> None:
    """The statistics over the samples, where the envelope has them over more than one: mean ±
    1 std as a band, the mean and the characteristic value (attribute ``rule``) as lines."""
    if not _over_samples(envelope, name):
        return
    have = {s: f"{name}_{s}" in envelope.data_vars for s in ("mean", "std", "characteristic")}
    x = kmh[order]
    if have["mean"]:
        mean = scale * np.asarray(envelope[f"{name}_mean"].values, dtype=float)[order]
        if have["std"]:
            std = scale * np.asarray(envelope[f"{name}_std"].values, dtype=float)[order]
            ax.fill_between(x, mean - std, mean + std, color="tab:blue", alpha=0.15, lw=0, gid=f"band:{name}",
                            label="mean ± 1 std over samples")
        ax.plot(x, mean, "-", color="tab:blue", lw=0.9, alpha=0.8, gid=f"mean:{name}", label="mean over samples")
    if have["characteristic"]:
        var = envelope[f"{name}_characteristic"]
        rule = var.attrs.get("rule")
        ax.plot(x, scale * np.asarray(var.values, dtype=float)[order], "--", color="tab:orange", lw=1.1,
                gid=f"characteristic:{name}", label=f"characteristic ({rule})" if rule else "characteristic")


def sweep_envelope(envelope, variables: Sequence[str] | None = None):
    """Peak value against speed [km/h], one panel per index of the envelope Dataset (dimension
    ``speed`` in m/s, coordinate ``speed_kmh``): each variable's ``limit`` attribute as a red
    line (points above it red), the resonance speeds of the attribute ``resonance_speeds`` [m/s]
    (orders ``resonance_orders``) as dash-dotted vertical lines, and, with the attribute
    ``line_speed`` [m/s], the line speed and its ±``speed_margin`` (default 20 %) band.

    Over several trains (``<index>_governing_train`` per speed, the attribute ``governing_train``,
    or a dataset with a ``train`` dimension, whose maximum over trains is drawn) each point has the
    colour of the train that governs there. Over samples, ``<index>_mean`` ± ``<index>_std`` is a
    band and ``<index>_characteristic`` a line. An index that does not apply to the runs (NaN,
    ``status`` "not applicable", or a vehicle index of moving forces) is left out and named under
    the panels; asked for in ``variables``, its panel says "not applicable" and draws nothing. The
    companions of an index (``_x``, ``_time``, ``_mean``, ...) are not panels of their own."""
    if "speed" not in envelope.dims:
        raise InputError(f"sweep envelope: expected a dimension 'speed', got {tuple(envelope.dims)}")
    envelope = _envelope_over_trains(envelope)
    asked = variables is not None
    names = _envelope_variables(envelope, variables)
    inapplicable = {name: why for name in names if (why := _not_applicable(envelope, name)) is not None}
    if not asked:
        names = [name for name in names if name not in inapplicable]
    speed = np.asarray(envelope["speed"].values, dtype=float)
    kmh = np.asarray(envelope["speed_kmh"].values, dtype=float) if "speed_kmh" in envelope.variables else 3.6 * speed
    order = np.argsort(kmh)
    cols = 1 if len(names) <= 1 else 2 if len(names) <= 4 else 3
    rows = max(1, math.ceil(len(names) / cols))
    fig, axes = _figure(rows, cols, width=4.6 * cols + 0.6, height=2.9 * rows + 1.0, sharex=True)
    speeds_i = list(np.atleast_1d(envelope.attrs.get("resonance_speeds", [])))
    orders = list(np.atleast_1d(envelope.attrs.get("resonance_orders", range(1, len(speeds_i) + 1))))
    if len(orders) != len(speeds_i):  # orders unknown: their place in the list
        orders = list(range(1, len(speeds_i) + 1))
    resonances = [(float(v) * 3.6, int(i)) for v, i in zip(speeds_i, orders) if _finite(v) is not None]
    line_speed = _finite(envelope.attrs.get("line_speed"))
    margin = _finite(envelope.attrs.get("speed_margin")) or 0.2
    lo, hi = kmh.min(initial=math.inf), kmh.max(initial=-math.inf)
    governing = {name: _governing_trains(envelope, name, kmh.size) for name in names}
    colours = _train_colours(envelope, [t for g in governing.values() if g for t in g])
    for ax, name in zip(axes.ravel(), names):
        var = envelope[name]
        unit, scale = _reading_unit(name, str(var.attrs.get("unit") or var.attrs.get("units") or "–"))
        values = scale * np.asarray(var.values, dtype=float)[order]
        unit = _display_unit(unit)
        if name in inapplicable:
            ax.text(0.5, 0.5, "\n".join(textwrap.wrap(f"{NOT_APPLICABLE}: {inapplicable[name]}", 40)),
                    transform=ax.transAxes, ha="center", va="center", color="0.4", gid=f"not_applicable:{name}")
        else:
            _envelope_panel(ax, envelope, name, kmh, order, values, governing[name], colours, scale)
        shown = [(k, v, i) for k, (v, i) in enumerate(resonances) if lo <= v <= hi]
        for k, v, i in shown:
            ax.axvline(v, color="tab:purple", ls="-.", lw=1.0, gid=f"resonance:{k}",
                       label="resonance speeds f0·d/i" if k == shown[0][0] else "_nolegend_")
            ax.annotate(f"i={i}", xy=(v, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -10),
                        textcoords="offset points", fontsize="x-small", color="tab:purple")
        if line_speed is not None:
            v = 3.6 * line_speed
            ax.axvspan(v * (1 - margin), v * (1 + margin), color="tab:green", alpha=0.12, gid="margin",
                       label=f"line speed ±{100 * margin:.0f} %")
            ax.axvline(v, color="tab:green", lw=1.0, gid="line_speed", label=f"line speed {v:.4g} km/h")
        standard = var.attrs.get("standard")
        # the standard, wrapped under the name: long references stay inside the panel's width
        wrapped = textwrap.wrap(f"({standard})", 52) if standard else []
        ax.set_title("\n".join([name.replace("_", " ")] + wrapped), fontsize="small")
        ax.set_ylabel(f"{name.replace('_', ' ')} [{unit}]", fontsize="small")
        ax.grid(True, lw=0.3)
    for ax in axes.ravel()[len(names):]:
        ax.set_visible(False)
    for ax in axes[-1, :]:
        ax.set_xlabel("speed [km/h]")
    handles: dict[str, object] = {}
    for ax in axes.ravel()[:len(names)]:  # one legend for all panels: every kind of line once
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label.split(" ")[0] if label.startswith("limit") else label, (handle, label))
    left_out = {name: why for name, why in inapplicable.items() if name not in names}
    note = None
    if left_out:  # said under the panels, in the legend's title (the layout makes room for it)
        by_reason: dict[str, list[str]] = {}
        for name, why in left_out.items():
            by_reason.setdefault(why, []).append(name.replace("_", " "))
        note = "\n".join(line for why, n in by_reason.items()
                         for line in textwrap.wrap(f"{NOT_APPLICABLE}, not drawn: {', '.join(n)} ({why})",
                                                   40 + 45 * cols))
    if handles:
        entries = [(h, "limit (per panel)" if key == "limit" else "\n".join(textwrap.wrap(label, 48)))
                   for key, (h, label) in handles.items()]
        legend = fig.legend(*zip(*entries), loc="outside lower center", ncol=min(len(entries), 2 * cols),
                            fontsize="small", title=note, title_fontsize="x-small")
        legend.set_gid("legend")
    elif note:
        fig.supxlabel(note, fontsize="x-small", color="0.3")
    if lo < hi:
        axes.ravel()[0].set_xlim(lo - 0.02 * (hi - lo), hi + 0.02 * (hi - lo))
    fig.suptitle(_envelope_title(envelope, lo, hi))
    return fig


def _envelope_panel(ax, envelope, name, kmh, order, values, governing, colours, scale=1.0) -> None:
    """One index's peaks against speed (``values``, already times ``scale``, the factor from SI to
    the unit shown): the line, the points coloured by governing train, the statistics over
    samples, the limit and the points above it."""
    x = kmh[order]
    if governing is None:
        ax.plot(x, values, "o-", ms=3, lw=1.0, label="peak", gid=f"peak:{name}")
    else:
        ax.plot(x, values, "-", color="0.45", lw=0.9, label="peak (envelope over trains)", gid=f"peak:{name}")
        by_train = np.asarray(governing, dtype=object)[order]
        for train in colours:
            at = (by_train == train) & np.isfinite(values)
            if at.any():
                ax.plot(x[at], values[at], "o", ms=4, color=colours[train], gid=f"governing:{name}:{train}",
                        label=f"governing: {train}")
    _statistics(ax, envelope, name, kmh, order, scale)
    if not np.isfinite(values).any():
        ax.text(0.5, 0.5, "not evaluated in these runs", transform=ax.transAxes, ha="center", va="center",
                color="0.4", gid=f"no_data:{name}", bbox={"facecolor": "white", "edgecolor": "none"})
    limit = _finite(envelope[name].attrs.get("limit"))
    limit = None if limit is None else scale * limit
    per_speed = None
    if f"{name}_limit" in envelope.data_vars:  # the limit where each case's value occurs
        per_speed = scale * np.asarray(envelope[f"{name}_limit"].values, dtype=float)[order]
        finite = per_speed[np.isfinite(per_speed)]
        if finite.size == 0 or np.ptp(finite) <= 1e-12 * np.max(np.abs(finite)):
            limit, per_speed = (float(finite[0]) if finite.size else limit), None  # one value: a plain line
    if per_speed is not None:
        ax.plot(x, per_speed, "--", drawstyle="steps-mid", color="tab:red", lw=1.2, gid=f"limit:{name}",
                label="limit (per speed)")
        over = values > per_speed
        if over.any():
            ax.plot(x[over], values[over], "o", mfc="none", mec="tab:red", ms=7, gid=f"exceeds:{name}",
                    label="above the limit")
    elif limit is not None:
        ax.axhline(limit, color="tab:red", ls="--", lw=1.2, gid=f"limit:{name}", label=f"limit {limit:.4g}")
        ax.annotate(f"limit {limit:.3g}", xy=(1.0, limit), xycoords=("axes fraction", "data"), ha="right",
                    va="bottom", fontsize="x-small", color="tab:red", xytext=(-2, 1), textcoords="offset points")
        over = values > limit
        if over.any():
            ax.plot(x[over], values[over], "o", mfc="none", mec="tab:red", ms=7, gid=f"exceeds:{name}",
                    label="above the limit")


def _reading_unit(name: str, unit: str) -> tuple[str, float]:
    """The unit a person reads the index ``name`` in and the factor from SI, as the check table
    shows it (deflections and twist in mm)."""
    from trainbridge.indices.checks import display_unit

    return display_unit(name, unit)


def _display_unit(unit: str) -> str:
    return unit.replace("s2", "s²").replace("m2", "m²")


def _envelope_title(envelope, lo: float, hi: float) -> str:
    attrs = envelope.attrs
    title = str(attrs.get("title") or "Speed-sweep envelope")
    trains = [str(t) for t in np.atleast_1d(attrs.get("trains", [])) if str(t)]
    train = str(attrs.get("train") or "") or (f"{len(trains)} trains" if len(trains) > 1 else "".join(trains))
    who = [w for w in (train, str(attrs.get("bridge") or "")) if w]
    detail = " on ".join(who)
    span = f"{lo:.4g}–{hi:.4g} km/h" if lo <= hi else ""
    return title + ("\n" + ", ".join(p for p in (detail, span) if p) if detail or span else "")


# ---------------------------------------------------------------------------------- files
def save_figures(obj, directory, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Write every figure that applies to ``obj`` into ``directory`` (created if missing), once per
    format (png, pdf, svg); each file atomically. A :class:`Result` gives deck_histories,
    wheel_forces (not for a train of moving forces: its loads are the static ones),
    car_body_accelerations (when it has floor points) and iteration_residuals (when its iteration
    record has a positive residual: not moving forces, exact after one pass); the figures that
    draw check values share one :func:`check_report`. An envelope :class:`xarray.Dataset` gives
    sweep_envelope. Returns the paths written."""
    formats = tuple(str(f).lower().lstrip(".") for f in formats)
    bad = [f for f in formats if f not in FIGURE_FORMATS]
    if bad or not formats:
        raise InputError(f"figure formats {bad or list(formats)!r} unknown; expected some of {FIGURE_FORMATS}")
    if isinstance(obj, Result):
        from trainbridge.indices.checks import is_moving_force_run

        report = check_report(obj)  # once for all the figures that draw its values and limits
        makers = []  # what the result holds (a results file may keep only some history groups)
        if (obj.record_nodes and obj.node_displacement is not None) or obj.deck_motion is not None:
            makers.append(("deck_histories", lambda r: deck_histories(r, report=report)))
        if not is_moving_force_run(obj) and obj.forces is not None:  # moving forces: constant static loads
            makers.append(("wheel_forces", lambda r: wheel_forces(r, report=report)))
        if any(vh.floor_accelerations is not None and vh.floor_accelerations.shape[1] for vh in obj.vehicles):
            makers.append(("car_body_accelerations", lambda r: car_body_accelerations(r, report=report)))
        if _has_residuals(obj):
            makers.append(("iteration_residuals", iteration_residuals))
    elif hasattr(obj, "data_vars") and "speed" in getattr(obj, "dims", ()):
        makers = [("sweep_envelope", sweep_envelope)]
    else:
        raise InputError(f"save_figures: expected a trainbridge Result or a sweep-envelope Dataset (dimension "
                         f"'speed'), got {type(obj).__name__}")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in makers:
        fig = make(obj)
        for fmt in formats:
            path = directory / f"{name}.{fmt}"
            written.append(write_atomic(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=_DPI)))
    return written


__all__ = ["car_body_accelerations", "check_report", "deck_histories", "iteration_residuals", "save_figures",
           "sweep_envelope", "wheel_forces"]
