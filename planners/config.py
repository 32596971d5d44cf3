"""Planning settings shared by the base and arm planners, IK and retiming."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PlanningConfig:
    """Motion-planning settings (a section of the Scenario).

    Attributes:
        arm_planner: any OMPL geometric planner name (RRTConnect, RRTstar, PRM, ...).
        base_planner: OMPL planner for the base (x, y, yaw).
        arm_time_limit_s: wall-clock cap of one OMPL arm solve (a safety net: the
            check budget ends a solve first on any machine that is not overloaded).
        base_time_limit_s: wall-clock cap of one OMPL base solve.
        arm_check_budget: collision checks one OMPL arm solve may spend; the search
            ends there, so a plan depends on the seed, not on the machine's load.
        base_check_budget: collision checks one OMPL base solve may spend.
        padding_m: collision padding around the robot's geometry.
        collision_threads: threads of a batch of collision checks (1: no OpenMP
            threads; more pays only on cores nothing else uses).
        collision_precheck: ask SceneGraph whether anything penetrates before measuring
            distances within the padding (planners.penetration_first): the checker's
            answers, several times cheaper where most configurations collide.
        planar_guard: answer base-only checks without Drake where floor-plane geometry
            decides them: every robot part clear of every shape at its height, or an
            upright robot prism touching an upright scene prism
            (planners.planar_clearance); the answers, and so the plans, are the same
            either way.
        padded_twins: answer "surely free" from one boolean query in a copy of the
            planning world whose robot shapes have twins grown by the padding
            (planners.padded_twins), measuring distances only where a twin touches; the
            answers, and so the plans, are the same either way.
        person_clearance_m: the least distance kept between the robot (and what it
            holds) and the person's body in every plan.
        edge_step_rad: joint-space resolution of edge collision checks.
        base_edge_step_m: resolution of base edge checks (m, and rad of yaw).
        base_corner_cuts_m: corner roundings tried when timing a base path (the
            base keeps moving through a rounded corner; each must pass the dense check).
        ik_attempts: random restarts per grasp/place IK problem.
        ik_budget: most IK solves per pick or place before giving up (no_ik).
        max_base_speed: base linear speed limit (m/s); Fetch's published top speed is 1.0.
        max_base_accel: base linear acceleration limit (m/s^2).
        max_base_yaw_rate: base angular speed limit (rad/s); the yaw acceleration
            limit is ``accel_scale`` times it.
        accel_scale: joint acceleration limit as a multiple of the velocity limit.
        check_step_s: time resolution of the dense collision check after retiming.
        standoff_distances: base centre distances out from a receptacle's edge (m).
        max_standoffs: standoff poses tried per pick or place.
        max_reach_height_m: surfaces above this height are unreachable.
        lift_height_m: lift after grasping / height of the pre-place pose (m).
        approach_distance_m: pre-grasp and retreat distance along the approach (m).
        place_drop_m: the object is released this far above the surface (m).
        place_samples: candidate spots sampled on the target surface.
        place_edge_margin_m: keep placed objects this far in from the surface edge.
        place_edge_reach_m: place spots lie at most this far in from an accessible edge.
        object_clearance_m: keep placed objects this far from other objects.
        carry_height_m: grasp-frame height while carrying an object.
        gripper_time_s: duration of a gripper open/close motion.
        settle_time_s: physics time after release before the outcome is judged.
        upright_tolerance_rad: the placed object's tilt allowed for success.
    """

    arm_planner: str = "RRTConnect"
    base_planner: str = "RRTConnect"
    arm_time_limit_s: float = 10.0
    base_time_limit_s: float = 15.0
    arm_check_budget: int = 25_000
    base_check_budget: int = 40_000
    padding_m: float = 0.01
    person_clearance_m: float = 0.1
    collision_threads: int = 1
    collision_precheck: bool = True
    planar_guard: bool = True
    padded_twins: bool = True
    edge_step_rad: float = 0.05
    base_edge_step_m: float = 0.05
    base_corner_cuts_m: tuple[float, ...] = (0.4, 0.15)
    ik_attempts: int = 8
    ik_budget: int = 160
    max_base_speed: float = 1.0
    max_base_accel: float = 1.0
    max_base_yaw_rate: float = 1.0
    accel_scale: float = 1.5
    check_step_s: float = 0.02
    standoff_distances: tuple[float, ...] = (0.42, 0.52, 0.65)
    max_standoffs: int = 12
    max_reach_height_m: float = 1.6
    lift_height_m: float = 0.08
    approach_distance_m: float = 0.10
    place_drop_m: float = 0.02
    place_samples: int = 6
    place_edge_margin_m: float = 0.05
    place_edge_reach_m: float = 0.30
    object_clearance_m: float = 0.03
    carry_height_m: float = 1.05
    gripper_time_s: float = 0.6
    settle_time_s: float = 0.6
    upright_tolerance_rad: float = 0.2
