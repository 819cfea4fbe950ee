"""Run a batch's rows on ``dask.distributed`` and write ``summary.csv``.

By default a ``LocalCluster`` of worker processes (one per core, one thread each:
the CAD kernel is neither thread-safe nor releases the GIL); ``scheduler``
sends the same tasks to an existing Dask cluster (its workers must see ``out``
at the same path). Rows already complete for the same inputs are skipped without
a worker; invalid rows fail without one.
"""
from __future__ import annotations

import contextlib
import csv
import io
import logging
import os
import warnings
from pathlib import Path

from handcad.batch.task import FIGURES, complete, run_row
from handcad.core.errors import HandcadError, InputError, cut
from handcad.core.fileio import write_text_atomic

SUMMARY = "summary.csv"
COLUMNS = ("name", "status", "reason", *FIGURES, "wall_s")
CONNECT_TIMEOUT_S = 10


def summary_text(results: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in results:
        w.writerow(["" if r.get(c) is None else r.get(c) for c in COLUMNS])
    return buf.getvalue()


def format_table(results: list[dict]) -> str:
    """The summary as an aligned text table (what ``handcad batch`` prints at the end)."""
    def fmt(r, c):
        v = r.get(c)
        if v is None:
            return "-"
        if c in ("J", "hand_mass_g"):
            return f"{v:,.0f}"
        if c in ("d_max_obj_mm", "cost_usd", "wall_s"):
            return f"{v:.1f}"
        return cut(str(v), 160)
    cells = [COLUMNS] + [tuple(fmt(r, c) for c in COLUMNS) for r in results]
    w = [max(len(row[i]) for row in cells) for i in range(len(COLUMNS))]
    order = [0, 1, *range(3, len(COLUMNS)), 2]                 # the reason last: it is long
    return "\n".join("  ".join(row[i].ljust(w[i]) if i != 2 else row[i] for i in order).rstrip() for row in cells)


@contextlib.contextmanager
def _client(workers: int, scheduler: str | None):
    """A Client of the given scheduler, or of a LocalCluster that is shut down with it."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as err:
            raise InputError("--scheduler", scheduler, f"must be the address of a running Dask scheduler "
                             f"({type(err).__name__}: {cut(str(err), 120)})") from None
        with client:
            yield client
        return
    # Dask's own log stays off the user's terminal: a heartbeat that meets the closing scheduler logs an ERROR
    # with a traceback on a loaded machine although every row finished; a row whose worker really dies is
    # reported as that row's failure ("worker lost: ...") in summary.csv and on stderr.
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    with warnings.catch_warnings():           # "port 8787 in use": its health page moves to a free port
        warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
        try:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=logging.CRITICAL)
        except Exception as err:
            raise HandcadError(f"batch: the local Dask cluster of {workers} worker(s) did not start "
                               f"({type(err).__name__}: {cut(str(err), 200)})") from None
    with cluster, Client(cluster) as client:
        yield client


def _failed(row, reason: str) -> dict:
    return {"name": row.name, "status": "failed", "reason": reason, **{k: None for k in FIGURES}, "wall_s": 0.0}


def run_batch(rows, out, *, workers: int | None = None, scheduler: str | None = None, on_row=None) -> list[dict]:
    """Every row's result, in file order; ``summary.csv`` in ``out`` is rewritten as rows finish.

    ``on_row(result)`` is called as each row finishes (skipped and invalid rows first).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[int, dict] = {}
    todo = []
    report = on_row or (lambda r: None)

    def done(row, res):
        results[row.line] = res
        write_text_atomic(out / SUMMARY, summary_text([results[r.line] for r in rows if r.line in results]))
        report(res)

    for row in rows:
        if row.inputs is None:
            done(row, _failed(row, row.error))
        elif (figures := complete(out / row.name, row.inputs)) is not None:
            done(row, {"name": row.name, "status": "skipped", "reason": "complete for the same inputs",
                       **figures, "wall_s": 0.0})
        else:
            todo.append(row)
    if todo:
        from distributed import as_completed

        n = max(1, min(workers or os.cpu_count() or 1, len(todo)))
        with _client(n, scheduler) as client:
            futures = {client.submit(run_row, row.inputs, str(out / row.name), key=f"handcad-row-{row.line}",
                                     pure=False): row for row in todo}
            for fut in as_completed(futures):
                row = futures[fut]
                try:
                    res = fut.result()
                except Exception as err:         # the worker died (killed, out of memory): this row only
                    res = _failed(row, cut(f"worker lost: {type(err).__name__}: {err}", 300))
                done(row, res)
    return [results[r.line] for r in rows]
