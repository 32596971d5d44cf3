"""TOPP-RA time parameterisation of geometric paths into Drake trajectories.

A path from the planners is a polyline in joint space whose edges were
collision-checked. ``retime_path`` first fits a cubic spline through the
polyline densified every ``densify_step`` (so the spline stays within a few
millimetres of the checked edges), times it with TOPP-RA under joint velocity
and acceleration limits, and checks a dense resampling (every
``check_step_s``) with the caller's validity function. It also times the
polyline rest-to-rest segment by segment (which follows the checked edges
exactly); the faster of the two that passes the dense check is returned (a
spline through sharp corners of a long base path can be several times
slower than stopping at each corner). Both results are
``PiecewisePolynomial`` trajectories (cubic Hermite over TOPP-RA's samples).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import toppra
import toppra.algorithm as talgo
import toppra.constraint as tconstraint
from pydrake.trajectories import PiecewisePolynomial

logging.getLogger("toppra").setLevel(logging.WARNING)


class RetimeError(RuntimeError):
    """TOPP-RA failed, or the retimed trajectory is not collision-free."""

    def __init__(self, name: str, detail: str) -> None:
        self.name = name
        super().__init__(f"retiming '{name}' failed: {detail}")


@dataclass
class RetimeResult:
    """A timed trajectory and how it was obtained."""

    trajectory: PiecewisePolynomial
    duration_s: float
    method: str  # "spline" or "segments"
    compute_time_s: float


def _densify(path: np.ndarray, step: float) -> np.ndarray:
    rows = [path[0]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step)))
        for k in range(1, n + 1):
            rows.append(a + (b - a) * (k / n))
    return np.array(rows)


def _dedupe(path: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    keep = [path[0]]
    for q in path[1:]:
        if np.max(np.abs(q - keep[-1])) > tol:
            keep.append(q)
    return np.array(keep)


def _toppra(
    waypoints: np.ndarray, vel: np.ndarray, acc: np.ndarray, grid_points: int
) -> PiecewisePolynomial:
    """Time a spline through ``waypoints`` with TOPP-RA (rest to rest)."""
    # Chord-length knots keep the spline's speed even along the path.
    lengths = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(lengths)]) / max(lengths.sum(), 1e-12)
    s[-1] = 1.0
    path = toppra.SplineInterpolator(s, waypoints, bc_type="clamped")
    constraints = [
        tconstraint.JointVelocityConstraint(np.column_stack([-vel, vel])),
        tconstraint.JointAccelerationConstraint(np.column_stack([-acc, acc])),
    ]
    gridpoints = np.linspace(0.0, 1.0, max(grid_points, len(waypoints) * 2))
    instance = talgo.TOPPRA(constraints, path, gridpoints=gridpoints)
    traj = instance.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise RuntimeError("TOPP-RA found no feasible parameterisation")
    # TOPP-RA's default parametrizer is a clamped cubic spline through
    # (t_k, q_k) with zero end velocities: the same curve as Drake's
    # CubicWithContinuousSecondDerivatives, so the conversion is exact.
    t, q = np.asarray(traj.waypoints[0], float), np.asarray(traj.waypoints[1], float)
    q[0], q[-1] = waypoints[0], waypoints[-1]
    return _clamped_cubic(t, q)


def _clamped_cubic(t: np.ndarray, q: np.ndarray) -> PiecewisePolynomial:
    zero = np.zeros((q.shape[1], 1))
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(t, q.T, zero, zero)


def limit_ratios(
    traj: PiecewisePolynomial, vel: np.ndarray, acc: np.ndarray
) -> tuple[float, float]:
    """Largest |qdot|/vel and |qddot|/acc over the trajectory.

    Acceleration of a cubic piece is linear (extremes at the knots); velocity
    is quadratic, so each piece is sampled at five points.
    """
    breaks = np.asarray(traj.get_segment_times())
    ts = np.unique(
        np.concatenate([np.linspace(a, b, 5) for a, b in zip(breaks[:-1], breaks[1:], strict=True)])
    )
    v_ratio = a_ratio = 0.0
    for t in ts:
        v_ratio = max(v_ratio, float(np.max(np.abs(traj.EvalDerivative(t, 1).ravel()) / vel)))
    for k in range(traj.get_number_of_segments()):
        for t in (breaks[k] + 1e-9, breaks[k + 1] - 1e-9):
            a = np.abs(traj.EvalDerivative(t, 2).ravel())
            a_ratio = max(a_ratio, float(np.max(a / acc)))
    return v_ratio, a_ratio


def _within_limits(
    traj: PiecewisePolynomial, vel: np.ndarray, acc: np.ndarray
) -> PiecewisePolynomial:
    """Slow ``traj`` uniformly in time until it is inside the limits.

    TOPP-RA enforces limits at its grid points only; between them the spline
    can exceed them by a few percent. Stretching time by k divides velocity by
    k and acceleration by k^2.
    """
    v_ratio, a_ratio = limit_ratios(traj, vel, acc)
    k = max(1.0, v_ratio / 0.995, np.sqrt(a_ratio / 0.995))
    if k == 1.0:
        return traj
    breaks = np.asarray(traj.get_segment_times())
    q = np.array([traj.value(t).ravel() for t in breaks])
    return _clamped_cubic(breaks * k, q)


def _segments(path: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> PiecewisePolynomial:
    """Rest-to-rest trapezoidal timing of each straight segment (exact polyline).

    Knots sit at the phase switches, so each cubic Hermite piece reproduces the
    quadratic (or linear) phase exactly.
    """
    times, qs, qds = [0.0], [path[0]], [np.zeros(path.shape[1])]
    for a, b in zip(path[:-1], path[1:], strict=True):
        d = b - a
        ratio = np.abs(d)
        mask = ratio > 1e-12
        if not mask.any():
            continue
        # Largest speed / acceleration of the segment parameter s in [0, 1].
        v = float(np.min(vel[mask] / ratio[mask])) * 0.995
        a_max = float(np.min(acc[mask] / ratio[mask])) * 0.995
        t_acc = v / a_max
        if a_max * t_acc**2 >= 1.0:  # triangular profile
            t_acc = float(np.sqrt(1.0 / a_max))
            v = a_max * t_acc
            t_flat = 0.0
        else:
            t_flat = (1.0 - a_max * t_acc**2) / v
        s_acc = 0.5 * a_max * t_acc**2
        t0 = times[-1]
        if t_flat > 0.0:
            times += [t0 + t_acc, t0 + t_acc + t_flat]
            qs += [a + d * s_acc, a + d * (1.0 - s_acc)]
            qds += [d * v, d * v]
        else:
            times.append(t0 + t_acc)
            qs.append(a + d * 0.5)
            qds.append(d * v)
        times.append(t0 + 2 * t_acc + t_flat)
        qs.append(b.copy())
        qds.append(np.zeros_like(b))
    return PiecewisePolynomial.CubicHermite(np.array(times), np.array(qs).T, np.array(qds).T)


def sample_trajectory(traj: PiecewisePolynomial, step_s: float) -> np.ndarray:
    """Configurations every ``step_s`` from start to end, end included: (n, dim)."""
    t0, t1 = traj.start_time(), traj.end_time()
    n = max(2, int(np.ceil((t1 - t0) / step_s)) + 1)
    return np.array([traj.value(t).ravel() for t in np.linspace(t0, t1, n)])


def retime_path(
    path: np.ndarray,
    *,
    vel_limits: np.ndarray,
    acc_limits: np.ndarray,
    is_valid: Callable[[np.ndarray], bool] | None,
    check_step_s: float,
    name: str,
    densify_step: float = 0.1,
    grid_points: int = 100,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    bound_tolerance: float = 1e-5,
) -> RetimeResult:
    """Time ``path`` (n, dim) with TOPP-RA; the result is checked collision-free.

    ``vel_limits``/``acc_limits`` are per-dimension magnitudes; ``lower``/``upper``
    (optional) are position bounds the samples must respect. Raises
    RetimeError if neither the spline nor the segment-wise timing is valid.
    """
    started = time.perf_counter()
    path = _dedupe(np.atleast_2d(np.asarray(path, float)))
    vel = np.asarray(vel_limits, float)
    acc = np.asarray(acc_limits, float)
    if len(path) == 1:
        traj = PiecewisePolynomial.ZeroOrderHold([0.0, 1e-3], np.column_stack([path[0], path[0]]))
        return RetimeResult(traj, 1e-3, "static", time.perf_counter() - started)

    def checked(traj: PiecewisePolynomial) -> bool:
        samples = sample_trajectory(traj, check_step_s)
        if lower is not None and np.any(samples < np.asarray(lower) - bound_tolerance):
            return False
        if upper is not None and np.any(samples > np.asarray(upper) + bound_tolerance):
            return False
        if is_valid is None:
            return True
        return all(is_valid(q) for q in samples)

    candidates: list[tuple[str, Callable[[], PiecewisePolynomial]]] = [
        (
            "spline",
            lambda: _within_limits(
                _toppra(_densify(path, densify_step), vel, acc, grid_points), vel, acc
            ),
        ),
        ("segments", lambda: _segments(path, vel, acc)),
    ]
    detail = ""
    built = []
    for method, build in candidates:
        try:
            built.append((method, build()))
        except Exception as exc:  # TOPP-RA numerical failure: try the next method
            detail += f"{method}: {exc}; "
    # The faster timing first (a spline through sharp corners can be slower
    # than stopping at each waypoint); the first that passes the check wins.
    built.sort(key=lambda mt: mt[1].end_time() - mt[1].start_time())
    for method, traj in built:
        if checked(traj):
            return RetimeResult(
                traj, traj.end_time() - traj.start_time(), method, time.perf_counter() - started
            )
        detail += f"{method}: dense check found a collision; "
    raise RetimeError(name, detail.rstrip("; "))
