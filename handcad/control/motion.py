"""How a servo moves when the Maestro carries out a target with speed and acceleration limits.

The Maestro ramps the pulse width towards a new target at most ``speed`` (units of 0.25 us per 10 ms) and
changes that rate by at most ``accel`` (0.25 us per 10 ms per 80 ms) on the way up and on the way down
(Pololu, "Maestro Servo Controller User's Guide", section 4.b: "the acceleration limit causes the speed of a
servo to slowly ramp up until it reaches the maximum speed, then to ramp down again as position approaches
target"); 0 means no limit. In horn degrees: a trapezoid of speed over time (a triangle when the move is too
short to reach full speed). No serial I/O here: the simulation (handcad.physics.trials) replays the
calibrated moves through it.
"""
from __future__ import annotations

import math

QUARTER_US = 0.25
SPEED_PERIOD_S = 0.010          # speed: quarter-us per 10 ms
ACCEL_PERIOD_S = 0.080          # acceleration: speed units per 80 ms


def deg_per_us(pulse_min_us: float, pulse_max_us: float, travel_deg: float) -> float:
    return float(travel_deg) / (float(pulse_max_us) - float(pulse_min_us))


def speed_deg_s(units: int, pulse_min_us: float, pulse_max_us: float, travel_deg: float) -> float | None:
    """A Maestro speed limit in horn deg/s (None: unlimited)."""
    if not units:
        return None
    return units * QUARTER_US / SPEED_PERIOD_S * deg_per_us(pulse_min_us, pulse_max_us, travel_deg)


def accel_deg_s2(units: int, pulse_min_us: float, pulse_max_us: float, travel_deg: float) -> float | None:
    """A Maestro acceleration limit in horn deg/s^2 (None: unlimited)."""
    if not units:
        return None
    return units * QUARTER_US / SPEED_PERIOD_S / ACCEL_PERIOD_S * deg_per_us(pulse_min_us, pulse_max_us, travel_deg)


def move_time_s(distance_deg: float, speed: float | None, accel: float | None) -> float:
    """How long a move of ``distance_deg`` takes at ``speed`` deg/s and ``accel`` deg/s^2 (None: unlimited)."""
    d = abs(float(distance_deg))
    if d == 0.0:
        return 0.0
    if accel is None:
        return 0.0 if speed is None else d / speed
    if speed is None or d < speed * speed / accel:       # a triangle: never at full speed
        return 2.0 * math.sqrt(d / accel)
    return d / speed + speed / accel


def fraction_done(distance_deg: float, speed: float | None, accel: float | None, t: float) -> float:
    """The part (0..1) of a move of ``distance_deg`` done ``t`` s after it began."""
    d = abs(float(distance_deg))
    total = move_time_s(d, speed, accel)
    if t <= 0.0:
        return 0.0
    if t >= total or d == 0.0:
        return 1.0
    if accel is None:
        return t / total
    t_acc = total / 2.0 if speed is None or d < speed * speed / accel else speed / accel
    v = accel * t_acc
    if t < t_acc:
        s = 0.5 * accel * t * t
    elif t <= total - t_acc:
        s = 0.5 * accel * t_acc * t_acc + v * (t - t_acc)
    else:
        r = total - t
        s = d - 0.5 * accel * r * r
    return min(max(s / d, 0.0), 1.0)
