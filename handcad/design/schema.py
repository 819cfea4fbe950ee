"""``HandDesign``: everything ``opt.json`` holds, its schema, load/save and validation.

Lengths in mm, angles in degrees, names from the paper (Tables II and III).
This module validates types and ranges; the paper's constraints (spacing,
palm height, ring x < 0) are checked by :mod:`handcad.design.objective` when a
design is loaded through :func:`handcad.design.context.load_design`.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from handcad.core.errors import InputError
from handcad.core.frames import SIDES
from handcad.core.fileio import json_text, write_text_atomic
from handcad.core.units import CM
from handcad.design.profile import FINGERS, JointRanges, PinkyPlacement

SCHEMA = 1
LENGTH_MAX_MM = 400.0   # no link or radius of a hand is longer than this
ANGLE_MAX_DEG = 360.0


@dataclass(frozen=True)
class FingerLinks:
    l1: float  # proximal robot link, base joint to second joint, mm
    l2: float  # distal robot link, second joint to tip, mm


@dataclass(frozen=True)
class Arc:
    """Eq. 2: the 3D arc of finger bases, radii and offsets in mm, angles in degrees."""
    rx: float
    ry: float
    rz: float
    dx: float
    dy: float
    dz: float
    theta_min: float
    theta_max: float


@dataclass(frozen=True)
class Orientation:
    """Table II: orientation angles of index, middle and ring, degrees."""
    theta_2i: float
    theta_2m: float
    theta_2r: float


@dataclass(frozen=True)
class Thumb:
    theta_2t: float  # constant flexion of the metacarpal, deg
    theta_4t: float  # constant flexion of the distal phalanx, deg
    l_1t: float      # metacarpal, mm
    l_2t: float      # proximal phalanx, mm
    l_3t: float      # distal phalanx, mm


@dataclass(frozen=True)
class ProfileRef:
    name: str
    hand_length_mm: float
    hand_breadth_mm: float
    length_scale: float
    breadth_scale: float


@dataclass(frozen=True)
class HandDesign:
    name: str
    fingers: dict[str, FingerLinks]
    arc: Arc
    orientation: Orientation
    thumb: Thumb
    pinky: PinkyPlacement          # the pinky's manual placement
    joint_ranges: JointRanges      # the robot joint ranges the design was made for
    profile: ProfileRef
    optimizer: dict | None = None   # name, seed, budgets, settings
    objective: dict | None = None   # values reached: J, l_int, d_max_obj
    side: str = "right"             # right or left: a left hand is the right one mirrored x -> -x (core.frames)

    def with_(self, **changes) -> "HandDesign":
        return replace(self, **changes)

    def to_dict(self) -> dict:
        d = {"schema": SCHEMA}
        d.update(asdict(self))
        d["joint_ranges"] = {k: list(v) for k, v in d["joint_ranges"].items()}
        return d


# --- serialisation ---------------------------------------------------------

def dumps(design: HandDesign) -> str:
    """Canonical JSON text: sorted keys, floats rounded to 1e-6 mm/deg, newline at end."""
    return json_text(_rounded(design.to_dict()))


def _rounded(obj):
    if isinstance(obj, float):
        r = round(obj, 6)
        return 0.0 if r == 0 else r
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v) for v in obj]
    return obj


def canonical(design: HandDesign) -> HandDesign:
    """The design exactly as its file holds it (floats rounded as :func:`dumps` rounds them)."""
    return loads(dumps(design))


def save(design: HandDesign, path: Path) -> None:
    """Write the design file atomically (see handcad.core.fileio)."""
    write_text_atomic(Path(path), dumps(design))


def load(path: Path) -> HandDesign:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("params", str(path), "no such file") from None
    except (IsADirectoryError, UnicodeDecodeError) as err:
        raise InputError("params", str(path), f"not a readable JSON text file ({err.__class__.__name__})") from None
    except OSError as err:
        raise InputError("params", str(path), f"cannot be read ({err.strerror or err})") from None
    return loads(text, source=str(path))


def loads(text: str, source: str | None = None) -> HandDesign:
    if not text.strip():
        raise InputError("file", source or "<text>", "the design file is empty", None)
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as err:
        raise InputError("file", source or "<text>", f"malformed JSON at line {err.lineno} column {err.colno}: {err.msg}") from None
    except ValueError as err:  # NaN / Infinity literals
        raise InputError(*err.args, source=source) from None
    return from_dict(data, source=source)


def _reject_constant(name: str):
    raise ValueError("value", name, "must be a finite number (NaN and Infinity are not allowed)")


# --- validation -------------------------------------------------------------

def _number(data: dict, key: str, path: str, lo: float, hi: float, unit: str, src) -> float:
    if key not in data:
        raise InputError(f"{path}{key}", None, f"missing field ({unit}, {lo:g}..{hi:g})", src)
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{path}{key}", v, f"must be a number ({unit}, {lo:g}..{hi:g})", src)
    v = float(v)
    if not math.isfinite(v) or not lo <= v <= hi:
        raise InputError(f"{path}{key}", data[key], f"must be {unit}, {lo:g}..{hi:g}", src)
    return v


def _section(data: dict, key: str, path: str, keys: set[str], src) -> dict:
    if key not in data:
        raise InputError(f"{path}{key}", None, "missing section", src)
    sec = data[key]
    if not isinstance(sec, dict):
        raise InputError(f"{path}{key}", sec, "must be an object", src)
    unknown = sorted(set(sec) - keys)
    if unknown:
        raise InputError(f"{path}{key}.{unknown[0]}", sec[unknown[0]], f"unknown key; allowed: {', '.join(sorted(keys))}", src)
    return sec


def _dataclass_from(cls, data: dict, key: str, src, spec: dict[str, tuple[float, float, str]]):
    names = [f.name for f in fields(cls)]
    sec = _section(data, key, "", set(names), src)
    return cls(**{n: _number(sec, n, f"{key}.", *spec[n], src) for n in names})


_LEN = (0.0, LENGTH_MAX_MM, "a length in mm")
_POS = (1e-3, LENGTH_MAX_MM, "a positive length in mm")
_ANG = (-ANGLE_MAX_DEG, ANGLE_MAX_DEG, "an angle in degrees")
_OFF = (-LENGTH_MAX_MM, LENGTH_MAX_MM, "an offset in mm")
_ORIENT = (-90.0, 90.0, "an angle in degrees")
_THUMB_ANG = (-180.0, 180.0, "an angle in degrees")

TOP_KEYS = {"schema", "name", "fingers", "arc", "orientation", "thumb", "pinky", "joint_ranges",
            "profile", "optimizer", "objective", "side"}


def from_dict(data: object, source: str | None = None) -> HandDesign:
    src = source
    if not isinstance(data, dict):
        raise InputError("design", type(data).__name__, "must be a JSON object", src)
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise InputError(unknown[0], data[unknown[0]], f"unknown key; allowed: {', '.join(sorted(TOP_KEYS))}", src)
    if "schema" not in data:
        raise InputError("schema", None, f"missing field (this handcad reads schema {SCHEMA})", src)
    if data["schema"] != SCHEMA or isinstance(data["schema"], bool):
        raise InputError("schema", data["schema"], f"unsupported schema version; this handcad reads schema {SCHEMA}", src)
    name = data.get("name")
    if not isinstance(name, str) or not name or not name.replace("-", "_").isidentifier():
        raise InputError("name", name, "must be a non-empty identifier (letters, digits, _ and -)", src)

    fsec = _section(data, "fingers", "", set(FINGERS), src)
    fingers = {}
    for f in FINGERS:
        links = _section(fsec, f, "fingers.", {"l1", "l2"}, src)
        fingers[f] = FingerLinks(l1=_number(links, "l1", f"fingers.{f}.", *_POS, src),
                                 l2=_number(links, "l2", f"fingers.{f}.", *_POS, src))
    arc_spec = {k: _POS for k in ("rx", "ry", "rz")} | {k: _OFF for k in ("dx", "dy", "dz")} \
        | {"theta_min": _ANG, "theta_max": _ANG}
    arc = _dataclass_from(Arc, data, "arc", src, arc_spec)
    if not arc.theta_min < arc.theta_max:
        raise InputError("arc.theta_max", arc.theta_max, f"must be greater than arc.theta_min = {arc.theta_min:g}", src)
    orientation = _dataclass_from(Orientation, data, "orientation", src, {k: _ORIENT for k in ("theta_2i", "theta_2m", "theta_2r")})
    thumb = _dataclass_from(Thumb, data, "thumb", src, {"theta_2t": _THUMB_ANG, "theta_4t": _THUMB_ANG,
                                                         "l_1t": _POS, "l_2t": _POS, "l_3t": _POS})
    pinky = _dataclass_from(PinkyPlacement, data, "pinky", src, {"offset_x": _OFF, "offset_y": _OFF, "offset_z": _OFF,
                                                         "theta_2p": _ORIENT})
    jr_names = [f.name for f in fields(JointRanges)]
    jsec = _section(data, "joint_ranges", "", set(jr_names), src)
    ranges = {}
    for n in jr_names:
        if n not in jsec:
            raise InputError(f"joint_ranges.{n}", None, "missing field ([lo, hi] in degrees)", src)
        v = jsec[n]
        if (not isinstance(v, list) or len(v) != 2 or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v)):
            raise InputError(f"joint_ranges.{n}", v, "must be [lo, hi] in degrees", src)
        lo, hi = float(v[0]), float(v[1])
        if not (math.isfinite(lo) and math.isfinite(hi)) or not -180.0 <= lo < hi <= 180.0:
            raise InputError(f"joint_ranges.{n}", v, "must be [lo, hi] with -180 <= lo < hi <= 180 degrees", src)
        ranges[n] = (lo, hi)
    for n in ("finger_proximal", "finger_distal", "thumb_flexion"):
        lo, hi = ranges[n]
        if lo < 0.0 or hi > 180.0:
            raise InputError(f"joint_ranges.{n}", list(ranges[n]), "flexion must lie in 0..180 degrees", src)
    psec = _section(data, "profile", "", {f.name for f in fields(ProfileRef)}, src)
    pname = psec.get("name")
    if not isinstance(pname, str) or not pname:
        raise InputError("profile.name", pname, "must be a non-empty string", src)
    profile = ProfileRef(name=pname,
                         hand_length_mm=_number(psec, "hand_length_mm", "profile.", *_POS, src),
                         hand_breadth_mm=_number(psec, "hand_breadth_mm", "profile.", *_POS, src),
                         length_scale=_number(psec, "length_scale", "profile.", 0.1, 10.0, "a ratio", src),
                         breadth_scale=_number(psec, "breadth_scale", "profile.", 0.1, 10.0, "a ratio", src))
    for key in ("optimizer", "objective"):
        if data.get(key) is not None and not isinstance(data[key], dict):
            raise InputError(key, data[key], "must be an object or null", src)
    side = data.get("side") or "right"         # files written before handed designs (or null) are right hands
    if side not in SIDES:
        raise InputError("side", side, f"must be one of {', '.join(SIDES)}", src)
    return HandDesign(name=name, fingers=fingers, arc=arc, orientation=orientation, thumb=thumb,
                      pinky=pinky, joint_ranges=JointRanges(**ranges), profile=profile,
                      optimizer=data.get("optimizer"), objective=data.get("objective"), side=side)


# --- the paper's design -----------------------------------------------------

def paper_design() -> HandDesign:
    """Table III of the paper (cm and degrees there, converted once here), for the adult profile.

    The pinky placement and joint ranges are handcad's documented choices
    (templates/anatomy.toml): the paper prints neither.
    """
    from handcad.design.profile import load_profile

    prof = load_profile("adult")
    table3_cm = {"index": (4.8, 3.0), "middle": (5.1, 3.8), "ring": (4.9, 3.5), "pinky": (3.9, 2.8)}
    return HandDesign(
        name="paper",
        fingers={f: FingerLinks(l1 * CM, l2 * CM) for f, (l1, l2) in table3_cm.items()},
        arc=Arc(rx=9.6 * CM, ry=2.9 * CM, rz=12.0 * CM, dx=2.2 * CM, dy=0.0 * CM, dz=-0.2 * CM,
                theta_min=80.9, theta_max=125.9),
        orientation=Orientation(theta_2i=6.8, theta_2m=2.3, theta_2r=-1.8),
        thumb=Thumb(theta_2t=38.6, theta_4t=25.0, l_1t=6.0 * CM, l_2t=1.8 * CM, l_3t=3.8 * CM),
        pinky=prof.pinky,
        joint_ranges=prof.ranges,
        profile=profile_ref(prof),
        optimizer={"name": "paper", "source": "Table III of the paper"},
    )


def profile_ref(prof) -> ProfileRef:
    return ProfileRef(name=prof.name, hand_length_mm=prof.hand_length_mm, hand_breadth_mm=prof.hand_breadth_mm,
                      length_scale=prof.length_scale, breadth_scale=prof.breadth_scale)
