"""Exchange of bridge and vehicle data with other programs (files in documented layouts).

See ``docs/external-bridges.md``.
"""

# --- matrix formats (Matrix Market, Harwell-Boeing, Abaqus, own CSV/NetCDF) ---
from trainbridge.interop.bridges import bridge_matrix_set, export_bridge, load_bridge  # noqa: E402
from trainbridge.interop.formats import FORMATS, read_matrices, write_matrices  # noqa: E402
from trainbridge.interop.matrices import UNIT_SYSTEMS, MatrixSet  # noqa: E402
# --- end matrix formats ---
from trainbridge.interop.modal_table import (  # noqa: E402
    ModalTable,
    bridge_table,
    export_modes,
    nodal_mass_matrix,
    read_modes,
    write_modes,
)

__all__ = ["FORMATS", "MatrixSet", "UNIT_SYSTEMS", "ModalTable", "bridge_matrix_set", "bridge_table", "export_bridge",
           "export_modes", "load_bridge", "nodal_mass_matrix", "read_matrices", "read_modes", "write_matrices",
           "write_modes"]
