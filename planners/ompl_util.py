"""A thin, deterministic wrapper around OMPL's geometric planners.

OMPL facts this module relies on (OMPL 2.0.1, nanobind bindings):

* States are allocated with ``SpaceInformation.allocState`` and never freed
  (``freeState`` segfaults from Python); values are set by explicit slices.
* ``ompl.util.RNG.setSeed`` must be called before any sampling. OMPL hands
  every new RNG (planner, sampler, simplifier) the next seed of one global
  seed generator; calling ``setSeed`` again *resets* that generator (OMPL logs
  "Random number generation already started"; we silence it). We therefore
  seed once per planning problem, from the scenario seed and the problem's
  key, so a plan depends only on (seed, problem), not on what the process
  planned before. ``tests/test_planners_ompl.py`` pins this down.
* ``solve`` holds the GIL; validity checks are Python callbacks. A validity
  function with a ``batch`` form (PlanningWorld.validity) gets a Python
  ``MotionValidator`` that checks each edge in one parallel batch: about 2x
  fewer seconds per check on 2 cores, and one callback per edge, not per state.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import os
import sys
import time
from collections.abc import Callable, Sequence

import numpy as np
import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou

ou.setLogLevel(ou.LOG_WARN)

PLANNER_NAMES: tuple[str, ...] = tuple(
    name
    for name in dir(og)
    if name[:1].isupper()
    and isinstance(getattr(og, name), type)
    and issubclass(getattr(og, name), ob.Planner)
)


class PlanningTimeout(RuntimeError):
    """OMPL found no path within its time limit; ``goal`` names the motion."""

    def __init__(self, goal: str, time_limit_s: float, detail: str = "",
                 limit: str | None = None) -> None:
        self.goal = goal
        self.time_limit_s = time_limit_s
        msg = f"no path to '{goal}' within {limit or f'{time_limit_s:.2f} s'}"
        super().__init__(msg + (f" ({detail})" if detail else ""))


class InvalidEndpoint(RuntimeError):
    """The start or goal of a motion is in collision or out of bounds."""

    def __init__(self, goal: str, which: str) -> None:
        self.goal = goal
        self.which = which
        super().__init__(f"{which} configuration of motion '{goal}' is invalid (collision)")


# Planners that grow their roadmap in a second thread: that thread calls the Python
# validity checker while solve() holds the GIL in the calling thread -> deadlock.
THREADED_PLANNERS = ("PRM", "PRMstar")


def planner_class(name: str) -> type:
    """Resolve an OMPL geometric planner by name (``RRTConnect``, ``RRTstar``, ...)."""
    cls = getattr(og, name, None)
    usable = [n for n in PLANNER_NAMES if n not in THREADED_PLANNERS]
    if name not in PLANNER_NAMES or cls is None:
        raise ValueError(
            f"unknown OMPL planner '{name}'; valid geometric planners include: " + ", ".join(usable)
        )
    if name in THREADED_PLANNERS:
        raise ValueError(
            f"OMPL planner '{name}' builds its roadmap in a second thread, which deadlocks "
            f"with Python validity checks (solve holds the GIL); use one of: " + ", ".join(usable)
        )
    return cls


def problem_seed(seed: int, key: str) -> int:
    """A positive 31-bit seed derived from the scenario seed and a problem key."""
    digest = hashlib.sha256(f"{int(seed)}|{key}".encode()).digest()
    return int.from_bytes(digest[:4], "little") % (2**31 - 2) + 1


def seed_ompl(seed: int) -> None:
    """(Re)seed OMPL's global seed generator before a planning problem."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed))
    ou.setLogLevel(level)


