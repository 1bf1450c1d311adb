"""The design: a flat sheet outline with groups of grooves, a material and a protocol.

Plain frozen dataclasses, all lengths in mm, angles in rad, times in s (see
:mod:`groovemorph.units`). Coordinates: x along the sheet length, y across its width,
z through the thickness; the sheet occupies 0 <= z <= thickness, ``side="top"`` grooves
are cut from z = thickness downwards, ``side="bottom"`` ones from z = 0 upwards.
Rectangles occupy [0, length] x [0, width]; annulus sectors are centred at the origin
with the sector symmetric about the +y axis.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Union

from ..materials import Material


@dataclass(frozen=True)
class Rectangle:
    """Rectangular sheet [0, ``length``] x [0, ``width``] [mm]; x is the length axis."""

    length: float
    width: float
    kind: Literal["rectangle"] = "rectangle"


@dataclass(frozen=True)
class AnnulusSector:
    """Annulus sector between ``inner_radius`` and ``outer_radius`` over ``angle`` (theta_a,
    Fig. 4A, 0 < angle <= 2 pi; 2 pi is a full ring), centred at the origin, symmetric about
    +y (uncut, Fig. 4F). A cut sector (Fig. 4E) is the uncut sector intersected with the
    disk bounded by the circle through the three points ``outer_circle``, e.g.
    ((0, 36), (24, 0), (-24, 0)) mm, which then replaces the outer arc."""

    inner_radius: float
    outer_radius: float
    angle: float
    outer_circle: tuple[tuple[float, float], ...] | None = None
    kind: Literal["annulus_sector"] = "annulus_sector"


@dataclass(frozen=True)
class Polygon:
    """Closed polygon, points in mm, counter-clockwise (design files may list them either way:
    the readers turn them; validate() reports a clockwise one built in Python); ``source``
    records the file it came from (SVG/DXF) if any."""

    points: tuple[tuple[float, float], ...]
    source: str | None = None
    kind: Literal["polygon"] = "polygon"


Outline = Union[Rectangle, AnnulusSector, Polygon]


@dataclass(frozen=True)
class Sheet:
    """The flat as-made sheet: an outline (Rectangle, AnnulusSector, Polygon) and its
    ``thickness`` H [mm]."""

    outline: Outline
    thickness: float


@dataclass(frozen=True)
class Region:
    """Axis-aligned box in the sheet plane that clips a groove group (mm)."""

    xmin: float = float("-inf")
    xmax: float = float("inf")
    ymin: float = float("-inf")
    ymax: float = float("inf")


@dataclass(frozen=True)
class GrooveGroup:
    """One group of straight grooves on one face.

    ``parallel``: lines at ``angle`` (beta, Fig. 3A) to the x (length) axis, period
    ``width + gap`` measured perpendicular to the lines; the pattern is centred on the
    outline and starts and ends with a full gap (unless ``count``/``offset`` say otherwise).
    ``radial``: rays from ``center`` with angular period ``angular_period`` (Delta theta,
    Eq. 3); groove width is constant, so the gap grows with radius; ``gap`` then is the gap
    at the inner radius if given instead of ``angular_period``.

    ``width`` is the opening at the face; with ``wall_tilt`` > 0 the walls lean inwards
    and the groove bottom is ``width - 2 depth tan(wall_tilt)`` wide (frustum, Fig. 2C).

    ``offset`` shifts the pattern: a length [mm] across the lines for ``parallel``, an angle
    [rad] for ``radial``. ``inner_radius``/``outer_radius`` (radial only, mm from ``center``)
    end the grooves with vertical caps; without them the outline ends them. The gap of a
    radial group is measured at its inner radius: ``inner_radius`` if given, else the
    distance from ``center`` to the outline (the inner radius of an annulus sector).
    A groove is the straight prism of its trapezoid cross-section along its centre line,
    clipped by vertical walls: outline, ``region`` and the radial caps (see
    :mod:`groovemorph.design.layout`).
    """

    pattern: Literal["parallel", "radial"]
    side: Literal["top", "bottom"]
    width: float
    depth: float
    gap: float | None = None
    angle: float = 1.5707963267948966
    wall_tilt: float = 0.0
    angular_period: float | None = None
    count: int | None = None
    offset: float = 0.0
    center: tuple[float, float] = (0.0, 0.0)
    region: Region | None = None
    inner_radius: float | None = None
    outer_radius: float | None = None

    @property
    def bottom_width(self) -> float:
        import math

        return self.width - 2.0 * self.depth * math.tan(self.wall_tilt)


StageKind = Literal["swell", "deswell"]
#: the stage kinds a protocol knows (Eq. 6's target: the bath's potential 0, or the as-made one)
STAGE_KINDS: tuple[str, ...] = StageKind.__args__


@dataclass(frozen=True)
class Stage:
    """One stage of the protocol: ``kind`` "swell" (in solvent: mu~ relaxes to 0, Eq. 6) or
    "deswell" (in air: back to the as-made value), lasting ``duration`` [s]."""

    kind: StageKind
    duration: float
    #: surface time scale t_d of Eq. 6 for this stage; None = the material's
    t_d: float | None = None


@dataclass(frozen=True)
class Protocol:
    """The stages in order (physics.protocol turns them into the boundary potential of Eq. 6,
    smoothed at each switch); ``end_time`` [s] is their total duration."""

    stages: tuple[Stage, ...] = (Stage("swell", 600.0),)
    #: width of the Fermi-Dirac smoothing at a stage switch [s]; None = t_d / 8
    switch_width: float | None = None

    @property
    def end_time(self) -> float:
        return sum(s.duration for s in self.stages)


@dataclass(frozen=True)
class Symmetry:
    """Which mirror planes to cut the model at (half/quarter models): x = mid-length
    plane, y = mid-width plane (rectangles only)."""

    x: bool = False
    y: bool = False


@dataclass(frozen=True)
class MeshSettings:
    """The design's own mesh choices (``[mesh]`` in a design file); the solver settings'
    sizes, where given, override ``size``."""

    size: float | None = None          #: global element size [mm]; None = automatic
    groove_size: float | None = None   #: size in and around grooves [mm]; None = automatic
    #: radius of the rounded groove-bottom corners of a 2D section [mm]; None = automatic
    #: (0.1 mm, capped by the groove: mesh.section2d.corner_radius), 0 = sharp. A sharp
    #: re-entrant corner is a singularity of the swelling problem: the peak curvature keeps
    #: rising as the mesh is refined (docs/convergence.md); moulded grooves are rounded anyway.
    corner_radius: float | None = None
    #: segments of the polyline of a rounded corner per 90 deg of turn (2D sections); None =
    #: mesh.section2d.DEFAULT_CORNER_SEGMENTS (6). The peak curvature depends on it: refining the
    #: arc lets the compressed corner fold, and the runs read +5 % (12) or fail there (8, 24)
    #: (docs/convergence.md, "Session 16")
    corner_segments: int | None = None


@dataclass(frozen=True)
class Design:
    """A grooved sheet to simulate: material (Table S1 parameters), sheet, groove groups,
    protocol, symmetry planes to model, mesh choices, name and the smallest wall a mould can
    make. Lengths in mm, angles in rad, times in s (read from TOML with units by load_design;
    design.validate lists what is wrong with one built in Python)."""

    material: Material
    sheet: Sheet
    grooves: tuple[GrooveGroup, ...] = ()
    protocol: Protocol = field(default_factory=Protocol)
    symmetry: Symmetry = field(default_factory=Symmetry)
    mesh: MeshSettings = field(default_factory=MeshSettings)
    name: str = "design"
    #: minimum wall (solid material between neighbouring grooves) allowed [mm]
    min_wall: float = 0.1


def expect_design(obj, what: str) -> None:
    """A GroovemorphError when ``obj`` is no Design: a file or example name handed to a function
    of the Python API, which takes designs (``what`` names the function)."""
    if not isinstance(obj, Design):
        from pathlib import Path

        from ..errors import GroovemorphError

        hint = " (read a file or an example with groovemorph.load_design)" if isinstance(obj, (str, Path)) else ""
        raise GroovemorphError(f"{what} takes a Design, got {type(obj).__name__}{hint}")


def shorten(design: Design, end: float) -> Design:
    """The design with its protocol cut at ``end`` seconds (later stages dropped; an ``end`` at or
    past the protocol's end keeps it whole). ValueError unless ``end`` is a positive number."""
    import dataclasses
    import math
    import numbers

    expect_design(design, "shorten")
    if isinstance(end, bool) or not isinstance(end, numbers.Real) or not math.isfinite(end) or end <= 0:
        raise ValueError(f"shorten: end = {end!r} must be a positive time in s")

    stages, t = [], 0.0
    for st in design.protocol.stages:
        if t >= end:
            break
        stages.append(dataclasses.replace(st, duration=min(st.duration, end - t)))
        t += st.duration
    return dataclasses.replace(design, protocol=Protocol(tuple(stages), design.protocol.switch_width))
