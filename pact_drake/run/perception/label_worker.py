"""Head-camera label images rendered in a second process.

A label image costs about 10 ms in VTK's software rasteriser and holds the GIL, so a
thread gains nothing. A :class:`LabelWorker` is a fresh Python process, started with
``python -c`` (it never re-imports the caller's main module, so a script without a
``__main__`` guard is safe), with its own copy of the episode's station: the same
scenario and scene, the head camera, no logger. It renders each
:class:`~pact_drake.sim.head_camera.FrameState` it is sent and answers with what a
watch needs of the image: the keypoints seen and the objects visible
(:func:`visibility`, which the episode's process runs on its own renders too). The
geometry, the poses and the renderer are the same, so the answer does not depend on
which process rendered a frame, nor on when the worker became ready: the records are
the same with or without it.

Requests (about 4 kB) and answers (about 100 bytes) are small, and the watch takes
answers in as they arrive, so neither side blocks on a full pipe. A worker that fails
or dies hands its unanswered frames back (:meth:`LabelWorker.collect`); the episode's
process renders them, and every later frame, itself.
"""

from __future__ import annotations

import dataclasses
import logging
import socket
import subprocess
import sys
import weakref
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from pact_drake.sim.head_camera import PERSON_LABEL, FrameState, add_head_camera

log = logging.getLogger(__name__)

ANSWER_TIMEOUT_S = 120.0  # a worker silent this long while frames wait is given up


@dataclass(frozen=True)
class FrameJob:
    """One frame to render: its index in the clip, the state, the camera pose (R_WC,
    p_WC), the person's 17 keypoints (W) and the objects' labels."""

    k: int
    state: FrameState
    R_WC: np.ndarray
    p_WC: np.ndarray
    keypoints: np.ndarray
    labels: np.ndarray


def visibility(camera, label: np.ndarray, job: FrameJob) -> tuple[np.ndarray, np.ndarray]:
    """(keypoints seen, objects visible) in ``label``, the image of ``job``'s frame."""
    X_WC = RigidTransform(RotationMatrix(job.R_WC), job.p_WC)
    kp = camera.seen(label, X_WC, job.keypoints, np.full(len(job.keypoints), PERSON_LABEL))
    seen = camera.visible_labels(label)
    return kp, np.array([int(lb) in seen for lb in job.labels], dtype=bool)


def camera_station(scenario, scene: str, station_kwargs: dict[str, Any] | None = None):
    """The assistance station of ``scenario`` in ``scene`` with its head camera mounted;
    returns (station, camera). ``station_kwargs`` go to the station's builder (the
    episode logger's hooks)."""
    from pact_drake.sim.execution import build_assistance_station

    scenario = dataclasses.replace(
        scenario, station=dataclasses.replace(scenario.station, scene=scene))
    kwargs = dict(station_kwargs or {})
    hook = kwargs.pop("before_build", None)
    mounted = []

    def before_build(builder, plant, animator, handles) -> None:
        mounted.append(add_head_camera(builder, plant, handles.scene_graph, animator,
                                       handles.fetch))
        if hook is not None:
            hook(builder, plant, animator, handles)

    station = build_assistance_station(scenario, before_build=before_build, **kwargs)
    camera = mounted[0]
    camera.detach(station)  # images come from the camera's render context
    return station, camera


def _serve(conn: Connection) -> None:
    """The worker's loop: take the scenario and scene, build the station, say so, answer
    frames until told to stop."""
    try:
        scenario, scene = conn.recv()
        station, camera = camera_station(scenario, scene)
        conn.send(("ready", None))
        while True:
            job = conn.recv()
            if job is None:
                return
            label = camera.label_of(station, job.state)
            conn.send(("frame", (job.k, *visibility(camera, label, job))))
    except EOFError:  # the episode's process went away
        return
    except BaseException as exc:  # noqa: BLE001 - reported to the episode, which goes on
        try:
            conn.send(("failed", f"{type(exc).__name__}: {exc}"))
        except OSError:
            pass


def main(fd: int) -> None:
    """The worker process's entry: serve on the socket ``fd`` it inherited."""
    _serve(Connection(fd))


def _shutdown(proc: subprocess.Popen, conn: Connection) -> None:
    try:
        conn.send(None)
    except OSError:
        pass
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)
    conn.close()


class LabelWorker:
    """A label-rendering process for one station (see the module docstring)."""

    def __init__(self, scenario, scene: str) -> None:
        mine, theirs = socket.socketpair()
        code = f"from {__name__} import main; main({theirs.fileno()})"
        self._proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.DEVNULL,
                                      pass_fds=(theirs.fileno(),))
        theirs.close()
        self._conn = Connection(mine.detach())
        self.ready = False
        self.failure: str | None = None
        self._sent: dict[int, FrameJob] = {}
        self._answers: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._close = weakref.finalize(self, _shutdown, self._proc, self._conn)
        try:
            self._conn.send((scenario, scene))
        except OSError as exc:
            self._fail(f"start: {exc}")

    @property
    def available(self) -> bool:
        """True once the worker has built its station and while it works."""
        self._take_answers(block=False)
        return self.ready and self.failure is None

    @property
    def backlog(self) -> int:
        """Frames sent and not answered yet."""
        return len(self._sent)

    def submit(self, job: FrameJob) -> None:
        """Send a frame (call only while :attr:`available`)."""
        self._sent[job.k] = job  # kept until answered, or handed back by collect
        try:
            self._conn.send(job)
        except OSError as exc:
            self._fail(f"send: {exc}")

    def collect(self) -> tuple[dict[int, tuple[np.ndarray, np.ndarray]], list[FrameJob]]:
        """Wait for the frames sent; returns the answers by frame index and the frames
        left unanswered by a worker that failed (to be rendered by the caller)."""
        self._take_answers(block=True)
        answers, left = self._answers, list(self._sent.values())
        self._answers, self._sent = {}, {}
        return answers, left

    def close(self) -> None:
        """Stop the worker (idempotent)."""
        self._close()

    def _take_answers(self, block: bool) -> None:
        while self.failure is None and (self._conn.poll() or block and self._sent):
            if block and not self._conn.poll(ANSWER_TIMEOUT_S):
                self._fail(f"no answer in {ANSWER_TIMEOUT_S:.0f} s")
                return
            try:
                kind, value = self._conn.recv()
            except (EOFError, OSError) as exc:
                self._fail(f"the worker ended ({type(exc).__name__})")
                return
            if kind == "ready":
                self.ready = True
            elif kind == "frame":
                k, kp, ov = value
                self._sent.pop(k, None)
                self._answers[k] = (kp, ov)
            else:
                self._fail(str(value))

    def _fail(self, why: str) -> None:
        self.failure = why
        log.warning("label worker stopped (%s): the episode's process renders its frames", why)
        self._close()
