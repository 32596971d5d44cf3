"""Meshcat recordings exported to HTML, rendered by headless Chromium, and ``view``.

The render tests skip (with a message) only where Chromium is not installed.
"""

from __future__ import annotations

import argparse
import shutil

import numpy as np
import pytest
from PIL import Image

from pact_drake.logs.episode_logger import LoggingConfig
from pact_drake.logs.render import RenderConfig, RenderError, image_stats, render_html
from tests.fixtures.logged_steps import STEP, hand_record, logged_step, scenario

needs_chromium = pytest.mark.skipif(shutil.which("chromium") is None,
                                    reason="chromium is not installed (apt-get install chromium)")
# SwiftShader draws every virtual frame on the CPU: ~15 s a shot on idle cores, minutes on a
# loaded machine. The tests are about what is drawn, so they allow far more than the default.
SHOT = RenderConfig(timeout_s=500.0)


def test_image_stats_tell_blank_from_busy(tmp_path):
    flat = tmp_path / "flat.png"
    Image.fromarray(np.full((64, 64, 3), 200, np.uint8)).save(flat)
    busy = tmp_path / "busy.png"
    rng = np.random.default_rng(0)
    Image.fromarray(rng.integers(0, 255, (64, 64, 3), dtype=np.uint8)).save(busy)
    assert not image_stats(flat).not_blank()
    assert image_stats(flat).colors == 1 and image_stats(flat).std == 0
    assert image_stats(busy).not_blank()


def test_render_of_a_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(RenderError, match="no such HTML file"):
        render_html(tmp_path / "nothing.html", tmp_path / "x.png")


def _mean_abs_diff(a, b) -> float:
    with Image.open(a) as ia, Image.open(b) as ib:
        return float(np.abs(np.asarray(ia.convert("RGB"), float)
                            - np.asarray(ib.convert("RGB"), float)).mean())


@pytest.fixture(scope="module")
def recorded_run(tmp_path_factory):
    """A run directory with one logged physics step: MCAP, a step recording, a record."""
    from pact_drake.run.episode import scenario_yaml
    from pact_drake.run.run_dir import RunDir

    rd = RunDir(tmp_path_factory.mktemp("run") / "run")
    sc = scenario()
    rd.create({"method": "ASK-RL", "seed": 0, "fidelity": "physics"}, scenario_yaml(sc))
    record = hand_record()
    logger, _ = logged_step(rd.path, LoggingConfig(record="step"), record=record)
    rd.append_record(record)
    logger.close()
    return rd, logger


@pytest.mark.slow
@needs_chromium
def test_step_recording_renders_the_scene(recorded_run, tmp_path):
    from pydrake.geometry import Meshcat

    _, logger = recorded_run
    (html,) = logger.recordings
    assert html.name == f"step_{STEP:04d}.html" and html.stat().st_size > 100_000
    shot = render_html(html, tmp_path / "step.png", SHOT)
    stats = image_stats(shot)
    assert (stats.width, stats.height) == (1024, 768)
    assert stats.not_blank(min_std=10, min_colors=200), stats
    # An empty Meshcat page (background and grid only) seen from the same camera looks
    # clearly different.
    from pact_drake.catalog import load_scene
    from pact_drake.logs.recording import frame_camera

    meshcat = Meshcat()
    frame_camera(meshcat, load_scene(scenario().station.scene))
    empty = tmp_path / "empty.html"
    empty.write_text(meshcat.StaticHtml())
    empty_shot = render_html(empty, tmp_path / "empty.png", SHOT)
    assert _mean_abs_diff(shot, empty_shot) > 8.0


@pytest.mark.slow
@needs_chromium
def test_view_lists_the_run_and_replays_the_mcap(recorded_run, tmp_path, capsys):
    from pact_drake.cli.commands import add_view_arguments, view_command
    from pact_drake.logs.recording import replay_frames

    rd, logger = recorded_run
    parser = argparse.ArgumentParser()
    add_view_arguments(parser)
    assert view_command(parser.parse_args([str(rd.path)])) == 0
    out = capsys.readouterr().out
    assert f"step {STEP:>3}" in out and "step_0017.html" in out and "episode.mcap" in out
    frames, start = replay_frames(logger.mcap_path, step=STEP)
    assert start["step"] == STEP and len(frames) >= 20
    assert sum(f.fetch_q is not None for f in frames) >= 20
    html = tmp_path / "replay.html"
    assert view_command(parser.parse_args([str(rd.path), "--step", str(STEP),
                                           "--html", str(html)])) == 0
    assert "replayed" in capsys.readouterr().out
    stats = image_stats(render_html(html, tmp_path / "replay.png", SHOT))
    assert stats.not_blank(min_std=10, min_colors=200), stats


