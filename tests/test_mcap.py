"""MCAP logging: Foxglove schemas read back, simulated timestamps, crash safety."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import BodyIndex

from pact_drake.logs.episode_logger import LoggingConfig
from pact_drake.logs.mcap_log import (
    NS_PER_S,
    McapConfig,
    McapLog,
    McapLogError,
    Primitive,
    SimClock,
    Topics,
    frame_transforms,
    joint_states,
    scene_entity,
    scene_update,
)
from tests.fixtures.logged_steps import DAY, HOUR, STEP, hand_record, logged_step

PROTO_TYPES = {"foxglove.FrameTransforms": FrameTransforms, "foxglove.JointStates": JointStates,
               "foxglove.SceneUpdate": SceneUpdate,
               "foxglove.CameraCalibration": CameraCalibration,
               "foxglove.CompressedImage": CompressedImage}


def read_all(path: Path) -> tuple[list[tuple[str, int, object]], dict[str, dict[str, str]]]:
    """Every message decoded (protobuf with the Foxglove schemas, JSON with json)."""
    decoder = DecoderFactory()
    out = []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[decoder])
        for schema, channel, message in reader.iter_messages():
            if channel.message_encoding == "json":
                assert schema.encoding == "jsonschema"
                out.append((channel.topic, message.log_time, json.loads(message.data)))
            else:
                assert channel.message_encoding == "protobuf"
                decoded = decoder.decoder_for("protobuf", schema)(message.data)
                # The embedded schema decodes to the same message as the Foxglove type.
                typed = PROTO_TYPES[schema.name].FromString(message.data)
                assert decoded.SerializeToString() == typed.SerializeToString()
                out.append((channel.topic, message.log_time, typed))
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return out, metadata


def test_writer_round_trip(tmp_path):
    path = tmp_path / "x.mcap"
    clock = SimClock(McapConfig().epoch_ns)
    clock.start_step(day=2, hour=15, station_time=40.0)
    t = clock.ns(41.5)
    assert t == McapConfig().epoch_ns + ((2 * 24 + 15) * 3600 + 1.5) * NS_PER_S
    with McapLog(path) as log:
        log.add_metadata("run", {"seed": 7, "name": "x"})
        log.write_proto(Topics.TF, frame_transforms({"fetch/base_link": ((1, 2, 3),
                                                                         (1, 0, 0, 0))}, t), t)
        log.write_proto(Topics.JOINT_STATES, joint_states(["a", "b"], [0.5, -1], [0, 2], t), t)
        box = Primitive("box", (1, 2, 3), ((0, 0, 1), (1, 0, 0, 0)), (1, 0, 0, 1))
        log.write_proto(Topics.SCENE, scene_update([scene_entity("e", "world", [box], t)]), t)
        log.write_json(Topics.NEED, {"ground_truth": True, "x": np.float64(2.5)}, t)
        with pytest.raises(McapLogError, match="/tf"):
            log.write_json(Topics.TF, {}, t)
    msgs, meta = read_all(path)
    assert meta["run"] == {"seed": "7", "name": "x"}
    by_topic = {m[0]: m for m in msgs}
    tf = by_topic[Topics.TF][2].transforms[0]
    assert (tf.parent_frame_id, tf.child_frame_id) == ("world", "fetch/base_link")
    assert (tf.translation.x, tf.rotation.w) == (1, 1)
    assert tf.timestamp.seconds * NS_PER_S + tf.timestamp.nanos == t
    js = by_topic[Topics.JOINT_STATES][2]
    assert [(j.name, j.position, j.velocity) for j in js.joints] == [("a", .5, 0), ("b", -1, 2)]
    cube = by_topic[Topics.SCENE][2].entities[0].cubes[0]
    assert (cube.size.x, cube.size.y, cube.size.z, cube.color.r) == (1, 2, 3, 1)
    assert by_topic[Topics.NEED][2] == {"ground_truth": True, "x": 2.5}
    assert all(m[1] == t for m in msgs)


def test_bad_compression_is_named(tmp_path):
    with pytest.raises(ValueError, match="compression 'gzip'"):
        McapLog(tmp_path / "x.mcap", McapConfig(compression="gzip"))


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """One logged station step (physics), its MCAP decoded."""
    run = tmp_path_factory.mktemp("run")
    logger, station = logged_step(run, LoggingConfig(), record=hand_record())
    final_q = station.fetch_positions()
    X_WB = station.plant.EvalBodyPoseInWorld(station.plant_context(),
                                             station.plant.GetBodyByName("base_link",
                                                                         station.fetch))
    end_time = station.time
    logger.close()
    msgs, meta = read_all(logger.mcap_path)
    return {"msgs": msgs, "meta": meta, "q": final_q, "X_WB": X_WB, "end_time": end_time,
            "path": logger.mcap_path}


def test_every_topic_is_logged_with_simulated_time(logged):
    msgs = logged["msgs"]
    counts = Counter(m[0] for m in msgs)
    for topic in (Topics.TF, Topics.SCENE, Topics.JOINT_STATES,
                  Topics.PERSON_JOINTS, Topics.PLAN_EE, Topics.PLAN_BASE, Topics.PLAN_FRAMES,
                  Topics.PLAN_KNOTS, Topics.STEP, Topics.NEED, Topics.OBSERVATION,
                  Topics.INTENT_STAGE, Topics.TASK_STAGE, Topics.QUESTION, Topics.ANSWER,
                  Topics.ASSISTANCE, Topics.OUTCOME, Topics.FEEDBACK):
        assert counts[topic] >= 1, topic
    # 10 Hz over the 2.5 s simulated in the step, plus one at the step's start.
    assert abs(counts[Topics.TF] - (logged["end_time"] / 0.1 + 1)) <= 1.5
    step_start = McapConfig().epoch_ns + (DAY * 24 + HOUR) * 3600 * NS_PER_S
    times = [m[1] for m in msgs]
    assert min(times) >= step_start
    assert max(times) <= step_start + int((logged["end_time"] + 1e-6) * NS_PER_S)
    tf_times = [m[1] for m in msgs if m[0] == Topics.TF]
    assert tf_times == sorted(tf_times) and len(set(tf_times)) == len(tf_times)


def test_tf_and_joint_states_match_the_plant(logged):
    msgs = logged["msgs"]
    last_tf = [m[2] for m in msgs if m[0] == Topics.TF][-1]
    frames = {tf.child_frame_id: tf for tf in last_tf.transforms}
    assert any(f.startswith("objects/") for f in frames)
    assert any(f.startswith("humanoid/") for f in frames)
    base = frames["fetch/base_link"]
    p = logged["X_WB"].translation()
    # The last tick is at most one period before the end of the step.
    assert np.allclose([base.translation.x, base.translation.y, base.translation.z], p, atol=0.03)
    last_js = [m[2] for m in msgs if m[0] == Topics.JOINT_STATES][-1]
    assert len(last_js.joints) == 15 and last_js.joints[0].name == "base_x"
    q = np.array([j.position for j in last_js.joints])
    assert np.allclose(q, logged["q"], atol=0.03)
    person = [m[2] for m in msgs if m[0] == Topics.PERSON_JOINTS][-1]
    assert [j.name for j in person.joints][:4] == ["x", "y", "z", "yaw"]


def test_scene_has_geometry_of_every_body(logged):
    scene = [m[2] for m in logged["msgs"] if m[0] == Topics.SCENE][0]
    by_frame = defaultdict(int)
    for e in scene.entities:
        by_frame[e.frame_id.split("/")[0]] += len(e.cubes) + len(e.cylinders) + len(e.spheres)
    assert by_frame["world"] > 10  # walls, floor, furniture
    assert by_frame["fetch"] > 5 and by_frame["objects"] > 0 and by_frame["humanoid"] > 5
    assert all(e.frame_locked for e in scene.entities)


def test_plan_trace_and_knots(logged):
    msgs = logged["msgs"]
    ee = [m[2] for m in msgs if m[0] == Topics.PLAN_EE][0].entities[0]
    pts = np.array([[p.x, p.y, p.z] for p in ee.lines[0].points])
    assert len(pts) >= 20 and np.ptp(pts, axis=0).max() > 0.2  # the gripper moved
    base = [m[2] for m in msgs if m[0] == Topics.PLAN_BASE][0].entities[0]
    bx = [p.x for p in base.lines[0].points]
    assert bx[-1] - bx[0] == pytest.approx(0.3, abs=1e-6)
    knots = [m[2] for m in msgs if m[0] == Topics.PLAN_KNOTS][0]
    assert knots["knots"]["times"] == pytest.approx([0.0, 0.75, 1.5])
    assert len(knots["knots"]["q"][0]) == 15 and knots["step"] == STEP
    assert knots["ee_end"] == pytest.approx(pts[-1].tolist())


def test_events_and_metadata(logged):
    msgs = logged["msgs"]
    need = [m[2] for m in msgs if m[0] == Topics.NEED]
    assert len(need) == 1 and need[0]["ground_truth"] is True
    assert need[0]["data"]["intent"]["id"] == "true_intent"
    assert (need[0]["day"], need[0]["hour"], need[0]["step"]) == (DAY, HOUR, STEP)
    for topic in (Topics.OBSERVATION, Topics.FEEDBACK, Topics.INTENT_STAGE):
        assert "ground_truth" not in [m[2] for m in msgs if m[0] == topic][0]
    stage = [m[2] for m in msgs if m[0] == Topics.INTENT_STAGE][0]["data"]
    assert stage["candidates"] and "score" in stage["candidates"][0]
    ends = [m[2] for m in msgs if m[0] == Topics.STEP and m[2]["event"] == "end"]
    assert ends[0]["budget_left"] == hand_record().budget_left
    meta = logged["meta"]
    assert meta["run"]["seed"] == "0"
    assert meta["versions"]["drake"].startswith("1.")
    assert set(meta["versions"]) >= {"drake", "ompl", "toppra", "torch", "pact-drake"}
    scenario = json.loads(meta["scenario"]["scenario"])
    assert scenario["station"]["scene"] == "apartment"


KILLED_WRITER = textwrap.dedent("""
    import sys, time
    from pact_drake.logs.mcap_log import McapLog, McapConfig, frame_transforms
    log = McapLog(sys.argv[1], McapConfig(chunk_size=1 << 20))
    for step in range(1000):
        for k in range(50):
            t = (step * 50 + k) * 1000
            log.write_proto("/tf", frame_transforms({"a": ((step, k, 0), (1, 0, 0, 0))}, t), t)
        log.flush()
        print(step, flush=True)
        # The next step's messages sit in an unfinished chunk when the kill comes.
        for k in range(20):
            log.write_json("/pact/event", {"pending": k}, (step * 50 + 49) * 1000 + k)
        time.sleep(0.05)
