"""Collision checks that ask SceneGraph "does anything penetrate?" before measuring distances.

``SceneGraphCollisionChecker`` answers every configuration with
``ComputeSignedDistancePairwiseClosestPoints(largest padding)``: it measures every
pair within the padding, and a penetrating box-box or box-capsule pair costs an
expansion (EPA) each. In a narrow passage, where most samples collide (an object held
over a sink beside the person), a check cost about 325 us there on average.

:class:`PenetrationFirst` answers the same question in two steps, in one context:

1. ``QueryObject.HasCollisions()``: a boolean query that stops at the first
   penetrating pair. Penetration means a signed distance below 0, and every padding
   is at least 0, so the checker would also report a collision: answer "in collision".
2. Otherwise the signed distances within the largest padding, each compared with its
   pair's padding, exactly as the checker does (the poses computed in step 1 are
   reused).

Step 1 is sound only if SceneGraph skips exactly the pairs the checker skips.
The checker's filtered body pairs are therefore declared in SceneGraph too
(:meth:`declaration`), and the class refuses a checker that filters a robot body against the
environment (world) body. Those filters would sit on anchored geometry whose
filters ``ChangeShape`` drops. A negative padding anywhere, or a filter changed in
the checker after the declaration, also turns it off (``usable``). The answers equal
the checker's, so plans do not change (tests/test_penetration_first.py compares them
in full scenes).
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.multibody.tree import BodyIndex

RATE_THRESHOLD = 0.3  # colliding share above which penetration-first checks pay (measured)
RATE_WEIGHT = 0.02  # weight of one configuration in the moving colliding share


def body_pair_filters(filtered: np.ndarray, geometries: dict[int, list]
                      ) -> CollisionFilterDeclaration:
    """ExcludeBetween the geometries of every two bodies (``geometries``: body index ->
    geometry ids) that the checker's ``filtered`` matrix filters, both with geometry."""
    out = CollisionFilterDeclaration()
    bodies = sorted(b for b, ids in geometries.items() if ids)
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:]:
            if filtered[a, b] == 1:
                out.ExcludeBetween(GeometrySet(geometries[a]), GeometrySet(geometries[b]))
    return out


