"""The cargo-securing product, on the generic co-simulation core (``ssp``, ``master``, ``fmi``, ``report``).

- :mod:`.system`: the SSP system of ``ssp/`` (road, quarter vehicle, cargo on six ropes; parameter sets, the
  ``literal-eq13``, ``c-vehicle`` and ``native`` variants, the SSP 2.0 twin in ``ssp/ssp2``);
- :mod:`.variants_6dof`: the 6-DOF variants (``class-E-60kmh-6dof``, ``braking-0p8g-6dof``,
  ``cornering-0p5g-6dof`` and their native twins);
- :mod:`.verdict`: the securing verdict (rope tensions against S_p and EN 12195-1, slack, overload, sliding,
  tipping, lift-off), computed on the fly;
- :mod:`.postprocess` and :mod:`.figure`: what ``run_ssp`` records, prints and draws for a cargo-securing
  component.

Importing this package registers the cargo-securing post-processor (:mod:`cargo_cosim.report.postprocess`) and the
former names of the 6-DOF variants (:func:`cargo_cosim.ssp.loader.register_variant_aliases`); the command layer
imports it (:mod:`cargo_cosim.commands.products`). The models themselves are in the repository's ``models/``.
"""

from __future__ import annotations

from ..report.postprocess import register
from ..ssp.loader import register_variant_aliases
from .postprocess import SecuringPostProcessor
from .variants_6dof import VARIANT_ALIASES

register(SecuringPostProcessor())
register_variant_aliases(VARIANT_ALIASES)
