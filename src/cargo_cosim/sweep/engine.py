"""Run the cases of a sweep on ``dask.distributed``: a local cluster of worker processes, or a given scheduler.

Processes, not threads: pythonfmu FMUs share one Python interpreter per process, and the master holds the GIL for
its whole loop, so one case per worker process (``threads_per_worker=1``) is the only layout that scales. Cases are
independent; each result is written to the store the moment it arrives (``as_completed``).
"""

from __future__ import annotations

import contextlib
import logging
import sys
from pathlib import Path
from typing import Callable, Dict, Iterator, List, Optional, Sequence

from ..errors import OptionError
from .cases import Case
from .store import CaseStore
from .worker import SweepSettings, run_case


@contextlib.contextmanager
def dask_client(scheduler: Optional[str], workers: int) -> Iterator[object]:
    """A ``distributed.Client`` on ``scheduler`` (address) or on a new local cluster of ``workers`` processes."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - the sweep extra is missing
        raise OptionError("the envelope needs dask.distributed: pip install 'cargo-cosim[sweep]'") from None
    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise OptionError(f"--scheduler {scheduler!r}: cannot connect ({exc})") from None
        try:
            yield client
        finally:
            client.close()
        return
    if workers < 1:
        raise OptionError(f"--workers {workers}: need at least 1")
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
    )
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def run_sweep(
    settings: SweepSettings,
    cases: Sequence[Case],
    out_dir: Path,
    *,
    scheduler: Optional[str] = None,
    workers: int = 2,
    progress: bool = True,
    on_row: Optional[Callable[[Dict[str, object]], None]] = None,
    retry_failed: bool = True,
    restart: bool = False,
) -> List[Dict[str, str]]:
    """Run every case not yet done in ``out_dir/cases.csv`` (failed ones again unless ``retry_failed`` is False;
    ``restart``: a new sweep in that folder); return all rows (old and new) in case order. The options are
    checked (:func:`~cargo_cosim.sweep.worker.check_settings`) before any case runs."""
    from .store import content_hash
    from .worker import check_settings

    if not cases:
        raise OptionError("no cases to run")
    check_settings(settings, cases)
    options = {"settings": settings.as_dict(), "cases": [c.case_id for c in cases],
               "system_sha256": content_hash(Path(settings.system_path))}
    store = CaseStore(out_dir, options, restart=restart)
    done = store.done_ids(retry_failed)
    todo = [c for c in cases if c.case_id not in done]
    if todo:
        from distributed import as_completed

        with dask_client(scheduler, workers) as client:
            futures = [client.submit(run_case, settings, case, key=f"case-{case.case_id}", pure=False) for case in todo]
            bar = _progress_bar(len(cases), len(done), progress)
            try:
                for future in as_completed(futures):
                    row = future.result()
                    store.append(row)
                    if on_row is not None:
                        on_row(row)
                    if bar is not None:
                        bar.set_postfix_str(f"{row['case_id']} {row['status']}", refresh=False)
                        bar.update(1)
            finally:
                if bar is not None:
                    bar.close()
    store.rewrite_sorted([c.case_id for c in cases])
    return store.rows()


def _progress_bar(total: int, initial: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="case", file=sys.stderr, disable=not sys.stderr.isatty())
