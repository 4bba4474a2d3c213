"""Maglev Lab core: models, controllers, simulation, analysis, metrics and CLI (no GUI code)."""

__version__ = "0.1.0"
