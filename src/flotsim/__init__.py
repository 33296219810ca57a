"""flotsim: floating debris in violent shallow flows."""

__version__ = "0.1.0"
