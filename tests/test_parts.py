"""Real geometry of handcad.parts: every family, single watertight solids, measured figures."""
from __future__ import annotations

import math

import manifold3d
import numpy as np
import pytest
import trimesh

from handcad.core.errors import InputError
from handcad.core.partset import FAMILIES
from handcad.design import kinematics
from handcad.design import poses as PS
from handcad.design import schema as dz
from handcad.design.profile import FINGERS, load_profile
from handcad.design.schema import Arc, FingerLinks, Thumb
from handcad.parts import assembly as A
from handcad.parts import build_parts
from handcad.parts.geometry import box, transform
from handcad.parts.params import PartParams

pytestmark = pytest.mark.slow
TOL = 0.1


def child_design():
    """The paper design scaled to the child profile (lengths by the length scale, pinky by the profile)."""
    d = dz.paper_design()
    prof = load_profile("child")
    s = prof.length_scale
    a = d.arc
    return d.with_(name="paper_child",
                   fingers={f: FingerLinks(v.l1 * s, v.l2 * s) for f, v in d.fingers.items()},
                   arc=Arc(a.rx * s, a.ry * s, a.rz * s, a.dx * s, a.dy * s, a.dz * s, a.theta_min, a.theta_max),
                   thumb=Thumb(d.thumb.theta_2t, d.thumb.theta_4t, d.thumb.l_1t * s, d.thumb.l_2t * s, d.thumb.l_3t * s),
                   pinky=prof.pinky, profile=dz.profile_ref(prof))


@pytest.fixture(scope="module")
def adult(paper_parts):
    """The paper design (adult-sized), built once for the session (conftest.py)."""
    d, parts, _ = paper_parts
    return d, parts


@pytest.fixture(scope="module")
def child():
    d = child_design()
    parts = build_parts(d)
    return d, {p.name: p for p in parts}


def to_manifold(shape, tol=0.05):
    verts, tris = shape.copy().tessellate(tol, 0.2)
    m = trimesh.Trimesh(np.array([v.toTuple() for v in verts]), np.array(tris), process=True)
    m.merge_vertices()
    return manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.asarray(m.vertices, np.float32),
                                               tri_verts=np.asarray(m.faces, np.uint32)))


def local(shape, T):
    return transform(shape, np.linalg.inv(T))


def bbox(shape):
    b = shape.BoundingBox()
    return np.array([[b.xmin, b.ymin, b.zmin], [b.xmax, b.ymax, b.zmax]])


# --- every family, one valid watertight solid -------------------------------------

@pytest.mark.parametrize("which", ["adult", "child"])
def test_every_part_single_watertight_solid(which, request):
    d, parts = request.getfixturevalue(which)
    assert {p.family for p in parts.values()} >= set(FAMILIES) - {"wrist_bay"}
    for p in parts.values():
        assert len(p.shape.Solids()) == 1 and p.shape.isValid(), p.name
        m = to_manifold(p.shape)
        assert m.status() == manifold3d.Error.NoError, p.name
        assert m.volume() > 0, p.name
        assert abs(m.volume() - p.shape.Volume()) < 0.02 * p.shape.Volume() + 1.0, p.name
        assert p.print_transform.shape == (4, 4)
        assert abs(bbox(transform(p.shape, p.print_transform))[0, 2]) < 1e-6, p.name


def test_part_counts(adult, child):
    for d, parts in (adult, child):
        fam = lambda f: [p for p in parts.values() if p.family == f]
        assert len(fam("finger_shell")) == 16 and len(fam("flexure")) == 5 and len(fam("pet_insert")) == 5
        assert len(fam("servo")) == 5 and len(fam("pulley")) == 4 and len(fam("servo_mount")) == 5
        assert all(p.material == "bought" for p in fam("servo"))
        assert all(p.outline and p.outline[0][0] == p.outline[0][-1] for p in fam("pet_insert"))
    assert adult[1]["palm_lower"].meta["layout"] == "palm" and "wrist_bay" not in adult[1]
    assert child[1]["palm_lower"].meta["layout"] == "wrist_bay" and "wrist_bay" in child[1]



