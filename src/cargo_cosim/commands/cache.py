"""``cargo-cosim cache``: where the runtime cache is, what it holds; ``--clear`` empties it.

The cache (:mod:`cargo_cosim.cache`) holds unpacked .ssp archives and FMUs and the compiled native loop, under
``$CARGO_COSIM_CACHE_DIR`` (else ``$XDG_CACHE_HOME/cargo-cosim``, ``~/.cache/cargo-cosim``), capped at
``$CARGO_COSIM_CACHE_MAX_BYTES`` (default 2 GiB) by least-recently-used eviction. ``--clear`` removes every entry
that no running process uses (those are listed and kept).
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--clear", action="store_true", help="remove every cached entry not in use by a process")


def _mib(n: int) -> str:
    return f"{n / 2 ** 20:.1f} MiB"


def run(args: argparse.Namespace) -> int:
    from .. import cache

    root = cache.cache_root()
    cap = cache.max_bytes()
    if args.clear:
        removed, kept = cache.clear(root)
        print(f"{root}: removed {len(removed)} entries ({_mib(sum(e.size_bytes for e in removed))})"
              + (f"; kept {len(kept)} in use: " + ", ".join(f"{e.kind}/{e.name}" for e in kept) if kept else ""))
        return 0
    found = cache.entries(root)
    total = sum(e.size_bytes for e in found)
    print(f"{root}: {len(found)} entries, {_mib(total)} of the cap {_mib(cap) if cap else 'none'} "
          f"(CARGO_COSIM_CACHE_MAX_BYTES)")
    for e in found:
        print(f"  {e.kind}/{e.name}  {_mib(e.size_bytes)}")
    return 0
