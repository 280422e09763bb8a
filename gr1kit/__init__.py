"""gr1kit: provably correct high-level robot behaviour on partly known maps."""
__version__ = "0.1.0"