class PenetrationFirst:
    """Penetration-first configuration checks with a ``SceneGraphCollisionChecker``'s answers.

    Args:
        checker: the checker whose answers these are (its padding matrix is read at
            every call, so a changed padding is in force at once).
        plant: the checker's plant.
    """

    def __init__(self, checker, plant) -> None:
        self.checker = checker
        self.plant = plant
        self.context = checker.MakeStandaloneModelContext()
        self.filtered = np.asarray(checker.GetFilteredCollisionMatrix(), int)
        n = plant.num_bodies()
        self._body_of: dict[int, int] = {}
        self._geometries: list[list] = []
        for b in range(n):
            ids = list(plant.GetCollisionGeometriesForBody(plant.get_body(BodyIndex(b))))
            self._geometries.append(ids)
            for gid in ids:
                self._body_of[gid.get_value()] = b
        robot = [checker.IsPartOfRobot(plant.get_body(BodyIndex(b))) for b in range(n)]
        environment = [b for b in range(n) if not robot[b]]
        self.supported = not any(self.filtered[b, e] == 1 for b in range(n) if robot[b]
                                 for e in environment)
        self.reason = "" if self.supported else (
            "the checker filters a robot body against the environment")
        self.colliding_rate = 0.0  # recent share of colliding configurations (see worth_it)
        # The checker's padding and filters are read at every call; what is derived from
        # them (extremes, the per-pair lists) is recomputed only when their bytes change.
        self._filtered_key = checker.GetFilteredCollisionMatrix().tobytes()
        self._padding_key = b""
        self._padding: list[list[float]] = []
        self._largest = self._smallest = 0.0
        self._filtered_rows = self.filtered.tolist()

    def declaration(self) -> CollisionFilterDeclaration:
        """ExcludeBetween for every body pair the checker filters (both bodies with geometry)."""
        return body_pair_filters(self.filtered, dict(enumerate(self._geometries)))

    def partners(self, body: int) -> list:
        """Geometries of every body the checker filters ``body`` against."""
        return [g for b, ids in enumerate(self._geometries)
                if b != body and self.filtered[body, b] == 1 for g in ids]

    def _read_padding(self) -> None:
        """The checker's padding now, its extremes and rows refreshed if it changed."""
        padding = self.checker.GetPaddingMatrix()
        key = padding.tobytes()
        if key != self._padding_key:
            self._padding_key = key
            self._padding = np.asarray(padding, float).tolist()
            self._largest = float(np.max(padding))
            self._smallest = float(np.min(padding))

    def usable(self) -> bool:
        """Sound now: supported, no padding below 0, and the checker's filters the ones
        declared in SceneGraph (a filter changed since would not be)."""
        if not self.supported:
            return False
        self._read_padding()
        return (self._smallest >= 0.0
                and self.checker.GetFilteredCollisionMatrix().tobytes() == self._filtered_key)

    def worth_it(self) -> bool:
        """Sound now, and most recent configurations collide enough to pay for it.

        A free configuration costs more this way (one more query, and a Python loop:
        about 53 against 32 us in the apartment), a colliding one much less (26 against
        78 us there; the checker averaged 325 us a check over a sink with an object in
        hand), so in the apartment it pays from about 0.3 colliding (RATE_THRESHOLD).
        Reading the padding and filters through numpy at every call cost about 30 us
        more per single check (87 against 54 us free, 73 against 36 colliding, measured
        side by side); they are now compared as bytes. By those per-check costs the path
        would pay from about 0.17, but whole kinematic days ran no faster at 0.2 (within
        their noise of about 15%), so the threshold stayed.
        The rate follows the verdicts only, which are the same on either path: the
        choice never changes an answer.
        """
        return self.colliding_rate > RATE_THRESHOLD and self.usable()

    def record(self, verdicts: np.ndarray) -> None:
        """Fold a batch's verdicts into ``colliding_rate`` (a moving average per configuration)."""
        n = len(verdicts)
        if n == 0:
            return
        keep = (1.0 - RATE_WEIGHT) ** n
        share = 1.0 - float(np.count_nonzero(verdicts)) / n
        self.colliding_rate = keep * self.colliding_rate + (1.0 - keep) * share

    def record_one(self, free: bool) -> None:
        """``record`` of a single verdict."""
        self.colliding_rate = ((1.0 - RATE_WEIGHT) * self.colliding_rate
                               + RATE_WEIGHT * (0.0 if free else 1.0))

    def are_free(self, Q_full: np.ndarray, first_collision_ends: bool = False) -> np.ndarray:
        """The checker's ``CheckConfigCollisionFree`` for each row of ``Q_full`` (full plant
        q); with ``first_collision_ends``, only up to the first colliding row (the verdicts
        checked: free ones, then that one)."""
        self._read_padding()
        if not first_collision_ends:
            return np.fromiter((self._free(q) for q in Q_full), bool, len(Q_full))
        out = []
        for q in Q_full:
            out.append(self._free(q))
            if not out[-1]:
                break
        return np.array(out, bool)

    def is_free(self, q_full: np.ndarray) -> bool:
        """``are_free`` of one configuration."""
        self._read_padding()
        return self._free(q_full)

    def _free(self, q: np.ndarray) -> bool:
        """One configuration, with the padding last read (``_read_padding``)."""
        self.checker.UpdateContextPositions(self.context, q)
        query = self.context.GetQueryObject()
        if query.HasCollisions():
            return False
        body_of, filtered, padding = self._body_of, self._filtered_rows, self._padding
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(self._largest):
            a = body_of[pair.id_A.get_value()]
            b = body_of[pair.id_B.get_value()]
            if filtered[a][b] != 1 and pair.distance <= padding[a][b]:
                return False
        return True