""")


def test_killed_writer_leaves_a_readable_file(tmp_path):
    path = tmp_path / "killed.mcap"
    script = tmp_path / "writer.py"
    script.write_text(KILLED_WRITER)
    proc = subprocess.Popen([sys.executable, str(script), str(path)], stdout=subprocess.PIPE,
                            text=True, cwd=Path(__file__).resolve().parents[1])
    flushed = -1
    try:
        for line in proc.stdout:
            flushed = int(line)
            if flushed >= 4:
                proc.send_signal(signal.SIGKILL)
                break
    finally:
        proc.kill()
        proc.wait(30)
    assert flushed >= 4, "the writer died before its fifth flush"
    # No summary, no footer: the seeking reader cannot use it, a stream reader can.
    n_tf, error = 0, None
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, Message) and record.channel_id == 1:
                    n_tf += 1
        except (McapError, EOFError, ValueError) as exc:
            error = exc
    # Every message up to the last completed flush is there (the kill may come a little
    # after the print, so a few more steps may have made it).
    assert n_tf >= (flushed + 1) * 50 and n_tf % 50 == 0
    assert isinstance(error, McapError)  # the file just stops: no data end, no footer
    # And make_reader in streaming mode decodes them.
    from pact_drake.logs.recording import iter_mcap_messages

    decoded = [m for m in iter_mcap_messages(path, ["/tf"])]
    assert len(decoded) == n_tf
    assert decoded[-1][2].transforms[0].translation.y == 49


def test_logging_does_not_change_the_simulation(tmp_path):
    """The streaming system only publishes: same commands, same plant state, bit for bit."""
    from pact_drake.logs.episode_logger import EpisodeLogger
    from pact_drake.sim.station import build_station
    from tests.fixtures.logged_steps import ready_trajectory, scenario

    def simulate(logger):
        station = build_station(scenario(), **(logger.station_kwargs() if logger else {}))
        if logger is not None:
            logger.on_station(station)
            logger.on_step_start(0, 0, 9)
        station.command_trajectory(ready_trajectory(station, duration=1.0))
        station.advance(1.3)
        ctx = station.plant_context()
        return np.concatenate([station.plant.GetPositions(ctx), station.plant.GetVelocities(ctx)])

    with EpisodeLogger(tmp_path, LoggingConfig()) as logger:
        logged = simulate(logger)
        assert logger.system.busy_s > 0
    assert np.array_equal(simulate(None), logged)


def test_every_moving_frame_on_tf_is_the_plants_pose(tmp_path):
    """/tf poses the objects from their free joints' q and the Fetch's links from the
    plant's body poses: both are the plant's poses, to rounding, after physics moved them."""
    from pact_drake.logs.episode_logger import EpisodeLogger
    from pact_drake.logs.mcap_system import body_frame_name
    from pact_drake.sim.station import build_station
    from tests.fixtures.logged_steps import ready_trajectory, scenario

    with EpisodeLogger(tmp_path, LoggingConfig()) as logger:
        station = build_station(scenario(), **logger.station_kwargs())
        logger.on_station(station)
        logger.on_step_start(0, 0, 9)
        station.wake_all()
        station.command_trajectory(ready_trajectory(station, duration=0.6))
        station.advance(0.73)  # between ticks: the write below is the last /tf
        system = logger.system
        system.write(system.GetMyContextFromRoot(station.context))
        plant, ctx = station.plant, station.plant_context()
        bodies = [plant.get_body(BodyIndex(i)) for i, _ in system._moving]
        expected = {body_frame_name(plant, b): plant.EvalBodyPoseInWorld(ctx, b)
                    for b in bodies}
        assert len(system._free_rows) >= 20 and len(system._linked_rows) >= 10  # both paths
    msgs, _ = read_all(logger.mcap_path)
    last_tf = [m[2] for m in msgs if m[0] == Topics.TF][-1]
    last = {tf.child_frame_id: tf for tf in last_tf.transforms}
    for name, X in expected.items():
        tf = last[name]
        p = [tf.translation.x, tf.translation.y, tf.translation.z]
        r = tf.rotation
        R = RotationMatrix(Quaternion(np.array([r.w, r.x, r.y, r.z]))).matrix()
        assert np.allclose(p, X.translation(), atol=1e-12, rtol=0), name
        assert np.allclose(R, X.rotation().matrix(), atol=1e-12, rtol=0), name
        assert r.w >= 0, name
    assert any(n.startswith("objects/") for n in expected)
    assert any(n.startswith("fetch/") for n in expected)


@pytest.mark.slow
def test_episode_events_are_logged_per_step(tmp_path):
    """run_episode(logger=LoggingConfig()) with fidelity none: every step's events, at its
    simulated hour; only the need carries ground_truth."""
    from pact_drake.run.episode import run_episode
    from pact_drake.scenario import load_scenario

    sc = load_scenario("default", ["episode.fidelity=none", "episode.steps_per_day=2",
                                   "episode.days=1", "episode.method=ASK-RL"])
    result = run_episode(sc, tmp_path / "run", progress=False, logger=LoggingConfig())
    msgs, meta = read_all(tmp_path / "run" / "episode.mcap")
    assert meta["run"]["seed"] == str(sc.random_seed)
    for record in result.records:
        hour_ns = McapConfig().epoch_ns + (record.day * 24 + record.hour) * 3600 * NS_PER_S
        mine = [m for m in msgs if isinstance(m[2], dict) and m[2].get("step") == record.step]
        topics = {m[0] for m in mine}
        assert topics >= {Topics.STEP, Topics.NEED, Topics.OBSERVATION, Topics.INTENT_STAGE,
                          Topics.TASK_STAGE, Topics.ASSISTANCE, Topics.OUTCOME,
                          Topics.FEEDBACK}
        assert all(m[1] == hour_ns for m in mine)  # no station: the clock stays at the hour
        need = next(m[2] for m in mine if m[0] == Topics.NEED)
        assert need["ground_truth"] is True
        assert need["data"]["intent"]["id"] == record.need.intent.id
        assert not any("ground_truth" in m[2] for m in mine if m[0] != Topics.NEED)
        asked = int(record.intent_stage.asked) + int(record.task_stage.asked)
        assert sum(m[0] == Topics.QUESTION for m in mine) == asked


# --------------------------------------------------------------------------
# JSON schemas of the event topics
# --------------------------------------------------------------------------


def _json_channels(path: Path) -> dict[str, dict]:
    """topic -> the JSON schema its channel carries (decoded)."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    out = {}
    for channel in summary.channels.values():
        if channel.message_encoding == "json":
            schema = summary.schemas[channel.schema_id]
            assert schema.encoding == "jsonschema", channel.topic
            out[channel.topic] = json.loads(schema.data)
    return out