def test_view_of_a_non_run_directory_is_an_error(tmp_path, capsys):
    from pact_drake.cli.commands import add_view_arguments, view_command

    parser = argparse.ArgumentParser()
    add_view_arguments(parser)
    assert view_command(parser.parse_args([str(tmp_path)])) == 2
    assert "not a run directory" in capsys.readouterr().err


def test_day_recordings_hold_all_steps_of_a_day(tmp_path):
    from pact_drake.logs.episode_logger import EpisodeLogger
    from pact_drake.sim.station import build_station
    from tests.fixtures.logged_steps import ready_trajectory

    sc = scenario()
    logger = EpisodeLogger(tmp_path, LoggingConfig(mcap=False, record="day"))
    station = build_station(sc, **logger.station_kwargs())
    logger.on_station(station)
    for index, (day, hour) in enumerate([(0, 9), (0, 10), (1, 9)]):
        logger.on_step_start(index, day, hour)
        station.command_trajectory(ready_trajectory(station, duration=0.4))
        station.advance(0.5)
        logger.on_step_end(hand_record(step=index, day=day))
        assert len(logger.recordings) == day  # a day's file is written when it is over
    logger.close()
    assert [p.name for p in logger.recordings] == ["day_00.html", "day_01.html"]
    assert all(p.stat().st_size > 100_000 for p in logger.recordings)
    assert logger.mcap_path is None and not list(tmp_path.glob("*.mcap"))


def _animation_tracks(html) -> dict[str, list]:
    """path -> the recorded '.position' keys ({time: frame, value: xyz}) of a recording's
    set_animation command (msgpack, base64-embedded by Meshcat's StaticHtml)."""
    import base64
    import re

    msgpack = pytest.importorskip("msgpack")
    text = html.read_text()
    for blob in re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"',
                           text):
        unpacker = msgpack.Unpacker(raw=False, strict_map_key=False)
        unpacker.feed(base64.b64decode(blob))
        cmd = next(unpacker)
        if isinstance(cmd, dict) and cmd.get("type") == "set_animation":
            return {a["path"]: next(t["keys"] for t in a["clip"]["tracks"]
                                    if t["name"] == ".position")
                    for a in cmd["animations"]}
    return {}


@pytest.fixture(scope="module")
def kinematic_recordings(tmp_path_factory):
    """Three recorded kinematic steps: no motion, a 1.2 s plan, a 2.4 s plan."""
    from pact_drake.logs.episode_logger import EpisodeLogger
    from pact_drake.sim.kinematic_playback import play_kinematically
    from pact_drake.sim.station import build_station
    from tests.fixtures.logged_steps import ready_trajectory

    run = tmp_path_factory.mktemp("kin")
    sc = scenario()
    logger = EpisodeLogger(run, LoggingConfig(mcap=False, record="step"))
    station = build_station(sc, **logger.station_kwargs())
    logger.on_station(station)
    q0 = station.fetch_positions()
    for index, duration in enumerate((None, 1.2, 2.4)):
        logger.on_step_start(index, 0, 9 + index)
        station.set_fetch_positions(q0)
        if duration is not None:
            play_kinematically(station, ready_trajectory(station, duration=duration))
        logger.on_step_end(hand_record(step=index, day=0))
    logger.close()
    return logger.recordings


def test_kinematic_recordings_hold_the_motion_of_their_step(kinematic_recordings):
    still, short, long_ = kinematic_recordings
    texts = [p.read_bytes() for p in kinematic_recordings]
    assert len(set(texts)) == 3
    # Each animation frame (12.5 fps) adds the moving bodies' transforms.
    assert still.stat().st_size < short.stat().st_size < long_.stat().st_size


def test_kinematic_recording_animates_the_fetch_along_the_plan(kinematic_recordings):
    _, short, long_ = kinematic_recordings
    for html, duration in ((short, 1.2), (long_, 2.4)):
        tracks = _animation_tracks(html)
        base = next(keys for path, keys in tracks.items() if path.endswith("fetch/base_link"))
        frames = [k["time"] for k in base]
        assert frames[-1] - frames[0] == pytest.approx(duration * 12.5, abs=1.01)
        x = [k["value"][0] for k in base]
        # The plan's 0.3 m base move (frame 0 holds the 0.04 s sample: two samples per
        # 0.08 s frame, the later one kept, as under physics).
        assert 0.3 * (1 - 0.04 / duration) - 1e-6 <= x[-1] - x[0] <= 0.3 + 1e-6
        assert len(set(np.round(x, 6))) >= duration * 10
