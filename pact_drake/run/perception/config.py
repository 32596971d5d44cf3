"""Perception settings (one frozen dataclass shared by every fidelity)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from pact_drake.run.perception.pose_tracker import NoiseModel
from pact_drake.run.perception.visibility import CameraModel

LABEL_WORKER_ENV = "PACT_LABEL_WORKER"  # "0": no label worker (PerceptionConfig.label_worker)


@dataclass(frozen=True)
class PerceptionConfig:
    """Perception settings (SI units).

    Attributes:
        camera_rate_hz: the tracker's frame rate.
        label_every: render the label image (visibility) every this many frames; the
            frames between keep the last rendered frame's visibility (rendered fidelities).
        keyframes: colour keyframes saved as PNG (rendered fidelities).
        label_worker: render label images in a second process too (rendered
            fidelities; :mod:`pact_drake.run.perception.label_worker`): the same images,
            so the same records; off (or ``PACT_LABEL_WORKER=0``), the episode's process
            renders them all.
        moved_threshold_m: an object whose observed centre moved farther than this
            between its first and last sightings has moved.
        receptacle_tol_m: height tolerance for the true pose of an object on a receptacle
            (the station's catalog sync).
        observed_receptacle_tol_m: the same for an observed (noisy) pose.
        hand_radius_m: an object this close to a tracked hand moves with it.
        min_held_frames: frames an object must be seen moving with a hand to be held.
        still_speed: pelvis speed (m/s) below which the person is at a key frame.
        camera: the head camera's pinhole model.
        noise: the tracker's noise model.
    """

    camera_rate_hz: float = 5.0
    label_every: int = 1
    keyframes: int = 4
    label_worker: bool = field(default_factory=lambda: os.environ.get(LABEL_WORKER_ENV) != "0")
    moved_threshold_m: float = 0.10
    receptacle_tol_m: float = 0.04
    observed_receptacle_tol_m: float = 0.08
    hand_radius_m: float = 0.25
    min_held_frames: int = 2
    still_speed: float = 0.15
    camera: CameraModel = field(default_factory=CameraModel)
    noise: NoiseModel = field(default_factory=NoiseModel)
