"""Base-only checks answered without Drake (planners.planar_clearance): the floor-plane
bounds, and the same answers as the checker through PlanningWorld.validity."""

import math

import numpy as np
import pytest
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.person_shapes import PersonShapes
from pact_drake.planners.planar_clearance import GuardCache, PlanarGuard, RoundedRects, shadow
from pact_drake.planners.planar_tiles import Packed, TiledTests, _Kept
from pydrake.geometry import Box, Capsule, Cylinder, Sphere
from pydrake.math import RigidTransform, RollPitchYaw

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.fetch import load_fetch_spec

M = load_fetch_spec()


def test_rounded_rectangle_distances():
    rects = RoundedRects.of([(np.array([0.0, 0.0]), np.array([1.0, 0.5]), 0.0, 0.0)])
    d = rects.distance(np.array([[2.0, 0.0], [0.0, 1.5], [2.0, 1.5], [0.5, 0.0]]))
    assert d == pytest.approx([1.0, 1.0, math.hypot(1.0, 1.0), -0.5])
    turned = RoundedRects.of([(np.array([1.0, 1.0]), np.array([1.0, 0.5]), math.pi / 2, 0.25)])
    # Turned a quarter: 1 m half length along y; grown by 0.25 m.
    assert turned.distance(np.array([[1.0, 3.0], [2.0, 1.0]])) == pytest.approx([0.75, 0.25])
    assert turned.farthest_from_origin() == pytest.approx(math.hypot(1.5, 2.0) + 0.25)
    assert RoundedRects.of([]).distance(np.zeros((3, 2))).tolist() == [np.inf] * 3


def test_shadows_bound_each_shape():
    yawed = RigidTransform(RollPitchYaw(0, 0, 0.3), [1.0, 2.0, 0.5])
    box = shadow(Box(0.4, 0.2, 1.0), yawed)
    assert box.prism and box.rect[2] == pytest.approx(0.3)
    assert (box.z_lo, box.z_hi) == pytest.approx((0.0, 1.0))
    tilted = shadow(Box(0.4, 0.2, 1.0), RigidTransform(RollPitchYaw(0.5, 0, 0), [0, 0, 1]))
    assert not tilted.prism  # its world-aligned bounding box instead
    assert tilted.rect[1][1] == pytest.approx(0.1 * math.cos(0.5) + 0.5 * math.sin(0.5))
    lying = shadow(Cylinder(0.1, 0.6), RigidTransform(RollPitchYaw(0, math.pi / 2, 0), [0, 0, 1]))
    assert not lying.prism and lying.rect[1] == pytest.approx([0.3, 0.0])
    assert (lying.z_lo, lying.z_hi) == pytest.approx((0.9, 1.1))
    standing = shadow(Cylinder(0.1, 0.6), RigidTransform([0, 0, 1]))
    assert standing.prism and standing.rect[3] == pytest.approx(0.1)
    assert shadow(Capsule(0.1, 0.6), RigidTransform()).z_hi == pytest.approx(0.4)
    assert shadow(Sphere(0.2), RigidTransform()).rect[3] == pytest.approx(0.2)


def test_a_guard_clears_far_poses_and_proves_hits_near_prisms():
    # A base cylinder (the core) and a hand 0.5 m ahead: the disc has radius 0.55.
    robot = [shadow(Cylinder(0.3, 0.3), RigidTransform([0, 0, 0.2])),
             shadow(Sphere(0.05), RigidTransform([0.5, 0, 0.8]))]
    wall = shadow(Box(0.1, 4.0, 2.0), RigidTransform([2.0, 0.0, 1.0]))  # face at x = 1.95
    guard = PlanarGuard(robot, [wall], 0.01, [(robot[0], [wall])], 0.01)
    assert guard.radius == pytest.approx(0.55)
    xy = np.array([[1.38, 0.0], [1.5, 0.0], [1.65, 0.0], [1.8, 0.0]])
    clear, hit = guard.verdicts(xy, np.zeros(4))
    assert clear.tolist() == [True, False, False, False]
    # Closer than the padding (the least gap, 0.01 m, at x = 1.64) is a hit.
    assert hit.tolist() == [False, False, True, True]


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(load_scene("apartment"), load_object_kinds(), PlanningConfig())


def _poses(world: PlanningWorld, n: int, seed: int) -> np.ndarray:
    rooms = world.catalog.rooms
    lo = [min(r.box_min[0] for r in rooms), min(r.box_min[1] for r in rooms)]
    hi = [max(r.box_max[0] for r in rooms), max(r.box_max[1] for r in rooms)]
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(lo[0], hi[0], n), rng.uniform(lo[1], hi[1], n),
                            rng.uniform(-math.pi, math.pi, n)])