def test_event_topics_carry_json_schemas_listing_their_fields(logged):
    """Every /pact/* topic has its own JSON schema naming its fields (down into the
    record dataclasses), and every logged message validates against it."""
    jsonschema = pytest.importorskip("jsonschema")
    schemas = _json_channels(logged["path"])
    pact = {t for t in schemas if t.startswith("/pact/")}
    assert pact >= {Topics.STEP, Topics.NEED, Topics.OBSERVATION, Topics.INTENT_STAGE,
                    Topics.TASK_STAGE, Topics.QUESTION, Topics.ANSWER, Topics.ASSISTANCE,
                    Topics.OUTCOME, Topics.FEEDBACK}
    assert len({schemas[t]["title"] for t in pact}) == len(pact)  # one schema per topic
    for topic in pact:
        props = schemas[topic]["properties"]
        assert {"step", "day", "hour"} <= set(props), topic
        jsonschema.Draft202012Validator.check_schema(schemas[topic])
    step = schemas[Topics.STEP]["properties"]
    assert {"event", "budget_left", "assistance_score", "utility", "ask", "intent_asked",
            "task_asked"} <= set(step)
    assert step["utility"]["type"] == ["number", "null"]
    feedback = schemas[Topics.FEEDBACK]["properties"]["data"]["properties"]
    assert feedback["assistance_score"]["type"] == ["number", "null"]
    assert feedback["intent_correct"] == {"type": "boolean"}
    stage = schemas[Topics.INTENT_STAGE]["properties"]["data"]["properties"]
    assert {"candidates", "asked", "ask_probability", "question", "answer"} <= set(stage)
    scored = stage["candidates"]["items"]["properties"]
    assert scored["score"]["type"] == ["number", "null"] and scored["kept"]["type"] == "boolean"
    need = schemas[Topics.NEED]["properties"]
    assert need["ground_truth"]["const"] is True
    assert "intent" in need["data"]["properties"] and "tasks" in need["data"]["properties"]
    knots = schemas[Topics.PLAN_KNOTS]["properties"]
    assert {"plan", "knots", "duration_s", "joint_names"} <= set(knots)
    checked = 0
    for topic, _, msg in logged["msgs"]:
        if topic in schemas:
            jsonschema.validate(msg, schemas[topic])  # raises on a field of the wrong type
            checked += 1
    assert checked >= len(pact)
    with pytest.raises(jsonschema.ValidationError):  # the schema does constrain
        jsonschema.validate({"step": "x", "day": 0, "hour": 0, "event": "start"},
                            schemas[Topics.STEP])


