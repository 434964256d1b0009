"""Cargo securing (paper Sec. 2): one import point for the geometry, ropes, EN 12195-1 and cargo vertical modules.

``securing_geometry`` (Eq. 1-8), ``ropes`` (Eq. 9-11, tension-only ropes, stiffness matrices), ``en12195``
(Eq. 12), ``cargo_vertical`` (Eq. 13 row 3). Import from here or from the concept module.
"""

from __future__ import annotations

from .securing_geometry import *  # noqa: F401,F403
from .securing_geometry import __all__ as _geometry_all

__all__ = [*_geometry_all]