def _checker_answers(world: PlanningWorld, posture: np.ndarray, X: np.ndarray) -> np.ndarray:
    Q = np.tile(posture, (len(X), 1))
    Q[:, M.base] = X
    full = np.tile(world.q_full, (len(X), 1))
    full[:, world.fetch_slice] = Q
    return np.asarray(world.checker.CheckConfigsCollisionFree(list(full)), bool)


def _person_at(x: float, y: float) -> np.ndarray:
    q = PersonShapes().default_positions()
    q[4:7] = [x, y, 0.95]
    return q


@pytest.mark.parametrize("posture_name", ["stow", "ready", "holding"])
def test_guarded_base_checks_are_the_checkers_answers(world, posture_name):
    x0, y0 = world.catalog.robot_start[:2]
    world.set_person_positions(_person_at(x0 + 1.2, y0 + 0.3))
    posture = M.configuration("ready" if posture_name == "ready" else "stow")
    X = _poses(world, 1500, seed=len(posture_name))
    held = world.catalog.objects[0].id
    if posture_name == "holding":
        world.attach(held, RigidTransform([0.0, 0.0, 0.0]))
    try:
        skipped = world.num_skipped
        valid = world.validity(posture, np.asarray(M.base))
        guarded = valid.batch(X)
        singles = np.array([valid(x) for x in X[:150]])
        checks = world.num_checks
        valid.batch(X[:600])
        batch_checks, checks = world.num_checks - checks, world.num_checks
        wholes = np.array([valid.all_free(X[k:k + 4]) for k in range(0, 600, 4)])
        whole_checks = world.num_checks - checks
        truth = _checker_answers(world, posture, X)
    finally:
        if posture_name == "holding":
            world.detach(world.object_pose(held))
    assert np.array_equal(guarded, truth)
    assert np.array_equal(singles, truth[:150])
    # All-or-nothing batches: np.all of the verdicts; a guard-seen collision needs no check.
    assert np.array_equal(wholes, truth[:600].reshape(-1, 4).all(axis=1))
    assert 0 < wholes.sum() < len(wholes)
    assert whole_checks < batch_checks  # the checker saw fewer of them
    assert 0 < truth.sum() < len(X)  # both answers occur
    assert world.num_skipped - skipped > len(X) // 4  # the guard answered many itself


def test_a_guard_that_missed_a_move_disagrees_with_the_checker(world):
    """Positive control: the comparison above sees a guard built before the person
    walked in (its geometry version put back, as if the move had not been seen)."""
    x0, y0 = world.catalog.robot_start[:2]
    world.set_person_positions(_person_at(x0 + 40.0, y0))  # far outside the scene
    posture = M.stow
    valid = world.validity(posture, np.asarray(M.base))
    rng = np.random.default_rng(5)
    near = np.column_stack([x0 + 1.5 + rng.uniform(-0.6, 0.6, 400),
                            y0 + rng.uniform(-0.6, 0.6, 400), rng.uniform(-3, 3, 400)])
    valid.batch(near[:1])  # the guard is built with the person far away
    version = world._geometry_version
    world.set_person_positions(_person_at(x0 + 1.5, y0))
    truth = _checker_answers(world, posture, near)
    world._geometry_version = version  # hide the move from the guard
    stale = valid.batch(near)
    assert np.any(stale != truth)
    world._geometry_version += 1  # seen again: the same answers as the checker
    assert np.array_equal(valid.batch(near), truth)


def _guard_in(world: PlanningWorld, posture: np.ndarray) -> PlanarGuard:
    return world._build_guard(posture)


