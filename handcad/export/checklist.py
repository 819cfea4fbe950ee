"""checklist.html: a self-contained, print-friendly list to tick off while printing and buying.

The check results come first, then the printed parts grouped by material (a
thumbnail, quantity, print orientation and settings, slicer grams and time
when known, a tick box), then the laser-cut and bought items.
"""
from __future__ import annotations

import base64
import html

from handcad.export.guide import CSS as GUIDE_CSS

CSS = """
@page { size: A4; margin: 12mm; }
body { font: 10pt/1.3 sans-serif; color: #111; margin: 0 auto; max-width: 186mm; }
h1 { font-size: 16pt; margin: 0 0 4mm; } h2 { font-size: 12pt; margin: 6mm 0 2mm; break-after: avoid; }
table { width: 100%; border-collapse: collapse; table-layout: fixed; }
th, td { border-bottom: 0.3mm solid #bbb; padding: 1mm 1.5mm; text-align: left; vertical-align: middle;
         overflow-wrap: anywhere; }
tr { break-inside: avoid; page-break-inside: avoid; }
th { background: #eee; }
img.thumb { width: 28mm; height: 21mm; object-fit: contain; display: block; }
.tick { width: 7mm; } .tick span { display: inline-block; width: 4.5mm; height: 4.5mm; border: 0.4mm solid #111; }
.ok { color: #060; } .fail { color: #a00; font-weight: bold; }
.num { text-align: right; } .small { font-size: 8.5pt; color: #444; }
.nowrap { white-space: nowrap; overflow-wrap: normal; } .file { font-size: 7.5pt; color: #444; }
"""


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def _settings(mat: dict) -> str:
    pr = mat.get("print", {})
    keys = [("layer_height_mm", "layer {} mm"), ("perimeters", "{} perimeters"), ("infill_percent", "{} % infill"),
            ("temperature_c", "{} °C"), ("bed_temperature_c", "bed {} °C")]
    return ", ".join(fmt.format(pr[k]) for k, fmt in keys if k in pr)


