"""Differential-drive base motion: limits, turn-drive-turn paths, timing, body velocity.

A differential drive moves along its heading or turns in place; it never slides
sideways. A base path here is a polyline of (x, y, yaw) poses in which each
step either turns in place (x, y fixed) or drives straight along the heading,
forwards or backwards (yaw fixed, the step parallel to it). ``turn_drive_turn``
makes such a path from a planar route (the planner's waypoints): at each
waypoint the base turns to face the next leg, drives it, and at the end turns
to the goal heading. Which way each leg is driven (forwards, or backwards for
at most ``max_reverse``) and which way each turn goes (the short way or the
long way round) is chosen for the least time among choices whose turns and
drives a caller's checks accept (a lazy shortest path: the cheapest choice is
checked piece by piece, a rejected piece is struck out, and the search runs
again). ``time_profile`` times such a path rest to rest piece by piece, so the
trajectory is exactly the checked polyline; ``add_torso`` adds a torso moving
at its own pace during it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from pact_drake.fetch import DriveSpec

EPS = 1e-9
TURN_OVERHEAD_S = 0.5  # cost of a stop to turn (acceleration phases), in the choice only
REVERSE_COST = 2.0  # a metre backwards costs as much time as two forwards, in the choice


@dataclass(frozen=True)
class DriveLimits:
    """Body speed and acceleration limits of the base (m/s, m/s^2, rad/s, rad/s^2)."""

    speed: float
    accel: float
    yaw_rate: float
    yaw_accel: float

    @classmethod
    def of(cls, drive: DriveSpec, speed: float, accel: float, yaw_rate: float,
           yaw_accel: float) -> DriveLimits:
        """The planning limits tightened to what the wheels allow: driving straight each
        wheel moves at the body speed, turning in place at yaw_rate * separation / 2."""
        half = drive.wheel_separation / 2
        return cls(
            speed=min(speed, drive.max_wheel_speed),
            accel=min(accel, drive.max_wheel_accel),
            yaw_rate=min(yaw_rate, drive.max_wheel_speed / half),
            yaw_accel=min(yaw_accel, drive.max_wheel_accel / half),
        )

    def vel(self) -> np.ndarray:
        """Per-axis (x, y, yaw) speed limits; x and y are limited as a 2-D norm."""
        return np.array([self.speed, self.speed, self.yaw_rate])

    def acc(self) -> np.ndarray:
        return np.array([self.accel, self.accel, self.yaw_accel])


def wrap(angle: float) -> float:
    """``angle`` in (-pi, pi]."""
    return -math.remainder(-angle, 2 * math.pi)


def wheel_speeds(v: np.ndarray, w: np.ndarray, separation: float) -> tuple[np.ndarray, np.ndarray]:
    """Ground speeds of the (left, right) wheels at body speed ``v`` and yaw rate ``w``."""
    half = separation / 2
    return np.asarray(v) - np.asarray(w) * half, np.asarray(v) + np.asarray(w) * half


def body_velocity(yaw: np.ndarray, xdot: np.ndarray, ydot: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(forward, lateral) velocity in the base frame from the world-frame planar velocity."""
    c, s = np.cos(yaw), np.sin(yaw)
    return c * xdot + s * ydot, -s * xdot + c * ydot