def test_running_utility_and_ask_flags_on_step_end(tmp_path):
    """/pact/step end events carry A_t, the ASK flags and U = sum A / (T + K) so far."""
    from pact_drake.logs.episode_logger import EpisodeLogger

    with EpisodeLogger(tmp_path, LoggingConfig()) as logger:
        records = []
        for step in range(3):
            rec = hand_record(step=step, day=0)
            logger.on_step_start(step, 0, 9 + step)
            logger.on_step_end(rec)
            records.append(rec)
    msgs, _ = read_all(logger.mcap_path)
    ends = [m[2] for m in msgs if m[0] == Topics.STEP and m[2]["event"] == "end"]
    A = np.cumsum([r.feedback.assistance_score for r in records])
    K = np.cumsum([r.questions_asked for r in records])
    assert [e["utility"] for e in ends] == pytest.approx(A / (np.arange(1, 4) + K))
    assert [e["ask"] for e in ends] == [1, 1, 1] and ends[0]["intent_asked"] == 1
    assert [e["logged_steps"] for e in ends] == [1, 2, 3]


def test_non_finite_numbers_are_written_as_null(tmp_path):
    """JSON has no NaN: a NaN (fidelity none's physical success) is written as null."""
    path = tmp_path / "x.mcap"
    with McapLog(path) as log:
        log.write_json(Topics.STEP, {"physical_success": float("nan"),
                                     "v": np.array([1.0, np.inf]), "s": np.float32("nan")}, 0)
    with open(path, "rb") as f:
        raw = [m.data for _, _, m in make_reader(f).iter_messages()]
    assert json.loads(raw[0], parse_constant=lambda c: pytest.fail(f"{c} in JSON")) == {
        "physical_success": None, "s": None, "v": [1.0, None]}