def plan_path(
    *,
    lower: np.ndarray,
    upper: np.ndarray,
    is_valid: Callable[[np.ndarray], bool],
    start: np.ndarray,
    goals: Sequence[np.ndarray],
    planner: str,
    time_limit_s: float,
    edge_step: float,
    seed: int,
    name: str,
    simplify: bool = True,
    check_budget: int | None = None,
) -> np.ndarray:
    """Plan a collision-free joint-space path from ``start`` to any of ``goals``.

    The space is the box [lower, upper]; edges are checked every ``edge_step``
    (in the space's units). Returns the (simplified) path as an (n, dim) array
    whose first row is ``start`` and whose last row is one of ``goals``.
    Raises InvalidEndpoint or PlanningTimeout.

    ``check_budget``: a solve stops after this many configuration checks, so
    that its result depends on the seed and the problem only, never on the
    machine's speed or load; ``time_limit_s`` then only caps a pathological
    solve (a solve stopped by it says so). Without a budget the wall clock
    decides, as OMPL's own ``solve(seconds)`` does.
    """
    lower = np.asarray(lower, float)
    upper = np.asarray(upper, float)
    start = np.clip(np.asarray(start, float), lower, upper)
    if not is_valid(start):
        raise InvalidEndpoint(name, "start")
    goals = [np.clip(np.asarray(g, float), lower, upper) for g in goals]
    goals = [g for g in goals if is_valid(g)]
    if not goals:
        raise InvalidEndpoint(name, "goal")
    for g in goals:
        if _edge_valid(start, g, is_valid, edge_step / 4):
            return np.vstack([start, g])

    # OMPL checks edges at its resolution; a denser look (what the retimed
    # trajectory's dense check sees) can still find a grazing contact. Validate the
    # result at a quarter of the edge step and retry, each time twice as fine, with
    # the next seed. A first solve that runs out of time is tried once more at the
    # same resolution with another seed (another random tree often finds the
    # narrow passage).
    def solve(step: float, problem_seed: int) -> np.ndarray:
        return _solve_once(
            lower, upper, is_valid, start, goals, planner, time_limit_s, step,
            problem_seed, name, simplify, check_budget,
        )

    for attempt in range(3):
        step = edge_step / 2**attempt
        try:
            out = solve(step, seed + attempt)
        except PlanningTimeout:
            if attempt > 0:
                raise
            out = solve(step, seed + 3)
        if path_valid(out, is_valid, edge_step / 4):
            return out
    raise PlanningTimeout(name, time_limit_s, "paths found graze obstacles between checks")


class CheckBudget:
    """A validity function that counts its configurations, and OMPL's termination
    condition on that count (or on a wall-clock cap)."""

    def __init__(self, is_valid: Callable[[np.ndarray], bool], budget: int | None,
                 time_limit_s: float) -> None:
        self.is_valid = is_valid
        self.budget = budget
        self.time_limit_s = time_limit_s
        self.used = 0
        self.deadline = 0.0
        self.out_of_time = False
        batch = getattr(is_valid, "batch", None)
        if batch is not None:
            self.batch = self._batch
        self._inner_batch = batch
        all_free = getattr(is_valid, "all_free", None)
        if all_free is not None:
            self.all_free = self._all_free
        self._inner_all_free = all_free

    def __call__(self, q: np.ndarray) -> bool:
        self.used += 1
        return bool(self.is_valid(q))

    def _batch(self, X: np.ndarray) -> np.ndarray:
        self.used += len(X)
        return self._inner_batch(X)

    def _all_free(self, X: np.ndarray) -> bool:
        # Counted whole, as ``_batch`` counts it: where the check stops at a collision
        # is the checker's business, and the search (and its budget) never sees it.
        self.used += len(X)
        return self._inner_all_free(X)

    def condition(self) -> ob.PlannerTerminationCondition:
        self.deadline = time.perf_counter() + self.time_limit_s

        def stop() -> bool:
            if self.budget is not None and self.used >= self.budget:
                return True
            if time.perf_counter() > self.deadline:
                self.out_of_time = True
                return True
            return False

        return ob.PlannerTerminationCondition(stop)

    def limit(self) -> str:
        """What stopped the solve, for PlanningTimeout."""
        if self.budget is None:
            return f"{self.time_limit_s:.2f} s"
        if self.out_of_time:
            return f"the {self.time_limit_s:.2f} s cap ({self.used} of {self.budget} checks)"
        return f"{self.budget} collision checks"


def solve_states(si, dim: int, start: np.ndarray, goals: Sequence[np.ndarray], planner: str,
                 budget: CheckBudget, name: str):
    """Solve from ``start`` to any of ``goals`` in ``si`` with the named OMPL planner,
    ended by ``budget``; returns OMPL's solution path (raises PlanningTimeout)."""
    s0 = si.allocState()
    s0[0:dim] = [float(x) for x in start[:dim]]
    goal = ob.GoalStates(si)
    for g in goals:
        gs = si.allocState()
        gs[0:dim] = [float(x) for x in g[:dim]]
        goal.addState(gs)
    pdef = ob.ProblemDefinition(si)
    pdef.addStartState(s0)
    pdef.setGoal(goal)
    algo = planner_class(planner)(si)
    algo.setProblemDefinition(pdef)
    algo.setup()
    status = algo.solve(budget.condition())
    if str(status) != "Exact solution":
        raise PlanningTimeout(name, budget.time_limit_s, str(status), budget.limit())
    return pdef.getSolutionPath()


