"""twin: a co-simulation digital twin for service and social robots."""

__version__ = "0.1.0"