def _floor_poses(world: PlanningWorld, n: int, seed: int) -> np.ndarray:
    """Poses across the floor, half of them in batches of ten along short edges, as
    the planners ask."""
    rng = np.random.default_rng(seed)
    X = _poses(world, n, seed)
    edges = X[: n // 2].reshape(-1, 10, 3)
    edges[:] = edges[:, :1] + np.linspace(0, 1, 10)[None, :, None] * rng.uniform(
        -0.4, 0.4, (len(edges), 1, 3))
    return X


@pytest.mark.parametrize("posture_name", ["stow", "ready"])
def test_tiled_verdicts_are_those_of_measuring_every_shape(world, posture_name):
    x0, y0 = world.catalog.robot_start[:2]
    world.set_person_positions(_person_at(x0 + 1.2, y0 + 0.3))
    guard = _guard_in(world, M.configuration(posture_name))
    X = _floor_poses(world, 4000, seed=7)
    tiled, exact = [], []
    for batch in X.reshape(-1, 10, 3):  # batches, so tiles are found as they are reached
        tiled.append(np.column_stack(guard.verdicts(batch[:, :2], batch[:, 2])))
        exact.append(np.column_stack(guard.measure_all(batch[:, :2], batch[:, 2])))
    tiled, exact = np.concatenate(tiled), np.concatenate(exact)
    assert np.array_equal(tiled, exact)
    clear, hit = exact.T
    assert clear.sum() > 500 and hit.sum() > 100 and (~clear & ~hit).sum() >= 20  # all three
    sizes = guard.tiles.tile_sizes()
    assert 0 < len(sizes) and np.mean(sizes) < len(guard.tiles.rows) / 5  # rows left out


def test_tiles_that_forget_their_size_disagree(world):
    """Positive control: rows found at a tile's centre alone (its size taken as 0)
    miss rows that decide poses away from the centre."""
    guard = _guard_in(world, M.stow)
    guard.tiles = TiledTests(guard.tiles.rows, guard._extent(), True)
    guard.tiles.half_diagonal = 0.0
    X = _floor_poses(world, 4000, seed=8)
    tiled = np.column_stack(guard.verdicts(X[:, :2], X[:, 2]))
    exact = np.column_stack(guard.measure_all(X[:, :2], X[:, 2]))
    assert np.any(tiled != exact)


def test_guard_cache_keeps_recent_postures_while_geometry_and_padding_stay():
    built = []

    def build(posture: np.ndarray) -> object:
        built.append(posture.copy())
        return object()

    cache = GuardCache(size=2)
    a, b, c = np.zeros(3), np.ones(3), np.full(3, 2.0)

    def get(p: np.ndarray, version: int = 0, padding: bytes = b"p") -> object:
        return cache.get(p, version, padding, build)

    ga, gb = get(a), get(b)
    assert get(a) is ga and get(b) is gb and len(built) == 2  # both kept
    get(c)  # a is now the least recent: it goes
    assert get(b) is gb and len(built) == 3
    assert get(a) is not ga and len(built) == 4
    assert get(c, version=1) is not None and len(built) == 5  # a shape changed
    assert get(c, version=1, padding=b"q") is not None and len(built) == 6  # padding changed
    assert get(b, version=1, padding=b"q") is not gb  # the old guards went with them


def test_a_padding_change_rebuilds_the_guard(world):
    """After the checker's padding grows, base queries get the checker's answers under
    the new padding. Positive control: the guard built before the change calls poses
    clear that now collide."""
    posture = M.stow
    X = _floor_poses(world, 3000, seed=11)
    valid = world.validity(posture, np.asarray(M.base))
    valid.batch(X[:1])
    stale = world._build_guard(posture)
    saved = np.array(world.checker.GetPaddingMatrix(), copy=True)
    grown = saved + 0.08
    np.fill_diagonal(grown, saved.diagonal())
    world.checker.SetPaddingMatrix(grown)
    try:
        answers = valid.batch(X)
        truth = _checker_answers(world, posture, X)
        stale_clear, _ = stale.verdicts(X[:, :2], X[:, 2])
    finally:
        world.checker.SetPaddingMatrix(saved)
    assert np.array_equal(answers, truth)
    assert np.any(stale_clear & ~truth)


def test_kept_rows_survive_their_arrays_growing():
    """Tiles' rows kept one after another: gathered back the same after the arrays grew."""
    rng = np.random.default_rng(3)
    kept, packs = _Kept(), []
    for k in (3000, 2500, 7, 5000):
        packs.append(Packed(rng.normal(size=(4, k)) + 1j * rng.normal(size=(4, k)),
                            rng.uniform(size=k), rng.uniform(size=k),
                            rng.integers(1, 5, k).astype(np.int8)))
        assert kept.add(packs[-1]) == len(packs)
    rows, sizes, starts = kept.gather(np.array([4, 1, 3, 4]))
    assert sizes.tolist() == [5000, 3000, 7, 5000] and starts.tolist() == [0, 5000, 8000, 8007]
    for p, s in zip([packs[3], packs[0], packs[2], packs[3]], starts, strict=True):
        n = len(p)
        assert np.array_equal(rows.z[:, s:s + n], p.z)
        assert np.array_equal(rows.bits[s:s + n], p.bits)
        assert np.array_equal(rows.limit2[s:s + n], p.limit2)
