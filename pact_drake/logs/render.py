"""Headless Chromium screenshots of HTML files (Meshcat exports), and pixel statistics.

``render_html(html, png)`` runs ``chromium --headless --screenshot`` with a fresh
profile directory and a short virtual-time budget (a step recording's picture at 300 ms
matches the one at 3000 ms within 0.11 grey levels on average). Headless
Chromium 156 sometimes deadlocks before it writes the screenshot (its processes sit idle
for good); the run is watched, and a browser whose processes together used under 5% of a
core for ``stall_s`` is killed, with every process of its session, and started again with a
fresh profile.
:func:`image_stats` says whether a PNG shows something (standard deviation and number of
distinct colours of its pixels).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


class RenderError(RuntimeError):
    """Chromium is missing, failed, or wrote no screenshot."""


@dataclass
class RenderConfig:
    """How an HTML file is rendered.

    Attributes:
        width, height: window size in pixels.
        virtual_time_budget_ms: virtual time Chromium lets the page run before the shot.
            Chromium 156 with SwiftShader draws the frames on the CPU, and its wall time
            varies widely from run to run (a step recording on idle cores: 5-18 s at
            300 ms, 5-67 s at 500 ms, 28-56 s at 1000 ms, 4-72 s at 3000 ms, with the same
            picture within 0.11 grey levels on average).
        timeout_s: wall-clock limit for one Chromium run.
        stall_s: a run whose processes together use under 5% of a core for this long is
            taken as deadlocked, killed and retried.
        attempts: runs tried before a stall is an error.
        use_gl: WebGL backend flag (``swiftshader`` software rendering by default, so
            Meshcat's WebGL canvas draws without a GPU); empty to leave Chromium's default.
    """

    width: int = 1024
    height: int = 768
    virtual_time_budget_ms: int = 500
    timeout_s: float = 300.0
    stall_s: float = 30.0
    attempts: int = 3
    use_gl: str = "swiftshader"

    def __post_init__(self) -> None:
        if self.attempts < 1:
            raise ValueError(f"RenderConfig.attempts={self.attempts}: at least 1 run is needed")


def chromium_path() -> str | None:
    """The Chromium executable on PATH, or None."""
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def chromium_command(executable: str, html: Path, png: Path, profile: Path,
                     config: RenderConfig) -> list[str]:
    cmd = [
        executable, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--hide-scrollbars", f"--user-data-dir={profile}", f"--screenshot={png}",
        f"--window-size={config.width},{config.height}",
        f"--virtual-time-budget={config.virtual_time_budget_ms}",
    ]
    if config.use_gl:
        cmd += ["--enable-unsafe-swiftshader", f"--use-gl={config.use_gl}"] \
            if config.use_gl == "swiftshader" else [f"--use-gl={config.use_gl}"]
    return cmd + [html.resolve().as_uri()]


def render_html(html: str | Path, png: str | Path, config: RenderConfig | None = None) -> Path:
    """Screenshot ``html`` into ``png`` with headless Chromium; returns the PNG path."""
    config = config or RenderConfig()
    html, png = Path(html), Path(png)
    if not html.is_file():
        raise RenderError(f"{html}: no such HTML file")
    executable = chromium_path()
    if executable is None:
        raise RenderError("chromium is not installed (apt-get install chromium)")
    png.parent.mkdir(parents=True, exist_ok=True)
    for attempt in range(1, config.attempts + 1):
        if png.exists():
            png.unlink()
        with tempfile.TemporaryDirectory(prefix="pact_chromium_",
                                         ignore_cleanup_errors=True) as profile:
            cmd = chromium_command(executable, html, png.resolve(), Path(profile), config)
            run = run_watched(cmd, Path(profile) / "chromium.log", config.timeout_s,
                              config.stall_s)
        if run.outcome == "timeout":
            raise RenderError(f"chromium took over {config.timeout_s:.0f} s on {html}")
        if run.outcome == "stalled":
            if attempt == config.attempts:
                raise RenderError(f"chromium stalled (no CPU for {config.stall_s:.0f} s) on "
                                  f"{html} in all {config.attempts} attempts")
            continue
        if not png.is_file():
            raise RenderError(f"chromium wrote no screenshot of {html} (exit {run.returncode}): "
                              + " | ".join(run.log_tail))
        return png
    raise AssertionError("unreachable: every attempt returns or raises")


@dataclass(frozen=True)
class WatchedRun:
    """How a watched process ended: ``exited``, ``stalled`` or ``timeout`` (both killed)."""

    outcome: str
    returncode: int | None
    wall_s: float
    log_tail: list[str]


_CLOCK_TICKS = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


def _session_stats(session_id: int) -> dict[int, list[str]] | None:
    """The proc(5) stat fields (from field 3 on) of each live process of a session, by pid;
    None where there is no /proc."""
    proc = Path("/proc")
    if not proc.is_dir():
        return None
    found = {}
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue  # exited meanwhile
        fields = stat[stat.rfind(")") + 2:].split()
        if int(fields[3]) == session_id:  # field 6: session
            found[int(entry.name)] = fields
    return found


def session_cpu_s(session_id: int) -> float | None:
    """CPU seconds used so far by the live processes of a session (Linux /proc), else None."""
    stats = _session_stats(session_id)
    if stats is None:
        return None
    return sum(int(f[11]) + int(f[12]) for f in stats.values()) / _CLOCK_TICKS  # utime+stime


def run_watched(cmd: list[str], log: Path, timeout_s: float, stall_s: float,
                poll_s: float = 1.0, idle_share: float = 0.05) -> WatchedRun:
    """Run ``cmd`` in a session of its own; kill the whole session when it times out or when
    its processes together use under ``idle_share`` of a core for ``stall_s`` seconds."""
    start = time.monotonic()
    with open(log, "wb") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
        outcome = "exited"
        window: list[tuple[float, float]] = []  # (time, session CPU) samples
        while True:
            try:
                proc.wait(timeout=poll_s)
                break
            except subprocess.TimeoutExpired:
                pass
            now = time.monotonic()
            if now - start > timeout_s:
                outcome = "timeout"
                break
            cpu = session_cpu_s(proc.pid)
            if cpu is None:
                continue
            window.append((now, cpu))
            while len(window) > 1 and now - window[1][0] >= stall_s:
                window.pop(0)
            t0, cpu0 = window[0]
            if now - t0 >= stall_s and cpu - cpu0 < idle_share * (now - t0):
                outcome = "stalled"
                break
        _kill_session(proc)
    tail = log.read_text(errors="replace").strip().splitlines()[-5:] if log.exists() else []
    return WatchedRun(outcome, proc.returncode if outcome == "exited" else None,
                      time.monotonic() - start, tail)


def _kill_session(proc: subprocess.Popen) -> None:
    """SIGKILL every process of ``proc``'s session (Chromium's helpers outlive their parent,
    some in process groups of their own)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    for pid in _session_stats(proc.pid) or {}:
        try:
            os.kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    proc.wait()


@dataclass(frozen=True)
class ImageStats:
    """Pixel statistics of an image."""

    width: int
    height: int
    std: float  # standard deviation of all RGB channel values (0-255)
    colors: int  # distinct RGB colours

    def not_blank(self, min_std: float = 5.0, min_colors: int = 64) -> bool:
        return self.std >= min_std and self.colors >= min_colors


def image_stats(png: str | Path) -> ImageStats:
    """Standard deviation and distinct colours of a PNG's RGB pixels."""
    import numpy as np
    from PIL import Image

    with Image.open(png) as img:
        rgb = np.asarray(img.convert("RGB"))
    flat = rgb.reshape(-1, 3)
    packed = (flat[:, 0].astype(np.uint32) << 16) | (flat[:, 1].astype(np.uint32) << 8) \
        | flat[:, 2].astype(np.uint32)
    return ImageStats(width=rgb.shape[1], height=rgb.shape[0], std=float(rgb.std()),
                      colors=int(np.unique(packed).size))


__all__ = [
    "ImageStats",
    "RenderConfig",
    "RenderError",
    "chromium_path",
    "image_stats",
    "render_html",
]
