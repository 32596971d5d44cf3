"""Planning settings shared by the base and arm planners, IK and retiming."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PlanningConfig:
    """Motion-planning settings (a section of the Scenario).

    Attributes:
        arm_planner: any OMPL geometric planner name (RRTConnect, RRTstar, PRM, ...).
        base_planner: OMPL planner for the base (x, y, yaw).
        arm_time_limit_s: OMPL solve time limit per arm motion.
        base_time_limit_s: OMPL solve time limit per base motion.
        padding_m: collision padding around the robot's geometry.
        edge_step_rad: joint-space resolution of edge collision checks.
        ik_attempts: random restarts per grasp/place IK problem.
        max_base_speed: base linear speed limit (m/s); Fetch tops out at 1.0.
        max_base_yaw_rate: base angular speed limit (rad/s).
        accel_scale: joint acceleration limit as a multiple of the velocity limit.
        check_step_s: time resolution of the dense collision check after retiming.
    """

    arm_planner: str = "RRTConnect"
    base_planner: str = "RRTConnect"
    arm_time_limit_s: float = 2.0
    base_time_limit_s: float = 1.0
    padding_m: float = 0.01
    edge_step_rad: float = 0.05
    ik_attempts: int = 8
    max_base_speed: float = 0.6
    max_base_yaw_rate: float = 1.0
    accel_scale: float = 1.5
    check_step_s: float = 0.02
