"""The simulated person walks around furniture and walls (issue 17, item 5).

Unit tests of the navigation grid (pure numpy), then Drake: a real generated person's
day of clips played through the station's HumanAnimator, the humanoid's collision
geometry checked against every furniture and wall box (tests/person_probe.py). While
walking (every walk and turn between the pick, place and activity), no penetration is
deeper than 1 cm; the old straight-line walk (``plan_walks=False``) does penetrate.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from pact_drake.human.motion import MotionConfig, clip_for_task, walk_path

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.nav_grid import NavGrid, path_length, scene_boxes
from pact_drake.world import Box, Task
from tests.fixtures.person import KINDS, small_catalog

SCENES = ("apartment", "cottage", "family_house", "loft", "townhouse")
MAX_DEPTH = 0.01


def _wall_with_gap() -> list[Box]:
    """A wall along x = 2 from y = 0 to 4 with a 1 m gap at y 1.5..2.5."""
    return [Box((2.0, 0.75, 1.0), (0.1, 1.5, 2.0)), Box((2.0, 3.25, 1.0), (0.1, 1.5, 2.0))]


def test_grid_marks_inflated_boxes_and_bounds():
    grid = NavGrid.from_boxes([Box((1.0, 1.0, 0.5), (0.4, 0.2, 1.0))], ((0, 0), (2, 2)), 0.3)
    assert not grid.is_free((1.0, 1.0)) and not grid.is_free((1.0, 1.35))  # 0.25 from the face
    assert grid.is_free((1.0, 1.45)) and grid.is_free((0.2, 0.2))
    assert not grid.is_free((2.5, 1.0)), "outside the bounds counts as occupied"
    yawed = NavGrid.from_boxes([Box((1.0, 1.0, 0.5), (1.0, 0.1, 1.0), yaw=math.pi / 2)],
                               ((0, 0), (2, 2)), 0.1)
    assert not yawed.is_free((1.0, 1.45)) and yawed.is_free((1.45, 1.0))
    with pytest.raises(ValueError, match="radius"):
        NavGrid.from_boxes([], ((0, 0), (1, 1)), -1.0)


def test_astar_goes_through_the_gap_and_smoothing_keeps_clear():
    grid = NavGrid.from_boxes(_wall_with_gap(), ((0, 0), (4, 4)), 0.3)
    path = grid.plan((0.5, 3.5), (3.5, 3.5))
    assert path is not None and path[0] == (0.5, 3.5) and path[-1] == (3.5, 3.5)
    assert any(abs(x - 2.0) < 0.3 and 1.5 < y < 2.5 for x, y in path), "passes the gap"
    for a, b in zip(path, path[1:], strict=False):
        assert grid.segment_free(a, b, slack=0.5 * grid.resolution)
    assert len(path) <= 5, "line-of-sight smoothing leaves a few corners of ~60 cells"
    assert path_length(path) < 1.2 * (math.dist((0.5, 3.5), (2.0, 2.0)) * 2)
    assert grid.plan((0.5, 3.5), (3.5, 3.5)) == path, "deterministic"
    assert grid.plan((0.5, 0.5), (0.5, 3.0)) == [(0.5, 0.5), (0.5, 3.0)], "line of sight"


def test_no_path_through_a_closed_wall_or_a_gap_too_narrow():
    closed = [Box((2.0, 2.0, 1.0), (0.1, 4.0, 2.0))]
    assert NavGrid.from_boxes(closed, ((0, 0), (4, 4)), 0.3).plan((0.5, 2), (3.5, 2)) is None
    narrow = NavGrid.from_boxes(_wall_with_gap(), ((0, 0), (4, 4)), 0.55)
    assert narrow.plan((0.5, 3.5), (3.5, 3.5)) is None
    grid = NavGrid.from_boxes(_wall_with_gap(), ((0, 0), (4, 4)), 0.3)
    assert grid.astar(grid.cell((2.0, 0.5)), grid.cell((3.5, 3.5))) is None, "start occupied"


def _cells_free_pairwise(grid: NavGrid, a, b) -> bool:
    """The grid check of one segment as the walk planner made it before it checked many
    at once: samples every half cell, any sample off the grid or on an occupied cell fails."""
    n = max(2, int(math.ceil(math.dist(a, b) / (grid.resolution / 2))) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    pts = (1 - s) * np.asarray(a, float) + s * np.asarray(b, float)
    cells = np.rint((pts - np.asarray(grid.origin)) / grid.resolution).astype(int)
    nx, ny = grid.free.shape
    if cells.min() < 0 or cells[:, 0].max() >= nx or cells[:, 1].max() >= ny:
        return False
    return bool(grid.free[cells[:, 0], cells[:, 1]].all())


def test_the_grid_check_of_many_ends_at_once_is_the_pairwise_one():
    grid = NavGrid.for_scene(load_scene("apartment"), radius=0.25)
    rng = np.random.default_rng(4)
    free = np.argwhere(grid.free)
    answers = []
    for _ in range(40):
        a = grid.point(tuple(free[rng.integers(len(free))]))
        ends = [tuple(np.add(grid.point(tuple(free[rng.integers(len(free))])),
                             rng.normal(0, 0.03, 2))) for _ in range(25)]
        ends.append((a[0] + 30.0, a[1]))  # off the grid: not free
        ends.append(a)  # no length: two samples on the start
        many = grid._cells_free_to(a, ends)
        assert many.tolist() == [_cells_free_pairwise(grid, a, b) for b in ends]
        assert not many[-2]
        answers += many.tolist()
    assert 0.1 < np.mean(answers) < 0.9  # both answers, often


def _grid_of_every_footprint(grid: NavGrid) -> np.ndarray:
    """``free`` as the grid was rasterised before blocks: every cell against every box."""
    nx, ny = grid.free.shape
    gx, gy = np.meshgrid(grid.origin[0] + grid.resolution * np.arange(nx),
                         grid.origin[1] + grid.resolution * np.arange(ny), indexing="ij")
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    return (grid.footprints.distance(points) >= grid.radius).reshape(nx, ny)


@pytest.mark.parametrize("scene", ["apartment", "townhouse"])
def test_the_grid_rasterised_in_blocks_is_the_grid_of_every_footprint(scene, monkeypatch):
    catalog = load_scene(scene)
    for radius in (0.42, 0.27, 0.0):
        grid = NavGrid.for_scene(catalog, radius)
        assert np.array_equal(grid.free, _grid_of_every_footprint(grid))
    # Positive control: blocks that keep only the footprints within half the radius
    # mark cells free that are not.
    footprints = type(grid.footprints)
    distance = footprints.distance
    monkeypatch.setattr(footprints, "distance", lambda self, p, within=None: distance(
        self, p, None if within is None else within / 2))
    tight = NavGrid.for_scene(catalog, 0.42)
    assert not np.array_equal(tight.free, _grid_of_every_footprint(tight))


def _astar_by_cell_tuples(grid: NavGrid, start, goal, lifo: bool = False):
    """A* as the walk planner ran it before flat indices: cells as tuples, the octile
    heuristic by a function, ties by insertion order (``lifo``: the latest first)."""
    if not (grid._inside(start) and grid._inside(goal) and grid.free[start] and grid.free[goal]):
        return None
    free, (nx, ny) = grid.free.tolist(), grid.free.shape
    gi, gj = goal

    def h(i, j):
        di, dj = abs(i - gi), abs(j - gj)
        return max(di, dj) + (math.sqrt(2.0) - 1.0) * min(di, dj)

    steps = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0), (1, 1, math.sqrt(2.0)),
             (1, -1, math.sqrt(2.0)), (-1, 1, math.sqrt(2.0)), (-1, -1, math.sqrt(2.0)))
    cost, parent, closed, count = {start: 0.0}, {}, set(), 0
    heap = [(h(*start), 0, start)]
    while heap:
        _, _, c = heapq.heappop(heap)
        if c in closed:
            continue
        if c == goal:
            path = [c]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            return path[::-1]
        closed.add(c)
        for di, dj, step in steps:
            n = (c[0] + di, c[1] + dj)
            if not (0 <= n[0] < nx and 0 <= n[1] < ny) or not free[n[0]][n[1]] or n in closed:
                continue
            if di and dj and not (free[n[0]][c[1]] and free[c[0]][n[1]]):
                continue
            g = cost[c] + step
            if g < cost.get(n, math.inf):
                cost[n], parent[n] = g, c
                count += 1
                heapq.heappush(heap, (g + h(*n), -count if lifo else count, n))
    return None


def test_astar_finds_the_paths_of_the_search_by_cell_tuples():
    differ_if_ties_differ = 0
    for scene, radius in (("apartment", 0.42), ("family_house", 0.27)):
        grid = NavGrid.for_scene(load_scene(scene), radius)
        free = np.argwhere(grid.free)
        rng = np.random.default_rng(8)
        for _ in range(30):
            a, b = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
            path = grid.astar(a, b)
            assert path == _astar_by_cell_tuples(grid, a, b)
            differ_if_ties_differ += path != _astar_by_cell_tuples(grid, a, b, lifo=True)
        assert grid.astar((0, 0), tuple(free[0])) is None  # a start off the free cells
    # Positive control: ties broken the other way give other (equally short) paths.
    assert differ_if_ties_differ > 0


def test_plan_steps_out_of_a_tight_start_and_into_a_tight_goal():
    grid = NavGrid.from_boxes(_wall_with_gap(), ((0, 0), (4, 4)), 0.3)
    start, goal = (1.8, 0.5), (2.2, 3.6)  # both 0.15 m from the wall
    assert not grid.is_free(start) and not grid.is_free(goal)
    path = grid.plan(start, goal)
    assert path is not None and path[0] == start and path[-1] == goal
    assert math.dist(path[0], path[1]) <= 0.6 and math.dist(path[-2], path[-1]) <= 0.6
    assert grid.nearest_free((2.0, 0.5), 0.1) is None


def test_scene_boxes_leave_out_what_a_person_cannot_hit():
    catalog = load_scene("apartment")
    boxes = scene_boxes(catalog)
    assert len(boxes) <= len(catalog.walls) + sum(len(f.boxes) for f in catalog.furniture)
    assert all(b.center[2] - b.size[2] / 2 < 2.0 for b in boxes)
    assert scene_boxes(catalog, max_height=0.0) == []


def test_walks_in_the_small_scene_keep_the_footprint_clear():
    catalog, cfg = small_catalog(), MotionConfig()
    task = Task("pick_place", "mug to table", "mug_1", "mug", "drinkware", "table", "counter_a")
    clip = clip_for_task(task, catalog, KINDS, catalog.person_start, seed=0)
    grid = NavGrid.for_scene(catalog, cfg.body_radius)
    for x, y, z, _ in clip.pelvis:
        if z >= cfg.pelvis_height - 0.02:  # standing or walking
            assert grid.clearance([(x, y)])[0] >= cfg.body_radius - 0.03, (x, y)
    path = walk_path(catalog, (1.0, 1.2), (7.5, 3.0), cfg)
    straight = MotionConfig(plan_walks=False)
    assert walk_path(catalog, (1.0, 1.2), (7.5, 3.0), straight) == [(1.0, 1.2), (7.5, 3.0)]
    assert path_length(path) >= math.dist((1.0, 1.2), (7.5, 3.0)) - 1e-9


# ---- Drake: the humanoid's own geometry ------------------------------------------------

def _walk_depths(scene: str, profile: str, config: MotionConfig | None = None
                 ) -> tuple[float, float]:
    """(deepest penetration while walking, deepest overall) over a day of ``profile``."""
    from tests.person_probe import PersonProbe, day_clips

    kinds = load_object_kinds()
    catalog = load_scene(scene)
    probe = PersonProbe(catalog, kinds)
    walking, overall = 0.0, 0.0
    for clip in day_clips(catalog, kinds, profile, seed=0, config=config):
        hits = probe.depths(clip)
        walking = max([walking] + [h.depth for h in hits if h.walking])
        overall = max([overall] + [h.depth for h in hits])
    return walking, overall


def test_walks_clear_furniture_and_the_straight_walk_does_not():
    """A real person's day in the apartment: planned walks stay clear; the old straight
    lines (same tasks, same code path) walk through walls and furniture."""
    walking, _ = _walk_depths("apartment", "person_01")
    assert walking <= MAX_DEPTH
    straight, _ = _walk_depths("apartment", "person_01", MotionConfig(plan_walks=False))
    assert straight > 0.1, "positive control: a straight walk must cross furniture"


def test_the_probe_sees_a_person_inside_a_box():
    """The probe itself: a person standing inside the kitchen counter is reported."""
    from pact_drake.world import MotionClip
    from tests.person_probe import PersonProbe

    catalog = load_scene("apartment")
    probe = PersonProbe(catalog, load_object_kinds())
    counter = next(f for f in catalog.furniture if f.id == "kitchen_counter").boxes[0]
    pose = (counter.center[0], counter.center[1] + 0.3, 0.93, 0.0)
    still = MotionClip("stand", (0.0, 1.0), (pose, pose), ((0.0,) * 14, (0.0,) * 14))
    hit = probe.deepest(still)
    assert hit is not None and hit.depth > 0.05 and "kitchen_counter" in hit.scene


@pytest.mark.slow
@pytest.mark.parametrize("scene", SCENES)
def test_a_day_of_walks_in_every_scene_stays_clear(scene):
    walking, _ = _walk_depths(scene, "person_01")
    assert walking <= MAX_DEPTH, f"{scene}: the person walked {walking:.3f} m into furniture"


def test_grid_is_pure_numpy():
    import ast
    from pathlib import Path

    import pact_drake.nav_grid as module

    tree = ast.parse(Path(module.__file__).read_text())
    names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
             for a in n.names}
    names |= {n.module.split(".")[0] for n in ast.walk(tree)
              if isinstance(n, ast.ImportFrom) and n.module}
    assert names <= {"__future__", "heapq", "math", "collections", "dataclasses", "numpy",
                     "pact_drake"}
    assert np.all(np.isfinite(NavGrid.for_scene(small_catalog(), 0.3).clearance([(1, 1)])))


# ---- the person steps aside for a waiting robot (pact_drake.sim.person_yield) ----------

def test_the_person_steps_aside_clear_of_the_robot_and_the_furniture():
    from pact_drake.clips import sample_clip, standing_pose, validate_clip
    from pact_drake.sim.person_yield import BODY_RADIUS, ROBOT_HALF_SIDE, step_aside_clip
    from tests.person_probe import PersonProbe

    catalog = load_scene("apartment")
    rec = catalog.receptacle("coffee_counter")  # the person in front of it, the robot near
    start = (rec.center[0], rec.center[1] + rec.extent[1] / 2 + 0.3)
    robot = (rec.center[0] - 0.9, start[1] + 0.3)
    keep = [start, tuple(rec.center[:2])]
    clip = step_aside_clip(catalog, standing_pose(*start, -math.pi / 2), keep, 0.8, robot,
                           tuple(rec.center[:2]))
    assert clip is not None
    validate_clip(clip)
    end = clip.pelvis[-1][:2]
    assert min(math.dist(end, k) for k in keep) >= 0.8 - 1e-9
    assert catalog.room_at(end) is not None
    for t in np.linspace(clip.times[0], clip.times[-1], 200):  # never through the robot
        x, y = sample_clip(clip, float(t))[:2]
        gap = np.maximum(np.abs(np.array([x, y]) - np.array(robot)) - ROBOT_HALF_SIDE, 0.0)
        assert float(np.linalg.norm(gap)) >= BODY_RADIUS - 0.03, (t, x, y)
    deepest = PersonProbe(catalog, load_object_kinds()).deepest(clip)
    assert deepest is None or deepest.depth <= MAX_DEPTH, deepest
    # Nowhere far enough: no clip (the robot then stops waiting).
    assert step_aside_clip(catalog, standing_pose(*start, 0.0), keep, 50.0, robot) is None