def test_flush_ends_the_chunk_with_the_public_writer_api(tmp_path, monkeypatch):
    """McapLog.flush() calls mcap's public Writer.flush(), and what was flushed is
    readable before close."""
    from mcap.writer import Writer

    calls = []
    original = Writer.flush
    monkeypatch.setattr(Writer, "flush", lambda self: (calls.append(1), original(self))[1])
    path = tmp_path / "x.mcap"
    log = McapLog(path, McapConfig(chunk_size=1 << 20))
    log.write_json(Topics.STEP, {"event": "start"}, 5)
    log.flush()
    assert calls == [1]
    from pact_drake.logs.recording import iter_mcap_messages

    assert [m[2] for m in iter_mcap_messages(path)] == [{"event": "start"}]  # before close
    log.close()


# --------------------------------------------------------------------------
# Kinematic fidelity: the same motion topics as physics
# --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def kinematic(tmp_path_factory):
    """One logged kinematic step: a trajectory stepped through by the executor's
    kinematic playback (sim.kinematic_playback), an object carried with the gripper."""
    from pact_drake.logs.episode_logger import EpisodeLogger
    from pact_drake.sim.kinematic_playback import play_kinematically
    from pact_drake.sim.station import build_station
    from tests.fixtures.logged_steps import ready_trajectory, scenario

    run = tmp_path_factory.mktemp("kin")
    sc = scenario()
    logger = EpisodeLogger(run, LoggingConfig(), scenario=sc)
    station = build_station(sc, **logger.station_kwargs())
    logger.on_station(station)
    logger.on_step_start(STEP, DAY, HOUR)
    t_start = station.time
    obj = station.object_ids()[0]
    X_GO = station.X_WG().inverse().multiply(station.object_pose(obj))
    traj = ready_trajectory(station, duration=2.0)
    q_end = play_kinematically(station, traj, carry=(obj, X_GO))
    out = {"t_start": t_start, "t_end": station.time, "q_end": q_end, "object": obj,
           "X_WO_end": station.object_pose(obj), "duration": 2.0}
    logger.on_step_end(hand_record())
    logger.close()
    out["msgs"], _ = read_all(logger.mcap_path)
    return out