def simplify_cheaply(si, path) -> None:
    """Two rounds of OMPL's vertex reduction and partial shortcuts, in place."""
    simplifier = og.PathSimplifier(si)
    for _ in range(2):
        simplifier.reduceVertices(path)
        simplifier.partialShortcutPath(path)


def _solve_once(
    lower, upper, is_valid, start, goals, planner, time_limit_s, edge_step, seed, name, simplify,
    check_budget=None,
) -> np.ndarray:
    dim = lower.size
    seed_ompl(seed)
    counter = CheckBudget(is_valid, check_budget, time_limit_s)
    search_valid: Callable[[np.ndarray], bool] = counter
    space = ob.RealVectorStateSpace(dim)
    bounds = ob.RealVectorBounds(dim)
    for i in range(dim):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(max(upper[i], lower[i] + 1e-9)))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    buffer = np.empty(dim)

    def valid(state) -> bool:
        for i in range(dim):
            buffer[i] = state[i]
        return bool(search_valid(buffer))

    si.setStateValidityChecker(valid)
    si.setup()
    extent = si.getMaximumExtent()
    si.setStateValidityCheckingResolution(min(0.5, edge_step / max(extent, 1e-9)))
    if getattr(is_valid, "batch", None) is not None:
        validator = BatchMotionValidator(si, dim, counter, edge_step)
        si.setMotionValidator(validator)
    si.setup()

    path = solve_states(si, dim, start, goals, planner, counter, name)
    if simplify:
        # A couple of OMPL's cheap passes (vertex reduction, shortcuts between points
        # inside edges), then a greedy vertex shortcut below; simplifyMax (B-spline
        # smoothing until nothing improves) costs several times the checks of the
        # solve itself and gave no shorter paths here.
        simplify_cheaply(si, path)
    out = np.array([[path.getState(k)[i] for i in range(dim)] for k in range(path.getStateCount())])
    out[0] = start
    # Snap the last row exactly onto the goal it reached.
    nearest = min(goals, key=lambda g: float(np.linalg.norm(g - out[-1])))
    out[-1] = nearest
    return shortcut(out, is_valid, edge_step) if simplify else out


def shortcut(path: np.ndarray, is_valid: Callable[[np.ndarray], bool], step: float) -> np.ndarray:
    """Greedy shortcut: from each kept waypoint jump to the farthest one a
    collision-free straight edge (checked every ``step``) reaches."""
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not _edge_valid(path[i], path[j], is_valid, step):
            j -= 1
        out.append(path[j])
        i = j
    return np.array(out)


class BatchMotionValidator(ob.MotionValidator):
    """OMPL motion checks as one batched validity call per edge.

    The edge from ``s1`` to ``s2`` is sampled every ``step`` (max-norm, the
    space's units) and the samples after ``s1`` are checked with
    ``is_valid.batch`` (parallel collision checks, see PlanningWorld.validity).
    OMPL's own validator makes one Python call per state. The overload with a
    last-valid-state output is never called by the planners OMPL's bindings expose
    (tests/test_planners.py runs four with it); it is answered like the plain check.
    """

    def __init__(self, si, dim: int, is_valid: Callable[[np.ndarray], bool], step: float) -> None:
        super().__init__(si)
        self.dim = dim
        self.is_valid = is_valid
        self.step = step

    def checkMotion(self, s1, s2, *last_valid) -> bool:  # noqa: N802 (OMPL's name)
        a = np.array([s1[i] for i in range(self.dim)])
        b = np.array([s2[i] for i in range(self.dim)])
        return _edge_valid(a, b, self.is_valid, self.step)


BATCH = 64  # configurations per parallel batch in all_valid
COARSE_FIRST = 8  # edge samples checked before the rest


