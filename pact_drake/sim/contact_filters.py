"""The station's contact filters: a union of named exclusions, applied incrementally.

The station switches contacts off for three reasons: the kinematic person (always,
lifted briefly to measure its distance to the Fetch), objects the person carries,
and sleeping objects (:mod:`pact_drake.sim.object_sleep`). Each is an *exclusion*:
``ExcludeBetween(A, B)`` under a key. A pair of geometries is filtered when the
plant's own (model) filters or any active exclusion filter it.

Drake's transient declarations give that union too, but every ``ApplyTransient`` and
``RemoveDeclaration`` rebuilds the whole pairwise filter state (N x N over all
proximity geometries, several hundred in a scene), and object sleep changes it
thousands of times a day. :class:`ContactFilters` keeps every exclusion in the
context's persistent configuration instead: adding one excludes its own pairs,
removing one allows exactly those of its pairs that neither the model's filters nor
another active exclusion cover. The filtered pairs after any sequence of calls are
those of the same exclusions declared as transients, so contact is unchanged.
All of the station context's filters must go through here (a transient declaration
in that context would make Drake refuse the persistent updates).

A geometry out of all contact for a while (a sleeping object) is better *parked*
(:meth:`ContactFilters.park`): its proximity role leaves the context, so the broad
phase no longer updates its bounding box and tests its candidate pairs every step, as
it does for a filtered geometry. A parked geometry takes part in no pair, as one
excluded against every other does; :meth:`ContactFilters.unpark` gives the role back
with the model's filters and those of the active exclusions that involve it.
Drake returns contact pairs sorted by geometry id, so the contacts are the same.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable

from pydrake.geometry import (
    CollisionFilterDeclaration,
    GeometryId,
    GeometrySet,
    Role,
    RoleAssign,
    SceneGraph,
    SourceId,
)
from pydrake.systems.framework import Context

IdSet = frozenset  # of GeometryId.get_value() ints: set algebra in C, not via pybind


class ContactFilters:
    """Named ``ExcludeBetween`` exclusions and parked geometries in one SceneGraph
    context, exact and cheap.

    Args:
        scene_graph: the station's SceneGraph (its model filters are the base).
        root_context: the station's root context, whose filters are managed.
    """

    def __init__(self, scene_graph: SceneGraph, root_context: Context) -> None:
        self._scene_graph = scene_graph
        self._context = root_context
        self._inspector = scene_graph.model_inspector()
        self._ids = {g.get_value(): g for g in self._inspector.GetAllGeometryIds(Role.kProximity)}
        self.all_ids: IdSet = frozenset(self._ids)
        frames: dict = {}
        for i, g in self._ids.items():
            frames.setdefault(self._inspector.GetFrameId(g), set()).add(i)
        # Geometries on one frame never collide (Drake filters them invariantly).
        self._siblings = {i: frozenset(group) for group in frames.values() for i in group}
        self._exclusions: dict[Hashable, tuple[IdSet, IdSet]] = {}
        self._sets: dict[IdSet, GeometrySet] = {}  # GeometrySet per id set, built once
        self._base: dict[int, IdSet] = {}  # model-filtered partners per geometry, lazily
        self._parked: dict[Hashable, tuple[SourceId, IdSet]] = {}

    def _manager(self):
        return self._scene_graph.collision_filter_manager(self._sg_context())

    def _geometry_set(self, ids: IdSet) -> GeometrySet:
        found = self._sets.get(ids)
        if found is None:
            found = self._sets[ids] = GeometrySet([self._ids[i] for i in sorted(ids)])
        return found

    def _sg_context(self):
        return self._scene_graph.GetMyMutableContextFromRoot(self._context)

    def active(self, key: Hashable) -> bool:
        return key in self._exclusions or key in self._parked

    def keys(self) -> list[Hashable]:
        return list(self._exclusions) + list(self._parked)

    def park(self, key: Hashable, source_id: SourceId, ids: IdSet) -> None:
        """Take geometries ``ids`` (registered by ``source_id``) out of contact under
        ``key``: their proximity role leaves the context (no-op if active)."""
        if key in self._parked:
            return
        self._parked[key] = (source_id, ids)
        sg_context = self._sg_context()
        for i in sorted(ids):
            self._scene_graph.RemoveRole(sg_context, source_id, self._ids[i], Role.kProximity)

    def unpark(self, key: Hashable) -> None:
        """Give park ``key``'s geometries their proximity role back (the model's
        properties; no-op if inactive), filtered against what the model's filters and
        the active exclusions filter."""
        parked = self._parked.pop(key, None)
        if parked is None:
            return
        source_id, ids = parked
        sg_context = self._sg_context()
        for i in sorted(ids):
            self._scene_graph.AssignRole(sg_context, source_id, self._ids[i],
                                         self._inspector.GetProximityProperties(self._ids[i]),
                                         RoleAssign.kNew)
        groups: dict[IdSet, list[int]] = {}
        for a in sorted(ids):
            covered = frozenset(self._covered(a)) - self._siblings[a]
            if covered:
                groups.setdefault(covered, []).append(a)
        self._apply(groups, allow=False)

    def exclude(self, key: Hashable, set_A: Iterable[GeometryId],
                set_B: Iterable[GeometryId]) -> None:
        """Filter every pair between ``set_A`` and ``set_B`` under ``key`` (no-op if active)."""
        if key not in self._exclusions:
            self.exclude_ids(key, frozenset(g.get_value() for g in set_A),
                             frozenset(g.get_value() for g in set_B))

    def exclude_ids(self, key: Hashable, A: IdSet, B: IdSet) -> None:
        """:meth:`exclude` given the ``get_value()`` ids (e.g. ``all_ids``). Parked
        geometries are skipped by Drake and covered again when unparked."""
        if key in self._exclusions:
            return
        self._exclusions[key] = (A, B)
        if A and B:
            self._manager().Apply(CollisionFilterDeclaration().ExcludeBetween(
                self._geometry_set(A), self._geometry_set(B)))

    def remove(self, key: Hashable) -> None:
        """Drop exclusion ``key`` (no-op if inactive): its pairs filtered for no other
        reason collide again."""
        exclusion = self._exclusions.pop(key, None)
        if exclusion is None:
            return
        A, B = exclusion
        groups: dict[IdSet, list[int]] = {}
        for a in sorted(A):
            free = B - self._covered(a)
            if free:
                # Same-frame pairs (a with itself too) are invariant: Allow leaves them
                # filtered, and one frame's geometries then share one declaration.
                groups.setdefault(free | (B & self._siblings[a]), []).append(a)
        self._apply(groups, allow=True)

    def _apply(self, groups: dict[IdSet, list[int]], *, allow: bool) -> None:
        """Allow (or exclude) each group's geometries against its partner id set."""
        manager = self._manager() if groups else None
        for partners, members in groups.items():
            declaration = CollisionFilterDeclaration()
            between = declaration.AllowBetween if allow else declaration.ExcludeBetween
            manager.Apply(between(GeometrySet([self._ids[i] for i in members]),
                                  self._geometry_set(partners)))

    def _covered(self, a: int) -> set[int]:
        """Partners of ``a`` filtered by the model or by an active exclusion."""
        covered = set(self._base_partners(a))
        for A, B in self._exclusions.values():
            if a in A:
                covered |= B
            if a in B:
                covered |= A
        return covered

    def _base_partners(self, a: int) -> IdSet:
        partners = self._base.get(a)
        if partners is None:
            inspector, g_a = self._inspector, self._ids[a]
            partners = frozenset(i for i, g in self._ids.items()
                                 if i != a and inspector.CollisionFiltered(g_a, g))
            self._base[a] = partners
        return partners
