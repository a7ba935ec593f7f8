"""pysilo: continuum (mu(I)) simulation of granular silos with inserts."""

__version__ = "0.1.0"

from .config import ConfigError, RunConfig, from_mapping, load
from .pipeline import SiloRun, run_silo
from .results import Results
from .results import load as load_results

__all__ = ["ConfigError", "Results", "RunConfig", "SiloRun", "from_mapping", "load", "load_results", "run_silo"]
