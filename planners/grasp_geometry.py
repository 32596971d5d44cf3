"""Grasp geometry without IK: grasp candidates, standoffs, reach, receptacle depths.

Grasp candidates come from an object's primitive shape alone (no scene).

The Fetch gripper frame G (``grasp_frame`` in fetch.urdf) sits between the
finger pads: +x is the approach direction, y runs across the fingers, z is
normal to both. The pads are 0.06 m long along x and 0.03 m tall along z; the
palm face lies ``PALM_OFFSET`` behind G's origin.

A candidate is ``X_OG``: the gripper pose in the object frame O (origin at the
object's geometric centre, z up when upright). The set is discrete on purpose
so that the physics station can build one weld constraint per candidate
before Finalize() (a SAP weld's relative pose is fixed at creation).

The rest is the planar geometry the grasp planner (planners.grasp) builds on: base
standoff poses facing a receptacle's sides (:func:`free_sides` gives the accessible
ones), the arm's reach shell, footprints, depths inside an edge, upright error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from pact_drake.scene_rules import SceneRules, Side, accessible_sides, nav_grid
from pact_drake.world import ObjectKind, Receptacle, SceneCatalog

PAD_HALF_LENGTH = 0.03  # pad extent along G's x, either side of G's origin
PAD_HALF_HEIGHT = 0.015  # pad extent along G's z
PALM_OFFSET = 0.035  # palm face, behind G's origin along -x
MAX_HALF_OPENING = 0.05  # finger joint upper limit (half gap)
OPEN_MARGIN = 0.012  # extra half-gap when opening around an object (up to the limit)
FIT_MARGIN = 0.002  # an object fits if its half width plus this is within the opening
SQUEEZE = 0.004  # half-gap below the object's half width when closed
SIDE_PAD_OVERLAP = 0.018  # a side grasp's pads overlap the object by at least this (height)
FLAT_HEIGHT = 2 * PAD_HALF_HEIGHT + 0.01  # objects lower than this are too flat for side grasps
FLAT_TIP_CLEARANCE = 0.004  # fingertips this far above the support in a flat top grasp
FINE_PADDING = 0.002  # finger padding against the scene while a flat grasp is near its support
TILT_RAD = math.radians(40)  # a tilted grasp's approach, this far from straight down
TILT_TIP_CLEARANCE = 0.016  # a low (not flat) object's tilted grasp: lowest pad corner this high
PALM_HALF_SIZE = (0.05, 0.065, 0.03)  # the palm box (fetch.urdf), behind its face at PALM_OFFSET
TURN_FACING = math.cos(math.radians(30))  # a turned object's side grasp: this near the heading
TILT_PALM_MARGIN = 0.005  # a low object's tilted grasp is kept if the palm clears it by this


@dataclass(frozen=True)
class GraspCandidate:
    """One way to hold an object.

    Attributes:
        name: "top_<deg>" or "side_<deg>" (angle about the object's z).
        X_OG: gripper pose in the object frame.
        half_width: object half width across the fingers (m).
        open_half_gap: finger joint value before closing.
        closed_half_gap: finger joint value commanded when closed.
        approach_O: unit approach direction in O (G's x axis).
        flat: a top grasp of a flat object (lower than ``FLAT_HEIGHT``): the fingers
            straddle its short side with their tips ``FLAT_TIP_CLEARANCE`` above the
            support, below the object's top; planned with ``FINE_PADDING`` on the fingers.
    """

    name: str
    X_OG: RigidTransform
    half_width: float
    open_half_gap: float
    closed_half_gap: float
    approach_O: np.ndarray
    flat: bool = False

    @property
    def is_top(self) -> bool:
        return self.name.startswith("top")

    @property
    def is_side(self) -> bool:
        """A side grasp: level (G's x horizontal), or pitched down a little."""
        return self.name.startswith("side")

    @property
    def is_pitched(self) -> bool:
        """A side grasp pitched down (planners.grasp_pitched): the wrist above the grasp."""
        return self.name.endswith("_pitched")

    @property
    def is_tilted(self) -> bool:
        """A top grasp tilted by ``TILT_RAD`` (the wrist lower: under a board); a flat
        object's, or a low one's whose top edge the tilted palm clears."""
        return self.name.startswith("tilt")


def _top_rotation(yaw: float) -> RotationMatrix:
    """G's x down, G's y horizontal at ``yaw`` about O's z."""
    y = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    x = np.array([0.0, 0.0, -1.0])
    z = np.cross(x, y)
    return RotationMatrix(np.column_stack([x, y, z]))


def _side_rotation(yaw: float) -> RotationMatrix:
    """G's x horizontal, pointing at O's centre from direction ``yaw``; G's z up."""
    x = np.array([-math.cos(yaw), -math.sin(yaw), 0.0])  # approach towards centre
    z = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    return RotationMatrix(np.column_stack([x, y, z]))


def _width_across(kind: ObjectKind, across_yaw: float) -> float:
    """Object full width along the horizontal direction ``across_yaw`` (in O)."""
    if kind.shape != "box":
        return float(kind.size[0])
    c, s = abs(math.cos(across_yaw)), abs(math.sin(across_yaw))
    return float(c * kind.size[0] + s * kind.size[1])


def _depth_along(kind: ObjectKind, yaw: float) -> float:
    return _width_across(kind, yaw)


_CANDIDATES: dict[tuple, tuple[GraspCandidate, ...]] = {}


def grasp_candidates(kind: ObjectKind, *, clearance_margin: float = 0.015) -> list[GraspCandidate]:
    """Top and side grasps of a box, cylinder or sphere, in a fixed order.

    Boxes get the four axis-aligned directions; round shapes get eight
    directions 45 degrees apart. A grasp is kept only if the object fits the
    open fingers. ``clearance_margin`` keeps pads and palm off the support.
    A flat object (lower than ``FLAT_HEIGHT``: phones, remotes, notebooks) gets
    only top grasps, across its short side first, with the fingertips just above
    the support (``FLAT_TIP_CLEARANCE``, independent of ``clearance_margin``, so
    the station's welds and the planner agree): the pads pinch its edges below
    its top instead of closing on air above it.

    The set depends on the shape and size alone and is computed once for each (a new
    list each call; the candidates' arrays are read-only).
    """
    key = (kind.shape, tuple(float(x) for x in kind.size), float(clearance_margin))
    if key not in _CANDIDATES:
        _CANDIDATES[key] = tuple(_read_only(c) for c in _candidates(kind, clearance_margin))
    return list(_CANDIDATES[key])


def _read_only(candidate: GraspCandidate) -> GraspCandidate:
    candidate.approach_O.setflags(write=False)
    return candidate


def _candidates(kind: ObjectKind, clearance_margin: float) -> list[GraspCandidate]:
    h = float(kind.size[2])
    flat = h < FLAT_HEIGHT
    round_shape = kind.shape in ("cylinder", "sphere")
    yaws = (
        [k * math.pi / 4 for k in range(8)] if round_shape else [k * math.pi / 2 for k in range(4)]
    )
    if flat:  # the short side first (stable sort keeps the fixed order among equals)
        yaws = sorted(yaws, key=lambda yaw: round(_width_across(kind, yaw), 6))
    out: list[GraspCandidate] = []
    for yaw in yaws:
        # Top grasp: fingers close along direction ``yaw``.
        width = _width_across(kind, yaw)
        half = width / 2
        if half + FIT_MARGIN <= MAX_HALF_OPENING:
            # Lowest G height keeping pads above the support; palm above the top.
            tip = FLAT_TIP_CLEARANCE if flat else clearance_margin
            z_pads = -h / 2 + PAD_HALF_LENGTH + tip
            z_palm = h / 2 - PALM_OFFSET + 0.008
            z = max(z_pads, z_palm)
            out.append(
                GraspCandidate(
                    name=f"top_{round(math.degrees(yaw)) % 360}",
                    X_OG=RigidTransform(_top_rotation(yaw), [0.0, 0.0, z]),
                    half_width=half,
                    open_half_gap=min(MAX_HALF_OPENING, half + OPEN_MARGIN),
                    closed_half_gap=max(0.0, half - SQUEEZE),
                    approach_O=np.array([0.0, 0.0, -1.0]),
                    flat=flat,
                )
            )
    if flat:  # too flat to pinch from the side; tilted top grasps too (under a board)
        return out + _tilted(kind, out)
    tops = list(out)
    for yaw in yaws:
        # Side grasp from direction ``yaw``: fingers close across it.
        width = _width_across(kind, yaw + math.pi / 2)
        half = width / 2
        if half + FIT_MARGIN > MAX_HALF_OPENING:
            continue
        depth_half = _depth_along(kind, yaw) / 2
        # Object centre sits ``offset`` ahead of G so the palm face clears it.
        # (The pads then overlap the object by at least PAD_HALF_LENGTH + ~3 cm.)
        offset = max(0.0, depth_half - PALM_OFFSET + 0.008)
        # Grasp height: centre, but the pads' lower edge and the palm (0.03 below G)
        # keep off the support; on a low object the pads may stand above its top,
        # overlapping it by at least SIDE_PAD_OVERLAP.
        z = max(0.0, -h / 2 + 0.03 + clearance_margin)
        z = min(z, h / 2 + PAD_HALF_HEIGHT - SIDE_PAD_OVERLAP)
        direction = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        p_OG = direction * offset + np.array([0.0, 0.0, z])
        out.append(
            GraspCandidate(
                name=f"side_{round(math.degrees(yaw)) % 360}",
                X_OG=RigidTransform(_side_rotation(yaw), p_OG),
                half_width=half,
                open_half_gap=min(MAX_HALF_OPENING, half + OPEN_MARGIN),
                closed_half_gap=max(0.0, half - SQUEEZE),
                approach_O=-direction,
            )
        )
    # A low object (e.g. a toy car lying on a shelf's reach) also gets the tilted top
    # grasps whose palm clears it: placed under a board after a top pick (see
    # planners.pick_place) where a vertical hand finds no room.
    return out + [c for c in _tilted(kind, tops, TILT_TIP_CLEARANCE)
                  if _palm_clears(kind, c.X_OG, TILT_PALM_MARGIN)]


def _tilted(kind: ObjectKind, tops: list[GraspCandidate],
            tip: float = FLAT_TIP_CLEARANCE) -> list[GraspCandidate]:
    """The top grasps tilted about the closing direction by ``TILT_RAD`` (one per
    yaw: the yaw set is closed under a half turn, so both tilts occur), the lowest pad
    corner ``tip`` above the support: the wrist stays lower, so an object under (or for)
    a shelf board can be pinched where a vertical hand has no room. ``flat`` as the top
    grasps (a flat object's are planned with the fine finger padding)."""
    h = float(kind.size[2])
    c, s = math.cos(TILT_RAD), math.sin(TILT_RAD)
    tilt = RotationMatrix.MakeYRotation(TILT_RAD)
    z = -h / 2 + tip + PAD_HALF_LENGTH * c + PAD_HALF_HEIGHT * s
    out = []
    for top in tops:
        degrees = int(top.name.split("_")[1])
        R = _top_rotation(math.radians(degrees)).multiply(tilt)
        out.append(GraspCandidate(
            name=f"tilt_{degrees}",
            X_OG=RigidTransform(R, [0.0, 0.0, z]),
            half_width=top.half_width, open_half_gap=top.open_half_gap,
            closed_half_gap=top.closed_half_gap, approach_O=np.array(R.col(0)), flat=top.flat,
        ))
    return out


def _palm_clears(kind: ObjectKind, X_OG: RigidTransform, margin: float) -> bool:
    """The palm box (``PALM_HALF_SIZE`` behind its face) at grasp ``X_OG`` keeps at least
    ``margin`` off the object's bounding box (a separating axis of the two boxes, the
    palm's grown by ``margin``)."""
    R = X_OG.rotation().matrix()
    centre = X_OG.translation() + R[:, 0] * -(PALM_OFFSET + PALM_HALF_SIZE[0])
    half_palm = np.asarray(PALM_HALF_SIZE) + margin
    half_obj = np.asarray(kind.size, float) / 2
    axes = [np.eye(3)[i] for i in range(3)] + [R[:, j] for j in range(3)]
    axes += [np.cross(np.eye(3)[i], R[:, j]) for i in range(3) for j in range(3)]
    for a in axes:
        if np.linalg.norm(a) < 1e-9:
            continue
        reach = float(np.abs(a) @ half_obj + np.abs(R.T @ a) @ half_palm)
        if abs(float(centre @ a)) > reach:
            return True
    return False


# ---- standoffs, reach and receptacles (no IK) ----------------------------------

BASE_RADIUS = 0.28  # the Fetch base footprint (m)
SHOULDER_HEIGHT_RANGE = (0.78, 1.17)  # shoulder-lift joint height, torso down / up
ARM_REACH = 0.95  # shoulder-lift joint to grasp frame, arm straight

_SIDES_CACHE: dict[tuple[int, str], list[Side]] = {}
_GRID_CACHE: dict[int, object] = {}


def free_sides(catalog: SceneCatalog, rec: Receptacle) -> list[Side]:
    """The receptacle's accessible sides (scene_rules), cached per catalog and receptacle."""
    key = (id(catalog), rec.id)
    if key not in _SIDES_CACHE:
        if id(catalog) not in _GRID_CACHE:
            _GRID_CACHE[id(catalog)] = (catalog, nav_grid(catalog, SceneRules()))
        grid = _GRID_CACHE[id(catalog)][1]
        _SIDES_CACHE[key] = accessible_sides(catalog, rec, SceneRules(), grid)
    return _SIDES_CACHE[key]


def yaw_of(vec: np.ndarray) -> float:
    """Heading (rad) of a planar vector."""
    return math.atan2(vec[1], vec[0])


def untried(bases: list[np.ndarray], tried) -> list[np.ndarray]:
    """The standoffs of ``bases`` more than 5 cm (in the plane) from every one in ``tried``."""
    return [b for b in bases
            if all(np.linalg.norm(b[:2] - np.asarray(t)[:2]) > 0.05 for t in tried)]


def standoff_poses(
    rec: Receptacle,
    p_target: np.ndarray,
    distances: tuple[float, ...],
    laterals: tuple[float, ...],
    sides: tuple[str, ...] | None = None,
) -> list[np.ndarray]:
    """Base poses (x, y, yaw) facing the receptacle's sides, best first.

    Sides nearer the target come first; along each side the base lines up
    with the target (plus lateral offsets), ``distance`` out from the edge.
    ``sides`` (names "+x", "-x", "+y", "-y" in the surface frame) restricts
    the sides used; None means all four.
    """
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    ex, ey = np.array([c, s]), np.array([-s, c])
    centre = np.array(rec.center[:2])
    rel = np.asarray(p_target[:2]) - centre
    all_sides = {
        "+x": (ex, rec.extent[0] / 2, ey, rec.extent[1] / 2),
        "-x": (-ex, rec.extent[0] / 2, ey, rec.extent[1] / 2),
        "+y": (ey, rec.extent[1] / 2, ex, rec.extent[0] / 2),
        "-y": (-ey, rec.extent[1] / 2, ex, rec.extent[0] / 2),
    }
    names = list(all_sides) if sides is None else [n for n in all_sides if n in sides]
    scored = []
    for normal, half, along, along_half in (all_sides[n] for n in names):
        depth = half - float(rel @ normal)  # target's distance in from this edge
        u = float(np.clip(rel @ along, -along_half, along_half))
        for k, d in enumerate(distances):
            for m, lat in enumerate(laterals):
                xy = centre + normal * (half + d) + along * (u + lat)
                yaw = yaw_of(-normal)
                # Turn slightly towards the target when offset laterally.
                to_target = np.asarray(p_target[:2]) - xy
                yaw = yaw_of(to_target) if np.linalg.norm(to_target) > 1e-6 else yaw
                scored.append((depth, k + m * 0.5, np.array([xy[0], xy[1], yaw])))
    scored.sort(key=lambda t: (round(t[0], 3), t[1]))
    return [p for _, _, p in scored]


def _shoulder_xy(base: np.ndarray) -> np.ndarray:
    c, s = math.cos(base[2]), math.sin(base[2])
    return base[:2] + 0.03 * np.array([c, s])


def within_reach(base: np.ndarray, p_WG: np.ndarray) -> bool:
    """A cheap necessary condition before IK: the point is inside the arm's shell."""
    horizontal = float(np.linalg.norm(p_WG[:2] - _shoulder_xy(base)))
    lo, hi = SHOULDER_HEIGHT_RANGE
    dz = 0.0 if lo <= p_WG[2] <= hi else min(abs(p_WG[2] - lo), abs(p_WG[2] - hi))
    return math.hypot(horizontal, dz) <= ARM_REACH


def footprint_radius(kind: ObjectKind) -> float:
    """Radius of the circle around the object's footprint (m)."""
    if kind.shape == "box":
        return 0.5 * math.hypot(kind.size[0], kind.size[1])
    return kind.size[0] / 2


def depth_inside(rec: Receptacle, p_W: np.ndarray, outward: np.ndarray) -> float:
    """How far ``p_W`` lies inside ``rec``'s edge in the horizontal direction ``outward``."""
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    ex, ey = np.array([c, s]), np.array([-s, c])
    half = abs(float(outward[:2] @ ex)) * rec.extent[0] / 2
    half += abs(float(outward[:2] @ ey)) * rec.extent[1] / 2
    return half - float((np.asarray(p_W[:2]) - np.array(rec.center[:2])) @ outward[:2])


def offset_pose(X: RigidTransform, d_W: np.ndarray) -> RigidTransform:
    """``X`` translated by ``d_W`` (in W), same rotation."""
    return RigidTransform(X.rotation(), X.translation() + d_W)


def top_grasp_fits(kind: ObjectKind, rec: Receptacle | None) -> bool:
    """A top grasp leaves the hand room above the object on ``rec`` (or no board)."""
    return rec is None or rec.clearance is None or rec.clearance - kind.size[2] > 0.25


def place_yaws(cand: GraspCandidate, forward_yaw: float, extra: list[float] = ()) -> list[float]:
    """Object yaws (W) to place with ``cand`` from a base facing ``forward_yaw``: a side
    grasp fixes it; a top grasp turns the wrist (four yaws, plus ``extra`` ones)."""
    if not cand.is_top:
        return [forward_yaw - yaw_of(cand.approach_O)]
    yaws = [forward_yaw + k * math.pi / 2 for k in range(4)]
    for yaw in extra:
        if all(abs(math.remainder(yaw - y, 2 * math.pi)) > 1e-3 for y in yaws):
            yaws.append(yaw)
    return yaws


def side_grasp_faces(sides: list[GraspCandidate], yaw: float, heading: float) -> bool:
    """One of the side grasps ``sides`` of an object at ``yaw`` (W) comes in within 30
    degrees of a base heading ``heading`` (well inside the 60 degrees a pick allows:
    an object set down turned so that it can be picked again in a side grasp)."""
    c, s = math.cos(yaw), math.sin(yaw)
    forward = np.array([math.cos(heading), math.sin(heading)])
    for cand in sides:
        a = cand.approach_O
        if float(np.array([c * a[0] - s * a[1], s * a[0] + c * a[1]]) @ forward) >= TURN_FACING:
            return True
    return False


def upright_error(X_WO: RigidTransform) -> float:
    """Angle (rad) between the object's z axis and the world's z axis."""
    z = X_WO.rotation().col(2)
    return float(math.acos(np.clip(z[2], -1.0, 1.0)))


def yaw_rotation(yaw: float) -> RotationMatrix:
    return RotationMatrix.MakeZRotation(yaw)
