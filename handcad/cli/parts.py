"""``handcad parts`` and ``handcad export``: build, check and write a design's part set, and say what was written."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from handcad.cli.design import after_optimizing, design_arg, optimize_progress
from handcad.core.frames import SIDES
from handcad.core.options import SEED, whole
from handcad.parts.params import DIGITS_VERSIONS, PartParams


def register(subparsers) -> None:
    m = subparsers.add_parser("parts", help="optimize (or reuse) and export a user's part set (make parts)")
    m.add_argument("--user", default="adult", help="profile name, default adult (handcad profiles lists them)")
    m.add_argument("--seed", type=SEED, default=0, help="random seed of the optimization (default 0)")
    m.add_argument("--side", choices=SIDES, default=None,
                   help="the hand to build: right or left (its mirror image); default OUT/opt.json's, else right")
    m.add_argument("--redo", action="store_true", help="optimize again even if OUT/opt.json exists")
    m.add_argument("--out", required=True, help="the export folder to write, e.g. out/adult")
    m.add_argument("--force", action="store_true", help="publish even if checks fail")
    m.add_argument("--slice", action="store_true", help="also slice every STL with PrusaSlicer (grams, time)")
    m.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    m.set_defaults(func=cmd_parts)

    x = subparsers.add_parser("export", help="build, check and write the part set of a design")
    x.add_argument("--params", required=True, help="'paper' or a design file, e.g. out/adult/opt.json")
    x.add_argument("--side", choices=SIDES, default=None,
                   help="build this side (right or left, the mirror image); default the design file's own")
    x.add_argument("--out", required=True, help="the export folder to write (replaced only if every check passes)")
    x.add_argument("--force", action="store_true", help="publish even if checks fail")
    x.add_argument("--slice", action="store_true", help="also slice every STL with PrusaSlicer (grams, time)")
    x.add_argument("--digits", type=whole(min(DIGITS_VERSIONS), max(DIGITS_VERSIONS)), default=1,
                   help="1: today's fingers and thumb (default); 2: the v2 digits, screwed into the palm's sockets and "
                        "onto the abduction horn, with tip tensioners and pads (issue 13: the palm's side is not done)")
    x.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    x.set_defaults(func=cmd_export)


def _note(msg: str) -> None:
    print(f"handcad: note: {msg}", file=sys.stderr)


def cmd_parts(args) -> int:
    from handcad.export.folder import prepare_out
    from handcad.export.buildable import export_accept
    from handcad.optimize.run import design_for_user

    prepare_out(args.out)                                  # before minutes of optimizing
    side = args.side or _existing_side(Path(args.out))
    callback, finish = optimize_progress(not args.quiet)
    exporting = export_accept(lambda d: export_set_staged(d, args.out, force=args.force, slice=args.slice,
                                                          quiet=args.quiet),
                              **({"label": "handcad.parts.buildable.refusal (export forced)"} if args.force else {}))
    accept, finished = after_optimizing(exporting, finish, quiet=args.quiet)
    design = design_for_user(args.user, args.seed, args.redo, Path(args.out), progress=callback, note=_note,
                             accept=accept, side=side)
    finished()
    m = exporting.manifest
    if m is None:                                          # OUT/opt.json was reused: exported as it is
        from handcad.check.report import ChecksFailed
        try:
            m = export_set_staged(design, args.out, force=args.force, slice=args.slice, quiet=args.quiet)
        except ChecksFailed:
            _note(f"{Path(args.out) / 'opt.json'} was reused as it is; --redo (make parts REDO=1) optimizes again "
                  "and publishes the GA's best design whose checks pass")
            raise
    return report_written(m, args.out)


def _existing_side(out: Path) -> str:
    """The side of an existing OUT/opt.json (so a re-run without --side keeps a left hand left), else right."""
    try:
        return json.loads((out / "opt.json").read_text(encoding="utf-8")).get("side") or "right"
    except (OSError, ValueError, AttributeError):
        return "right"                     # no file, or one design_for_user refuses with its own message


def cmd_export(args) -> int:
    from handcad.design.profile import check_supported
    from handcad.export.folder import prepare_out

    prepare_out(args.out)
    if args.params != "paper":                 # a hand outside the supported range: refused before its constraints
        from handcad.design import schema as D
        pr = D.load(Path(args.params)).profile
        check_supported(pr.hand_length_mm, pr.hand_breadth_mm, source=args.params, prefix="profile.")
    design = design_arg(args.params)
    if args.side is not None:
        design = design.with_(side=args.side)
    from handcad.check.report import ChecksFailed
    params = None if args.digits == 1 else PartParams(digits_version=args.digits)
    try:
        return export_and_report(design, args.out, force=args.force, slice=args.slice, quiet=args.quiet, params=params)
    except ChecksFailed:
        hint = layout_judged_hint(design, args.params)
        if hint:
            print(hint, file=sys.stderr)
        raise


def layout_judged_hint(design, source) -> str | None:
    """What to do when the export refuses a design that only the parts layout judged (``handcad optimize``
    writes those: ``optimizer.buildable.checked_by`` is :func:`handcad.parts.buildable.refusal`'s name); None for
    any other design (the paper's, one the export's checks already judged)."""
    from handcad.optimize.run import judge_of
    from handcad.parts.buildable import refusal
    b = (design.optimizer or {}).get("buildable") or {}
    if b.get("checked_by") != judge_of(refusal):
        return None
    return (f"handcad: note: {source} is the GA's best member the parts layout takes (handcad optimize judges by "
            "the layout only, optimizer.buildable); handcad parts --user NAME, make parts, or handcad batch with this "
            "hand as one row also let the export's checks judge, and publish the GA's next best member whose set "
            "passes")


def print_open_gaps(checks: dict) -> None:
    """Warn on stderr of every open gap of a manifest's ``checks`` (handcad.check.gaps)."""
    from handcad.check.report import gap_lines
    lines = gap_lines(checks.get("checks", ()))
    if lines:
        print("handcad: warning: this part set does not yet meet every builder's claim (known gaps, tracked by "
              "the issues named):", file=sys.stderr)
    for line in lines:
        print(line, file=sys.stderr)


def export_and_report(design, out, force: bool = False, slice: bool = False, quiet: bool = False, params=None) -> int:
    """Build, check and write the full part set of a design into ``out`` (atomically); print what was written.

    Exit status: 0 published with every check passed or covered by a known gap
    (each printed as a warning); 1 a check failed (nothing
    published, the previous folder left as it was; with ``force`` published
    anyway, the failures recorded in the manifest). ``slice`` also runs PrusaSlicer
    on every STL (grams and print time in the BOM and checklist).
    """
    return report_written(export_set_staged(design, out, force=force, slice=slice, quiet=quiet, params=params), out)


def export_set_staged(design, out, force: bool = False, slice: bool = False, quiet: bool = False, params=None) -> dict:
    """:func:`handcad.export.folder.export_set` with the default writers and a line (or bar) per stage; the
    manifest. Raises :class:`handcad.check.report.ChecksFailed` when a check fails (unless ``force``)."""
    from handcad.core.progress import Stages
    from handcad.export.folder import export_set
    from handcad.export.writers import DEFAULT_WRITERS

    stages = Stages("export", ("build parts", "write parts", "check", *("x" for _ in DEFAULT_WRITERS), "publish"),
                    enabled=not quiet)
    try:
        m = export_set(design, Path(out), force=force, writers=DEFAULT_WRITERS, slice=slice, progress=stages,
                       params=params)
    except BaseException:
        stages.close()
        raise
    stages.done()
    return m


def report_written(m: dict, out) -> int:
    """Print what an export wrote (files, parts, checks, open gaps); the exit status (see export_and_report)."""
    c = m["checks"]
    n_files = len(m["files"]) + 1          # + the manifest itself
    printed = sum(1 for p in m["parts"] if p.get("file"))
    n_open = c.get("n_open", 0)
    print(f"wrote {out}: {n_files} files, {printed} printed parts; "
          f"{c['n_checks'] - c['n_failed'] - n_open} of {c['n_checks']} checks passed"
          + (f", {n_open} open (known gaps)" if n_open else ""))
    print_open_gaps(c)
    if not c["ok"]:
        print(f"handcad: warning: published with --force although {c['n_failed']} check(s) failed "
              f"(see {Path(out) / 'manifest.json'})", file=sys.stderr)
        return 1
    return 0
