"""Fixtures of the SSP reader tests (helpers live in support/ssp_toys.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from support.ssp_toys import make_toy_dir


@pytest.fixture
def toy_dir(tmp_path: Path) -> Path:
    """tmp_path with resources/Source.fmu and resources/Sink.fmu (hand-written FMI 2.0 modelDescriptions)."""
    return make_toy_dir(tmp_path)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    """Unpack .ssp archives into a per-test cache, never into the user's ~/.cache."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("xdg-cache")))
    monkeypatch.delenv("CARGO_COSIM_CACHE_DIR", raising=False)  # (it would take precedence over XDG_CACHE_HOME)
