"""The figures of a report: those of :mod:`trainbridge.plots` (the same functions ``trainbridge
plot`` writes), each encoded as a PNG for embedding in the HTML file."""

from __future__ import annotations

import io
from dataclasses import dataclass

#: Resolution of the embedded PNGs [dots per inch]: sharp on screen and on an A4 page.
DPI = 110


@dataclass
class FigureImage:
    """One embedded figure: an HTML id, its caption and the PNG bytes."""

    id: str
    caption: str
    png: bytes


def png_of(fig) -> bytes:
    """The figure as PNG bytes (matplotlib's Agg canvas, as plots.save_figures writes them)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return buf.getvalue()


def result_figures(result, report, prefix: str = "", what: str = "") -> list[FigureImage]:
    """The figures :func:`trainbridge.plots.save_figures` makes of ``result``, drawn with the check
    report ``report`` (the rows of the report's checks table: the same values and limits)."""
    from trainbridge import plots
    from trainbridge.indices.checks import is_moving_force_run

    makers = []
    if (result.record_nodes and result.node_displacement is not None) or result.deck_motion is not None:
        makers.append(("deck_histories", "deck histories: displacement and acceleration as the deck checks read "
                                         "them, with their limits and peaks",
                       lambda r: plots.deck_histories(r, report=report)))
    if not is_moving_force_run(result) and result.forces is not None:
        makers.append(("wheel_forces", "wheel-rail forces: the wheelsets that govern the running-safety checks",
                       lambda r: plots.wheel_forces(r, report=report)))
    if any(vh.floor_accelerations is not None and vh.floor_accelerations.shape[1] for vh in result.vehicles):
        makers.append(("car_body_accelerations", "car-body floor accelerations as the comfort checks read them",
                       lambda r: plots.car_body_accelerations(r, report=report)))
    if plots._has_residuals(result):  # the same condition as save_figures
        makers.append(("iteration_residuals", "residuals of the coupling iteration per pass",
                       plots.iteration_residuals))
    out = []
    for name, caption, make in makers:
        fig = make(result)
        out.append(FigureImage(f"figure-{prefix}{name}", f"{what}{caption}", png_of(fig)))
    return out


def envelope_figure(envelope) -> FigureImage:
    """The envelope over speeds (:func:`trainbridge.plots.sweep_envelope`): limits, resonance speeds,
    the line speed's margin, the governing train per speed and the statistics over samples."""
    from trainbridge import plots

    fig = plots.sweep_envelope(envelope)
    return FigureImage("figure-sweep_envelope", "envelopes over speed with the limits (red), the resonance "
                       "speeds (dash-dotted) and the governing train at each speed", png_of(fig))


__all__ = ["DPI", "FigureImage", "envelope_figure", "png_of", "result_figures"]