def test_deterministic(adult):
    d, parts = adult
    again = {p.name: p for p in build_parts(d)}
    for n, p in parts.items():
        assert np.allclose(bbox(p.shape), bbox(again[n].shape), atol=1e-9)
        assert p.shape.Volume() == pytest.approx(again[n].shape.Volume(), abs=1e-9)


def test_printable_pieces_fit_bed(adult, child):
    for d, parts in (adult, child):
        for p in parts.values():
            if p.material == "pla":
                e = np.diff(bbox(transform(p.shape, p.print_transform)), axis=0)[0]
                assert e[0] <= 220 and e[1] <= 220 and e[2] <= 250, p.name


# --- fingers: lengths, thickness, strip -------------------------------------------

@pytest.mark.parametrize("which", ["adult", "child"])
def test_link_lengths_and_thickness(which, request):
    d, parts = request.getfixturevalue(which)
    for f in FINGERS:
        T = kinematics.finger_base2world(d, f)
        g = parts[f"{f}_link1_dorsal"].meta["joint_gap_mm"]
        b1 = bbox(local(parts[f"{f}_link1_dorsal"].shape, T))
        b2 = bbox(local(parts[f"{f}_link2_dorsal"].shape, T))
        # joint centres: half a gap beyond the link ends at the sandwich plane; the tip is the link-2 end
        j1, j2a, j2b, tip = b1[0, 2] - g / 2, b1[1, 2] + g / 2, b2[0, 2] - g / 2, b2[1, 2]
        assert j1 == pytest.approx(0.0, abs=1e-6) and j2a == pytest.approx(j2b, abs=1e-6)
        assert j2a - j1 == pytest.approx(d.fingers[f].l1, abs=TOL)
        assert tip - j2a == pytest.approx(d.fingers[f].l2, abs=TOL)
        for link, zmid in (("link1", d.fingers[f].l1 / 2), ("link2", d.fingers[f].l1 + d.fingers[f].l2 / 2)):
            slab = box(-50, 50, -50, 50, zmid - 0.05, zmid + 0.05)
            both = [local(parts[f"{f}_{link}_{s}"].shape, T).intersect(slab) for s in ("palmar", "dorsal")]
            y = np.concatenate([bbox(s)[:, 1] for s in both])
            assert y.max() - y.min() == pytest.approx(8.0, abs=TOL)


def test_thumb_thickness_and_lengths(adult):
    d, parts = adult
    from handcad.design.poses import metacarpal_frame, open_abduction
    M = metacarpal_frame(d, open_abduction(d))
    g = parts["thumb_link1_dorsal"].meta["joint_gap_mm"]
    zm = d.thumb.l_1t * 0.75
    slab = box(-50, 50, -50, 50, zm - 0.05, zm + 0.05)
    y = np.concatenate([bbox(local(parts[f"thumb_link1_{s}"].shape, M).intersect(slab))[:, 1] for s in ("palmar", "dorsal")])
    assert y.max() - y.min() == pytest.approx(10.0, abs=TOL)
    b1 = bbox(local(parts["thumb_link1_dorsal"].shape, M))
    b2 = bbox(local(parts["thumb_link2_dorsal"].shape, M))
    assert b1[1, 2] + g / 2 == pytest.approx(d.thumb.l_1t, abs=TOL)
    assert b2[0, 2] - g / 2 == pytest.approx(d.thumb.l_1t, abs=TOL)
    # the thumb tip lies where the kinematics put it
    tip = kinematics.thumb_points(d, open_abduction(d), 0.0)[3]
    dist = min(np.linalg.norm(np.array(v.toTuple()) - tip) for v in parts["thumb_link2_dorsal"].shape.Vertices())
    assert dist == pytest.approx(parts["thumb_link1_dorsal"].meta["width_mm"] / 2, abs=1e-6)   # tip edge corners at +-W/2


