"""``cargo-cosim doctor``: check that this machine has what every command needs, and say how to get what is missing.

Each check names what it is for and, when it fails, the one command that fixes it. Required: the Python packages
of the base install and a C compiler (``cargo-cosim build`` compiles the Python FMUs' binary and the native FMUs;
``pip install`` compiles run_ssp's native stepping loop, which falls back to the slower Python loop without one).
Optional:
the extras of ``pip install -e ".[all]"`` (third-party hosts and MuJoCo for ``verify``, dask for ``envelope``),
Debian's libtbb12 (the native ecos host of ``verify``), a shared libpython (the Python FMUs in non-Python hosts),
MinGW-w64 (the native FMUs' win64 binaries) and Wine (running them in ``verify`` and the tests).
Exit code 0 when every required check passes, 1 otherwise.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
import sys
import sysconfig
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

INSTALL_ALL = 'python3 -m pip install -e ".[all]"'


@dataclass(frozen=True)
class Check:
    """One line of the report: ``ok`` and, when not, ``fix`` (a command or what to do)."""

    name: str
    ok: bool
    required: bool
    used_by: str
    detail: str
    fix: str = ""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true", help="print only the checks that fail")


def _package(module: str, used_by: str, required: bool, fix: str) -> Check:
    spec = importlib.util.find_spec(module)
    if spec is None:
        return Check(f"python: {module}", False, required, used_by, "not importable", fix)
    version = ""
    try:
        from importlib.metadata import PackageNotFoundError, version as dist_version

        try:
            version = dist_version({"distributed": "distributed", "fmpy": "fmpy"}.get(module, module))
        except PackageNotFoundError:
            version = ""
    except ImportError:  # pragma: no cover - Python >= 3.8 has importlib.metadata
        pass
    return Check(f"python: {module}", True, required, used_by, version or "importable")


def _native_loop() -> Check:
    """The master's native stepping loop, the extension ``pip install`` builds (optional: the Python loop runs the
    same program, slower)."""
    from ..master import native

    reason = native.available()
    return Check("native stepping loop", not reason, False, "run_ssp (speed; results are the same without it)",
                 reason or "built", "" if not reason else "install a C compiler, then pip install -e . again")


_COMPILER_USERS = "build (Python FMUs' binary, C FMUs), pip install (the native stepping loop)"


def compiler_check() -> Check:
    """The C compiler ``$CC`` (or ``cc``/``gcc``), as ``cargo-cosim build`` and ``pip install`` look for it."""
    names = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc"]
    found = next((shutil.which(n) for n in names if shutil.which(n)), None)
    fix = "apt-get install -y gcc (Debian/Ubuntu), or set CC to a C compiler"
    if not found:
        return Check("C compiler", False, True, _COMPILER_USERS, f"none of {', '.join(names)} on PATH", fix)
    return Check("C compiler", True, True, _COMPILER_USERS, found)


def _pythonfmu_version() -> Check:
    check = _package("pythonfmu", "build (the FMUs' Python runtime)", True, INSTALL_ALL)
    if not check.ok:
        return check
    if not check.detail.startswith("0.7."):
        return Check(check.name, False, True, check.used_by,
                     f"{check.detail}: the FMUs are built against pythonfmu 0.7 (cargo-cosim build refuses another)",
                     'python3 -m pip install "pythonfmu>=0.7,<0.8"')
    return check


def _libpython() -> Check:
    libdir, name = sysconfig.get_config_var("LIBDIR") or "", sysconfig.get_config_var("INSTSONAME") or ""
    library = Path(libdir) / name
    used_by = "pythonfmu FMUs in non-Python hosts (ecos, OMSimulator, ...)"
    if name and ".so" in name and library.is_file():
        venv = (f"; in this venv give hosts CARGO_COSIM_PYTHON={sys.executable}" if sys.prefix != sys.base_prefix
                else "")
        return Check("shared libpython", True, False, used_by, f"{library}{venv}")
    return Check("shared libpython", False, False, used_by, f"this Python has no shared library ({library})",
                 "use a Python built with --enable-shared (Debian's python3 is)")


def _ecos_libraries() -> Check:
    used_by = "verify (native ecos host)"
    if importlib.util.find_spec("ecospy") is None:
        return Check("ecos libraries", False, False, used_by, "ecospy not installed", INSTALL_ALL)
    from ..verification.hosts import HostUnavailable
    from ..verification.hosts.ecos_host import ecos_executable, missing_libraries

    try:
        binary = ecos_executable()
    except HostUnavailable as exc:
        return Check("ecos libraries", False, False, used_by, str(exc), INSTALL_ALL)
    missing = missing_libraries(binary)
    if missing:
        return Check("ecos libraries", False, False, used_by, f"{', '.join(missing)} not found",
                     "apt-get install -y libtbb12" if any("libtbb" in m for m in missing) else "install " +
                     ", ".join(missing))
    return Check("ecos libraries", True, False, used_by, "all found")


def _tool(name: str, used_by: str, fix: str) -> Check:
    found = shutil.which(name)
    return Check(name, bool(found), False, used_by, found or "not on PATH", "" if found else fix)


def _wine() -> Check:
    # the lookup of verification.windows.wine_executable, without importing the verification layer (doctor must
    # run where fmpy or numpy are missing)
    used_by = "verify and tests (the native FMUs' win64 binaries run under Wine)"
    found = shutil.which("wine64") or shutil.which("wine") or (
        "/usr/lib/wine/wine64" if Path("/usr/lib/wine/wine64").is_file() else None)
    return Check("wine64", bool(found), False, used_by, found or "not found",
                 "" if found else "apt-get install -y wine64")


def checks() -> List[Check]:
    """Every check, required first."""
    version_ok = sys.version_info >= (3, 10)
    result = [
        Check("python", version_ok, True, "everything", sys.version.split()[0] + (f" ({sys.executable})"),
              "" if version_ok else "install Python >= 3.10"),
        _package("numpy", "everything", True, INSTALL_ALL),
        _package("scipy", "physics, FMUs", True, INSTALL_ALL),
        _package("fmpy", "run_ssp, verify", True, INSTALL_ALL),
        _pythonfmu_version(),
        _package("matplotlib", "run_ssp --plot, verify figures", True, INSTALL_ALL),
        _package("defusedxml", "SSP reading", True, INSTALL_ALL),
        compiler_check(),
        _native_loop(),
        _package("distributed", "envelope", False, INSTALL_ALL),
        _package("libcosimpy", "verify (libcosim host)", False, INSTALL_ALL),
        _package("ecospy", "verify (ecos host)", False, INSTALL_ALL),
        _package("mujoco", "verify (6-DOF cargo against MuJoCo)", False, INSTALL_ALL),
        _ecos_libraries(),
        _libpython(),
        _tool("ldd", "verify (checks what ecos links)", "apt-get install -y libc-bin"),
        _tool("x86_64-w64-mingw32-gcc", "build (the native FMUs' win64 binaries)",
              "apt-get install -y gcc-mingw-w64-x86-64"),
        _wine(),
    ]
    return result


def format_checks(items: List[Check], only_failing: bool = False) -> str:
    lines = []
    for c in items:
        if only_failing and c.ok:
            continue
        mark = "ok" if c.ok else ("MISSING" if c.required else "missing (optional)")
        line = f"{mark:19} {c.name:22} {c.detail}  [for: {c.used_by}]"
        if not c.ok and c.fix:
            line += f"\n{'':19} {'':22} fix: {c.fix}"
        lines.append(line)
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    items = checks()
    text = format_checks(items, only_failing=args.quiet)
    if text:
        print(text)
    bad = [c for c in items if c.required and not c.ok]
    optional = [c for c in items if not c.required and not c.ok]
    print(f"{len(bad)} required missing, {len(optional)} optional missing"
          + ("" if bad else ": every command can run" + (" (some checks of verify are skipped or fail without "
                                                          "the optional ones)" if optional else "")))
    return 1 if bad else 0


def missing_compiler() -> Optional[str]:
    """One line saying that no C compiler is found and how to get one, or None when there is one."""
    check = compiler_check()
    return None if check.ok else f"no C compiler ({check.detail}): {check.fix}"


__all__ = ["Check", "checks", "compiler_check", "format_checks", "missing_compiler"]