def all_valid(samples: np.ndarray, is_valid: Callable[[np.ndarray], bool]) -> bool:
    """True if every row of ``samples`` is valid.

    A validity function with a ``batch`` attribute (PlanningWorld.validity) checks
    them in parallel batches, stopping at the first batch with an invalid row; one
    with an ``all_free`` attribute (a batch's all-or-nothing verdict, which may stop
    at its first invalid row) answers each batch with that.
    """
    whole = getattr(is_valid, "all_free", None)
    if whole is not None:
        return all(whole(samples[k : k + BATCH]) for k in range(0, len(samples), BATCH))
    batch = getattr(is_valid, "batch", None)
    if batch is None:
        return all(is_valid(q) for q in samples)
    return all(bool(np.all(batch(samples[k : k + BATCH]))) for k in range(0, len(samples), BATCH))


def _edge_valid(
    a: np.ndarray, b: np.ndarray, is_valid: Callable[[np.ndarray], bool], step: float,
    euclidean: bool = False,
) -> bool:
    """Samples every ``step`` (max-norm, or Euclidean) after ``a`` up to ``b`` valid;
    COARSE_FIRST of them, spread along the edge, are checked first (a collision usually
    shows there, at less cost)."""
    length = float(np.linalg.norm(b - a)) if euclidean else float(np.max(np.abs(b - a)))
    n = max(1, int(np.ceil(length / step)))
    samples = a + np.outer(np.arange(1, n + 1) / n, b - a)
    if n <= COARSE_FIRST:
        return all_valid(samples, is_valid)
    coarse, rest = _coarse_first(n)
    return all_valid(samples[coarse], is_valid) and all_valid(samples[rest], is_valid)


@functools.lru_cache(maxsize=1024)
def _coarse_first(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The indices of COARSE_FIRST of ``n`` edge samples spread along it, and the rest's."""
    coarse = np.zeros(n, bool)
    coarse[np.linspace(0, n - 1, COARSE_FIRST).round().astype(int)] = True
    return np.flatnonzero(coarse), np.flatnonzero(~coarse)


def path_valid(path: np.ndarray, is_valid: Callable[[np.ndarray], bool], step: float) -> bool:
    """True if every vertex and every edge (checked every ``step``) is valid."""
    if not is_valid(path[0]):
        return False
    return all(_edge_valid(path[k], path[k + 1], is_valid, step) for k in range(len(path) - 1))


def distance_to_polyline(X: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Euclidean distance of each row of ``X`` to the polyline through ``path``'s rows."""
    X = np.atleast_2d(X)
    if len(path) == 1:
        return np.linalg.norm(X - path[0], axis=1)
    A, D = path[:-1], np.diff(path, axis=0)
    lengths2 = np.maximum(np.einsum("kd,kd->k", D, D), 1e-18)
    rel = X[:, None, :] - A[None, :, :]  # (m, k, d)
    t = np.clip(np.einsum("mkd,kd->mk", rel, D) / lengths2, 0.0, 1.0)
    gap = rel - t[:, :, None] * D[None, :, :]
    return np.sqrt(np.min(np.einsum("mkd,mkd->mk", gap, gap), axis=1))


def covered_validity(
    path: np.ndarray, is_valid: Callable[[np.ndarray], bool], tolerance: float
) -> Callable[[np.ndarray], bool]:
    """``is_valid`` for a trajectory timed along ``path``, whose edges are checked already.

    A configuration within ``tolerance`` (Euclidean, so also in max-norm) of the
    polyline is as covered by the edge checks (samples ``step`` apart along each
    edge) as the edge's own points between samples, and is not checked again;
    only where the timed curve leaves the polyline (a spline's corner cuts, an
    overshoot) is it checked. Keeps the ``batch`` form of ``is_valid``.
    """
    path = np.atleast_2d(np.asarray(path, float))
    batch = getattr(is_valid, "batch", None)
    skipped = [0]

    def valid(x: np.ndarray) -> bool:
        if distance_to_polyline(np.asarray(x, float), path)[0] <= tolerance:
            skipped[0] += 1
            return True
        return is_valid(x)

    def valid_batch(X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, float))
        out = np.ones(len(X), bool)
        off = distance_to_polyline(X, path) > tolerance
        skipped[0] += int(np.count_nonzero(~off))
        if off.any():
            out[off] = batch(X[off]) if batch is not None else [is_valid(x) for x in X[off]]
        return out

    valid.batch = valid_batch  # type: ignore[attr-defined]
    valid.skipped = skipped  # type: ignore[attr-defined]
    return valid


def _silence_nanobind_leak_report() -> None:
    """nanobind reports OMPL's binding 'leaks' at interpreter exit: harmless noise."""
    try:
        sys.stderr.flush()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
    except OSError:
        pass


atexit.register(_silence_nanobind_leak_report)
