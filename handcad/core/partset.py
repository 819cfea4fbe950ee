"""What a part set is made of: the contract between the builders (:mod:`handcad.parts`), which make the
parts and their meta, and the readers (:mod:`handcad.check`, :mod:`handcad.export`).

Part families and materials, which families bend (they are drawn straight and left out of the
rigid-body motion checks), and the routing rules both sides apply.
"""
from __future__ import annotations

FAMILIES = ("finger_shell", "flexure", "pet_insert", "thumb", "palm", "servo_mount", "pulley", "wrist_bay", "servo")
MATERIALS = ("pla", "tpu", "pet", "bought")
PRINTABLE = ("pla", "tpu")                        # materials printed from an STL
DEFORMABLE_FAMILIES = ("flexure", "pet_insert")   # modelled straight: they bend with the joints, never rigid
ENTRY_MIN_ANGLE_DEG = 15.0                        # a cable meets the face of its entry hole at least this steeply


def is_deformable(part) -> bool:
    """Does a part (a built part, or a part read back) bend with the joints? Its family, or its meta says so."""
    return part.family in DEFORMABLE_FAMILIES or bool(part.meta.get("deformable"))

NO_RECORD = "absent"          # a part set without an assembly record (the manifest has no "assembly" key)
HOSTS = {"palm_back": "palm_upper"}     # a digit's outside part -> the part of the set that is it


def hosted(rec: dict) -> dict:
    """A digit's fastening record with its outside parts (:data:`HOSTS`) named as the set's parts."""
    out = dict(rec, joins=[HOSTS.get(n, n) for n in rec["joins"]])
    if "screw" in rec:
        s = dict(rec["screw"], into=HOSTS.get(rec["screw"]["into"], rec["screw"]["into"]))
        s["clearance"] = [HOSTS.get(n, n) for n in s["clearance"]]
        out["screw"] = s
    return out


def fastener_counts(meta: dict, quantity: int = 1) -> dict[str, int]:
    """The screws a part receives, as the BOM counts and names them: ``"screw:<key>:<length>"`` -> count, from
    ``meta["fasteners"]`` ({key: n}) and ``meta["fastener_lengths"]`` ({key: {length: n}}); a screw whose
    length the part does not give is ``"screw:<key>:0"`` (the catalogue's default length)."""
    out = {}
    lengths = meta.get("fastener_lengths") or {}
    for key, n in (meta.get("fasteners") or {}).items():
        by_len = {float(L): m for L, m in (lengths.get(key) or {}).items()}
        for L, m in by_len.items():
            out[f"screw:{key}:{L:g}"] = out.get(f"screw:{key}:{L:g}", 0) + m * quantity
        rest = n - sum(by_len.values())
        if rest > 0:
            out[f"screw:{key}:0"] = out.get(f"screw:{key}:0", 0) + rest * quantity
    return out
