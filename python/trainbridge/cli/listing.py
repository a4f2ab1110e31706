"""``trainbridge list``: the bundled library (trains, vehicles, track spectra) with its sources."""

from __future__ import annotations

import textwrap
import tomllib
from pathlib import Path

WIDTH = 100  # the tables a person reads fit 100 columns
INDENT = " " * 4

KINDS = ("trains", "vehicles", "spectra")


def _train_sources(spec) -> list[str]:
    """The sources of a library train: its own ``sources`` key, else those of its vehicles."""
    from trainbridge import library

    sources: list[str] = []
    if spec.file:  # the library keeps only the vehicles' sources; a train's are read from its file
        with open(spec.file, "rb") as fh:
            sources = [str(s) for s in tomllib.load(fh).get("trains", {}).get(spec.name, {}).get("sources", [])]
    for name in dict.fromkeys(spec.vehicles):
        for source in library.vehicle_spec(name).sources:
            if source not in sources:
                sources.append(source)
    return sources


def train_entries() -> list[dict]:
    from trainbridge import library
    from trainbridge.train import Train

    entries = []
    for name in library.train_names():
        spec = library.train_spec(name)
        train = Train.from_library(name)
        description = spec.description or getattr(train, "description", "") or ""
        entries.append({
            "name": name, "description": description, "file": Path(spec.file).name,
            "vehicles": int(train.n_vehicles), "axles": int(train.n_axles),
            "length_m": float(train.length), "mass_kg": float(train.mass),
            "scenario": f'[train] library = "{name}"', "sources": _train_sources(spec),
        })
    return entries


def vehicle_entries() -> list[dict]:
    from trainbridge import library

    entries = []
    for name in library.vehicle_names():
        spec = library.vehicle_spec(name)
        entries.append({
            "name": name, "kind": spec.kind, "description": spec.description, "file": Path(spec.file).name,
            "scenario": f'[train] formation = ["{name}", ...]', "sources": list(spec.sources),
            "assumed": dict(spec.assumed),
        })
    return entries


def spectrum_entries() -> list[dict]:
    from trainbridge.irregularity import spectra

    entries = []
    for name in spectra.SPECTRUM_NAMES:
        spectrum_set = spectra.spectrum_set(name)
        components = [c for c, s in spectrum_set.items() if not isinstance(s, spectra.ZeroSpectrum)]
        entries.append({
            "name": name, "components": components,
            "validity_m": list(spectrum_set.validity), "typical_band_m": list(spectrum_set.typical_band),
            "scenario": f'[track] spectrum = "{name}"', "sources": [spectrum_set.vertical.source],
        })
    return entries


ENTRIES = {"trains": train_entries, "vehicles": vehicle_entries, "spectra": spectrum_entries}


def _wrapped(label: str, text: str) -> list[str]:
    return textwrap.wrap(text, WIDTH, initial_indent=f"{INDENT}{label}", subsequent_indent=INDENT + "  ")


def _text_trains(entries) -> list[str]:
    lines = ["Trains (scenario: [train] library = \"NAME\"; Python: Train.from_library(NAME))"]
    for e in entries:
        lines.append(f"  {e['name']}: {e['vehicles']} vehicle{'s' if e['vehicles'] > 1 else ''}, "
                     f"{e['axles']} axles, {e['length_m']:.1f} m, {e['mass_kg'] / 1e3:.0f} t ({e['file']})")
        if e["description"]:
            lines += _wrapped("", e["description"])
        lines += [line for s in e["sources"] for line in _wrapped("source: ", s)]
    return lines


def _text_vehicles(entries) -> list[str]:
    lines = ["Vehicles (scenario: [train] formation = [\"NAME\", ...]; Python: Vehicle.from_library(NAME))"]
    for e in entries:
        lines.append(f"  {e['name']}: {e['kind']} ({e['file']})")
        if e["description"]:
            lines += _wrapped("", e["description"])
        lines += [line for s in e["sources"] for line in _wrapped("source: ", s)]
        if e["assumed"]:
            lines += _wrapped("assumed (not in the sources): ", ", ".join(e["assumed"]))
    return lines


def _text_spectra(entries) -> list[str]:
    lines = ["Track spectra (scenario: [track] spectrum = \"NAME\"; "
             "Python: irregularity.spectrum_set(NAME))"]
    for e in entries:
        lo, hi = e["validity_m"]
        blo, bhi = e["typical_band_m"]
        lines.append(f"  {e['name']}: {', '.join(e['components'])}; wavelengths {lo:g}-{hi:g} m "
                     f"(usual band {blo:g}-{bhi:g} m)")
        lines += [line for s in e["sources"] for line in _wrapped("source: ", s)]
    return lines


TEXT = {"trains": _text_trains, "vehicles": _text_vehicles, "spectra": _text_spectra}


def listing(kinds) -> dict[str, list[dict]]:
    """The entries of each kind asked for (all three when none)."""
    return {kind: ENTRIES[kind]() for kind in (kinds or KINDS)}


def listing_text(data: dict[str, list[dict]]) -> str:
    blocks = ["\n".join(TEXT[kind](entries)) for kind, entries in data.items()]
    return "\n\n".join(blocks)


__all__ = ["KINDS", "listing", "listing_text", "train_entries", "vehicle_entries", "spectrum_entries"]
