"""Whole-motion clearance, fasteners counted from the CAD, contact gaps, and every optimized profile builds.

Designs: the paper's, the optimized adult and child (``handcad.optimize.run.optimize(..., seed=0)``) and, for the
build test, every profile at the paper's budgets. Each design is built once (the session's
``paper_parts``, ``adult_parts``, ``child_parts`` in conftest.py; the other profiles in a module fixture).
"""
from __future__ import annotations

import time
from collections import Counter

import numpy as np
import pytest

from handcad.check.limits import Limits
from handcad.check.mating import contact_checks
from handcad.check.model import Model, PartGeom
from handcad.check.motion import motion_checks
from handcad.core.catalogue import load_hardware, printer_profile
from handcad.parts import assembly as A
from handcad.parts import build_parts
from handcad.parts.tessellate import tessellate

pytestmark = pytest.mark.slow
PROFILES = ("adult", "child", "teen", "small_adult", "large_adult")
MEASURED = {}


def _build(d):
    t = time.perf_counter()
    parts = build_parts(d)
    return d, {p.name: p for p in parts}, time.perf_counter() - t


@pytest.fixture(scope="module")
def paper(paper_parts):
    return paper_parts


@pytest.fixture(scope="module")
def opt_adult(adult_parts):
    return adult_parts


@pytest.fixture(scope="module")
def opt_child(child_parts):
    return child_parts


@pytest.fixture(scope="module")
def profile_builds(profile_designs, request):
    """Every profile as `make parts USER=<name>` optimizes it, built once: {name: (design, parts | exception,
    seconds)}. (Not the quick budget: some of those designs leave a cable no clear route through the
    wrist bay, and the build then refuses them with an InputError naming the cable holes.)"""
    out = {}
    for name in PROFILES:
        d = profile_designs[name]
        if name in ("adult", "child"):       # the session's builds of the same designs (conftest)
            out[name] = request.getfixturevalue(f"{name}_parts")
            continue
        try:
            out[name] = _build(d)
        except Exception as e:   # reported by the test, per profile
            out[name] = (d, e, 0.0)
    return out


def _model(d, parts):
    """The check's model of a built part set, meshed at the export tolerance, as ``handcad check`` reads it."""
    geoms = {n: PartGeom(n, p.family, p.material, p.quantity, p.body, np.eye(4), p.meta, mesh_world=tessellate(p.shape))
             for n, p in parts.items()}
    contacts = {tuple(sorted(k)): v for k, v in A.contacts(parts.values()).items()}
    return Model(design=d, parts=dict(sorted(geoms.items())), contacts=contacts, printer=printer_profile(None))


@pytest.fixture(scope="module")
def models(request):
    """{which: the check's model} of the built designs, each made once."""
    cache = {}

    def get(which):
        if which not in cache:
            d, parts, _ = request.getfixturevalue(which)
            cache[which] = _model(d, parts)
        return cache[which]
    return get


# --- 1. the whole motion (handcad.check.motion) -------------------------------------------

@pytest.mark.parametrize("which", ["paper", "opt_adult", "opt_child"])
def test_motion_no_collisions(which, models):
    """All four fingers together open -> closed (11 poses) and the thumb over a 5 x 5 abduction x flexion
    grid: no two parts on bodies not meant to touch meet. The optimized designs pass because of the
    optimizer's finger_clearance constraint (without it, converging flexion planes made 14 mm fingers meet
    from ~10 % of the closing motion on). Every finger's distal link keeps the palm's clearance (the pockets
    are the swept region grown by params.part_clearance)."""
    rep = motion_checks(models(which), Limits())
    assert rep.ok, rep.table(only_failures=True)
    assert rep.info["motion"]["poses"] >= 11 + 25
    palm_gaps = [r.figure for r in rep.results if r.name == "finger_palm_gap"]
    MEASURED[(which, "finger_palm")] = min(palm_gaps)
    assert len(palm_gaps) == 4 and min(palm_gaps) >= 0.9, palm_gaps
    finger_gaps = [r.figure for r in rep.results if r.name == "finger_gap"]
    assert len(finger_gaps) == 3 and min(finger_gaps) > 0.0


def test_motion_detects_a_collision(paper):
    """The motion check fails when the palm is not recessed: a box in front of the pinky's base is hit."""
    from handcad.design import kinematics
    from handcad.parts.geometry import box
    d, parts, _ = paper
    b = kinematics.finger_bases(d)["pinky"]
    part = next(iter(parts.values()))
    fake = type(part)("blocker", "palm", "pla", 1, box(b[0] - 3, b[0] + 3, b[1] - 30, b[1] - 20, b[2] - 20, b[2] - 10),
                      "palm", np.eye(4))
    rep = motion_checks(_model(d, {**parts, "blocker": fake}), Limits())
    hits = [r for r in rep.failures() if r.name == "motion_collision"]
    assert hits and all("blocker" in r.parts for r in hits) and any("pinky_link1" in r.note for r in hits)


