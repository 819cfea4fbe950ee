"""Bill of materials: printed parts from their meshes, bought items from the templates.

Printed mass is estimated from the mesh at the material's print settings:
the outer shell (surface area x perimeters x line width, at most the whole
volume) is solid, the rest is filled at the infill fraction. When the slicer
ran, its grams are listed beside the estimate and used for the totals.
Every bought item carries its unit price's source and date
(``templates/prices.toml``). Totals are recomputed from the rows.
"""
from __future__ import annotations

import csv
import io
from collections import Counter
from dataclasses import asdict, dataclass

from handcad.core import templates
from handcad.core.catalogue import material
from handcad.core.errors import HandcadError
from handcad.core.partset import fastener_counts

COLUMNS = ("item", "kind", "material", "quantity", "unit_volume_cm3", "unit_mass_g", "slicer_mass_g",
           "unit_cost_usd", "total_mass_g", "total_cost_usd", "in_hand", "source", "date")


@dataclass(frozen=True)
class Row:
    item: str
    kind: str              # printed | bought | cut
    material: str
    quantity: float
    unit_volume_cm3: float
    unit_mass_g: float
    slicer_mass_g: float | None
    unit_cost_usd: float
    total_mass_g: float
    total_cost_usd: float
    in_hand: bool          # counts towards the hand's mass (not the controller or supply)
    source: str
    date: str
    key: str = ""          # what the assembly record's steps call it (not a CSV column): the part's name,
                           # "servo:<model>", "screw:<key>:<length or 0>", "tendon:<digit>", "sheet:pet",
                           # "controller", "supply"


def printed_mass_g(volume_mm3: float, area_mm2: float, mat: dict) -> float:
    """Mass of a printed part at the material's print settings (see module doc)."""
    shell = min(volume_mm3, area_mm2 * mat["perimeters"] * mat["line_width_mm"])
    filled = shell + mat["infill"] * max(0.0, volume_mm3 - shell)
    return filled * mat["density_g_cm3"] / 1000.0


def _material(name: str) -> dict:
    """A material's density, USD cost per kg and print settings from templates/materials.toml."""
    m = material(name)
    rates = templates.load("prices")["currency"]
    try:
        cur = m.get("currency", "USD")
        usd_per_unit = 1.0 if cur == "USD" else float(rates[f"usd_per_{cur.lower()}"])
        pr = m["print"]
        return {"density_g_cm3": float(m["density_g_cm3"]), "cost_per_kg_usd": float(m["cost_per_kg"]) * usd_per_unit,
                "perimeters": float(pr["perimeters"]), "infill": float(pr["infill_percent"]) / 100.0,
                "line_width_mm": float(pr["nozzle_mm"]),
                "source": f"{m.get('price_source', 'templates/materials.toml')} ({cur}"
                          + (f" at {usd_per_unit:g} USD/{cur})" if cur != "USD" else ")"),
                "date": rates["date"] if cur != "USD" else ""}
    except KeyError as err:
        raise HandcadError(f"bom: templates/materials.toml [{name}] lacks {err}") from None


def _row(item, kind, material, qty, vol_cm3, mass_g, cost_usd, in_hand, source, date, slicer=None, key="") -> Row:
    used = slicer if slicer is not None else mass_g
    return Row(item, kind, material, qty, vol_cm3, mass_g, slicer, cost_usd, qty * used, qty * cost_usd,
               in_hand, source, date, key or item)


