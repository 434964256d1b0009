"""The product packages the commands serve: importing one registers its post-processors and variant aliases.

The generic runner (``run_ssp``) names no product; it calls :func:`load` and then asks the registry
(:mod:`cargo_cosim.report.postprocess`). A new product package registers itself on import and is added here.
"""

from __future__ import annotations


def load() -> None:
    """Import every product package of this installation (each registers itself once, on its first import)."""
    from .. import cargo  # noqa: F401 - imported for its registrations; lazy to keep `--help` cheap
