"""The head camera renders in its own context; the station's context has no renderer.

A renderer in the station's context makes every physics step push the moved geometries'
poses into VTK. The camera takes the renderer out of the station's context and renders
in a second context of the diagram, synced from the station before each image: the
images must be those the station's own context would render.
"""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def station_and_camera():
    from pact_drake.scenario import load_scenario
    from pact_drake.sim.execution import build_assistance_station
    from pact_drake.sim.head_camera import add_head_camera

    mounted = []

    def before_build(builder, plant, animator, handles) -> None:
        mounted.append(add_head_camera(builder, plant, handles.scene_graph, animator,
                                       handles.fetch))

    station = build_assistance_station(load_scenario("default", []),
                                       before_build=before_build)
    station.hold_fetch()
    station.advance(0.3)
    return station, mounted[0]


def _label_in_station_context(st, cam) -> np.ndarray:
    """The label image rendered by a renderer in the station's own context."""
    from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams

    from pact_drake.sim.head_camera import RENDERER

    sg_context = cam.scene_graph.GetMyMutableContextFromRoot(st.context)
    if not cam.scene_graph.HasRenderer(sg_context, RENDERER):
        cam.scene_graph.AddRenderer(sg_context, RENDERER,
                                    MakeRenderEngineVtk(RenderEngineVtkParams()))
        # a new renderer gets the poses at the next pose update: force one
        st.plant.SetPositions(st.plant_context(), st.plant.GetPositions(st.plant_context()))
    img = cam.sensor.label_image_output_port().Eval(cam.sensor.GetMyContextFromRoot(st.context))
    return np.array(img.data, copy=True).reshape(cam.config.height, cam.config.width)


@pytest.mark.slow
def test_the_render_context_renders_what_the_station_context_does(station_and_camera):
    st, cam = station_and_camera
    assert cam.attached(st)  # the model's renderer, cloned into the station's context
    built = _label_in_station_context(st, cam)
    assert len(cam.visible_labels(built)) >= 3  # objects and furniture in view
    label = cam.label(st)
    assert not cam.attached(st)  # an image takes the renderer out of the station's context
    assert np.array_equal(label, built)


@pytest.mark.slow
def test_the_render_context_follows_the_simulation(station_and_camera):
    st, cam = station_and_camera
    before = cam.label(st)
    q = st.fetch_positions().copy()
    q[st.fetch_indices("head")[0]] += 0.4  # pan the head: another view
    st.hold_fetch(q)
    st.advance(1.5)
    assert not cam.attached(st)  # simulated without the renderer
    after = cam.label(st)
    assert not np.array_equal(after, before)  # the render context took the new state
    assert np.array_equal(after, _label_in_station_context(st, cam))
    cam.detach(st)
