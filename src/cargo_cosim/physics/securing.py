"""Cargo securing (paper Sec. 2): one import point for the geometry, ropes, EN 12195-1 and cargo vertical modules.

``securing_geometry`` (Eq. 1-8: frames, pose, rope vectors, default geometry and its Table 1 / Eq. 8 check),
``ropes`` (Eq. 9-11: E, pretension, tension-only tension law, strength, 3x3 and 6x6 stiffness, K_zz),
``en12195`` (Eq. 12: required tension), ``cargo_vertical`` (Eq. 13 row 3: EQUIVALENT and ROPES securing, exact /
fixed-substep step, per-step outputs). Import from here or from the concept module.
"""

from __future__ import annotations

from .cargo_vertical import *  # noqa: F403
from .cargo_vertical import __all__ as _vertical_all
from .en12195 import *  # noqa: F403
from .en12195 import __all__ as _en12195_all
from .ropes import *  # noqa: F403
from .ropes import __all__ as _ropes_all
from .securing_geometry import *  # noqa: F403
from .securing_geometry import __all__ as _geometry_all

__all__ = sorted(set(_geometry_all) | set(_ropes_all) | set(_en12195_all) | set(_vertical_all))