def test_kinematic_step_logs_plans_and_motion_at_the_physics_rate(kinematic):
    msgs = kinematic["msgs"]
    counts = Counter(m[0] for m in msgs)
    for topic in (Topics.PLAN_EE, Topics.PLAN_BASE, Topics.PLAN_FRAMES, Topics.PLAN_KNOTS):
        assert counts[topic] == 1, topic
    assert kinematic["t_end"] - kinematic["t_start"] == pytest.approx(kinematic["duration"])
    # 10 Hz over the 2 s plan plus the step start's: as many as physics would write.
    assert abs(counts[Topics.TF] - (kinematic["duration"] / 0.1 + 1)) <= 1.5
    assert counts[Topics.JOINT_STATES] == counts[Topics.TF]
    tf_times = [m[1] for m in msgs if m[0] == Topics.TF]
    assert tf_times == sorted(tf_times) and len(set(tf_times)) == len(tf_times)
    span = (tf_times[-1] - tf_times[0]) / NS_PER_S
    assert kinematic["duration"] - 0.1 - 1e-6 <= span <= kinematic["duration"] + 1e-6
    assert np.diff(tf_times).max() / NS_PER_S <= 0.1 + 0.04 + 1e-6  # no gap over a period
    # The joint states follow the plan: the base moves 0.3 m, the last one is its end.
    js = [np.array([j.position for j in m[2].joints]) for m in msgs
          if m[0] == Topics.JOINT_STATES]
    assert js[0][0] == pytest.approx(kinematic["q_end"][0] - 0.3, abs=1e-9)
    assert np.allclose(js[-1], kinematic["q_end"], atol=0.03)
    assert len({round(float(q[0]), 6) for q in js}) >= 15  # many distinct base positions


