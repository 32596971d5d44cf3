"""Run many protocol episodes in parallel: local worker processes or a Ray cluster.

Every episode is fully determined by its :class:`~pact_drake.run.protocol.EpisodeSpec`
(its scenario, seed and overrides), so a sweep gives the same records whether
it runs serially, in ``spawn`` worker processes, or on Ray: every episode
runs in a fresh process (a spawn worker or Ray worker used for one task
only, also when ``workers == 1``) with one torch/BLAS thread, and the
sentence embeddings do not depend on batching (:mod:`pact_drake.embedding`).
(Two episodes run one after the other in one process were seen to differ
from fresh-process runs in the last float32 bits of the intent scores.) Each episode
writes its own run directory ``<out>/<spec.run_name>``; an episode that
fails is reported (its error and log) and the sweep goes on. A worker process that
dies (a crash such as SIGSEGV, or killed) is noticed through its process sentinel:
its episode is retried once in a fresh process (resuming its run directory), and
reported failed, with the exit signal, if the retry dies too; the sweep always ends.

Ray is optional (the ``cluster`` extra): ``ray_address`` imports it lazily and
raises a clear error if it is missing. On Ray every episode is a task of one CPU
in a worker process used once; the driver's ``PACT_*``, ``OPENAI_*`` and Hugging
Face settings travel with the tasks; run directories are absolute paths (the
nodes need ``out_dir`` on a shared file system). A task whose worker or node dies
is retried by Ray (:data:`RAY_RETRIES` times) and resumes its run directory; one
that still fails is reported like a crashed local worker, and the sweep ends.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import multiprocessing as mp
import os
import signal
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any

from pact_drake.run.protocol import EpisodeSpec, protocol_steps


@dataclass
class EpisodeOutcome:
    """One finished (or failed) episode of a sweep."""

    spec: EpisodeSpec
    run_dir: str
    wall_time_s: float
    steps: int = 0
    summary: dict[str, Any] | None = None
    error: str | None = None
    node: str | None = None  # the Ray node that ran it (None: a local worker)


def _limit_threads() -> None:
    """One BLAS / torch thread per worker and no label worker (workers already run in
    parallel); quiet where the parent is (``--no-progress``)."""
    from pact_drake.run.perception.config import LABEL_WORKER_ENV
    from pact_drake.run.quiet import apply_inherited

    apply_inherited()
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    os.environ.setdefault(LABEL_WORKER_ENV, "0")
    os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass


LOG_MODES = ("none", "mcap")


def _logging(log: str):
    """The LoggingConfig of a sweep's ``--log`` mode (None: no logger)."""
    if log not in LOG_MODES:
        raise ValueError(f"sweep log mode '{log}' is not one of {LOG_MODES}")
    if log == "none":
        return None
    from pact_drake.logs.episode_logger import LoggingConfig

    return LoggingConfig(mcap=True)


