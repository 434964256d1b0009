"""``run_ssp PATH`` / ``cargo-cosim run PATH``: run an SSP system of FMI 2.0 co-simulation FMUs.

Reads the system (:func:`cargo_cosim.ssp.load_system`: variant, parameter set, ``--set`` overrides), runs it with
the master (:func:`cargo_cosim.master.simulate`), streams the rows to the output file (CSV ``"time","road.z",...``,
or MDF 4 for a ``.mf4`` name), the statistics, the post-processors' sinks and the figure's rows (bounded memory,
whatever the run's length), and prints a summary: min/max/RMS per recorded output and what the post-processors
registered for the system's kinds of component conclude (:mod:`cargo_cosim.report.postprocess`; the cargo product
registers the securing verdict). A system of unknown components (any third-party SSP) gets the statistics alone.
The file is written to ``<output>.partial`` and renamed over ``--output`` when the run ends (completed, failed or
interrupted): an existing file is replaced only then, and only with ``--force``.
Exit codes (via :mod:`cargo_cosim.cli`): 0 ran, 1 the simulation failed or diverged (the rows so far are still
written), 2 bad input, 130/143 interrupted by SIGINT/SIGTERM (every FMU freed, the rows so far written, the
verdict of a partial run marked as such). An FMU that ends the run the FMI way (fmi2Terminated) ends it
normally (exit 0, said in one line).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Callable, List, Optional, Sequence, Union

from ..errors import OptionError, SimulationError, SspError
from .paths import output_file

if TYPE_CHECKING:  # (the master is imported inside run(): `cargo-cosim --help` stays cheap)
    from ..master.sinks import Column, Sink
    from ..master.stop import StopRequest

ALGORITHMS = ("jacobi", "gauss-seidel")
EXTRAPOLATIONS = ("none", "linear", "quadratic")  # global; "start" only per input
LOOPS = ("auto", "native", "python")
FEEDTHROUGH_ROWS = ("exact", "stale")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("path", metavar="PATH", help="system: .ssp archive, unpacked folder or .ssd file")
    parser.add_argument("--stop-time", type=float, metavar="S", help="stop time [s] (default: the SSD's)")
    parser.add_argument("--step-size", type=float, metavar="S", help="communication step [s] (default: the SSD's)")
    parser.add_argument("--output-interval", type=float, metavar="S",
                        help="time between recorded rows [s], a whole multiple of the step (default: every step)")
    parser.add_argument("--algorithm", choices=ALGORITHMS, default="gauss-seidel",
                        help="coupling: jacobi (all from t_k) or gauss-seidel (connection-graph order; default)")
    parser.add_argument("--extrapolation", choices=EXTRAPOLATIONS, default="linear",
                        help="set continuous Real coupling inputs to their estimated step-midpoint value")
    parser.add_argument("--extrapolate-input", action="append", default=[], metavar="COMPONENT.VARIABLE=MODE",
                        help="per-input extrapolation (MODE: " + ", ".join(EXTRAPOLATIONS + ("start",)) + "; start = "
                        "the step-start value, for an FMU that moves the input inside the step itself; repeatable)")
    parser.add_argument("--loop", choices=LOOPS, default="auto",
                        help="stepping loop: native (C, calls the FMUs directly), python, or auto (native when "
                        "possible; results are identical)")
    parser.add_argument("--feedthrough-rows", choices=FEEDTHROUGH_ROWS, default="exact",
                        help="direct-feedthrough outputs in a row: exact (as at the row's time; default) or stale "
                        "(as libcosim and FMPy record them: one get per FMU per output point)")
    parser.add_argument("--parameter-set", metavar="NAME|FILE.ssv", help="parameter set: resources/NAME.ssv or a file")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="COMPONENT.VARIABLE=VALUE", help="override a start value or parameter (repeatable)")
    parser.add_argument("--variant", metavar="NAME", help="variant .ssd beside SystemStructure.ssd (file stem)")
    parser.add_argument("--output", metavar="results.csv|.mf4",
                        help="write the recorded rows as CSV, or as ASAM MDF 4 when the name ends in .mf4 (written "
                        "to FILE.partial while the run goes on, renamed at its end)")
    parser.add_argument("--plot", metavar="results.png", help="write a figure of the run (.png/.pdf/.svg)")
    parser.add_argument("--record", action="append", default=[], metavar="COMPONENT.VARIABLE,...",
                        help="record only these variables (comma separated, repeatable; default: every output)")
    parser.add_argument("--force", action="store_true", help="overwrite existing --output/--plot files")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar and no statistics table (the post-processors' findings, e.g. the "
                        "securing verdict, are still printed)")


def _check_writable(option: str, value: Optional[str], force: bool) -> Optional[Path]:
    return output_file(option, value, force)


def _record_names(raw: List[str]) -> Optional[List[str]]:
    names = [n.strip() for item in raw for n in item.split(",") if n.strip()]
    return names or None


def run(args: argparse.Namespace) -> int:
    from ..master.stop import StopRequest, signals_stop

    stop = StopRequest()
    with signals_stop(stop):  # from here on SIGINT/SIGTERM end the run cleanly (master/stop.py)
        return _run(args, stop)


def _run(args: argparse.Namespace, stop: StopRequest) -> int:
    from ..master import (
        Algorithm,
        Extrapolation,
        FeedthroughRows,
        LoopBackend,
        SimulationSettings,
        build_components,
        simulate,
    )
    from ..master.mdf_sink import sink_for
    from ..master.partial_file import check_target
    from ..master.sinks import DecimatedSink, Selected
    from ..master.validate import default_record
    from ..report import summary
    from ..report.postprocess import attach_all
    from ..report.streaming import StatisticsSink
    from ..ssp import load_system
    from . import products

    products.load()  # the post-processors of the kinds of component the products define (e.g. cargo securing)
    if args.plot is not None and Path(args.plot).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise OptionError(f"--plot {args.plot}: unknown figure format (expected .png, .pdf or .svg)")
    output = _check_writable("--output", args.output, args.force)
    if output is not None:
        check_target(output, args.force)  # (and no .partial of a killed run beside it)
    plot = _check_writable("--plot", args.plot, args.force)
    source = Path(args.path)
    if not source.exists():
        raise SspError(f"{source}: no such file or folder")
    system = load_system(source, variant=args.variant, parameter_set=args.parameter_set,
                         overrides=tuple(args.overrides))
    components = build_components(system)
    attachments = attach_all(system, components)  # components of a registered kind (report/postprocess.py)
    default = [f"{components[e.component].name}.{e.info.name}" for e in default_record(components)]
    user_record = _record_names(args.record)
    record: Optional[List[str]] = list(user_record) if user_record is not None else None
    snapshot: List[str] = []
    if attachments:  # what the user asked for, or every output (as the master records by default), and what they need
        record = list(default) if record is None else record
        for attachment in attachments:
            record += [n for n in attachment.record if n not in record]
            snapshot += attachment.snapshot
    per_input = tuple(_per_input(item) for item in args.extrapolate_input)
    show_progress = not args.quiet and sys.stderr.isatty()
    settings = SimulationSettings(
        stop_time_s=args.stop_time, step_size_s=args.step_size, output_interval_s=args.output_interval,
        algorithm=Algorithm(args.algorithm), extrapolation=Extrapolation(args.extrapolation),
        extrapolation_per_input=per_input, loop=LoopBackend(args.loop),
        feedthrough_rows=FeedthroughRows(args.feedthrough_rows),
        record=tuple(record) if record is not None else None, snapshot=tuple(snapshot), progress=show_progress,
    )
    # the rows stream to their sinks (bounded memory): the file, the statistics, the post-processors, the figure's
    # rows; the file and the statistics show what the user asked for, or every output (not what was recorded only
    # for a post-processor)
    shown: Union[List[str], Callable[[Sequence[Column]], List[str]]]
    if user_record is not None:
        shown = user_record
    elif attachments:
        outputs = set(default)
        shown = lambda columns: [c.name for c in columns if c.name in outputs]  # noqa: E731
    else:
        shown = lambda columns: [c.name for c in columns]  # noqa: E731
    file_sink = sink_for(output, comment=system.name) if output is not None else None
    stats = StatisticsSink() if not args.quiet else None
    figure = DecimatedSink() if plot is not None else None

    def numeric(columns: Sequence[Column]) -> List[str]:  # the statistics table: numbers only
        names = shown(columns) if callable(shown) else shown
        kinds = {c.name: c.type for c in columns}
        return [n for n in names if kinds.get(n) != "String"]

    sinks: List[Sink] = [Selected(file_sink, shown)] if file_sink is not None else []
    sinks += [Selected(stats, numeric)] if stats is not None else []
    sinks += [attachment.sink for attachment in attachments]
    sinks += [figure] if figure is not None else []
    result = simulate(system, settings, components=components, sinks=sinks, stop=stop)

    findings = [f for f in (a.finish(result.snapshot, result.stop_time_s) for a in attachments) if f is not None]
    if figure is not None and plot is not None and result.n_rows:
        from ..report.plots import plot_result

        time_s, values = figure.arrays()
        title = figure_title(system.name, args)
        drawn = next((f.plot for f in findings if f.plot is not None), None)  # the first kind that draws its own
        if drawn is not None:
            drawn(plot, time_s, result.names, values, result.units, title)
        else:
            plot_result(plot, time_s, result.names, values, result.units, title=title)

    end = result.end_time_s if result.end_time_s is not None else result.start_time_s
    lines = list(system.warnings) + list(result.notes)
    lines.append(f"{system.name}: {result.algorithm}, h = {result.step_size_s:g} s, t = {result.start_time_s:g} .. "
                 f"{end:g} s, {result.n_rows} rows, {result.wall_time_s:.2f} s wall")
    if result.terminated_by is not None:
        lines.append(f"component {result.terminated_by!r} ended the run at t = {result.terminated_at_s!r} s "
                     "(fmi2DoStep returned discard and fmi2Terminated is true)")
    if result.loop_note and not args.quiet:
        lines.append(f"stepping loop: python, not native: {result.loop_note}")
    if stats is not None and result.n_rows:
        lines.append(summary.format_statistics(stats.statistics()))
    lines += [f.text for f in findings]
    if file_sink is not None:
        lines.append(f"wrote {output} ({file_sink.n_rows} rows, {len(file_sink.columns)} columns)")
    if plot is not None and result.n_rows:
        lines.append(f"wrote {plot}")
    print("\n".join(lines))
    kept = (f"rows up to t = {end:g} s kept in {output}" if output is not None and result.n_rows else
            "no file written" if output is None else f"no rows; {output} has the header only")
    if result.interrupted is not None or stop.requested:  # (a signal after the last row: the rows are complete)
        from ..errors import RunInterrupted

        raise RunInterrupted(f"interrupted ({stop.name}) at t = {end:g} s; {kept}", stop.exit_code)
    if result.error is not None:
        raise SimulationError(result.error + (f"; {kept}" if output is not None else
                                              f"; rows up to t = {end:g} s" if result.n_rows else ""))
    return 0


def figure_title(system_name: str, args: argparse.Namespace) -> str:
    """What was run: the system, its parameter set (or the SSD's own bindings), the variant and any --set."""
    parts = [f"system {system_name}"]
    parts.append(f"parameter set {Path(args.parameter_set).stem}" if args.parameter_set else "the SSD's own bindings")
    if args.variant:
        parts.append(f"variant {args.variant}")
    if args.overrides:
        parts.append("--set " + ", ".join(args.overrides))
    return ", ".join(parts)


def _per_input(item: str):
    from ..master import Extrapolation

    name, sep, mode = item.partition("=")
    modes = {m.value: m for m in Extrapolation}
    if not sep or not name.strip() or mode.strip() not in modes:
        raise OptionError(f"--extrapolate-input {item!r}: expected COMPONENT.VARIABLE=MODE with MODE one of "
                          f"{', '.join(modes)}")
    return name.strip(), modes[mode.strip()]
