"""``cargo-cosim paper-check``: the paper's numbers beside ours (text table, ``--json`` or ``--markdown``)."""

from __future__ import annotations

import argparse
import json
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--json", action="store_true", help='print {"rows": [...]} as JSON')
    group.add_argument("--markdown", action="store_true", help="print a Markdown table (the README's)")


def run(args: argparse.Namespace) -> int:
    from ..report.paper_check import paper_rows, rows_as_json, rows_as_markdown, rows_as_text

    rows = paper_rows()
    if args.json:
        json.dump(rows_as_json(rows), sys.stdout, indent=2)
        sys.stdout.write("\n")
    elif args.markdown:
        sys.stdout.write(rows_as_markdown(rows))
    else:
        sys.stdout.write(rows_as_text(rows))
    # A row that should reproduce the paper and does not is a failed check.
    return 0 if all(r.status != "DIFFERS" for r in rows) else 1
