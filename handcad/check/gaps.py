"""Known gaps: failed checks of the v1 part set that an open issue tracks (``templates/gaps.toml``).

A failed row whose check and parts match a gap becomes *open*: it is not counted as passed, it does not
refuse the export, and every report prints it with its issue. A gap applies only to a set without an
assembly record (the v1 parts) unless it says ``record = true``: a claim the assembly record's own checks
find unmet in the v2 parts, named there with its figure.
"""
from __future__ import annotations

from dataclasses import dataclass
from fnmatch import fnmatchcase

from handcad.core.templates import load


@dataclass(frozen=True)
class Gap:
    check: str
    parts: tuple        # fnmatch patterns; empty: the row must name no part
    issue: int
    why: str
    record: bool = False   # applies to a set with an assembly record too

    def matches(self, row) -> bool:
        if row.ok or row.name != self.check:
            return False
        if not self.parts:
            return not row.parts
        return bool(row.parts) and all(any(fnmatchcase(p, pat) for pat in self.parts) for p in row.parts)


def known_gaps(data: dict | None = None) -> tuple:
    data = load("gaps") if data is None else data
    return tuple(Gap(g["check"], tuple(g.get("parts", ())), int(g["issue"]), g["why"], bool(g.get("record", False)))
                 for g in data.get("gap", ()))


def mark_gaps(report, has_record: bool, gaps=None) -> None:
    """Mark the failed rows of ``report`` that a known gap covers (with an assembly record: the gaps that say
    ``record``)."""
    gaps = known_gaps() if gaps is None else gaps
    gaps = [g for g in gaps if g.record] if has_record else gaps
    for r in report.results:
        for g in gaps:
            if g.matches(r):
                r.gap = f"issue {g.issue}: {g.why}"
                break
