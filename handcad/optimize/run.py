"""The design run: profile -> 2D CEM per finger (Algorithm 1) -> 3D GA (Algorithm 2) -> HandDesign.

Pure functions of their inputs and seed; the design file is written atomically.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from handcad.core.errors import HandcadError, InputError, cut
from handcad.core.frames import SIDES
from handcad.design import objective as H
from handcad.design import profile as P
from handcad.design import schema as D
from handcad.design.context import context_of, load_design, resolve_profile
from handcad.optimize.cem import CEMSettings
from handcad.optimize.fingers import optimize_finger
from handcad.optimize.ga import GASettings, ga

BUDGET_SCALE_RANGE = (0.01, 100.0)


def hand_picked(prof: P.Profile) -> D.HandDesign:
    """The GA's hand-picked member: the paper's Table III, lengths scaled to the profile."""
    paper = D.paper_design()
    s = prof.length_scale
    a, t = paper.arc, paper.thumb
    return paper.with_(
        arc=D.Arc(rx=a.rx * s, ry=a.ry * s, rz=a.rz * s, dx=a.dx * s, dy=a.dy * s, dz=a.dz * s,
                  theta_min=a.theta_min, theta_max=a.theta_max),
        thumb=D.Thumb(theta_2t=t.theta_2t, theta_4t=t.theta_4t, l_1t=t.l_1t * s, l_2t=t.l_2t * s, l_3t=t.l_3t * s))


def optimize(prof: P.Profile, seed: int = 0, budget_scale: float = 1.0, progress=None, accept=None,
             side: str = "right") -> D.HandDesign:
    """Algorithm 1 for each finger, then Algorithm 2 over the 16 parameters of Table II.

    The design returned is exactly what its opt.json holds (:func:`handcad.design.schema.canonical`):
    building from it or from the file gives the same bytes.

    ``progress(done, total, j_best)`` is called after each GA generation when given.

    ``accept(design) -> None | str`` (the parts stage's :func:`handcad.parts.buildable.refusal`, given by the
    commands) makes the run return only a design the parts stage can build: the GA's best member it takes,
    else the next of its ranked members (:func:`_first_buildable`); without it, the GA's best.

    ``side`` (right or left) is recorded in the design; the model and J do not depend on it (a left hand is
    the right one mirrored), so both sides of a profile and seed get the same numbers.
    """
    if side not in SIDES:
        raise InputError("side", side, f"must be one of {', '.join(SIDES)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**32:
        raise InputError("seed", seed, "must be a whole number in 0..4294967295")
    if not (np.isfinite(budget_scale) and BUDGET_SCALE_RANGE[0] <= budget_scale <= BUDGET_SCALE_RANGE[1]):
        raise InputError("budget_scale", budget_scale, f"must be in {BUDGET_SCALE_RANGE[0]:g}..{BUDGET_SCALE_RANGE[1]:g}")
    cem_s = CEMSettings(n_iter=max(1, round(CEMSettings.n_iter * budget_scale)))
    ga_s = GASettings(n_iter=max(1, round(GASettings.n_iter * budget_scale)))
    fingers, finger_j = {}, {}
    for i, f in enumerate(P.FINGERS):
        l1, l2, j, _ = optimize_finger(prof.fingers[f], prof.human_ranges, prof.ranges,
                                       np.random.default_rng([seed, 1, i]), cem_s)
        fingers[f] = D.FingerLinks(l1=float(l1), l2=float(l2))
        finger_j[f] = float(j)
    start = hand_picked(prof).with_(name=prof.name, fingers=fingers, pinky=prof.pinky,
                                    joint_ranges=prof.ranges, profile=D.profile_ref(prof))
    ctx = context_of(start, prof)
    B = H.bounds_array(prof.ga_bounds)
    rng = np.random.default_rng([seed, 2])
    x0 = H.to_vector(start)
    members = []
    if np.all((x0 >= B[:, 0]) & (x0 <= B[:, 1])) and H.feasible(x0[None], ctx)[0]:
        members.append(H.to_unit(x0, B))
    P0 = np.vstack(members + [H.sample_feasible(ga_s.k - len(members), B, ctx, rng)])
    objective = lambda U: H.evaluate(H.from_unit(U, B), ctx)["J"]
    feasible = lambda U: H.feasible(H.from_unit(U, B), ctx)
    res = ga(objective, feasible, P0, rng, ga_s, progress=progress)
    meta = {"name": "cem+ga", "seed": int(seed), "budget_scale": float(budget_scale),
            "hand_picked_member": bool(members),
            "cem": {"k": cem_s.k, "k_e": cem_s.k_e, "epsilon": cem_s.epsilon, "N": cem_s.n_iter,
                    "sigma0": cem_s.sigma0_scale},
            "ga": {"k": ga_s.k, "k_p": ga_s.k_p, "alpha": ga_s.alpha, "C": ga_s.crossover,
                   "mu": ga_s.mutation, "N": ga_s.n_iter},
            "bounds": {p: list(v) for p, v in prof.ga_bounds.items()},
            "finger_J_mm2": finger_j, "ga_children_generated": int(res.attempts)}

    def design_of(u, extra=None):
        d = H.from_vector(start, H.from_unit(u, B))
        rep = H.report(d, ctx)
        return D.canonical(d.with_(
            side=side, optimizer={**meta, **(extra or {})},
            objective={"J": rep["J"], "d_max_obj_mm": rep["d_max_obj_mm"], "l_int_mm": rep["l_int_mm"],
                       "d_max_obj_mm_by_finger": rep["d_max_obj_mm_by_finger"]}))

    if accept is None:
        return design_of(res.u_best)
    return _first_buildable(design_of, res, accept, prof)


def judge_of(accept) -> str:
    """Who judged a design (``optimizer.buildable.checked_by``): ``accept.label``, else its name."""
    return getattr(accept, "label", None) or f"{accept.__module__}.{accept.__qualname__}"


def _first_buildable(design_of, res, accept, prof) -> D.HandDesign:
    """The repair step: the best of the GA's ranked members (best first) that ``accept`` takes.

    ``accept(design) -> None | str`` is the parts stage's own test (why it cannot build the design, or None);
    each design it is given is the one returned, its ``optimizer.buildable`` recording its rank and why the
    better ones were refused (``accept.label``, else its name, says who judged)."""
    refused = []
    by = judge_of(accept)
    for rank, (u, j) in enumerate(zip(res.ranked, res.ranked_j)):
        design = design_of(u, {"buildable": {"checked_by": by, "rank": rank, "refused": list(refused)}})
        why = accept(design)
        if why is None:
            return design
        refused.append({"rank": rank, "J": round(float(j), 3), "reason": cut(" ".join(str(why).split()), 400)})
    raise InputError("design", prof.name, f"none of the GA's {len(refused)} best distinct designs can be built: "
                     + "; ".join(f"#{r['rank']} {r['reason']}" for r in refused[:3]))


def design_for_user(user: str, seed: int, redo: bool, out: Path, progress=None, note=None, accept=None,
                    side: str = "right") -> D.HandDesign:
    """Reuse ``out/opt.json`` when it was made for this profile, seed and side, else optimize.

    An unreadable or invalid ``out/opt.json`` is refused (an :class:`InputError`) unless
    ``redo``; one made for another profile or seed is re-optimized, said through ``note``.
    """
    prof = resolve_profile(user)
    existing = Path(out) / "opt.json"
    if existing.exists() and not redo:
        try:
            design = load_design(existing)
        except HandcadError as err:
            raise InputError("design", str(existing), f"unusable ({err}); fix or remove it, or give --redo to "
                             "optimize again") from None
        made_for = (design.profile.name, (design.optimizer or {}).get("seed"), design.side)
        if made_for == (prof.name, seed, side) and np.isclose(design.profile.hand_length_mm, prof.hand_length_mm):
            return design
        if note:
            note(f"{existing} was made for profile {made_for[0]} seed {made_for[1]} side {made_for[2]}; optimizing "
                 f"{prof.name} seed {seed} side {side}")
    return optimize(prof, seed=seed, progress=progress, accept=accept, side=side)
