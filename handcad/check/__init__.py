"""Verification of a part set: every check returns figures with their limits, never a bare bool.

A :class:`Report` holds :class:`CheckResult` rows (name, parts, ok, figure,
limit, unit, note). The same code runs inside ``export_set`` (on the files it
has just written) and in ``handcad check DIR`` (on a folder read back from
disk), through :func:`handcad.check.model.load_model` and
:func:`handcad.check.run.run_checks`. The checks read the files and the
design alone: this package imports only :mod:`handcad.core` and
:mod:`handcad.design` (no CAD kernel).

Modules: :mod:`.report` (results), :mod:`.limits`, :mod:`.model` (a folder
read back), :mod:`.geometry` (capsules, boxes, overlaps), :mod:`.integrity` (the manifest's own hash, file hashes, unknown and
unreadable files), :mod:`.part` (per part), :mod:`.mating` (pairs and cable routes),
:mod:`.posed` (parts at a pose), :mod:`.motion`, :mod:`.grasp` (pinch and
grasp size), :mod:`.overhang` (support-free printing), :mod:`.slicer`,
:mod:`.record` (the assembly record of ``manifest["assembly"]``) and its checks
:mod:`.assembly` (:mod:`.fastening`, :mod:`.screws`, :mod:`.tendons` with
:mod:`.cable`, :mod:`.stiffness`, :mod:`.envelope`; :mod:`.probe` casts rays and
tests points on cropped manifolds), :mod:`.run` (everything, and ``handcad check``).

Checks, with the named limits of :class:`handcad.check.limits.Limits`:

per part (from the STL file; PET sheets and bought envelopes from ``hand.glb``)
    ``manifold`` (manifold3d status NoError after merging vertices, no open
    or over-shared edge), ``one_body``, ``genus`` (when ``meta["genus"]``),
    ``volume`` (> 0), ``bed_fit`` (printer profile of templates/printers.toml),
    ``wall_thickness`` (inward ray casting from sampled surface points: the
    thinnest wall must be >= two nozzle widths; flexure parts and
    ``meta["thin_zones"]`` boxes have their own minimum; a far face more than
    :data:`~handcad.core.mesh.WALL_ANTIPARALLEL_DEG` from antiparallel is a sharp edge, not a
    wall), ``cable_channel`` and ``fastener_hole`` (a cylinder of cable
    diameter + clearance, or of the fastener diameter, swept along the
    channel or hole axis must not cut the part). Part meta keys read:
    ``genus``, ``min_wall_mm``, ``thin_zones`` [{box: [[x,y,z],[x,y,z]] world,
    min_wall_mm}], ``channels`` [{name, points: world polyline, diameter_mm
    (cable), clearance_mm, channel_mm (optional, the modelled diameter)}],
    ``holes`` [{name, center, axis (world), length_mm, fastener_d_mm}]. Without
    ``channels``, finger shells' channels come from handcad.parts.finger's
    meta (:func:`handcad.check.part.derived_channels`).
mating
    ``contact_clearance``: every pair of the manifest's ``contacts`` has its
    minimum gap inside the intended range. ``static_overlap``: no two other
    parts intersect at the open pose. The palm's recorded cable routes: ``cable_route`` (no run cuts a
    part), ``cable_fleet_angle``, ``cable_entry_angle``, ``cable_bend_held`` (every turn rests on palm
    material: a hole's edge, a tube's mouth, a lid channel), ``tendon_wrap`` (the capstan factor of its turns
    from the pulley to the first joint, the thumb's way in included), and for the thumb's flexion cable
    ``cable_route_thumb_motion`` (its last run clear of the thumb's parts over the abduction range, open and
    closed) and ``tendon_length_abduction`` (the free run to its entry over the abduction range).
motion
    every finger open -> closed in :attr:`~handcad.check.limits.Limits.sweep_steps` steps (rigid
    bodies of ``poses.body_transforms``, :mod:`handcad.design.poses`), the thumb over a grid of its
    abduction and flexion ranges: ``motion_collision`` (intersection volume
    of parts on bodies not meant to touch, AABB prefiltered),
    ``finger_gap`` (neighbour fingers), ``finger_palm_gap``, ``pinch``
    (index and middle tip can meet the thumb tip), ``grasp_size`` (the
    largest cylinder between the real finger and thumb pads and the palm, next
    to the kinematic d_max,obj and the paper's figures).
integrity (``handcad check DIR`` only)
    ``manifest_hash``, ``file_present``, ``file_hash``, ``file_unknown``, ``file_readable``,
    ``manifest_parts``, ``part_geometry``.
printing
    ``overhang`` (unsupported facet area in print orientation, mm2, limit 0).
assembly record (:mod:`.assembly`; absent: one failed ``assembly`` row; ``null``: one ok row)
    ``assembly_names``, ``assembly_steps``, ``retention``, per screw ``screw_engagement``,
    ``screw_tip_clearance``, ``screw_floor``, ``screw_clearance``, ``screw_head``, ``screw_bearing``,
    ``tool_access``; ``captive``, ``snap``, ``snap_rest``, ``fit_clearance``; per tendon
    ``tendon_route``, ``bend_radius``, ``bend_support``, ``tendon_wrap``, ``tendon_length_abduction``,
    ``tendon_length_poses``, ``tendon_anchor``, ``tensioner_travel``; ``stiffness``,
    ``stiffness_ratio``; ``base_to_palm``, ``palm_width``, ``palm_thickness``, ``hand_length``.
    Without a record, ``stiffness`` and ``stiffness_ratio`` still run, on each finger's strip and PET
    from the parts' own meta (``check/stiffness.py``: ``parts_stiffness_checks``).
slicer (``--slice``, when ``prusa-slicer`` is on PATH)
    ``slice``: grams and print time of each STL with its material's settings;
    ``slicer_support``: grams of support material with supports enabled (limit 0).

Flexures and PET inserts (families ``flexure``, ``pet_insert``, or
``meta["deformable"]``) bend: they are left out of the rigid-body motion
checks (their fit is checked at the open pose), and flexure walls have their
own minimum. Contact pairs on different bodies are swept too: they may touch
(intersection <= the collision tolerance) but not interpenetrate.
"""