def run_spec(spec_dict: dict[str, Any], out_dir: str, resume: bool = True,
             log: str = "none") -> dict[str, Any]:
    """Run one episode (a top-level function: picklable for spawn and Ray); ``log``
    ``mcap`` writes ``episode.mcap`` into its run directory."""
    from pact_drake.run.episode import run_episode

    spec = EpisodeSpec.from_dict(spec_dict)
    run_dir = str(Path(out_dir) / spec.run_name)
    t0 = time.perf_counter()
    try:
        result = run_episode(spec.load(), run_dir, progress=False, resume=resume,
                             logger=_logging(log))
        return {"spec": spec_dict, "run_dir": run_dir, "wall_time_s": result.wall_time_s,
                "steps": len(result.records), "summary": result.summary, "error": None}
    except Exception as exc:
        return {"spec": spec_dict, "run_dir": run_dir, "wall_time_s": time.perf_counter() - t0,
                "steps": 0, "summary": None,
                "error": f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"}


def _ray_run_spec(spec_dict: dict[str, Any], out_dir: str, resume: bool = True,
                  log: str = "none"):
    """``run_spec`` in a Ray worker, with the same thread limits as local workers; the
    result names the node."""
    import ray

    _limit_threads()
    return {**run_spec(spec_dict, out_dir, resume, log),
            "node": ray.get_runtime_context().get_node_id()}


def _child(conn, runner: Callable, spec_dict: dict[str, Any], out_dir: str,
           resume: bool) -> None:
    """One spawn worker: one episode, its result sent back through ``conn``."""
    _limit_threads()
    try:
        result = runner(spec_dict, out_dir, resume)
    except BaseException as exc:  # runner catches episode errors; this is the rest
        result = {"spec": spec_dict, "run_dir": str(Path(out_dir) / "?"), "wall_time_s": 0.0,
                  "steps": 0, "summary": None,
                  "error": f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"}
    conn.send(result)
    conn.close()
    _end_worker()


def _end_worker() -> None:
    """End a worker without the interpreter's teardown (about 0.4 s once torch is
    loaded): the episode has closed its files and the result is sent."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    logging.shutdown()
    os._exit(0)


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exited with code {exitcode} without a result"


def _run_local(dicts: list[dict[str, Any]], out: str, resume: bool, workers: int,
               runner: Callable, done: Callable[[int, dict[str, Any]], None],
               order: list[int], retries: int = 1) -> None:
    """Every spec in its own spawn process, ``workers`` at a time, started in ``order``;
    crashes retried."""
    ctx = mp.get_context("spawn")
    queue = list(order)
    attempts = dict.fromkeys(queue, 0)
    running: dict[Any, tuple[int, Any, Any]] = {}  # sentinel -> (index, process, conn)
    results: dict[Any, dict[str, Any]] = {}  # sentinel -> result received
    while queue or running:
        while queue and len(running) < max(1, workers):
            i = queue.pop(0)
            attempts[i] += 1
            parent, child = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_child, args=(child, runner, dicts[i], out, resume),
                               daemon=True)
            proc.start()
            child.close()
            running[proc.sentinel] = (i, proc, parent)
        conns = {conn: s for s, (_, _, conn) in running.items() if s not in results}
        # Results are read as soon as they arrive (a child blocks in send() on a full
        # pipe until then); a process counts as ended when its sentinel fires.
        for ready in wait(list(running) + list(conns)):
            if ready in conns:
                sentinel = conns[ready]
                with contextlib.suppress(EOFError, OSError):
                    results[sentinel] = ready.recv()
                continue
        for sentinel in [s for s, (_, p, _) in running.items() if not p.is_alive()]:
            i, proc, conn = running.pop(sentinel)
            result = results.pop(sentinel, None)
            if result is None:
                with contextlib.suppress(EOFError, OSError):
                    if conn.poll():
                        result = conn.recv()
            proc.join()
            conn.close()
            if result is not None:
                done(i, result)
                continue
            why = _death(proc.exitcode)
            run_dir = str(Path(out) / EpisodeSpec.from_dict(dicts[i]).run_name)
            if attempts[i] <= retries:
                print(f"sweep: the worker of {run_dir} {why}; retrying it once",
                      file=sys.stderr)
                queue.insert(0, i)
                continue
            done(i, {"spec": dicts[i], "run_dir": run_dir, "wall_time_s": 0.0, "steps": 0,
                     "summary": None,
                     "error": f"WorkerCrash: the worker process {why} "
                              f"({attempts[i]} attempts)"})


def longest_first(specs: Sequence[EpisodeSpec]) -> list[int]:
    """Indices of ``specs``, the episodes with the most steps first (ties in the given
    order): the long ones do not end a parallel sweep alone. Each episode's records
    are its own, so the order changes only when each one finishes."""
    return sorted(range(len(specs)), key=lambda i: -protocol_steps([specs[i]]))


def describe_sweep(specs: Sequence[EpisodeSpec], scenarios: Sequence[Any],
                   out_dir: str | Path) -> list[str]:
    """The lines of a dry run: each episode's run folder, days x steps, fidelity, then
    the totals (``scenarios``: each spec's loaded scenario, in order). Writes nothing."""
    lines = []
    total = 0
    for spec, scenario in zip(specs, scenarios, strict=True):
        ep = scenario.episode
        steps = ep.days * ep.steps_per_day
        total += steps
        lines.append(f"  {Path(out_dir) / spec.run_name}  {ep.days} d x {ep.steps_per_day} "
                     f"steps = {steps} steps  fidelity {ep.fidelity}")
    lines.append(f"{len(specs)} episodes, {total} steps (dry run: nothing written to "
                 f"{out_dir})")
    return lines


def _outcome(d: dict[str, Any]) -> EpisodeOutcome:
    return EpisodeOutcome(spec=EpisodeSpec.from_dict(d["spec"]), run_dir=d["run_dir"],
                          wall_time_s=d["wall_time_s"], steps=d["steps"], summary=d["summary"],
                          error=d["error"], node=d.get("node"))


def _ray(address: str):
    try:
        import ray
    except ImportError:
        raise RuntimeError(
            f"--ray-address {address} needs Ray, which is not installed; install it on every "
            "node ('pip install \"ray[default]\"') or run locally with --workers N"
        ) from None
    return ray


RAY_RETRIES = 2  # Ray re-runs a task whose worker process or node died this often
ENV_PREFIXES = ("PACT_", "OPENAI_", "HF_", "TRANSFORMERS_")  # sent with every Ray task


def _run_ray(address: str, dicts: list[dict[str, Any]], out: str, resume: bool, log: str,
             done: Callable[[int, dict[str, Any]], None], order: list[int]) -> None:
    """Every spec as a Ray task on the cluster at ``address``; lost workers retried."""
    ray = _ray(address)
    env = {k: v for k, v in os.environ.items() if k.startswith(ENV_PREFIXES)}
    ray.init(address=address, ignore_reinit_error=True, runtime_env={"env_vars": env})
    try:
        remote = ray.remote(num_cpus=1, max_calls=1, max_retries=RAY_RETRIES,
                            retry_exceptions=False)(_ray_run_spec)
        pending = {remote.remote(dicts[i], out, resume, log): i for i in order}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                i = pending.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.RayError as exc:  # worker or node lost, retries spent
                    spec = EpisodeSpec.from_dict(dicts[i])
                    result = {"spec": dicts[i], "run_dir": str(Path(out) / spec.run_name),
                              "wall_time_s": 0.0, "steps": 0, "summary": None,
                              "error": f"WorkerCrash: the Ray task failed "
                                       f"({RAY_RETRIES + 1} attempts): "
                                       f"{type(exc).__name__}: {str(exc)[:300]}"}
                done(i, result)
    finally:
        ray.shutdown()


def run_specs(
    specs: Sequence[EpisodeSpec],
    out_dir: str | Path,
    *,
    workers: int = 1,
    ray_address: str | None = None,
    resume: bool = True,
    progress: bool = True,
    runner: Callable[[dict[str, Any], str, bool], dict[str, Any]] = run_spec,
    log: str = "none",
) -> list[EpisodeOutcome]:
    """Run every spec into ``out_dir``; outcomes in the order of ``specs``.

    ``workers`` > 1 runs that many spawn processes; ``ray_address``
    (``auto`` or ``host:port``) runs the episodes as Ray tasks instead (the
    cluster's nodes need this package installed and ``out_dir`` on a shared
    file system). ``runner``: the top-level function one local worker calls (a
    picklable stand-in for :func:`run_spec`, for tests). ``log``: ``none`` (the
    default) or ``mcap`` (every episode writes ``episode.mcap`` into its run
    directory, for ``view``; passed to the runner as its ``log`` keyword).
    """
    _logging(log)  # a bad mode fails before any episode starts
    if log != "none":
        runner = functools.partial(runner, log=log)
    out = str(Path(out_dir))
    Path(out).mkdir(parents=True, exist_ok=True)
    dicts = [s.to_dict() for s in specs]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(dicts), unit="episode", desc="sweep")
    results: dict[int, dict[str, Any]] = {}

    def done(i: int, r: dict[str, Any]) -> None:
        results[i] = r
        if bar is not None:
            bar.update(1)
            if r["error"]:
                bar.write(f"episode {r['run_dir']} failed: {r['error'].splitlines()[0]}")

    order = longest_first(specs)
    try:
        if ray_address is not None:
            _run_ray(ray_address, dicts, str(Path(out).resolve()), resume, log, done, order)
        else:
            # Every episode in a fresh spawn process (one per task), serial or not:
            # identical conditions whatever the worker count.
            _run_local(dicts, out, resume, workers, runner, done, order)
    finally:
        if bar is not None:
            bar.close()
    return [_outcome(results[i]) for i in range(len(dicts))]
