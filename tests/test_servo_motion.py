"""handcad.control.motion: the Maestro's speed- and acceleration-limited moves, in horn degrees (what the
simulation replays), against hand calculations."""
import pytest

from handcad.control import motion as M


def test_maestro_units_in_degrees():
    # 500..2400 us over 180 deg: 0.0947 deg/us. Speed 20 units = 20 x 0.25 us / 10 ms = 500 us/s = 47.4 deg/s;
    # acceleration 20 units = 500 us/s per 80 ms = 6250 us/s^2 = 592.1 deg/s^2.
    assert M.speed_deg_s(20, 500, 2400, 180) == pytest.approx(500 * 180 / 1900)
    assert M.accel_deg_s2(20, 500, 2400, 180) == pytest.approx(6250 * 180 / 1900)
    assert M.speed_deg_s(0, 500, 2400, 180) is None and M.accel_deg_s2(0, 500, 2400, 180) is None


def test_a_short_move_is_a_triangle_and_a_long_one_a_trapezoid():
    # 64 deg at 300 deg/s, 590 deg/s^2: full speed needs 300^2 / 590 = 152.5 deg, so a triangle: 2 sqrt(64/590)
    assert M.move_time_s(64, 300, 590) == pytest.approx(2 * (64 / 590) ** 0.5)
    assert M.fraction_done(64, 300, 590, M.move_time_s(64, 300, 590) / 2) == pytest.approx(0.5)
    # 300 deg: 0.508 s up, 0.492 s at 300 deg/s, 0.508 s down
    assert M.move_time_s(300, 300, 590) == pytest.approx(300 / 300 + 300 / 590)
    assert M.fraction_done(300, 300, 590, 300 / 590) == pytest.approx(0.5 * 590 * (300 / 590) ** 2 / 300)
    # no acceleration limit: constant speed; no limits at all: at once
    assert M.move_time_s(60, 300, None) == pytest.approx(0.2) and M.fraction_done(60, 300, None, 0.1) == 0.5
    assert M.move_time_s(60, None, None) == 0.0 and M.fraction_done(60, None, None, 0.0) == 0.0


def test_the_move_starts_and_ends_at_rest_and_never_goes_back():
    total = M.move_time_s(100, 250, 600)
    ts = [total * i / 400 for i in range(-5, 406)]
    s = [M.fraction_done(100, 250, 600, t) for t in ts]
    assert s[0] == 0.0 and s[-1] == 1.0 and all(b >= a for a, b in zip(s, s[1:]))
    dt = total / 400
    v = [(b - a) * 100 / dt for a, b in zip(s, s[1:])]
    assert max(v) <= 250 * 1.001                        # never faster than the limit
    assert max(abs(b - a) / dt for a, b in zip(v, v[1:])) <= 600 * 1.05   # nor accelerating harder
