"""``handcad batch HANDS.csv --out DIR``: a clinic's list, each row optimized and exported in parallel."""
from __future__ import annotations

from handcad.core.options import number, whole


def register(subparsers) -> None:
    b = subparsers.add_parser(
        "batch", help="optimize and export every hand of a CSV list into its own folder, in parallel (Dask)",
        description="Each row of HANDS.csv (columns name, hand_length_mm, hand_breadth_mm, optional seed and "
        "side) is optimized and exported into OUT/NAME, in parallel on dask.distributed. OUT/summary.csv gets a "
        "row per person: status (ok, failed, skipped), reason, J, d_max_obj_mm, hand_mass_g, cost_usd, wall_s. "
        "A failing row never stops or damages the others; a re-run skips the rows whose folder is complete for "
        "the same inputs. Exit status 1 if any row failed.")
    b.add_argument("hands", metavar="HANDS.csv", help="the list: name,hand_length_mm,hand_breadth_mm[,seed][,side]")
    b.add_argument("--out", required=True, help="folder of the rows' folders and summary.csv, e.g. out/clinic")
    b.add_argument("--workers", type=whole(1), default=None,
                   help="worker processes of the local cluster (default one per core)")
    b.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (its workers must see --out "
                   "at the same path)")
    b.add_argument("--budget-scale", type=number(), default=1.0,
                   help="multiply the optimizer's iteration budgets by this (default 1; 0.3 is a quick look)")
    b.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    b.set_defaults(func=cmd_batch)


def cmd_batch(args) -> int:
    from handcad.batch.rows import read_rows
    from handcad.batch.run import SUMMARY, format_table, run_batch
    from handcad.core.fileio import preflight
    from handcad.core.progress import Counter

    preflight("--out", args.out, folder=True)
    rows = read_rows(args.hands, budget_scale=args.budget_scale)
    counter = None if args.quiet else Counter("batch", len(rows))

    def on_row(r):
        if counter is not None:
            why = f" ({r['reason']})" if r["status"] == "failed" else ""
            counter.item(f"{r['name']}: {r['status']}{why} in {r['wall_s']:.0f} s", postfix=r["name"])
    try:
        results = run_batch(rows, args.out, workers=args.workers, scheduler=args.scheduler, on_row=on_row)
    finally:
        if counter is not None:
            counter.close()
    print(format_table(results))
    n_failed = sum(r["status"] == "failed" for r in results)
    print(f"wrote {args.out}/{SUMMARY}: {len(results)} rows, {n_failed} failed")
    return 1 if n_failed else 0