def render(design_name: str, checks: list[dict], parts: list[dict], materials: dict, bought: list[dict],
           thumbnails: dict[str, bytes], slicer: dict | None = None, performance: list[str] | None = None,
           assembly_html: str = "") -> str:
    """The HTML text.

    checks: [{"name", "parts", "ok", "figure", "limit", "unit"}]; parts: manifest part entries
    (name, material, quantity, file, meta); bought: [{"item", "quantity", "source"}];
    thumbnails: part name -> PNG bytes; slicer: part name -> {"grams", "time_s"}; assembly_html: the assembly
    section (:mod:`handcad.export.guide`), or "" (a set without an assembly record: a line says so).
    """
    slicer = slicer or {}
    n_fail = sum(not c["ok"] for c in checks)
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>handcad part checklist: {_e(design_name)}</title>", f"<style>{CSS}{GUIDE_CSS}</style></head><body>",
           f"<h1>Part checklist: {_e(design_name)}</h1>",
           f'<p>Checks: <span class="{"fail" if n_fail else "ok"}">{len(checks) - n_fail} of {len(checks)} passed</span>.'
           " Tick each part when it is printed and cleaned.</p>",
           "<h2>Checks</h2>", "<table><colgroup><col style='width:30%'><col style='width:12%'><col></colgroup>",
           "<tr><th>check</th><th class='num'>passed</th><th>failures (part: figure / limit)</th></tr>"]
    by_name: dict[str, list[dict]] = {}
    for c in checks:
        by_name.setdefault(c["name"], []).append(c)
    for name, cs in by_name.items():
        bad = [c for c in cs if not c["ok"]]
        unit = lambda c: _e(c.get("unit") or "")
        fails = "; ".join(f"{_e(', '.join(c.get('parts') or []))}: {_e(_num(c.get('figure')))} / "
                          f"{_e(_num(c.get('limit')))} {unit(c)}" for c in bad)
        out.append(f"<tr><td>{_e(name)}</td><td class='num {'fail' if bad else 'ok'}'>{len(cs) - len(bad)} / {len(cs)}</td>"
                   f"<td class='small'>{fails or '–'}</td></tr>")
    out.append("</table>")
    by_mat: dict[str, list[dict]] = {}
    for p in parts:
        by_mat.setdefault(p["material"], []).append(p)
    for mat in sorted(by_mat):
        if mat == "bought":
            continue
        info = materials.get(mat, {})
        printed = info.get("process", "fdm") == "fdm"
        title = f"{mat.upper()}: {info.get('description', '')}"
        out.append(f"<h2>{_e(title)}</h2>")
        if printed:
            out.append(f"<p class='small'>Print settings: {_e(_settings(info))}</p>")
        out.append("<table><colgroup><col class='tick'><col style='width:31mm'><col style='width:68mm'>"
                   "<col style='width:9mm'><col><col style='width:22mm'></colgroup>"
                   "<tr><th></th><th>picture</th><th>part / file</th><th class='num'>qty</th><th>orientation</th>"
                   "<th class='num'>slicer</th></tr>")
        for p in sorted(by_mat[mat], key=lambda p: p["name"]):
            img = thumbnails.get(p["name"])
            pic = (f"<img class='thumb' alt='{_e(p['name'])}' src='data:image/png;base64,"
                   f"{base64.b64encode(img).decode('ascii')}'>" if img else "")
            files = p.get("file") or ", ".join(p.get("outline_files", []))
            orient = "as in the file: flat on the bed" if printed else "cut from sheet"
            sl = slicer.get(p["name"])
            sl_txt = f"{sl['grams']:.1f} g, {sl['time_s'] / 60:.0f} min" if sl else "–"
            note = builder_note(p.get("meta") or {})
            note_html = f"<br><span class='small'>{_e(note)}</span>" if note else ""
            out.append(f"<tr data-part='{_e(p['name'])}'><td class='tick'><span></span></td><td>{pic}</td>"
                       f"<td class='nowrap'>{_e(p['name'])}<br><span class='file'>{_e(files)}</span>{note_html}</td>"
                       f"<td class='num'>{int(p['quantity'])}</td><td class='small'>{_e(orient)}</td>"
                       f"<td class='num'>{_e(sl_txt)}</td></tr>")
        out.append("</table>")
    out.append("<h2>Bought items</h2><table><colgroup><col class='tick'><col><col style='width:12%'><col style='width:40%'>"
               "</colgroup><tr><th></th><th>item</th><th class='num'>qty</th><th>source</th></tr>")
    for b in bought:
        out.append(f"<tr><td class='tick'><span></span></td><td>{_e(b['item'])}</td>"
                   f"<td class='num'>{_e(_num(b['quantity']))}</td><td class='small'>{_e(b['source'])}</td></tr>")
    out.append("</table>")
    if assembly_html:
        out.append(assembly_html)
    else:
        out.append("<h2>Assembly</h2><p class='small'>This set has no assembly record: in the v1 digits (the default) "
                   "nothing fastens the thumb or the fingers (issue 13). <code>handcad export --digits 2</code> "
                   "writes the v2 digits with their assembly steps.</p>")
    if performance:
        out.append("<h2>Performance (performance.json)</h2><ul class='small'>"
                   + "".join(f"<li>{_e(line)}</li>" for line in performance) + "</ul>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def builder_note(meta: dict) -> str:
    """What a builder does with a part beyond printing it, from its records: a pulley's cable anchor, a piece's
    wire exits ("" for none)."""
    notes = []
    a = meta.get("anchor")
    if isinstance(a, dict):
        notes.append(f"cable anchor: thread the cable from the groove through the {a['hole_d_mm']:g} mm hole and up "
                     f"the {a['bore_d_mm']:g} mm bore, tie a stopper knot (double overhand) in its end and pull it "
                     "into the bore")
    for ex in meta.get("wire_exits") or []:
        where = "the wrist socket (the controller and the supply)" if ex["into"] == "wrist socket" else f"the {ex['into']}"
        notes.append(f"wire exit: the leads of {len(ex['leads'])} servo(s) leave, plugs first, through the "
                     f"{ex['width_mm']:g} x {ex['thickness_mm']:g} mm slot in the floor into {where}")
    return "; ".join(notes)


def _num(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, float)):
        return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return str(v)