def _dedupe_points(points: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    keep = [points[0]]
    for p in points[1:]:
        if float(np.hypot(*(p - keep[-1]))) > tol:
            keep.append(p)
    if len(keep) > 1 and float(np.hypot(*(keep[-1] - points[-1]))) > EPS:
        keep[-1] = points[-1]  # end exactly at the last point
    return np.array(keep)


def _turn_options(delta: float) -> list[float]:
    """The short turn ``delta`` (in (-pi, pi]) and, unless it is none, the long one."""
    if abs(delta) < EPS:
        return [0.0]
    return [delta, delta - math.copysign(2 * math.pi, delta)]


DriveCheck = Callable[[np.ndarray, np.ndarray, float], bool]  # (xy from, xy to, yaw)
TurnCheck = Callable[[np.ndarray, float, float], bool]  # (xy, yaw from, signed turn)


def turn_drive_turn(
    points: np.ndarray,
    start_yaw: float,
    goal_yaw: float,
    limits: DriveLimits,
    max_reverse: float,
    drive_ok: DriveCheck | None = None,
    turn_ok: TurnCheck | None = None,
) -> np.ndarray | None:
    """The quickest turn-drive-turn poses (m, 3) along the planar route ``points`` (n, 2).

    The first pose is (points[0], start_yaw); the last is at points[-1] with yaw
    ``goal_yaw`` plus a whole number of turns. Each leg is driven forwards or
    backwards (a backward leg at most ``max_reverse`` long); each turn goes the
    short or the long way. ``drive_ok`` / ``turn_ok`` (None: anything goes) accept
    or reject a piece; each piece is asked at most once. None when no choice passes.
    """
    pts = _dedupe_points(np.asarray(points, float)[:, :2])
    legs = [(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    lengths = [float(np.hypot(*(b - a))) for a, b in legs]
    angles = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in legs]
    n = len(legs)
    dirs = (0, 1)  # forwards, backwards

    def heading(k: int, d: int) -> float:
        return wrap(angles[k] + d * math.pi)

    # Turns: turn j happens at pts[j] before leg j (j = n: the final turn).
    def turn_from(j: int, d_prev: int | None) -> float:
        return start_yaw if j == 0 else heading(j - 1, d_prev)

    def turn_to(j: int, d_next: int | None) -> float:
        return goal_yaw if j == n else heading(j, d_next)

    drive_cost = {}
    for k in range(n):
        for d in dirs:
            if d == 1 and lengths[k] > max_reverse + EPS:
                continue
            drive_cost[(k, d)] = lengths[k] / limits.speed * (REVERSE_COST if d else 1.0)

    def turn_cost(delta: float) -> float:
        return 0.0 if abs(delta) < EPS else abs(delta) / limits.yaw_rate + TURN_OVERHEAD_S

    verdicts: dict[tuple, bool] = {}

    def best_choice() -> list[tuple] | None:
        """Viterbi over the legs' directions and the turns' ways, rejected pieces out.

        Returns the pieces of the cheapest choice: ("turn", j, d_prev, d_next, way)
        and ("drive", k, d), in order.
        """
        # layer[d]: the cheapest (cost, pieces) so far ending with a leg driven in
        # direction d (None: before the first leg, and after the final turn).
        layer: dict[int | None, tuple[float, list[tuple]]] = {None: (0.0, [])}
        for j in range(n + 1):
            nexts = [None] if j == n else list(dirs)
            new: dict[int | None, tuple[float, list[tuple]]] = {}
            for d_next in nexts:
                if d_next is not None and (j, d_next) not in drive_cost:
                    continue
                for d_prev, (c0, pieces) in layer.items():
                    delta = wrap(turn_to(j, d_next) - turn_from(j, d_prev))
                    for way, turn in enumerate(_turn_options(delta)):
                        key = ("turn", j, d_prev, d_next, way)
                        if verdicts.get(key) is False:
                            continue
                        c = c0 + turn_cost(turn)
                        chain = [*pieces, key]
                        if d_next is not None:
                            dkey = ("drive", j, d_next)
                            if verdicts.get(dkey) is False:
                                continue
                            c += drive_cost[(j, d_next)]
                            chain.append(dkey)
                        if d_next not in new or c < new[d_next][0]:
                            new[d_next] = (c, chain)
            layer = new
            if not layer:
                return None
        return layer[None][1] if None in layer else None

    def turn_amount(key: tuple) -> float:
        _, j, d_prev, d_next, way = key
        return _turn_options(wrap(turn_to(j, d_next) - turn_from(j, d_prev)))[way]

    while True:
        pieces = best_choice()
        if pieces is None:
            return None
        rejected = False
        for key in pieces:
            if key in verdicts:
                continue
            if key[0] == "turn":
                _, j, d_prev, _, _ = key
                turn = turn_amount(key)
                ok = abs(turn) < EPS or turn_ok is None or turn_ok(pts[j], turn_from(j, d_prev),
                                                                     turn)
            else:
                _, k, d = key
                ok = drive_ok is None or drive_ok(legs[k][0], legs[k][1], heading(k, d))
            verdicts[key] = bool(ok)
            if not ok:
                rejected = True
                break
        if not rejected:
            return _poses(pts, start_yaw, pieces, turn_amount)


def _poses(pts: np.ndarray, start_yaw: float, pieces: list[tuple],
           turn_amount: Callable[[tuple], float]) -> np.ndarray:
    """The pose after each piece (zero turns dropped), yaw accumulated without wrapping."""
    yaw = float(start_yaw)
    out = [np.array([pts[0][0], pts[0][1], yaw])]
    for key in pieces:
        if key[0] == "turn":
            turn = turn_amount(key)
            if abs(turn) < EPS:
                continue
            yaw += turn
            xy = pts[key[1]]
        else:
            xy = pts[key[1] + 1]
        out.append(np.array([xy[0], xy[1], yaw]))
    return np.array(out)


def is_turn_drive_turn(poses: np.ndarray, tol: float = 1e-9) -> bool:
    """Every step of ``poses`` (m, 3) is a turn in place or a straight drive along its yaw."""
    for a, b in zip(poses[:-1], poses[1:], strict=True):
        d = b[:2] - a[:2]
        moved = float(np.hypot(*d)) > tol
        turned = abs(b[2] - a[2]) > tol
        if moved and turned:
            return False
        if moved and abs(float(-math.sin(a[2]) * d[0] + math.cos(a[2]) * d[1])) > tol:
            return False
    return True


def trapezoid(distance: float, v_max: float, a_max: float) -> tuple[float, float, float]:
    """Rest-to-rest (time accelerating, time at peak speed, peak speed) over ``distance``."""
    t_acc = v_max / a_max
    if a_max * t_acc**2 >= distance:  # triangular: the peak speed is never reached
        t_acc = math.sqrt(distance / a_max)
        return t_acc, 0.0, a_max * t_acc
    return t_acc, (distance - a_max * t_acc**2) / v_max, v_max


def time_profile(poses: np.ndarray, limits: DriveLimits, margin: float = 0.995
                 ) -> PiecewisePolynomial:
    """Rest-to-rest trapezoidal timing of each turn and drive of ``poses`` (m, 3).

    Knots sit at the phase switches, so the cubic Hermite pieces reproduce each
    quadratic and linear phase exactly: the base follows the polyline exactly.
    Limits are used at ``margin`` of their value.
    """
    times, qs, qds = [0.0], [poses[0]], [np.zeros(3)]
    for a, b in zip(poses[:-1], poses[1:], strict=True):
        d = b - a
        planar = float(np.hypot(d[0], d[1]))
        if planar > EPS:
            dist, v_max, a_max = planar, limits.speed, limits.accel
        elif abs(d[2]) > EPS:
            dist, v_max, a_max = abs(d[2]), limits.yaw_rate, limits.yaw_accel
        else:
            continue
        u = d / dist
        t_acc, t_flat, v = trapezoid(dist, v_max * margin, a_max * margin)
        s_acc = 0.5 * v * t_acc
        t0 = times[-1]
        if t_flat > 0.0:
            times += [t0 + t_acc, t0 + t_acc + t_flat]
            qs += [a + u * s_acc, b - u * s_acc]
            qds += [u * v, u * v]
        else:
            times.append(t0 + t_acc)
            qs.append(a + d * 0.5)
            qds.append(u * v)
        times.append(t0 + 2 * t_acc + t_flat)
        qs.append(b.copy())
        qds.append(np.zeros(3))
    if len(times) == 1:
        return PiecewisePolynomial.ZeroOrderHold([0.0, 1e-3], np.column_stack([poses[0]] * 2))
    return PiecewisePolynomial.CubicHermite(np.array(times), np.array(qs).T, np.array(qds).T)


def add_torso(base: PiecewisePolynomial, torso_from: float, torso_to: float,
              v_max: float, a_max: float) -> PiecewisePolynomial:
    """``base`` (3 rows) with a fourth row: the torso from ``torso_from`` to ``torso_to``
    rest to rest as fast as its limits allow, from the start; if it needs longer than
    the base, the base waits at its end. Knots at both profiles' phase switches keep
    every piece exact."""
    if abs(torso_to - torso_from) < EPS:
        raise ValueError(f"the torso does not move ({torso_from} -> {torso_to})")
    t_acc, t_flat, v = trapezoid(abs(torso_to - torso_from), v_max, a_max)
    sign = math.copysign(1.0, torso_to - torso_from)
    t_end = 2 * t_acc + t_flat
    base_knots = np.asarray(base.get_segment_times())
    end = max(float(base_knots[-1]), t_end)
    knots = np.unique(np.concatenate([base_knots, [t_acc, t_acc + t_flat, t_end, end]]))
    knots = knots[np.concatenate([[True], np.diff(knots) > 1e-9])]  # near-equal: one knot

    def torso(t: float) -> tuple[float, float]:
        if t >= t_end:
            return torso_to, 0.0
        if t <= t_acc:
            a = v / t_acc
            return torso_from + sign * 0.5 * a * t * t, sign * a * t
        if t <= t_acc + t_flat:
            return torso_from + sign * (0.5 * v * t_acc + v * (t - t_acc)), sign * v
        rest = t_end - t
        a = v / t_acc
        return torso_to - sign * 0.5 * a * rest * rest, sign * a * rest

    t_base_end = float(base_knots[-1])
    qs, qds = [], []
    for t in knots:
        tb = min(t, t_base_end)
        q = base.value(tb).ravel()
        qd = base.EvalDerivative(tb, 1).ravel() if t < t_base_end else np.zeros(3)
        p, pd = torso(float(t))
        qs.append(np.append(q, p))
        qds.append(np.append(qd, pd))
    qds[0][:] = 0.0
    qds[-1][:] = 0.0
    return PiecewisePolynomial.CubicHermite(knots, np.array(qs).T, np.array(qds).T)


__all__ = [
    "DriveLimits",
    "add_torso",
    "body_velocity",
    "is_turn_drive_turn",
    "time_profile",
    "trapezoid",
    "turn_drive_turn",
    "wheel_speeds",
    "wrap",
]