def test_kinematic_carried_object_rides_with_the_gripper(kinematic):
    frame = f"objects/{kinematic['object']}"
    positions = [np.array([(tf.translation.x, tf.translation.y, tf.translation.z)
                           for tf in m[2].transforms if tf.child_frame_id == frame][0])
                 for m in kinematic["msgs"] if m[0] == Topics.TF
                 and any(tf.child_frame_id == frame for tf in m[2].transforms)]
    assert len(positions) >= 15
    assert np.linalg.norm(positions[-1] - positions[0]) > 0.2  # carried, not left behind
    assert np.allclose(positions[-1], kinematic["X_WO_end"].translation(), atol=0.05)


def _layout_panels(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _layout_panels(node["first"]) + _layout_panels(node["second"])


def test_foxglove_layout_names_logged_topics_and_fields(logged):
    """docs/foxglove_layout.json: a 3D panel on the logged scene and plans, plots of U and
    ASK over steps and an events table, every path a topic and field the log has."""
    import re

    layout = json.loads((Path(__file__).resolve().parents[1] / "docs" /
                         "foxglove_layout.json").read_text())
    panels = _layout_panels(layout["layout"])
    assert set(panels) == set(layout["configById"])
    kinds = Counter(p.split("!")[0] for p in panels)
    assert kinds["3D"] == 1 and kinds["Plot"] >= 2 and kinds["Table"] == 1
    logged_topics = {m[0] for m in logged["msgs"]}
    schemas = _json_channels(logged["path"])
    three_d = layout["configById"]["3D!pact"]["topics"]
    assert {Topics.SCENE, Topics.PLAN_EE, Topics.PLAN_BASE} <= set(three_d) <= logged_topics | {
        Topics.CAMERA_IMAGE}
    paths = []
    for pid in panels:
        cfg = layout["configById"][pid]
        paths += [p["value"] for p in cfg.get("paths", [])]
        paths += [cfg[k]["value"] for k in ("xAxisPath",) if k in cfg]
        paths += [cfg["topicPath"]] if "topicPath" in cfg else []
    plotted = set()
    for path in paths:
        m = re.fullmatch(r'(/[a-z_/]+?)(?:\{(\w+)=="(\w+)"\})?(?:\.(\w+))?', path)
        assert m, path
        topic, filt, value, field = m.groups()
        assert topic in schemas, path
        props = schemas[topic]["properties"]
        if filt is not None:
            assert value in props[filt]["enum"], path
        if field is not None:
            assert field in props, path
            plotted.add(field)
    assert {"utility", "ask_rate", "intent_asked", "task_asked", "step"} <= plotted


@pytest.mark.slow
def test_benchmark_log_mcap_gives_every_run_directory_an_mcap(tmp_path, capsys):
    """`benchmark --log mcap`: each episode's run directory has episode.mcap with its
    steps, which `view` lists; without the flag a sweep writes none."""
    from pact_drake.cli.main import main
    from pact_drake.run.run_dir import find_run_dirs

    base = ["benchmark", "--methods", "No-Ask,ASK-RL", "--settings", "same_person_same_scene",
            "--types", "1", "--days", "1", "--steps-per-day", "2", "--fidelity", "none",
            "--no-report", "--no-progress"]
    assert main([*base, "--out", str(tmp_path / "plain")]) == 0
    assert not list((tmp_path / "plain").rglob("*.mcap"))
    assert main([*base, "--out", str(tmp_path / "logged"), "--log", "mcap"]) == 0
    runs = find_run_dirs([tmp_path / "logged"])
    assert len(runs) == 2
    for rd in runs:
        msgs, _ = read_all(rd.path / "episode.mcap")
        ends = [m[2] for m in msgs if m[0] == Topics.STEP and m[2]["event"] == "end"]
        assert [e["step"] for e in ends] == [0, 1]
        assert len(rd.read_record_dicts()) == 2
    capsys.readouterr()
    assert main(["view", str(runs[0].path)]) == 0
    assert "episode.mcap" in capsys.readouterr().out


@pytest.mark.slow
def test_kinematic_episode_logs_every_plan_it_executes(tmp_path):
    """A real kinematic episode step (OMPL, TOPP-RA, the executor's kinematic playback):
    its MCAP has each executed trajectory on /plan/* and /tf at 10 Hz over their whole
    simulated duration; its Meshcat recording holds the motion."""
    from pact_drake.run.episode import run_episode
    from pact_drake.scenario import load_scenario

    sc = load_scenario("default", ["episode.fidelity=kinematic", "episode.steps_per_day=1",
                                   "episode.days=1", "planning.arm_time_limit_s=30",
                                   "planning.base_time_limit_s=30"])
    result = run_episode(sc, tmp_path / "run", progress=False,
                         logger=LoggingConfig(record="step"))
    (record,) = result.records
    executed = [g for g in record.outcome.goals if g.trajectory_duration_s > 0]
    assert executed, "the step executed no goal; pick another seed for this test"
    msgs, _ = read_all(tmp_path / "run" / "episode.mcap")
    knots = [m[2] for m in msgs if m[0] == Topics.PLAN_KNOTS]
    planned = sum(k["duration_s"] for k in knots)
    assert planned >= sum(g.trajectory_duration_s for g in executed) - 1e-6
    for topic in (Topics.PLAN_EE, Topics.PLAN_FRAMES):
        assert sum(m[0] == topic for m in msgs) == len(knots)
    tf = [m[1] for m in msgs if m[0] == Topics.TF and any(
        t.child_frame_id == "fetch/base_link" for t in m[2].transforms)]
    span = (max(tf) - min(tf)) / NS_PER_S
    assert planned - 0.2 <= span <= planned + 0.2  # the motion spans the plans' time
    assert abs(len(tf) - planned / 0.1) <= len(knots) + 2  # 10 Hz, one period per plan
    html = tmp_path / "run" / "meshcat" / "step_0000.html"
    assert html.stat().st_size > 3_000_000  # the scene (2.6 MB) plus the animation
