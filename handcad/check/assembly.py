"""The checks of a part set's assembly record (:mod:`handcad.check.record`): every fastening's own checks
(screws, snaps, captive parts), then the retention graph over the fastenings that passed, the steps, the
slots' fits, the tendons, the flexures' stiffness and the hand's envelope.

A manifest without ``"assembly"`` fails one row ``assembly`` ("no assembly record"); ``"assembly": null``
(stand-in sets) passes one row saying the checks were not run; a malformed record fails one row naming
the field.
"""
from __future__ import annotations

import numpy as np

from handcad.check import fastening as FA
from handcad.check.envelope import envelope_checks
from handcad.check.record import ABSENT, RecordError, read_assembly
from handcad.check.report import Report
from handcad.check.screws import screw_geometry, tool_access
from handcad.check.stiffness import stiffness_checks
from handcad.check.tendons import tendon_checks

SKIPPED = ("retention, screws, tool access, fits, captive, snap, tendons, stiffness, envelope")


def read_record(raw) -> tuple[object, Report]:
    """(the Assembly, or None) and the row that says why there is none."""
    rep = Report()
    if raw is ABSENT:
        rep.add("assembly", (), False, None, "a record", "", "no assembly record (manifest has no 'assembly')")
        return None, rep
    if raw is None:
        rep.add("assembly", (), True, None, "a record", "", f"'assembly': null in the manifest: not checked ({SKIPPED})")
        return None, rep
    try:
        return read_assembly(raw), rep
    except RecordError as err:
        rep.add("assembly", (), False, None, "a record", "", f"malformed record: {err}")
        return None, rep


def _set_box(model):
    b = np.array([g.mesh_world.bounds for g in model.parts.values() if g.mesh_world is not None])
    return b[:, 0].min(axis=0), b[:, 1].max(axis=0)


def fastening_checks(model, assembly, limits, unknown: set) -> tuple[Report, dict]:
    """Every fastening's own rows, and whether each passed (for the retention graph)."""
    rep, passed = Report(), {}
    box = _set_box(model)
    screws = {f.id: f.screw for f in assembly.fastenings if f.kind == "screw"}
    for f in assembly.fastenings:
        own = Report()
        if any(p in unknown for p in (*f.joins, *FA.fastened_parts(f))):
            own.add("fastening", (f.id,), False, None, "its parts", "", "names a part the set does not hold")
        elif f.kind == "screw":
            own.extend(screw_geometry(f, model, limits))
            own.extend(tool_access(f, model, assembly, limits, box))
        elif f.kind == "snap":
            own.extend(FA.snap_check(f, model, limits))
        elif f.kind == "captive":
            own.extend(FA.captive_check(f, model, limits, screws.get(f.captive.get("held_by", ""))))
        passed[f.id] = own.ok
        rep.extend(own)
    return rep, passed


def assembly_checks(model, limits, poses) -> Report:
    assembly, rep = read_record(getattr(model, "assembly", ABSENT))
    if assembly is None:
        return rep
    names, unknown = FA.name_checks(model, assembly)
    rep.extend(names)
    rows, passed = fastening_checks(model, assembly, limits, unknown)
    rep.extend(rows)
    rep.extend(FA.retention(model, assembly, passed))
    rep.extend(FA.step_checks(model, assembly))
    for slot in assembly.slots:
        if slot.part not in unknown and slot.host not in unknown:
            rep.extend(FA.fit_check(slot, model, limits))
    rep.extend(tendon_checks(model, assembly, limits, poses))
    rep.extend(stiffness_checks(model, assembly, limits))
    rep.extend(envelope_checks(model, assembly))
    return rep
