"""Exchange of bridge and vehicle data with other programs (files in documented layouts).

See ``docs/external-bridges.md``.
"""

# --- matrix formats (issue 10: Matrix Market, Harwell-Boeing, Abaqus, own CSV/NetCDF) ---
from trainbridge.interop.bridges import bridge_matrix_set, export_bridge, load_bridge  # noqa: E402
from trainbridge.interop.formats import FORMATS, read_matrices, write_matrices  # noqa: E402
from trainbridge.interop.matrices import MatrixSet  # noqa: E402
# --- end matrix formats ---

__all__ = ["FORMATS", "MatrixSet", "bridge_matrix_set", "export_bridge", "load_bridge", "read_matrices",
           "write_matrices"]