@pytest.mark.parametrize("which", ["adult", "child"])
def test_strip_volume_continuity_and_section_ratio(which, request):
    d, parts = request.getfixturevalue(which)
    pp = PartParams()
    ratio = pp.base_joint_width_ratio * (1.2 - 2 * 0.2 * pp.base_joint_layers_off) / 1.2   # 0.2 mm TPU layers
    for f in FINGERS:
        p = parts[f"{f}_flexure"]
        m = p.meta
        W, Tt, L, g, wb = m["strip_width_mm"], m["strip_thickness_mm"], m["strip_length_mm"], m["joint_gap_mm"], m["base_joint_width_mm"]
        tb = m["base_joint_thickness_mm"]
        assert p.shape.Volume() == pytest.approx(L * W * Tt - g * (W * Tt - wb * tb), rel=1e-9)
        T = kinematics.finger_base2world(d, f)
        s = local(p.shape, T)
        b = bbox(s)
        # one solid from inside the palm column to the tip region, across both joints
        assert len(s.Solids()) == 1 and b[0, 2] < -5.0 and b[1, 2] > d.fingers[f].l1 + 0.5 * d.fingers[f].l2
        sect = lambda z: s.intersect(box(-50, 50, -50, 50, z - 0.01, z + 0.01)).Volume() / 0.02
        a_base, a_dist = sect(0.0), sect(d.fingers[f].l1)
        assert a_dist == pytest.approx(W * Tt, rel=1e-6)
        assert a_base / a_dist == pytest.approx(ratio, rel=1e-6)


# --- servos, pulleys, clearances ----------------------------------------------------

@pytest.mark.parametrize("which", ["adult", "child"])
def test_servo_envelopes_disjoint(which, request):
    d, parts = request.getfixturevalue(which)
    mans = {n: to_manifold(p.shape, 0.1) for n, p in parts.items()}
    for n, p in parts.items():
        if p.family != "servo":
            continue
        for m, q in parts.items():
            if m == n:
                continue
            inter = (mans[n] ^ mans[m]).volume()
            assert inter < 1e-3, (n, m, inter)


@pytest.mark.parametrize("which", ["adult", "child"])
def test_no_unintended_intersections_open(which, request):
    d, parts = request.getfixturevalue(which)
    mans = {n: to_manifold(p.shape, 0.1) for n, p in parts.items()}
    names = sorted(parts)
    bbs = {n: bbox(parts[n].shape) for n in names}
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if np.any(bbs[a][0] > bbs[b][1]) or np.any(bbs[b][0] > bbs[a][1]):
                continue
            inter = (mans[a] ^ mans[b]).volume()
            assert inter < 0.05, (a, b, inter)


def test_closed_pose_links_clear(adult):
    d, parts = adult
    motions = PS.body_transforms(d, PS.Pose.closed(d))
    for f in FINGERS:
        sh = {n: to_manifold(transform(parts[n].shape, motions[parts[n].body]), 0.1)
              for n in parts if n.startswith(f"{f}_link")}
        for a in sh:
            for b in sh:
                if a < b and a.split("_")[1] != b.split("_")[1]:
                    assert (sh[a] ^ sh[b]).volume() < 0.05, (a, b)


def test_proximal_flexion_clears_palm(adult):
    """At full base flexion (110 deg) no link 1 meets the palm lid (it used to hit its front edge)."""
    d, parts = adult
    col = to_manifold(parts["palm_upper"].shape, 0.1)
    jr = d.joint_ranges
    m1 = PS.body_transforms(d, PS.Pose({f: (jr.finger_proximal[1], 0.0) for f in FINGERS}, -90.0, 0.0))
    for f in FINGERS:
        for s in ("palmar", "dorsal"):
            n = f"{f}_link1_{s}"
            assert (to_manifold(transform(parts[n].shape, m1[n.rsplit("_", 1)[0]]), 0.1) ^ col).volume() < 0.05, n


def test_pulley_covers_excursion(adult, child):
    for d, parts in (adult, child):
        for p in parts.values():
            if p.family == "pulley":
                m = p.meta
                assert m["radius_mm"] * math.radians(m["servo_travel_deg"]) >= m["excursion_mm"]
                assert m["travel_used_deg"] <= m["servo_travel_deg"]


def test_contacts_and_assembly(adult):
    d, parts = adult
    c = A.contacts(list(parts.values()))
    assert ("index_link1_dorsal", "index_link1_palmar") in c
    assert all(a in parts and b in parts for a, b in c)
    asm = A.to_cq_assembly(list(parts.values()), d, PS.Pose.closed(d))
    assert asm.name == "hand" and len(asm.children) == len(parts)
    assert np.allclose(PS.body_transforms(d, PS.Pose.open(d))["index_link2"], np.eye(4))


