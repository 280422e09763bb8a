"""Maps: polygonal regions, adjacency, boundary, locatives (no BDDs, no SMT).

See :mod:`gr1kit.maps.regions`; drawing is in :mod:`gr1kit.maps.plot`.
"""
from .regions import *  # noqa: F401,F403 - the facade re-exports regions' __all__
from .regions import __all__ as _regions_all

__all__ = list(_regions_all)
