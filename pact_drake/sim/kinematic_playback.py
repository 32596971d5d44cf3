"""Kinematic fidelity's motion: a trajectory stepped through in simulated time.

Physics fidelity tracks a trajectory by simulating it; kinematic fidelity has no
dynamics, but its motion must still reach the logs. :func:`play_kinematically`
tells the station's ``trajectory_listeners`` (the episode logger draws the plan on
``/plan/*`` and in Meshcat), then sets the Fetch along the trajectory every
``station.config.publish_period`` seconds of simulated time (the Meshcat rate),
carrying a held object with the grasp frame, advancing the station's clock to
each sample and force-publishing the diagram: the Meshcat visualizer records a
frame, the MCAP streaming system its ``/tf`` and ``/joint_states`` at its own rate.
The end state is the trajectory's end configuration, as before.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.trajectories import Trajectory


def sample_times(trajectory: Trajectory, period: float) -> np.ndarray:
    """Trajectory times every ``period`` from start to end, the end included."""
    t0, t1 = trajectory.start_time(), trajectory.end_time()
    n = int(np.floor((t1 - t0) / period + 1e-9))
    times = t0 + period * np.arange(n + 1)
    return times if times[-1] >= t1 - 1e-9 else np.append(times, t1)


def play_kinematically(station, trajectory: Trajectory,
                       carry: tuple[str, RigidTransform] | None = None) -> np.ndarray:
    """Step the Fetch along ``trajectory`` (full q) in simulated time; returns its end q.

    ``carry``: (object id, X_GO) of a held object, kept at ``X_WG @ X_GO`` at every
    sample. The station's time advances by the trajectory's duration.
    """
    st = station
    start = st.time
    for listener in st.trajectory_listeners:
        listener(trajectory, start)
    t0 = trajectory.start_time()
    for t in sample_times(trajectory, float(st.config.publish_period)):
        st.context.SetTime(start + (t - t0))
        st.set_fetch_positions(trajectory.value(t).ravel())
        if carry is not None:
            st.set_object_pose(carry[0], st.X_WG().multiply(carry[1]))
        st.publish()
    return trajectory.value(trajectory.end_time()).ravel()


__all__ = ["play_kinematically", "sample_times"]
