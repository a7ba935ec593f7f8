"""pysilo: continuum (mu(I)) simulation of granular silos with inserts."""

__version__ = "0.1.0"

from .config import ConfigError, RunConfig, from_mapping, load
from .pipeline import SiloRun, run_silo

__all__ = ["ConfigError", "RunConfig", "SiloRun", "from_mapping", "load", "run_silo"]
