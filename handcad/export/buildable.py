"""The repair step carried through the export: the design a run publishes is the first of the GA's ranked
members that the parts layout takes (:func:`handcad.parts.buildable.refusal`) and whose exported set then
passes every check. For the runs that optimize and export in one go (``make parts``, ``handcad batch``):
a member the export's checks refuse (a palm wall a pocket thins, say) costs one more export, and the next
member is tried; the refused members and why are recorded in ``opt.json`` (``optimizer.buildable``).
"""
from __future__ import annotations

from pathlib import Path

from handcad.check.report import ChecksFailed
from handcad.core.errors import HandcadError


def export_accept(export, label: str = "handcad.parts.buildable.refusal, then the export's checks"):
    """``accept`` for :func:`handcad.optimize.run.optimize`: ``export(design) -> manifest`` (raising
    :class:`ChecksFailed` when a check fails; atomic, so a refused set leaves nothing) runs on each design the
    layout takes. The published manifest is left in ``accept.manifest``."""
    from handcad.parts.buildable import refusal

    def accept(design):
        why = refusal(design)
        if why is None:
            try:
                accept.manifest = export(design)
            except ChecksFailed as err:           # the reason without the folder: opt.json must not depend on it
                why = str(ChecksFailed(err.report))
            except HandcadError as err:           # the build refused the design in a way the layout does not model
                why = str(err)
        return why
    accept.label, accept.manifest = label, None
    return accept


def export_first_buildable(out_dir: Path, **export_kw):
    """:func:`export_accept` on :func:`handcad.export.folder.export_set` into ``out_dir``."""
    from handcad.export.folder import export_set
    return export_accept(lambda design: export_set(design, Path(out_dir), **export_kw))
