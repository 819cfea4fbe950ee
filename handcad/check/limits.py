"""The named limits the checks hold a part set to (:class:`Limits`); tolerances are
:class:`handcad.core.tolerances.Tolerances`."""
from __future__ import annotations

from dataclasses import dataclass

from handcad.core.mesh import WALL_ANTIPARALLEL_DEG, WALL_SAMPLES_MAX, WALL_SAMPLES_MIN, WALL_SAMPLES_PER_MM2
from handcad.core.tolerances import TOLERANCES, Tolerances
from handcad.design.poses import CLOSING_STEPS

NOZZLE_WALLS = 2                 # thinnest wall, in nozzle widths
FLEXURE_MIN_WALL_MM = 0.5        # deliberately thin flexure zones: their own minimum
SWEEP_STEPS = CLOSING_STEPS      # finger poses open -> closed (>= 10 steps): design/poses.py
THUMB_GRID = 5                   # thumb abduction x flexion samples over their ranges
PINCH_GAP_MAX_MM = 1.0           # index / middle tip must come this close to the thumb tip
GAP_SEARCH_MM = 5.0              # min_gap search length (figures above it read ">= 5")

# the assembly record's checks (handcad.check.fastening, .screws, .tendons, .stiffness, .envelope)
THREAD_ANGLES = 8                # points on the thread circle, radius (pilot_d + d) / 4, per axial sample
THREAD_INSIDE_MIN = 6            # ... of which this many in the part's solid: the thread is engaged there
AXIAL_STEP_MM = 0.05             # axial sampling of a screw
FLOOR_SEARCH_MM = 20.0           # floors and free runs beyond a screw tip are measured up to this
HEAD_BEARING_MM = 0.3            # material within this under the head annulus: the head bears there
HEAD_BEARING_MIN = 0.5           # ... over at least this fraction of the annulus
DRIVER_LENGTH_MM = 60.0          # a screwdriver's reach out of the head (clipped to the set's box)
FIT_SIDE_COS = 0.3               # a part's face within ~17 deg of parallel to its insert direction is a side
CAPTIVE_STEPS_MAX = 40           # a captive part is swept out of its cage's box in steps of its own extent
TENDON_LENGTH_MAX_MM = 0.3       # a tendon's length may change by this with abduction / other digits
ABDUCTION_SAMPLES = 9            # samples of the thumb's abduction range
BEND_RADIUS_CABLE_D = 3.0        # a guide's radius >= this many cable diameters
GUIDE_CONTACT_MM = 0.3           # the guide surface lies within cable_d / 2 + this of the cable's arc
GUIDE_CENTRE_MM = 0.5            # a guide's recorded centre agrees with its points' fillet centre
TURN_FREE_DEG = 2.0              # a tendon may turn this much at a point without a guide
STIFFNESS_RATIO_MAX = 0.6        # base joint stiffness / distal joint stiffness
# "the base bends first" (the paper's Fig. 7e, issue 15's measure): closing freely, the base joint reaches this
# fraction of its range before the distal joint reaches the next fraction of its own
BASE_FIRST_FRACTION = 0.5
DISTAL_LATER_FRACTION = 0.1


@dataclass(frozen=True)
class Limits:
    nozzle_mm: float = 0.4
    bed_mm: tuple = (220.0, 220.0, 250.0)
    flexure_min_wall_mm: float = FLEXURE_MIN_WALL_MM
    wall_samples_per_mm2: float = WALL_SAMPLES_PER_MM2
    wall_samples_max: int = WALL_SAMPLES_MAX
    wall_samples_min: int = WALL_SAMPLES_MIN
    wall_antiparallel_deg: float = WALL_ANTIPARALLEL_DEG
    sweep_steps: int = SWEEP_STEPS
    thumb_grid: int = THUMB_GRID
    pinch_gap_max_mm: float = PINCH_GAP_MAX_MM
    gap_search_mm: float = GAP_SEARCH_MM
    thread_angles: int = THREAD_ANGLES
    thread_inside_min: int = THREAD_INSIDE_MIN
    axial_step_mm: float = AXIAL_STEP_MM
    floor_search_mm: float = FLOOR_SEARCH_MM
    head_bearing_mm: float = HEAD_BEARING_MM
    head_bearing_min: float = HEAD_BEARING_MIN
    driver_length_mm: float = DRIVER_LENGTH_MM
    fit_side_cos: float = FIT_SIDE_COS
    captive_steps_max: int = CAPTIVE_STEPS_MAX
    tendon_length_max_mm: float = TENDON_LENGTH_MAX_MM
    abduction_samples: int = ABDUCTION_SAMPLES
    bend_radius_cable_d: float = BEND_RADIUS_CABLE_D
    guide_contact_mm: float = GUIDE_CONTACT_MM
    guide_centre_mm: float = GUIDE_CENTRE_MM
    turn_free_deg: float = TURN_FREE_DEG
    stiffness_ratio_max: float = STIFFNESS_RATIO_MAX
    tolerances: Tolerances = TOLERANCES

    @property
    def min_wall_mm(self) -> float:
        return NOZZLE_WALLS * self.nozzle_mm

    @classmethod
    def for_printer(cls, printer: dict, **kw) -> "Limits":
        return cls(nozzle_mm=float(printer["nozzle_mm"]),
                   bed_mm=(float(printer["bed_x_mm"]), float(printer["bed_y_mm"]), float(printer["bed_z_mm"])), **kw)
