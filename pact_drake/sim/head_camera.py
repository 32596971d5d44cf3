"""The Fetch head camera: a Drake RgbdSensor (colour, depth, label) rendered by VTK.

:func:`add_head_camera` is a ``before_build`` hook for
:func:`pact_drake.sim.station.build_station`: it adds a ``RenderEngineVtk`` renderer
(headless, on the CPU), gives the person's geometries the perception role with
:data:`PERSON_LABEL` (the multibody plant labels each visual with its body index, so
every object has its own label and the furniture is the world's, 0), mounts the sensor
on ``head_tilt_link`` (optical frame: +z out of the lens, +x right, +y down) and exports
its ports ``head_camera_rgb``, ``head_camera_depth``, ``head_camera_label`` and
``head_camera_pose``.

:class:`HeadCamera` renders those images for a station and decides visibility from the
label image: a point is seen when its pixel (or a neighbour) shows the thing it belongs
to.

A renderer in the station's context costs every physics step: SceneGraph pushes
every moved geometry's pose into VTK on each pose update, which more than halved the
real-time factor of a goal's execution (6.3 to 3.8). So the station's own context has
no renderer (:meth:`HeadCamera.detach`, called on every image): images are rendered in
a second context of the station's diagram, the camera's *render context*, which takes
the station's time, the plant's positions and the person's command before each image.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    PerceptionProperties,
    RenderCameraCore,
    RenderEngineVtkParams,
    RenderLabel,
    Rgba,
    Role,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from pact_drake.sim.human_animator import PersonCommand

CAMERA_LINK = "head_tilt_link"
PERSON_LABEL = 9000
RENDERER = "pact_head_vtk"
# The optical frame C in head_tilt_link: just in front of the lens, z_C = x_T, x_C = -y_T.
X_TC = RigidTransform(
    RotationMatrix(np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])),
    [0.055, 0.0, 0.03])
PORTS = ("head_camera_rgb", "head_camera_depth", "head_camera_label", "head_camera_pose")


@dataclass(frozen=True)
class HeadCameraConfig:
    """Image size, vertical field of view (rad), clipping and depth ranges (m)."""

    width: int = 320
    height: int = 240
    fov_y: float = 0.785
    near: float = 0.1
    far: float = 12.0
    depth_min: float = 0.35
    depth_max: float = 8.0
    skin: tuple[float, float, float, float] = (0.85, 0.66, 0.55, 1.0)

    def intrinsics(self) -> np.ndarray:
        """The 3x3 pinhole matrix K (Drake's CameraInfo for this size and fov)."""
        info = CameraInfo(self.width, self.height, self.fov_y)
        return np.array(info.intrinsic_matrix())


@dataclass(frozen=True)
class FrameState:
    """What a label image depends on: the station time, the plant's positions (Fetch,
    objects) and the person's 18-vector pose. Picklable: a label worker renders it."""

    time: float
    q: np.ndarray
    person_pose: np.ndarray


class HeadCamera:
    """The mounted sensor. Images come from the camera's render context, synced from the
    station's context before each one; the pose of the optical frame from the station's."""

    def __init__(self, sensor: RgbdSensor, config: HeadCameraConfig, scene_graph,
                 body) -> None:
        self.sensor = sensor
        self.config = config
        self.scene_graph = scene_graph
        self.body = body  # the plant body it is mounted on (CAMERA_LINK)
        self._render: tuple | None = None  # (station context, render context)

    def attached(self, station) -> bool:
        """True while the station's own context holds the renderer (each physics step
        then updates it); images detach it."""
        context = self.scene_graph.GetMyContextFromRoot(station.context)
        return self.scene_graph.HasRenderer(context, RENDERER)

    def detach(self, station) -> None:
        """Take the renderer out of the station's context (no-op if it is not there)."""
        if self.attached(station):
            context = self.scene_graph.GetMyMutableContextFromRoot(station.context)
            self.scene_graph.RemoveRenderer(context, RENDERER)

    def _synced(self, station, time: float, q: np.ndarray, command: PersonCommand):
        """The sensor's context in the render context (made on first use, the renderer
        detached from the station's), set to this time, plant q and person command."""
        self.detach(station)
        if self._render is None or self._render[0] is not station.context:
            self._render = (station.context, station.diagram.CreateDefaultContext())
        root = self._render[1]
        root.SetTime(time)
        station.plant.SetPositions(station.plant.GetMyMutableContextFromRoot(root), q)
        animator = station.animator
        animator.set_command(animator.GetMyMutableContextFromRoot(root), command)
        return self.sensor.GetMyContextFromRoot(root)

    def render_context(self, station):
        """The render context, synced to the station's state now: time, the plant's
        positions (Fetch, objects) and the person's command."""
        return self._synced(station, station.context.get_time(),
                            station.plant.GetPositions(station.plant_context()),
                            station.animator.command(station.animator_context()))

    def frame_state(self, station) -> FrameState:
        """What a label image depends on, now (see :class:`FrameState`)."""
        return FrameState(float(station.context.get_time()),
                          station.plant.GetPositions(station.plant_context()).copy(),
                          station.person_pose())

    def label_of(self, station, state: FrameState) -> np.ndarray:
        """(H, W) int label image of ``state`` (the station's own state is not read), the
        same image :meth:`label` renders when the station is in that state."""
        return self._label(self._synced(station, state.time, state.q,
                                        PersonCommand(pose=np.array(state.person_pose, float))))

    def X_WC(self, station) -> RigidTransform:
        """The optical frame's pose in W now: the mount's pose from the plant times
        :data:`X_TC`, which is what the sensor's ``body_pose_in_world`` port computes
        from SceneGraph, without SceneGraph's pose update of every geometry."""
        return station.plant.EvalBodyPoseInWorld(station.plant_context(), self.body) @ X_TC

    def label(self, station) -> np.ndarray:
        """(H, W) int label image now."""
        return self._label(self.render_context(station))

    def _label(self, sensor_context) -> np.ndarray:
        img = self.sensor.label_image_output_port().Eval(sensor_context)
        return np.array(img.data, copy=True).reshape(self.config.height, self.config.width)

    def depth(self, station) -> np.ndarray:
        """(H, W) float32 depth (m; inf beyond range) now."""
        img = self.sensor.depth_image_32F_output_port().Eval(self.render_context(station))
        return np.array(img.data, copy=True).reshape(self.config.height, self.config.width)

    def color(self, station) -> np.ndarray:
        """(H, W, 3) uint8 colour image now."""
        img = self.sensor.color_image_output_port().Eval(self.render_context(station))
        return np.array(img.data, copy=True).reshape(self.config.height, self.config.width,
                                                     -1)[..., :3]

    def project(self, X_WC: RigidTransform, points: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pixel columns, rows (rounded, int) and depths of W points (N, 3)."""
        p_C = X_WC.inverse().multiply(np.asarray(points, float).T).T
        K = self.config.intrinsics()
        z = np.maximum(p_C[:, 2], 1e-6)
        u = np.round(K[0, 0] * p_C[:, 0] / z + K[0, 2]).astype(int)
        v = np.round(K[1, 1] * p_C[:, 1] / z + K[1, 2]).astype(int)
        return u, v, p_C[:, 2]

    def seen(self, label: np.ndarray, X_WC: RigidTransform, points: np.ndarray,
             labels: np.ndarray, window: int = 1) -> np.ndarray:
        """True where a W point projects, within the depth range, onto a pixel (or one
        ``window`` pixels away) showing its own ``labels`` entry."""
        cfg = self.config
        u, v, z = self.project(X_WC, points)
        ok = ((z >= cfg.depth_min) & (z <= cfg.depth_max) & (u >= 0) & (u < cfg.width)
              & (v >= 0) & (v < cfg.height))
        out = np.zeros(len(u), dtype=bool)
        for du in range(-window, window + 1):
            for dv in range(-window, window + 1):
                uu = np.clip(u + du, 0, cfg.width - 1)
                vv = np.clip(v + dv, 0, cfg.height - 1)
                out |= ok & (label[vv, uu] == labels)
        return out

    def visible_labels(self, label: np.ndarray, min_pixels: int = 3) -> set[int]:
        """Labels covering at least ``min_pixels`` pixels of a label image."""
        values, counts = np.unique(label, return_counts=True)
        return {int(v) for v, c in zip(values, counts, strict=True) if c >= min_pixels}


def add_head_camera(builder, plant, scene_graph, animator, fetch,
                    config: HeadCameraConfig | None = None) -> HeadCamera:
    """Mount the head camera (call from ``build_station``'s ``before_build``)."""
    cfg = config or HeadCameraConfig()
    if not scene_graph.HasRenderer(RENDERER):
        scene_graph.AddRenderer(RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams()))
    inspector = scene_graph.model_inspector()
    for _, frame_id in animator.geometry_frames:
        for gid in inspector.GetGeometries(frame_id, Role.kIllustration):
            props = PerceptionProperties()
            props.AddProperty("phong", "diffuse", Rgba(*cfg.skin))
            props.AddProperty("label", "id", RenderLabel(PERSON_LABEL))
            scene_graph.AssignRole(animator.source_id, gid, props)
    body = plant.GetBodyByName(CAMERA_LINK, fetch)
    core = RenderCameraCore(RENDERER, CameraInfo(cfg.width, cfg.height, cfg.fov_y),
                            ClippingRange(cfg.near, cfg.far), RigidTransform())
    sensor = builder.AddNamedSystem("head_camera", RgbdSensor(
        plant.GetBodyFrameIdOrThrow(body.index()), X_TC, ColorRenderCamera(core, False),
        DepthRenderCamera(core, DepthRange(cfg.depth_min, cfg.depth_max))))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    for name, port in zip(PORTS, (sensor.color_image_output_port(),
                                  sensor.depth_image_32F_output_port(),
                                  sensor.label_image_output_port(),
                                  sensor.body_pose_in_world_output_port()), strict=True):
        builder.ExportOutput(port, name)
    return HeadCamera(sensor, cfg, scene_graph, body)


def png_bytes(rgb: np.ndarray) -> bytes:
    """PNG encoding of an (H, W, 3) uint8 image."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8)).save(buf, format="PNG")
    return buf.getvalue()
