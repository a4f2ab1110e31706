"""trainbridge: dynamic analysis of coupled train-bridge systems.

The bridge and the vehicles are solved separately over the whole run and coupled by the
inter-system iteration of Zhang & Xia (Computers and Structures, 2013). Units are SI; axes and
signs are defined in ``docs/conventions.md``.
"""

from __future__ import annotations

from trainbridge._threading import apply_thread_defaults

thread_settings = apply_thread_defaults()

from trainbridge import errors  # noqa: E402
from trainbridge.errors import (  # noqa: E402
    ConvergenceError,
    InputError,
    SolverError,
    TrainbridgeError,
    TrainbridgeWarning,
)
from trainbridge import _core  # noqa: E402,F401
from trainbridge.bridge import Bridge, BridgeResponse, Modes, Newmark, Section  # noqa: E402

# --- vehicle exports (issue 3) ---
from trainbridge import library  # noqa: E402
from trainbridge.train import Train  # noqa: E402
from trainbridge.vehicle import Vehicle, VehicleResponse, prudhomme_limit  # noqa: E402
# --- end vehicle exports ---

# --- irregularity exports (issue 4) ---
from trainbridge import irregularity  # noqa: E402
from trainbridge.irregularity import (  # noqa: E402
    ChineseSpectrum,
    FRASpectrum,
    GermanSpectrum,
    SpectrumSet,
    TrackProfile,
    generate_profile,
    read_measured_profile,
)
# --- end irregularity exports ---

__version__ = _core.__version__

__all__ = [
    "Bridge",
    "BridgeResponse",
    "Modes",
    "Newmark",
    "Section",
    "library",
    "Train",
    "Vehicle",
    "VehicleResponse",
    "prudhomme_limit",
    "irregularity",
    "ChineseSpectrum",
    "FRASpectrum",
    "GermanSpectrum",
    "SpectrumSet",
    "TrackProfile",
    "generate_profile",
    "read_measured_profile",
    "ConvergenceError",
    "InputError",
    "SolverError",
    "TrainbridgeError",
    "TrainbridgeWarning",
    "errors",
    "thread_settings",
    "__version__",
]

from trainbridge.errors import SubsystemError  # noqa: E402
from trainbridge.subsystems import (  # noqa: E402
    BridgeLoad,
    BridgeSubsystem,
    FEBridge,
    RunPlan,
    TrainSubsystem,
    VehicleSubsystem,
)
from trainbridge.bridge_import import DeckGeometry  # noqa: E402
from trainbridge.modal_bridge import ModalBridge  # noqa: E402
from trainbridge.isi import ISIOptions, plan_run, simulate  # noqa: E402
from trainbridge.results import Result  # noqa: E402

__all__ += ["BridgeLoad", "BridgeSubsystem", "DeckGeometry", "FEBridge", "ISIOptions", "ModalBridge", "Result", "RunPlan", "SubsystemError",
            "TrainSubsystem", "VehicleSubsystem", "plan_run", "simulate"]

# --- issue 6: indices, results files, scenarios ---
from trainbridge import indices  # noqa: E402
from trainbridge.indices import Check, CheckReport, check_result, peaks, resonance_speeds, sweep_envelope  # noqa: E402
from trainbridge.results import read_dataset, write_dataset_atomic  # noqa: E402
from trainbridge import scenario  # noqa: E402
from trainbridge import plots  # noqa: E402  (matplotlib is imported when a figure is made)
from trainbridge.scenario import Scenario, ScenarioError, load_scenario  # noqa: E402

__all__ += ["indices", "Check", "CheckReport", "check_result", "peaks", "resonance_speeds", "sweep_envelope",
            "read_dataset", "write_dataset_atomic", "scenario", "Scenario", "ScenarioError", "load_scenario", "plots"]