def build(parts, stats: dict[str, dict], hardware, tendons_mm: dict[str, float], slicer: dict | None = None) -> list[Row]:
    """Rows of the BOM.

    stats: part name -> {"volume_mm3", "area_mm2"} of its exported mesh;
    tendons_mm: routed cable length per tendon (mm, before the margin);
    slicer: part name -> {"grams"} when the slicer ran.
    """
    prices = templates.load("prices")
    allow = prices["allowances"]
    rows: list[Row] = []
    pet_area_mm2 = pet_volume_mm3 = 0.0
    for p in sorted(parts, key=lambda p: (p.material, p.name)):
        if p.material == "bought":
            continue
        if p.name not in stats:
            raise HandcadError(f"bom: no mesh figures for part {p.name}")
        st = stats[p.name]
        if p.material == "pet":
            pet_volume_mm3 += p.quantity * st["volume_mm3"]
            pet_area_mm2 += p.quantity * st["volume_mm3"] / hardware.pet_thickness_mm
            continue
        mat = _material(p.material)
        mass = printed_mass_g(st["volume_mm3"], st["area_mm2"], mat)
        grams = (slicer or {}).get(p.name, {}).get("grams")
        cost = (grams if grams is not None else mass) / 1000.0 * mat["cost_per_kg_usd"]
        rows.append(_row(p.name, "printed", p.material, p.quantity, st["volume_mm3"] / 1000.0, mass, cost, True,
                         mat["source"], mat["date"], grams, key=p.name))
    # bought items
    specs = [hardware.cable_servo] * 4 + [hardware.abduction_servo]   # index, middle, ring+pinky, thumb x2
    by_key = {s.key: s for s in specs}
    for key, n in sorted(Counter(s.key for s in specs).items()):
        spec, pr = by_key[key], prices["servo"][key]
        rows.append(_row(f"servo {spec.name}", "bought", "-", n, 0.0, spec.mass_g, pr["price_usd"], True,
                         f"{pr['source']}; mass: {spec.datasheet}", pr["date"], key=f"servo:{spec.name}"))
    ctl_model = templates.load("controller")["controller"]["model"]
    pr = prices["controller"][ctl_model]
    rows.append(_row(pr["name"], "bought", "-", 1, 0.0, pr["mass_g"], pr["price_usd"], False, pr["source"], pr["date"],
                     key="controller"))
    pr = prices["supply"]
    rows.append(_row(pr["name"], "bought", "-", 1, 0.0, pr["mass_g"], pr["price_usd"], False, pr["source"], pr["date"],
                     key="supply"))
    screws = {}            # (key, length mm or 0: the part gives none) -> count
    for p in parts:
        for item, n in fastener_counts(p.meta, p.quantity).items():
            _, key, length = item.split(":")
            screws[(key, float(length))] = screws.get((key, float(length)), 0) + n
    bag = prices["servo_bag"]
    sizes = templates.load("hardware").get("screw", {})
    for (key, length), n in sorted(screws.items()):
        if key in prices["screw"]:
            pr = prices["screw"][key]
            name = pr["name"]
            if length > 0:         # a screw chosen from its standard length series for its stack (the digits)
                name = f"M{float(sizes[key]['nominal_mm']):g} x {length:g} mm socket-head screw (ISO 4762), stainless"
            rows.append(_row(name, "bought", "steel", n, 0.0, pr["mass_g"], pr["price_usd"], True,
                             pr["source"], pr["date"], key=f"screw:{key}:{length:g}"))
        elif key in bag:           # comes in the servo's accessory bag: counted, not bought
            rows.append(_row(bag[key]["name"], "bought", "steel", n, 0.0, bag[key]["mass_g"], 0.0, True,
                             bag[key]["source"], bag[key]["date"], key=f"screw:{key}:{length:g}"))
        else:
            raise HandcadError(f"bom: fastener {key!r} has no price in templates/prices.toml [screw] or [servo_bag]")
    cable_key = templates.load("hardware")["defaults"]["cable"]
    pr = prices["cable"][cable_key]
    for tendon, length in sorted(tendons_mm.items()):
        m = (length + allow["cable_margin_mm"]) / 1000.0
        rows.append(_row(f"{pr['name']} tendon {tendon} (m)", "bought", "-", m, 0.0, pr["mass_g_per_m"],
                         pr["price_usd_per_m"], True, f"{pr['source']}; length = routed {length:.0f} mm + "
                         f"{allow['cable_margin_mm']:.0f} mm margin", pr["date"], key=f"tendon:{tendon}"))
    if pet_area_mm2 > 0:
        pr = prices["sheet"]["pet"]
        area_m2 = pet_area_mm2 * allow["pet_nesting_factor"] / 1e6
        inserts_g = pet_volume_mm3 * pr["density_g_cm3"] / 1000.0       # what ends up in the hand
        rows.append(_row(f"{pr['name']} (m^2, inserts {pet_area_mm2 / 100:.1f} cm^2 x nesting "
                         f"{allow['pet_nesting_factor']:g})", "cut", "pet", area_m2, 0.0, inserts_g / area_m2,
                         pr["price_usd_per_m2"], True, pr["source"], pr["date"], key="sheet:pet"))
    return rows


def totals(rows: list[Row]) -> dict:
    hand = sum(r.total_mass_g for r in rows if r.in_hand)
    return {"hand_mass_g": hand, "all_mass_g": sum(r.total_mass_g for r in rows),
            "cost_usd": sum(r.total_cost_usd for r in rows),
            "printed_mass_g": sum(r.total_mass_g for r in rows if r.kind == "printed")}


def to_csv(rows: list[Row]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        d = asdict(r)
        w.writerow([_fmt(d[c]) for c in COLUMNS])
    return buf.getvalue()


def _fmt(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4f}" if abs(v) < 10 else f"{v:.2f}"
    return v


def to_markdown(rows: list[Row], paper: dict | None = None, performance: list[str] | None = None) -> str:
    """The BOM as Markdown; ``performance``: the force model's summary lines (performance.json)."""
    t = totals(rows)
    out = ["# Bill of materials", "", "| item | kind | material | qty | unit mass g | slicer g | unit cost $ | total g | total $ |",
           "|---|---|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        out.append(f"| {r.item} | {r.kind} | {r.material} | {_fmt(r.quantity)} | {r.unit_mass_g:.2f} | "
                   f"{'' if r.slicer_mass_g is None else f'{r.slicer_mass_g:.2f}'} | {r.unit_cost_usd:.2f} | "
                   f"{r.total_mass_g:.1f} | {r.total_cost_usd:.2f} |")
    out += ["", f"**Hand mass** (printed parts, servos, fasteners, cable, PET): {t['hand_mass_g']:.0f} g"
            + (f" (the paper's hand: {paper['mass_g']:g} g)" if paper else ""),
            f"**Total cost**: ${t['cost_usd']:.2f}" + (f" (the paper: < ${paper['cost_usd']:g})" if paper else ""), "",
            "Unit prices are approximate list prices with their source and date in bom.csv; check before ordering."]
    if performance:
        out += ["", "## Performance (performance.json)", ""] + [f"- {line}" for line in performance]
    return "\n".join(out) + "\n"


PAPER_FIGURES = {"mass_g": 333.0, "cost_usd": 175.0}   # Sec. I / Table V of the paper
