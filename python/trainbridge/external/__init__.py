"""External FE programs as the bridge subsystem of the inter-system iteration
(docs/external-bridges.md, docs/subsystems.md).

- :class:`OpenSeesBridge`: a live OpenSeesPy model built by the user's script, one transient
  analysis per pass, plus its frequencies and its exported K, M, C;
- :class:`BatchBridge`: any program run as a job per pass, exchanging documented CSV/NetCDF files.
"""

from trainbridge.external.batch import BatchBridge
from trainbridge.external.opensees import OpenSeesBridge

__all__ = ["BatchBridge", "OpenSeesBridge"]
