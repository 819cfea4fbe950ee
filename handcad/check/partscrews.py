"""The screws a part set without an assembly record still records on its parts (the ``fastenings`` meta: the v2
digits' clamp, palm, hub, horn and tension screws, the servo mounts' wall screws), measured on the meshes as a record's are
(:func:`handcad.check.screws.screw_geometry`: engagement, tip clearance, floor, shank, head and bearing).

A digit's screw into "palm_back" goes into the palm piece that holds its socket, ``palm_upper``. The driver's
access (``tool_access``) needs the record's assembly order and is not checked here. A screw naming a part the
set does not hold fails (``fastening``).
"""
from __future__ import annotations

from handcad.check.record import RecordError, read_fastening
from handcad.check.report import Report
from handcad.check.screws import screw_geometry
from handcad.core.partset import hosted


def part_screw_records(model) -> list[tuple[str, dict]]:
    """(where, record) of every screw fastening in the parts' meta, hosts renamed, in part-name order."""
    out = []
    for name, g in sorted(model.parts.items()):
        for i, rec in enumerate(g.meta.get("fastenings") or []):
            if isinstance(rec, dict) and rec.get("kind") == "screw":
                out.append((f"parts.{name}.fastenings[{i}]", hosted(rec)))
    return out


def parts_screw_checks(model, limits) -> Report:
    rep = Report()
    for where, rec in part_screw_records(model):
        try:
            f = read_fastening(rec, where)
        except RecordError as err:
            rep.add("fastening", (str(rec.get("id", where)),), False, None, "a screw record", "", f"malformed: {err}")
            continue
        missing = [n for n in (*f.joins, f.screw.into) if n not in model.parts]
        if missing:
            rep.add("fastening", (f.id,), False, None, "its parts", "", f"names parts the set does not hold: {', '.join(missing)}")
            continue
        rep.extend(screw_geometry(f, model, limits))
    return rep
