"""The head camera in the station: rendered visibility, frames, MCAP, none vs kinematic.

Building a station and rendering ~100 label images per first task takes a while on two
cores: these are ``slow``.
"""

from __future__ import annotations

import numpy as np
import pytest

from pact_drake.logs.meshcat_plans import frustum_segments
from pact_drake.run.perception.activity_model import ACTIVITIES


def test_frustum_segments_span_the_image():
    K = np.array([[290.0, 0, 159.5], [0, 290.0, 119.5], [0, 0, 1]])
    start, end = frustum_segments(K, 320, 240, 2.0)
    assert start.shape == end.shape == (3, 8)
    assert np.allclose(start[:, :4], 0) and np.allclose(end[2, :4], 2.0)
    xs, ys = end[0, :4], end[1, :4]
    assert xs.min() < 0 < xs.max() and ys.min() < 0 < ys.max()
    assert np.isclose(xs.max() - xs.min(), 320 / 290.0 * 2.0)


def _first_tasks(catalog, n: int, seed: int):
    from pact_drake.human.simulator import SimulatedHuman

    from pact_drake.run.validate import load_person
    from pact_drake.world import CollaborationType

    human = SimulatedHuman(load_person("person_01"), seed)
    return [human.first_task(human.need_at(0, 8 + k, catalog, CollaborationType.FREE_FORM))
            for k in range(n)]


@pytest.mark.slow
def test_none_and_kinematic_recognise_the_same(tmp_path, one_torch_thread):
    """Same seed, same first tasks: none (boxes) and kinematic (rendered label images)
    give the same activity on >= 90% of steps; frames reach the run dir and the MCAP."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory
    from pydrake.geometry import Meshcat

    from pact_drake.catalog import load_object_kinds
    from pact_drake.logs.episode_logger import EpisodeLogger, LoggingConfig
    from pact_drake.logs.mcap_log import Topics
    from pact_drake.logs.meshcat_plans import CAMERA_PATH
    from pact_drake.run.embodiment import make_embodiment
    from pact_drake.run.perception import PerceptionConfig
    from pact_drake.run.scene_state import SceneState
    from pact_drake.scenario import load_scenario
    from pact_drake.sim.head_camera import PERSON_LABEL
    from pact_drake.world import CollaborationType

    sc = load_scenario("default", ["episode.fidelity=kinematic"])
    kinds = load_object_kinds()
    meshcat = Meshcat()
    logger = EpisodeLogger(tmp_path, LoggingConfig(mcap=True), scenario=sc, meshcat=meshcat)
    kw = dict(seed=11, collaboration=CollaborationType.FREE_FORM, kinds=kinds,
              perception=PerceptionConfig())
    none = make_embodiment(sc, "none", **kw)
    kin = make_embodiment(sc, "kinematic", logger=logger, **kw)
    s_none, s_kin = SceneState.fresh(sc.station.scene), SceneState.fresh(sc.station.scene)
    kin.start_day(s_kin)
    tasks = _first_tasks(s_none.catalog, 10, seed=11)
    same, seen = 0, []
    for k, task in enumerate(tasks):
        o_none = none.perform(s_none, task, day=0, k=k, hour=8 + k)
        o_kin = kin.perform(s_kin, task, day=0, k=k, hour=8 + k)
        same += o_none.activity == o_kin.activity
        seen.append((o_none.person_visible_fraction, o_kin.person_visible_fraction))
        assert o_kin.activity in (*ACTIVITIES, "unknown")
        assert len(o_kin.frames) == PerceptionConfig().keyframes
        assert all((tmp_path / "frames").joinpath(p.split("/")[-1]).is_file()
                   for p in o_kin.frames)
        assert o_none.frames == ()
    assert same / len(tasks) >= 0.9, (same, seen)
    # the head tracked the person: pan/tilt within limits, the person in the label image
    st = kin.station
    pan, tilt = st.fetch_positions()[st.fetch_indices("head")]
    assert -1.57 <= pan <= 1.57 and -0.76 <= tilt <= 1.45
    sight = kin.last_watch.sighting
    assert np.abs(sight.head).max() > 0.05  # the head moved
    assert sight.kp_visible.any() and PERSON_LABEL == 9000
    assert kin.last_watch.render_ms_per_frame > 0
    assert not kin.camera.attached(st)  # out of the context after each first task
    assert meshcat.HasPath(CAMERA_PATH)
    logger.close()
    with open(logger.mcap_path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        msgs = [(ch.topic, m) for _, ch, _, m in reader.iter_decoded_messages(
            topics=[Topics.CAMERA_IMAGE, Topics.CAMERA_CALIBRATION])]
    images = [m for t, m in msgs if t == Topics.CAMERA_IMAGE]
    calibs = [m for t, m in msgs if t == Topics.CAMERA_CALIBRATION]
    assert len(images) == len(calibs) == 10 * PerceptionConfig().keyframes
    assert images[0].format == "png" and images[0].data[:4] == b"\x89PNG"
    assert calibs[0].width == 320 and calibs[0].height == 240 and calibs[0].K[0] > 0
