"""The one compiled part of the package: the master's native stepping loop, ``cargo_cosim.master.native._step_loop``.

Everything else is in pyproject.toml. The extension is built by ``pip install`` (also ``pip install -e .``) and
is optional: without a working C compiler the install still succeeds and the master runs its Python interpreter
of the same program (``cargo_cosim.master.native.available()`` then says why).

Flags: ``-ffp-contract=off`` (no fused multiply-add) and ``-fno-fast-math`` keep the C arithmetic that of the
Python interpreter operation for operation, which the bit-identity tests of the two loops rely on; MSVC's
``/fp:precise`` does not contract either.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

_NATIVE = "src/cargo_cosim/master/native"
_SOURCES = ("step_loop.h", "step_loop.c", "step_loop_module.c")  # the order of cargo_cosim.master.native.SOURCES


def _sources_digest() -> str:
    """SHA-256 of the sources, compiled into the extension: the master refuses an extension built from other
    sources than the ones installed beside it (an editable install builds once; an edit needs a rebuild)."""
    digest = hashlib.sha256()
    for name in _SOURCES:
        digest.update((Path(__file__).resolve().parent / _NATIVE / name).read_bytes())
    return digest.hexdigest()

_FLAGS = {"msvc": ["/O2", "/fp:precise"]}
_GCC_FLAGS = ["-O2", "-ffp-contract=off", "-fno-fast-math"]


class BuildExt(build_ext):
    """build_ext with the floating-point flags of the compiler at hand (module doc)."""

    def build_extensions(self) -> None:
        flags = _FLAGS.get(self.compiler.compiler_type, _GCC_FLAGS)
        for extension in self.extensions:
            extension.extra_compile_args = list(flags)
        super().build_extensions()


setup(
    ext_modules=[
        Extension(
            "cargo_cosim.master.native._step_loop",
            sources=[f"{_NATIVE}/step_loop.c", f"{_NATIVE}/step_loop_module.c"],
            depends=[f"{_NATIVE}/step_loop.h"],
            include_dirs=[_NATIVE],
            define_macros=[("CC_SOURCES_DIGEST", f'"{_sources_digest()}"')],
            optional=True,
        )
    ],
    cmdclass={"build_ext": BuildExt},
)