def test_hand_height(adult):
    d, parts = adult
    top = max(bbox(p.shape)[1, 2] for n, p in parts.items() if p.family == "finger_shell")
    assert top == pytest.approx(max(kinematics.finger_points(d, f, 0, 0)[2][2] for f in FINGERS), abs=1e-6)
    assert abs(top - 203.0) < 5.0


# --- bad inputs ----------------------------------------------------------------------

def test_bad_inputs():
    d = dz.paper_design()
    with pytest.raises(InputError) as e:
        build_parts(d, PartParams(base_joint_width_ratio=1.5))
    assert e.value.field == "params.base_joint_width_ratio"
    with pytest.raises(InputError) as e:
        build_parts(d, PartParams(finger_width=6.0, finger_width_min=5.0))
    assert e.value.field == "params.finger_width"
    with pytest.raises(InputError) as e:
        build_parts(d.with_(fingers=dict(d.fingers, index=FingerLinks(10.0, 30.0))))
    assert e.value.field == "fingers.index.l1"
    with pytest.raises(InputError) as e:
        build_parts(d, "not params")
    assert e.value.field == "params"
    with pytest.raises(InputError) as e:
        PS.body_transforms(d, PS.Pose({"index": (200.0, 0.0)}))
    assert e.value.field == "pose.fingers.index.q1"


# --- the optimized child thumb: a nearly flat metacarpal on the hub plane ------------

def test_optimized_child_thumb_link1_has_no_feather_edges(child_optimized):
    """The child optimum has theta_2t ~ 7 deg: the hub-plane trim meets the metacarpal's faces at a shallow
    angle. The feather edges are cut back: no wall of the link-1 halves is thinner than the printable wall,
    and both halves still sit on the hub plane z = 0."""
    from handcad.check.limits import Limits
    from handcad.check.model import PartGeom
    from handcad.check.part import wall_thickness
    from handcad.core.catalogue import load_hardware
    from handcad.parts.tessellate import tessellate
    from handcad.parts.thumb import build_thumb

    d = child_optimized
    assert d.thumb.theta_2t < 20.0                     # shallower than the checker's wall angle
    limits = Limits(wall_samples_per_mm2=4.0, wall_samples_max=20000)
    parts = {p.name: p for p in build_thumb(d, PartParams(), load_hardware())}
    for name in ("thumb_link1_palmar", "thumb_link1_dorsal"):
        p = parts[name]
        mesh = tessellate(p.shape)
        g = PartGeom(p.name, p.family, p.material, 1, p.body, np.eye(4), p.meta, mesh_world=mesh, mesh_print=mesh)
        t, where, lim = wall_thickness(g, limits)
        assert lim == pytest.approx(0.8)
        assert t >= lim - limits.tolerances.wall_mm, (name, t, where)
        seat = sum(f.Area() for f in p.shape.Faces()
                   if abs(f.Center().z) < 1e-6 and abs(f.normalAt(f.Center()).z) > 1 - 1e-9)
        assert bbox(p.shape)[0, 2] == pytest.approx(0.0, abs=1e-6) and seat > 100.0, (name, seat)


# --- every tendon has an open straight path through the palm pieces ------------------

