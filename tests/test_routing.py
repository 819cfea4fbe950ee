"""handcad.parts.routing: floor-hole search on a line, fleet-angle limit against a real pulley mesh."""
from __future__ import annotations

import math

import numpy as np
import pytest

from handcad.core import mesh as M
from handcad.core.catalogue import load_hardware
from handcad.parts import pulley as pl
from handcad.parts import routing as rt
from handcad.parts.params import PartParams
from handcad.parts.tessellate import tessellate


def test_free_intervals_and_nearest():
    assert rt.free_intervals(0.0, 10.0, [(2.0, 3.0), (2.5, 5.0), (9.0, 12.0)]) == [(0.0, 2.0), (5.0, 9.0)]
    assert rt.free_intervals(0.0, 10.0, [(-1.0, 11.0)]) == []
    assert rt.nearest([(0.0, 2.0), (5.0, 9.0)], 3.9) == 5.0
    assert rt.nearest([], 1.0) is None


def test_candidates_start_nearest_and_stay_inside():
    c = rt.candidates([(0.0, 2.0), (5.0, 9.0)], 4.0, 1.0)
    assert c[0] == 5.0 and all(0.0 <= q <= 2.0 or 5.0 <= q <= 9.0 for q in c) and {0.0, 2.0, 9.0} <= set(c)


def test_line_holes_keep_their_spacing_and_obey_the_route_test():
    got = rt.line_holes([("a", 5.0), ("b", 5.0)], 0.0, 10.0, [], 3.0, lambda n, y, placed: 1.0)
    assert abs(got["a"][0] - got["b"][0]) >= 3.0
    # "b" routes only beyond y = 8: it gets the nearest such place
    got = rt.line_holes([("a", 5.0), ("b", 5.0)], 0.0, 10.0, [(4.0, 4.5)], 3.0,
                        lambda n, y, placed: y if n == "a" or y >= 8.0 else None)
    assert got["a"][0] == 5.0 and got["b"][0] == 8.0
    assert rt.line_holes([("a", 5.0)], 0.0, 10.0, [(-1.0, 11.0)], 3.0, lambda n, y, placed: 1.0) is None


def test_face_angle():
    assert rt.face_angle_deg((0, 0, 1), (0, 0, 0), np.array([0.0, 0.0, 1.0])) == pytest.approx(90.0)
    assert rt.face_angle_deg((1, 0, 1), (0, 0, 0), np.array([0.0, 0.0, 1.0])) == pytest.approx(45.0)
    assert rt.face_angle_deg((1, 0, -1), (0, 0, 0), np.array([0.0, 0.0, 1.0])) == pytest.approx(-45.0)


def test_fleet_limit_matches_the_pulley_mesh():
    """A cable leaving the groove tangentially at the limit angle minus a degree clears the flanges, up or down;
    at the limit plus two degrees down it cuts the lower flange (the limit is the lower, taller flange's: the
    upper one stands 1.0 mm over the groove on a chamfer, so up it clears to a wider angle)."""
    import manifold3d
    params, hw = PartParams(), load_hardware()
    servo, r_cab, radius = hw.cable_servo, hw.cable_diameter_mm / 2, 7.2
    pulley = M.to_manifold(tessellate(pl.pulley_local(radius, servo, params, hw.finger_screw.clearance_diameter_mm)))
    lim = rt.fleet_limit_deg(radius, params, r_cab)
    assert 3.0 < lim < 10.0
    rho, gz = radius + r_cab, pl.groove_z(servo, params)

    def cut(angle_deg):
        a = math.radians(angle_deg)
        start = np.array([rho, 0.0, gz])
        d = np.array([0.0, math.cos(a), math.sin(a)])      # tangent at (rho, 0), tilted out of the groove plane
        end = start + 30.0 * d
        length = 30.0
        T = np.column_stack([[1.0, 0.0, 0.0], np.cross(d, [1.0, 0.0, 0.0]), d, start])
        cyl = manifold3d.Manifold.cylinder(length, r_cab, r_cab, 24).transform(T.tolist())
        assert np.allclose(end, start + length * d)
        return (cyl ^ pulley).volume()

    assert cut(lim - 1.0) < 1e-4 and cut(-(lim - 1.0)) < 1e-4
    assert cut(-(lim + 2.0)) > 1e-3


def test_inside_thumb_never_says_inside_where_the_manifold_is_not():
    """The cheap test that spares the wrist-bay router a boolean per cable (clearance.inside_thumb) must be
    safe: a point it calls inside is inside thumb_manifold. Random points over the region's box of the paper
    design's thumb (it finds most of the inside: the region fills about 0.3 of its box), then points just
    inside each section edge at the facets' vertex azimuths, where the faceted revolve departs most from the
    section (without the facet margin, some of these are called inside and are not)."""
    import manifold3d
    import numpy as np

    from handcad.core.catalogue import load_hardware
    from handcad.design import schema as D
    from handcad.parts import clearance as cl
    from handcad.parts.params import PartParams
    from handcad.parts.thumb import thumb_geom

    params, hw = PartParams(), load_hardware()
    design = D.paper_design()
    bands = cl.thumb_bands(design, thumb_geom(design, params, hw), params, h_max=60.0)
    m = cl.thumb_manifold(bands)
    lo, hi = np.array(m.bounding_box()).reshape(2, 3)
    P = lo + (hi - lo) * np.random.default_rng(0).random((3000, 3))
    ins = cl.inside_thumb(bands, P)
    cube = manifold3d.Manifold.cube((0.002, 0.002, 0.002))
    assert all((cube.translate(tuple(p - 0.001)) ^ m).volume() > 0.9 * 8e-9 for p in P[ins])
    assert ins.mean() > 0.8 * m.volume() / np.prod(hi - lo)
    near = []
    for polys, start, span in bands:
        n = max(8, int(np.ceil(180 * span / 360.0)))
        for P in polys:
            P = np.asarray(P, float)
            for a, b in zip(P, np.roll(P, -1, axis=0)):
                mid, t = (a + b) / 2, (b - a) / np.linalg.norm(b - a)
                for side in (-1.0, 1.0):
                    for eps in (0.002, 0.005, 0.01, 0.02):
                        r, z = mid + side * eps * np.array([-t[1], t[0]])
                        for k in (1, n // 2, n - 1):
                            phi = np.radians(start + k * span / n)
                            near.append((r * np.cos(phi), r * np.sin(phi), z))
    near = np.array(near)
    said = cl.inside_thumb(bands, near)
    assert said.any()
    assert all((cube.translate(tuple(p - 0.001)) ^ m).volume() > 0.9 * 8e-9 for p in near[said])
