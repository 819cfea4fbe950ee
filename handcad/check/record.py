"""The assembly record of a part set (``manifest["assembly"]``, written by the parts stage) read into
typed objects; a malformed record is a :class:`RecordError` naming the field.

Every point is in world coordinates at the open pose (mm), every axis a unit vector (normalised here);
``body`` names a rigid body of ``poses.body_transforms``. Rule for folders without a record:
``"assembly"`` absent is a failure (one row ``assembly``: "no assembly record"); ``"assembly": null``
says explicitly that the set has none (stand-in sets of tests): the assembly checks are not run and
one ``ok`` row says so.

Record (see :func:`read_assembly` for the exact fields):
``root`` (a name or a list), ``steps`` [{id, title, parts, bought, fastenings, text, explode}],
``fastenings`` [{id, kind: screw | snap | captive | horn, joins, step, screw | snap | captive}],
``slots``, ``tendons``, ``flexures``, ``moduli_mpa``, ``envelope``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handcad.core.errors import HandcadError
from handcad.core.partset import NO_RECORD

ABSENT = NO_RECORD                 # Model.assembly when the manifest has no "assembly" key
SCREW_RULES = ("tap", "horn", "nut", "insert")
KINDS = ("screw", "snap", "captive", "horn", "pin", "bag")   # pin: a printed pin through both parts; bag: the servo's
#                                                             # accessory-bag screws (its tabs), not measured
JOINTS = ("base", "distal", "flexion")     # flexion: the thumb's one joint


class RecordError(HandcadError):
    def __init__(self, path: str, value, allowed: str):
        self.path = path
        shown = repr(value)
        super().__init__(f"{path} = {shown[:60] + '...' if len(shown) > 60 else shown}: {allowed}")


class _R:
    """A dict of the record with the path it came from, for messages."""

    def __init__(self, data, path: str):
        if not isinstance(data, dict):
            raise RecordError(path, data, "an object")
        self.d, self.path = data, path

    def at(self, key) -> str:
        return f"{self.path}.{key}"

    def get(self, key, default=None):
        return self.d.get(key, default)

    def req(self, key):
        if key not in self.d:
            raise RecordError(self.at(key), None, "missing")
        return self.d[key]

    def num(self, key, default=None, positive=False) -> float:
        v = self.req(key) if default is None else self.d.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            raise RecordError(self.at(key), v, "a finite number")
        if positive and not v > 0:
            raise RecordError(self.at(key), v, "must be > 0")
        return float(v)

    def name(self, key) -> str:
        v = self.req(key)
        if not isinstance(v, str) or not v:
            raise RecordError(self.at(key), v, "a part or body name")
        return v

    def names(self, key, allow_one=False) -> tuple:
        v = self.d.get(key, [])
        if allow_one and isinstance(v, str):
            v = [v]
        if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
            raise RecordError(self.at(key), v, "a list of names")
        return tuple(v)

    def vec(self, key, normal=False) -> np.ndarray:
        v = self.req(key)
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            a = np.zeros(0)
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            raise RecordError(self.at(key), v, "three finite numbers")
        if normal:
            n = float(np.linalg.norm(a))
            if not n > 1e-9:
                raise RecordError(self.at(key), v, "a non-zero direction")
            a = a / n
        return a

    def sub(self, key, optional=False):
        v = self.d.get(key)
        if v is None and optional:
            return None
        return _R(v, self.at(key))

    def items(self, key) -> list:
        v = self.d.get(key, [])
        if not isinstance(v, list):
            raise RecordError(self.at(key), v, "a list")
        return [_R(x, f"{self.at(key)}[{i}]") for i, x in enumerate(v)]


@dataclass(frozen=True)
class Screw:
    key: str
    d: float
    length: float
    head_d: float
    head_h: float
    seat: np.ndarray
    axis: np.ndarray          # from the seat into the material
    body: str
    clearance: tuple
    into: str
    rule: str
    pilot_d: float
    clear_d: float
    engagement_min: float
    tip_clearance_min: float
    floor_min: float
    driver_d: float

    @property
    def tip(self) -> np.ndarray:
        return self.seat + self.length * self.axis

    @property
    def head_top(self) -> np.ndarray:
        return self.seat - self.head_h * self.axis


@dataclass(frozen=True)
class Fastening:
    id: str
    kind: str
    joins: tuple
    step: str
    screw: Screw | None = None
    snap: dict | None = None          # part, host (tuple), pull, min_overlap_mm, body
    captive: dict | None = None       # part, cage (tuple), body, held_by (a screw's id through the part, or "")


@dataclass(frozen=True)
class Step:
    id: str
    title: str
    parts: tuple
    bought: tuple                     # (item, quantity)
    fastenings: tuple


@dataclass(frozen=True)
class Slot:
    id: str
    part: str
    host: str
    fit: str
    min_mm: float
    max_mm: float
    insert: np.ndarray


@dataclass(frozen=True)
class Guide:
    radius: float
    part: str
    centre: np.ndarray
    axis: np.ndarray


@dataclass(frozen=True)
class Anchor:
    part: str
    a: np.ndarray
    b: np.ndarray
    d: float


@dataclass(frozen=True)
class Tendon:
    id: str
    servo: str
    cable_d: float
    mu: float
    mu_source: str
    points: tuple                     # np arrays, world at the open pose
    bodies: tuple
    guides: tuple                     # Guide or None per point
    anchor_pulley: Anchor | None
    anchor_tip: Anchor | None
    tensioner: dict | None            # part, host, axis, travel_mm, need_mm, body
    abduction_invariant: bool


@dataclass(frozen=True)
class Flexure:
    digit: str
    joint: str
    z_mm: float
    free_length_mm: float
    strip: str
    pet: str | None
    frame: np.ndarray                 # 4x4, digit frame -> world


@dataclass(frozen=True)
class Assembly:
    roots: tuple
    steps: tuple
    fastenings: tuple
    slots: tuple
    tendons: tuple
    flexures: tuple
    moduli_mpa: dict
    envelope: dict | None


def _screw(r: _R) -> Screw:
    rule = r.req("rule")
    if rule not in SCREW_RULES:
        raise RecordError(r.at("rule"), rule, f"one of {', '.join(SCREW_RULES)}")
    return Screw(key=str(r.get("key", "")), d=r.num("d_mm", positive=True), length=r.num("length_mm", positive=True),
                 head_d=r.num("head_d_mm", positive=True), head_h=r.num("head_h_mm", positive=True),
                 seat=r.vec("seat"), axis=r.vec("axis", normal=True), body=r.name("body"),
                 clearance=r.names("clearance"), into=r.name("into"), rule=rule,
                 pilot_d=r.num("pilot_d_mm", positive=True), clear_d=r.num("clear_d_mm", positive=True),
                 engagement_min=r.num("engagement_min_mm", positive=True),
                 tip_clearance_min=r.num("tip_clearance_min_mm", 0.0), floor_min=r.num("floor_min_mm", 0.0),
                 driver_d=r.num("driver_d_mm", positive=True))


def _fastening(r: _R) -> Fastening:
    kind = r.req("kind")
    if kind not in KINDS:
        raise RecordError(r.at("kind"), kind, f"one of {', '.join(KINDS)}")
    f = dict(id=r.name("id"), kind=kind, joins=r.names("joins"), step=str(r.get("step") or ""))
    if kind == "screw":
        f["screw"] = _screw(r.sub("screw"))
    elif kind == "snap":
        s = r.sub("snap")
        f["snap"] = {"part": s.name("part"), "host": s.names("host", allow_one=True), "pull": s.vec("pull", normal=True),
                     "min_overlap_mm": s.num("min_overlap_mm", positive=True), "body": s.name("body")}
    elif kind == "captive":
        c = r.sub("captive")
        f["captive"] = {"part": c.name("part"), "cage": c.names("cage", allow_one=True), "body": c.name("body"),
                        "held_by": str(c.get("held_by") or "")}
    elif len(f["joins"]) < 2:
        raise RecordError(r.at("joins"), f["joins"], f"a {kind} joins two parts or more")
    return Fastening(**f)


def read_fastening(raw, path: str) -> Fastening:
    """One fastening record (a dict) read as :func:`read_assembly` reads each of a record's; ``path`` names it in
    a :class:`RecordError`."""
    return _fastening(_R(raw, path))


def _anchor(r: _R | None) -> Anchor | None:
    if r is None:
        return None
    return Anchor(part=r.name("part"), a=r.vec("a"), b=r.vec("b"), d=r.num("d_mm", positive=True))


def _tendon(r: _R) -> Tendon:
    pts, bodies, guides = [], [], []
    for p in r.items("points"):
        pts.append(p.vec("p"))
        bodies.append(p.name("body"))
        g = p.sub("guide", optional=True)
        guides.append(None if g is None else Guide(radius=g.num("radius_mm", positive=True), part=g.name("part"),
                                                   centre=g.vec("centre"), axis=g.vec("axis", normal=True)))
    if len(pts) < 2:
        raise RecordError(r.at("points"), len(pts), "at least two points (pulley tangent ... tip anchor)")
    t = r.sub("tensioner", optional=True)
    tens = None if t is None else {"part": t.name("part"), "host": t.names("host", allow_one=True),
                                   "axis": t.vec("axis", normal=True), "travel_mm": t.num("travel_mm", 0.0),
                                   "need_mm": t.num("need_mm", 0.0), "body": t.name("body")}
    return Tendon(id=r.name("id"), servo=str(r.get("servo", "")), cable_d=r.num("cable_d_mm", positive=True),
                  mu=r.num("mu", 0.0), mu_source=str(r.get("mu_source", "")), points=tuple(pts), bodies=tuple(bodies),
                  guides=tuple(guides), anchor_pulley=_anchor(r.sub("anchor_pulley", optional=True)),
                  anchor_tip=_anchor(r.sub("anchor_tip", optional=True)), tensioner=tens,
                  abduction_invariant=bool(r.get("abduction_invariant", False)))


def _flexure(r: _R) -> Flexure:
    joint = r.req("joint")
    if joint not in JOINTS:
        raise RecordError(r.at("joint"), joint, f"one of {', '.join(JOINTS)}")
    try:
        F = np.asarray(r.req("frame"), dtype=float)
    except (TypeError, ValueError):
        F = np.zeros(0)
    if F.shape != (4, 4) or not np.all(np.isfinite(F)):
        raise RecordError(r.at("frame"), r.get("frame"), "a finite 4x4 matrix (digit frame -> world)")
    pet = r.get("pet")
    return Flexure(digit=r.name("digit"), joint=joint, z_mm=r.num("z_mm", 0.0),
                   free_length_mm=r.num("free_length_mm", positive=True), strip=r.name("strip"),
                   pet=pet if isinstance(pet, str) and pet else None, frame=F)


def _step(r: _R) -> Step:
    bought = tuple((str(b.get("item", "")), b.num("quantity", 1.0)) for b in r.items("bought"))
    return Step(id=r.name("id"), title=str(r.get("title", "")), parts=r.names("parts"), bought=bought,
                fastenings=r.names("fastenings"))


def _slot(r: _R) -> Slot:
    return Slot(id=r.name("id"), part=r.name("part"), host=r.name("host"), fit=str(r.get("fit", "")),
                min_mm=r.num("min_mm", 0.0), max_mm=r.num("max_mm", 0.0), insert=r.vec("insert", normal=True))


def _envelope(r: _R | None) -> dict | None:
    if r is None:
        return None
    lim = r.sub("limits")
    return {"palm_parts": r.names("palm_parts"), "wrist_face_z_mm": r.num("wrist_face_z_mm"),
            "mode": str(r.get("mode", "")), "hand_length_mm": r.num("hand_length_mm", positive=True),
            "hand_breadth_mm": r.num("hand_breadth_mm", positive=True), "enforce": bool(r.get("enforce", True)),
            "limits": {k: lim.num(k, positive=True) for k in ("width_ratio", "thickness_mm", "length_ratio",
                                                              "base_to_palm_mm")}}


def read_assembly(raw) -> Assembly:
    """The record of ``manifest["assembly"]`` (a dict); RecordError names the first bad field."""
    r = _R(raw, "assembly")
    roots = r.names("root", allow_one=True)
    if not roots:
        raise RecordError(r.at("root"), r.get("root"), "a root part (or a list of them)")
    mod = r.sub("moduli_mpa", optional=True)
    moduli = {} if mod is None else {k: mod.num(k, positive=True) for k, v in mod.d.items() if k != "sources"}
    return Assembly(roots=roots, steps=tuple(_step(s) for s in r.items("steps")),
                    fastenings=tuple(_fastening(f) for f in r.items("fastenings")),
                    slots=tuple(_slot(s) for s in r.items("slots")),
                    tendons=tuple(_tendon(t) for t in r.items("tendons")),
                    flexures=tuple(_flexure(f) for f in r.items("flexures")),
                    moduli_mpa=moduli, envelope=_envelope(r.sub("envelope", optional=True)))
