"""pysilo: continuum (mu(I)) simulation of granular silos with inserts."""

__version__ = "0.1.0"