@pytest.mark.parametrize("which", ["paper", "adult", "child"])
def test_cable_paths_open(which, request):
    """Each cable's straight runs (pulley groove -> floor hole -> guide tube -> palm cavity -> lid channel in
    the wrist-bay layout, pulley -> lid channel in the palm layout, the thumb cable on to its entry on the
    metacarpal) meet no part at all: palm pieces, wrist bay, mounts, servo bodies, pulleys, the thumb hub and
    links; each leaves its pulley inside the fleet-angle limit and reaches the thumb's entry face steeply;
    the floor holes stay the printable wall clear of the palm, bay and abduction-housing walls."""
    from handcad.core import mesh as M
    from handcad.core.catalogue import load_hardware
    from handcad.core.partset import ENTRY_MIN_ANGLE_DEG
    from handcad.parts.tessellate import tessellate

    d, parts, _ = request.getfixturevalue(f"{which}_parts")
    pl = parts["palm_lower"]
    assert pl.meta["layout"] == "palm" or which != "paper"
    # the fingers' links and strips lie beyond the lid: every part from the palm's top down is tested
    solids = {n: M.to_manifold(tessellate(p.shape)) for n, p in parts.items()
              if p.family in ("palm", "wrist_bay", "servo_mount", "servo", "pulley", "thumb")}
    assert {"servo_thumb_abduction", "pulley_index", "thumb_base", "thumb_link1_palmar"} <= set(solids)
    r = load_hardware().cable_diameter_mm / 2
    routes = pl.meta["cable_routes"]
    assert {x["servo"] for x in routes} == {"index", "middle", "ring_pinky", "thumb_flexion"}
    for route in routes:
        pts = route["points"]
        for a, b in zip(pts, pts[1:]):
            cyl = M.segment_manifold(a, b, r)
            hit = {n: (cyl ^ s).volume() for n, s in solids.items()}
            assert all(v < 1e-3 for v in hit.values()), (route["servo"], a, b, {n: v for n, v in hit.items() if v >= 1e-3})
        assert 0.0 <= route["fleet_angle_deg"] <= route["fleet_limit_deg"], route
        if route["servo"] == "thumb_flexion":
            assert route["entry_face_angle_deg"] >= ENTRY_MIN_ANGLE_DEG, route
    holes = pl.meta["cable_holes"]
    assert len(holes) == (4 if pl.meta["layout"] == "wrist_bay" else 0)
    for h in holes:     # a hole's full bore, a little past both floor faces, is open
        x, y = h["xy"]
        z0, z1 = h["z_mm"]
        cyl = M.segment_manifold((x, y, z0 - 1.0), (x, y, z1 + 1.0), h["radius_mm"] - 0.05)
        assert all((cyl ^ s).volume() < 1e-3 for s in solids.values()), h
        top = h["guide_tube_top_mm"]
        if top is None:     # the printable wall all round: a bore grown by 0.8 mm meets the palm only in the floor
            grown = M.segment_manifold((x, y, z1), (x, y, z1 + 5.0), h["radius_mm"] + 0.8 - 0.05)
            assert all((grown ^ s).volume() < 1e-3 for s in solids.values()), h
        else:               # a guide tube: its bore is open to the mouth, and the tube stands there round it
            bore = M.segment_manifold((x, y, z1), (x, y, top + 1.0), h["radius_mm"] - 0.05)
            assert all((bore ^ s).volume() < 1e-3 for s in solids.values()), h
            ring = M.segment_manifold((x, y, z1 + 0.5), (x, y, top - 1.0), h["guide_tube_radius_mm"] - 0.05)
            wall = math.pi * ((h["guide_tube_radius_mm"] - 0.05) ** 2 - h["radius_mm"] ** 2) * (top - 1.5 - z1)
            assert (ring ^ solids["palm_lower"]).volume() == pytest.approx(wall, rel=0.03), h


def test_no_clear_cable_route_is_refused_by_name(child_optimized, monkeypatch):
    """Where no floor hole gives a cable a clear run (here: every run refused), the build stops with an
    InputError naming the wrist bay's cable holes: it never writes a part set with a blocked cable."""
    from handcad.parts import routing as rt
    monkeypatch.setattr(rt, "rise", lambda z0, z1, clear: None)
    with pytest.raises(InputError, match=r"wrist-bay layout.*cable holes.*clear route"):
        build_parts(child_optimized)


def test_a_cone_apex_meshes_watertight():
    """A cone's apex is a degenerate edge of the BRep: OCC's mesh gives it a triangle with a repeated vertex (an
    edge to itself, seen once), so a pocket whose cone tip lies inside a wall (the thumb's swept region in some
    palms) made the whole piece fail the manifold check. The STL must not carry it."""
    import cadquery as cq
    from handcad.parts.tessellate import tessellate
    tip_in_wall = cq.Workplane().box(20, 3, 10).val().cut(
        cq.Solid.makeCone(9, 0, 3.0, pnt=cq.Vector(0, 0, 3), dir=cq.Vector(0, 0, -1)))
    for shape in (cq.Solid.makeCone(5, 0, 8), tip_in_wall):
        mesh = tessellate(shape)
        f = mesh.faces
        assert not ((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])).any()
        assert mesh.is_watertight and len(mesh.split(only_watertight=False)) == 1
