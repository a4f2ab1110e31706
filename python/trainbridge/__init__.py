"""trainbridge: dynamic analysis of coupled train-bridge systems.

The bridge and the vehicles are solved separately over the whole run and coupled by the
inter-system iteration of Zhang & Xia (Computers and Structures, 2013). Units are SI; axes and
signs are defined in ``docs/conventions.md``.

Every public name below is importable from the package (``from trainbridge import Bridge,
simulate, Scenario``), but the module that defines it is imported on first use (PEP 562): a
plain ``import trainbridge`` (and so the command line's start-up) does not pay for scipy,
xarray, pydantic, matplotlib or the NetCDF/HDF5 readers it may never need.
"""

from __future__ import annotations

import importlib

from trainbridge._threading import apply_thread_defaults

# Before numpy (and its BLAS) is imported by anything: the thread defaults only act then.
thread_settings = apply_thread_defaults()

from trainbridge import errors  # noqa: E402  (cheap; every module raises these)
from trainbridge.errors import (  # noqa: E402
    ConvergenceError,
    InputError,
    NoSpaceError,
    SolverError,
    SubsystemError,
    TrainbridgeError,
    TrainbridgeWarning,
)

# Public name -> module that defines it, grouped by subject. A name equal to its module's last
# component ("library", "indices", ...) is the submodule itself.
_LAZY_EXPORTS: dict[str, tuple[str, ...]] = {
    # bridge models: the finite-element girder builder, imported and modal bridges
    "trainbridge.bridge": ("Bridge", "BridgeResponse", "Modes", "Newmark", "Section"),
    "trainbridge.bridge_import": ("DeckGeometry",),
    "trainbridge.modal_bridge": ("ModalBridge",),
    # sample bridges of the examples, the tests and docs/samples.md
    "trainbridge.samples": ("samples",),
    # vehicles and trains, and the bundled library of both
    "trainbridge.library": ("library",),
    "trainbridge.train": ("Train",),
    "trainbridge.vehicle": ("Vehicle", "VehicleResponse", "prudhomme_limit"),
    # track irregularity: spectra, generated and measured profiles
    "trainbridge.irregularity": ("irregularity", "ChineseSpectrum", "FRASpectrum", "GermanSpectrum",
                                 "SpectrumSet", "TrackProfile", "generate_profile", "read_measured_profile"),
    # the coupled simulation: subsystems, the inter-system iteration and its plan
    "trainbridge.subsystems": ("BridgeLoad", "BridgeSubsystem", "FEBridge", "RunPlan", "TrainSubsystem",
                               "VehicleSubsystem"),
    "trainbridge.isi": ("ISIOptions", "plan_run", "simulate"),
    # several trains on several track lines, meeting trains
    "trainbridge.crossing": ("crossing", "TrainRun", "meeting_sweep"),
    # trains that accelerate or brake
    "trainbridge.motion": ("motion", "ConstantSpeed", "ConstantAcceleration", "SpeedProfile"),
    # results files and the indices checked on them
    "trainbridge.results": ("Result", "read_dataset", "write_dataset_atomic"),
    "trainbridge.indices": ("indices", "Check", "CheckReport", "check_result", "peaks", "resonance_speeds",
                            "sweep_envelope"),
    # scenario files
    "trainbridge.scenario": ("scenario", "Scenario", "ScenarioError", "load_scenario"),
    # figures (matplotlib is imported when a figure is made)
    "trainbridge.plots": ("plots",),
}
_MODULE_OF = {name: module for module, names in _LAZY_EXPORTS.items() for name in names}


def __getattr__(name: str):
    if name == "__version__":
        from trainbridge import _core

        value = _core.__version__
    elif name in _MODULE_OF:
        module = importlib.import_module(_MODULE_OF[name])
        value = module if module.__name__.rpartition(".")[2] == name else getattr(module, name)
    else:
        raise AttributeError(f"module 'trainbridge' has no attribute {name!r}")
    globals()[name] = value  # once resolved, a plain module attribute
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "errors",
    "ConvergenceError",
    "InputError",
    "NoSpaceError",
    "SolverError",
    "SubsystemError",
    "TrainbridgeError",
    "TrainbridgeWarning",
    "thread_settings",
    "__version__",
    *_MODULE_OF,
]
