"""``handcad optimize`` and ``handcad evaluate``: a design from a profile, and a design's figures."""
from __future__ import annotations

import sys

from handcad.core.frames import SIDES
from handcad.core.options import SEED, number

MEASURING = ("hand length: from the wrist crease (the most distal one, palm side) to the tip of the middle "
             "finger, hand flat; hand breadth: straight across the palm at the knuckles (the metacarpal heads "
             "of index to little finger), thumb excluded. Both in mm.")


def supported_text() -> str:
    """The supported range as the help texts say it (from templates/anatomy.toml)."""
    from handcad.design.profile import supported_range
    r = supported_range()
    (lo, hi), (r_lo, r_hi) = r["hand_length_mm"], r["breadth_ratio"]
    return f"supported: length {lo:g}..{hi:g} mm, breadth {r_lo:g}..{r_hi:g} x the length"


def register(subparsers) -> None:
    o = subparsers.add_parser("optimize", help="optimize a hand for a user profile and write opt.json",
                              description="Optimize a hand (the paper's 2D CEM per finger, then the 3D GA) for a "
                              "named profile or a measured hand and write the design file. Measuring: "
                              f"{MEASURING} {supported_text()}.")
    o.add_argument("--user", default=None, help="profile name (handcad profiles lists them), default adult; "
                   "with --hand-length/--hand-breadth the design's name")
    o.add_argument("--hand-length", type=number(unit="mm"), default=None,
                   help="measured hand length, mm: wrist crease to the middle fingertip")
    o.add_argument("--hand-breadth", type=number(unit="mm"), default=None,
                   help="measured hand breadth, mm: across the knuckles (metacarpal heads), thumb excluded")
    o.add_argument("--seed", type=SEED, default=0, help="random seed, 0..4294967295 (default 0)")
    o.add_argument("--budget-scale", type=number(), default=1.0,
                   help="multiply the paper's iteration budgets (N) by this, default 1")
    o.add_argument("--side", choices=SIDES, default="right",
                   help="the hand: right (default) or left (the mirror image; the same numbers)")
    o.add_argument("-o", "--output", required=True, help="design file to write (opt.json)")
    o.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    o.set_defaults(func=cmd_optimize)

    e = subparsers.add_parser("evaluate", help="constraint margins, l_int, d_max,obj and J of a design")
    e.add_argument("--params", required=True, help="'paper' or a design file (opt.json)")
    e.add_argument("--json", action="store_true", help="print one JSON object")
    e.set_defaults(func=cmd_evaluate)


def design_arg(value: str):
    """``--params``: 'paper' or a design file, loaded and checked against the paper's constraints."""
    from handcad.design.context import load_design
    return load_design(value)


def optimize_progress(enabled: bool = True):
    """``(callback, finish)`` for :func:`handcad.optimize.run.optimize`: a GA bar on a terminal, one line per
    stage (CEM, GA) otherwise."""
    from handcad.core.progress import Counter, Stages, is_terminal

    if not enabled:
        return None, lambda: None
    tty = is_terminal(sys.stderr)
    stages = Stages("optimize", enabled=not tty)
    stages.stage("2D CEM, 4 fingers")
    state = {"bar": None, "j": None}

    def callback(done, total, j_best):
        if state["j"] is None:
            stages.stage(f"3D GA, {total} generations")
            if tty:
                state["bar"] = Counter("optimize: 3D GA", total)
        state["j"] = j_best
        if state["bar"] is not None:
            state["bar"].item(postfix=f"J = {j_best:,.0f} mm^2")

    def finish():
        if state["bar"] is not None:
            state["bar"].close()
        stages.done(f", J = {state['j']:,.0f} mm^2" if state["j"] is not None else "")
    return callback, finish


def cmd_optimize(args) -> int:
    from handcad.core.fileio import preflight
    from handcad.design.context import resolve_profile
    from handcad.design import schema as D
    from handcad.optimize.run import optimize
    from handcad.parts.buildable import refusal

    preflight("--output", args.output)
    prof = resolve_profile(args.user, args.hand_length, args.hand_breadth)
    callback, finish = optimize_progress(not args.quiet)
    accept, finished = after_optimizing(refusal, finish, quiet=args.quiet)
    design = optimize(prof, seed=args.seed, budget_scale=args.budget_scale, progress=callback, accept=accept,
                      side=args.side)
    finished()
    D.save(design, args.output)
    return 0


def after_optimizing(accept, finish, quiet: bool = False):
    """``(accept', finished)``: the repair step's ``accept`` (see :func:`handcad.optimize.run.optimize`) run
    after the optimizer's stage line (``finish``), each refused design said on stderr (unless ``quiet``);
    ``finished()`` ends the stage if ``accept'`` was never called."""
    from handcad.optimize.run import judge_of

    state = {"done": False}

    def end():
        if not state["done"]:
            state["done"] = True
            finish()

    def wrapped(design):
        end()
        why = accept(design)
        if why is not None and not quiet:
            b = design.optimizer["buildable"]
            print(f"handcad: note: the GA's design #{b['rank']} (J = {design.objective['J']:,.0f} mm^2) cannot be "
                  f"built ({why}); trying its next best", file=sys.stderr)
        return why
    wrapped.label = judge_of(accept)
    return wrapped, end


def cmd_evaluate(args) -> int:
    import json

    from handcad.design.context import evaluate_report, format_report
    rep = evaluate_report(design_arg(args.params))
    if args.json:
        print(json.dumps(rep, indent=2, sort_keys=True))
    else:
        print(format_report(rep))
    return 0