# --- 2. fasteners counted from the CAD --------------------------------------------------

def _hole_axes(shape, diameter, tol=1e-3):
    """Distinct holes: cylindrical faces of the given diameter grouped by axis, and along one axis by
    overlapping extent (a hole split into several faces counts once; two flanges on one axis count twice)."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Cylinder
    axes = {}
    for f in shape.Faces():
        s = BRepAdaptor_Surface(f.wrapped)
        if s.GetType() != GeomAbs_Cylinder:
            continue
        c = s.Cylinder()
        if abs(2 * c.Radius() - diameter) > tol:
            continue
        loc, dr = c.Axis().Location(), c.Axis().Direction()
        p, u = np.array([loc.X(), loc.Y(), loc.Z()]), np.array([dr.X(), dr.Y(), dr.Z()])
        u = u if (u[np.argmax(np.abs(u))] > 0) else -u
        p = p - np.dot(p, u) * u
        t = [np.dot(np.array(v.toTuple()), u) for v in f.Vertices()] or [0.0]
        axes.setdefault((tuple(np.round(u, 4)), tuple(np.round(p, 2))), []).append((min(t), max(t)))
    holes = []
    for key, spans in axes.items():
        spans.sort()
        end = None
        for a, b in spans:
            if end is None or a > end + 1e-3:
                holes.append((key, a))
                end = b
            else:
                end = max(end, b)
    return holes


@pytest.mark.parametrize("which", ["paper", "opt_child"])
def test_fasteners_match_the_holes(which, request):
    d, parts, _ = request.getfixturevalue(which)
    hw = load_hardware()
    from handcad.core import templates
    keys = set(templates.load("hardware")["screw"]) | {"servo_tab", "servo_horn"}
    totals = Counter()
    fs, ps = hw.finger_screw, hw.palm_screw
    for n, p in parts.items():
        f = p.meta.get("fasteners", {})
        assert set(f) <= keys, (n, f)
        totals.update(f)
        # receiving holes: tapped in printed parts; the pulleys and the thumb hub are screwed to the horn
        if p.family in ("finger_shell", "thumb") and n != "thumb_base":
            assert len(_hole_axes(p.shape, fs.tap_diameter_mm)) == f.get(fs.key, 0), n
        elif p.family == "servo_mount":      # the tab screws' pilots and the wall screws' (from outside the hand)
            assert len(_hole_axes(p.shape, fs.tap_diameter_mm)) == f["servo_tab"] + f.get(fs.key, 0), n
        elif p.family == "pulley" or n == "thumb_base":
            assert len(_hole_axes(p.shape, fs.clearance_diameter_mm)) == f[fs.key] + f["servo_horn"], n
        elif p.family in ("palm", "wrist_bay"):
            assert len(_hole_axes(p.shape, ps.tap_diameter_mm)) == f.get(ps.key, 0), n
        else:
            assert not f, n
    # the clamping screws seen from the other side: one clearance hole per tapped one
    shells_c = sum(len(_hole_axes(p.shape, fs.clearance_diameter_mm)) for p in parts.values()
                   if p.family in ("finger_shell", "thumb") and n != "thumb_base" and p.name.endswith("_dorsal"))
    assert shells_c == sum(p.meta["fasteners"].get(fs.key, 0) for p in parts.values()
                           if p.family in ("finger_shell", "thumb") and p.name.endswith("_palmar"))
    # the lid's screws go into the lower piece's rim: one clearance hole per rim tap
    rim_taps = [h for h in _hole_axes(parts["palm_lower"].shape, ps.tap_diameter_mm)
                if h[1] > parts["palm_lower"].meta["z_split_mm"] - 10]
    assert len(_hole_axes(parts["palm_upper"].shape, ps.clearance_diameter_mm)) == len(rim_taps) >= 3
    MEASURED[(which, "fasteners")] = dict(totals)
    assert totals[fs.key] == 2 * 10 + 2 * 4 + 2 + 2 * 5    # 10 link palmar halves, 4 pulleys, the thumb hub, 5 mounts
    assert totals["servo_tab"] == 10 and totals["servo_horn"] == 5


# --- 3. contacts: the real gap inside the stated range (handcad.check.mating) ---------------

@pytest.mark.parametrize("which", ["paper", "opt_adult", "opt_child"])
def test_contact_gaps_in_range(which, models):
    model = models(which)
    assert len(model.contacts) > 50
    rep = contact_checks(model, Limits())
    assert rep.ok, rep.table(only_failures=True)


# --- 4. every optimized profile builds; 5. fast, one solid each -------------------------------

@pytest.mark.parametrize("name", PROFILES)
def test_every_profile_builds(name, profile_builds):
    d, parts, seconds = profile_builds[name]
    assert not isinstance(parts, Exception), f"{name}: {type(parts).__name__}: {parts}"
    assert len([p for p in parts.values() if p.family == "finger_shell"]) == 16
    for p in parts.values():
        assert len(p.shape.Solids()) == 1 and p.shape.isValid(), (name, p.name)

