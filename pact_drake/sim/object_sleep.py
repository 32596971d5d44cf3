"""Sleeping objects: resting objects far from any activity stop costing physics.

Most of a scene's objects rest untouched for hours of simulated time, yet each costs
the contact solver every step. A *sleeping* object is out of contact (its geometries'
proximity role is parked, :meth:`ContactFilters.park`) and its weight carried by an
applied force equal to -m g, with zero velocity: it stays exactly where it rests at
the cost of a free body. Objects wake when the robot's hand, the person's hands or a
teleport come near (:meth:`ObjectSleep.update`).

:class:`GravityCompensation` is the LeafSystem that applies the supporting forces;
:class:`ObjectSleep` is the station's bookkeeping of who sleeps (``station.sleep``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import BodyIndex, RigidBody
from pydrake.systems.framework import Context, LeafSystem

from pact_drake.scenario import StationConfig
from pact_drake.sim.contact_filters import ContactFilters

WAKE_LINKS = ("gripper_link", "wrist_flex_link", "elbow_flex_link")  # Fetch links that wake


class GravityCompensation(LeafSystem):
    """Outputs ``spatial_forces``: -m g on each body in its abstract state set."""

    def __init__(self, plant: MultibodyPlant, bodies: list[BodyIndex]) -> None:
        super().__init__()
        g = plant.gravity_field().gravity_vector()
        self._support = {}
        for index in bodies:
            body = plant.get_body(index)
            p_BoBcm_B = body.default_com()
            self._support[index] = (p_BoBcm_B, -body.default_mass() * np.asarray(g))
        self._state_index = self.DeclareAbstractState(AbstractValue.Make(frozenset()))
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc,
            prerequisites_of_calc={self.abstract_state_ticket(self._state_index)},
        )

    def supported(self, root_context: Context) -> frozenset:
        context = self.GetMyContextFromRoot(root_context)
        return context.get_abstract_state(self._state_index).get_value()

    def set_supported(self, root_context: Context, bodies: frozenset) -> None:
        context = self.GetMyMutableContextFromRoot(root_context)
        context.get_mutable_abstract_state(self._state_index).set_value(frozenset(bodies))

    def _calc(self, context: Context, output: AbstractValue) -> None:
        forces = []
        for index in context.get_abstract_state(self._state_index).get_value():
            p_BoBcm_B, f_W = self._support[index]
            force = ExternallyAppliedSpatialForce()
            force.body_index = index
            force.p_BoBq_B = p_BoBcm_B
            force.F_Bq_W = SpatialForce(np.zeros(3), f_W)
            forces.append(force)
        output.set_value(forces)


class ObjectSleep:
    """Which objects sleep now: wakes them near a hand, puts still, far ones to sleep.

    Args:
        plant, scene_graph, context: the station's plant, SceneGraph and root context.
        support: the GravityCompensation system carrying sleeping objects.
        object_bodies: body index per object id.
        config: ``wake_radius``, ``sleep_check_period``, ``sleep_speed`` and
            ``sleep_angular_speed``.
        wake_bodies: robot bodies whose origins wake objects near them.
        person_hands: the person's hand positions in W now.
        carried: whether an object is carried by the person now (it never sleeps).
        filters: the station's contact filters (sleeping bodies' exclusions go there).
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        scene_graph: SceneGraph,
        context: Context,
        support: GravityCompensation,
        object_bodies: dict[str, BodyIndex],
        config: StationConfig,
        wake_bodies: list[RigidBody],
        person_hands: Callable[[], list[np.ndarray]],
        carried: Callable[[str], bool],
        filters: ContactFilters,
    ) -> None:
        self.plant = plant
        self.scene_graph = scene_graph
        self.context = context
        self.support = support
        self.object_bodies = object_bodies
        self.config = config
        self.wake_bodies = wake_bodies
        self._person_hands = person_hands
        self._carried = carried
        self.filters = filters
        self._body_geometries: dict = {}
        self._body_list: list | None = None  # built on first use
        self._xyz_index: np.ndarray | None = None  # (N, 3) indices of the positions in q
        # Objects start resting exactly on their receptacles: asleep from the start.
        self._awake_since: dict[str, float] = {oid: -np.inf for oid in object_bodies}

    def _plant_context(self) -> Context:
        return self.plant.GetMyMutableContextFromRoot(self.context)

    def sleeping_objects(self) -> list[str]:
        """Ids of the objects asleep now."""
        asleep = self.support.supported(self.context)
        return [oid for oid, b in self.object_bodies.items() if b in asleep]

    def wake_object(self, object_id: str) -> None:
        """Wake one object now (it then stays awake for at least one sleep period)."""
        index = self.object_bodies[object_id]
        self._awake_since[object_id] = self.context.get_time()
        asleep = self.support.supported(self.context)
        if index in asleep:
            self._set_sleeping(asleep - {index})

    def wake_all(self) -> None:
        """Wake every object now (as :meth:`wake_object` on each, in one filter update)."""
        now = self.context.get_time()
        for object_id in self.object_bodies:
            self._awake_since[object_id] = now
        if self.support.supported(self.context):
            self._set_sleeping(frozenset())

    def _wake_points(self) -> np.ndarray:
        pc = self._plant_context()
        points = [self.plant.EvalBodyPoseInWorld(pc, b).translation() for b in self.wake_bodies]
        points += list(self._person_hands())
        return np.array(points)

    def update(self) -> None:
        """Wake objects near a hand; put slow, long-awake, far objects to sleep."""
        now = self.context.get_time()
        pc = self._plant_context()
        points = self._wake_points()
        asleep = set(self.support.supported(self.context))
        before = frozenset(asleep)
        radius, period = self.config.wake_radius, self.config.sleep_check_period
        bodies = self._bodies()
        p_WO = self._positions(pc)
        # Each object's distance to its nearest wake point (the same arithmetic, row
        # by row, as one object at a time).
        nearest = np.min(np.linalg.norm(points[None, :, :] - p_WO[:, None, :], axis=2), axis=1)
        for (object_id, index, body), near in zip(bodies, nearest < radius, strict=True):
            carried = self._carried(object_id)
            if index in asleep:
                if near or carried:
                    asleep.discard(index)
                    self._awake_since[object_id] = now
                continue
            if near or carried or now - self._awake_since[object_id] < 3 * period:
                continue
            V = self.plant.EvalBodySpatialVelocityInWorld(pc, body)
            if (np.abs(V.translational()).max() < self.config.sleep_speed
                    and np.abs(V.rotational()).max() < self.config.sleep_angular_speed):
                self.plant.SetFreeBodySpatialVelocity(pc, body, SpatialVelocity.Zero())
                asleep.add(index)
        if frozenset(asleep) != before:
            self._set_sleeping(frozenset(asleep))

    def _bodies(self) -> list[tuple[str, BodyIndex, RigidBody]]:
        """(object id, body index, body) of every object, in ``object_bodies`` order."""
        if self._body_list is None:
            self._body_list = [(oid, index, self.plant.get_body(index))
                               for oid, index in self.object_bodies.items()]
        return self._body_list

    def _positions(self, pc: Context) -> np.ndarray:
        """(N, 3) object origins in W, in ``_bodies()`` order: a free body's q holds its
        quaternion then its position in W, so one read of q gives them all (exactly what
        ``EvalBodyPoseInWorld`` gives, without the call per object)."""
        if self._xyz_index is None:
            starts = []
            for object_id, _, body in self._bodies():
                if not body.is_floating_base_body():
                    raise ValueError(f"object '{object_id}' is not a free body")
                starts.append(body.floating_positions_start() + 4)
            self._xyz_index = np.asarray(starts)[:, None] + np.arange(3)[None, :]
        return self.plant.GetPositions(pc)[self._xyz_index]

    def _set_sleeping(self, asleep: frozenset) -> None:
        """Support ``asleep`` bodies against gravity and take them out of contact.

        Only the bodies whose state changes touch the filters: each sleeping body's
        geometries are parked in :class:`~pact_drake.sim.contact_filters.ContactFilters`
        (out of the broad phase, which an exclusion against every geometry is not).
        """
        before = self.support.supported(self.context)
        self.support.set_supported(self.context, asleep)
        for index in sorted(before - asleep, key=int):
            self.filters.unpark(("sleep", index))
        source_id = self.plant.get_source_id()
        for index in sorted(asleep - before, key=int):
            self.filters.park(("sleep", index), source_id, self._geometries(index))

    def _geometries(self, index: BodyIndex) -> frozenset:
        """The body's collision geometries (``get_value()`` ids, as the filters take)."""
        if index not in self._body_geometries:
            body = self.plant.get_body(index)
            self._body_geometries[index] = frozenset(
                g.get_value() for g in self.plant.GetCollisionGeometriesForBody(body))
        return self._body_geometries[index]
