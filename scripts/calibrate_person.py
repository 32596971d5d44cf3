"""Calibrate the simulated person's trait coherence against the PACT paper; report sensitivity.

The trait-coherence figures of :mod:`benchmarks.human_validity` (aligned 0.342,
mismatched -0.497 in the paper) are set by these parts of the need model:

* ``trait_contrast`` (c): the trait drive is (T_t - 3)/2 - c (mean of the other
  four traits - 3)/2. It sets the ratio of the two figures. If behaviour were the
  drive itself, the ten written profiles would give (aligned, mismatched) =
  (1.00, -0.04) at c = 0, (0.93, -0.19) at c = 1 (purely relative traits), (0.37, -0.42) at
  c = 6 and (0.24, -0.44) at c = 10: the paper's pair needs c well above 1, i.e.
  behaviour reflects the other traits (negatively) more than its own;
* ``trait_partial``: the behaviour is *measured* on the raw vocabulary affinities,
  whose traits overlap (extroverted and agreeable intents, r = 0.54), so a
  drive on one trait leaks into the others' scores. Choosing on affinities net
  of the other traits (A C^-1 D, see human.simulator.effective_affinities)
  removes the leak; without it the mismatched figure stays above -0.30 at any c;
* ``w_trait``: how strongly the trait terms weigh against hour, meal, work,
  hobby and routine terms (saturates above ~8: the routine skeleton is greedy);
* ``w_hobby`` and ``w_tidy``: hobbies and tidiness were written with the
  persona and carry trait information of their own (they raise *aligned*);
* ``day_noise``, ``off_routine`` and the routine variation: unstructured
  variation, which shrinks both figures and sets the day-to-day overlap and the
  temporal predictability; ``substitute_prob`` sets the task identifiability
  (step 5).

Procedure (deterministic; every number is reproducible from the seeds):

0. *Trait population* (``--population``): the people's ``traits`` are their
   persona-written ``written_traits`` re-coloured to the inter-trait correlation
   R(rho) = (1 - rho) I + rho 11^T (scripts/person_traits.py: means and spreads
   kept, rounded to 0.1). Grid over rho in {0, .05, .1, .15, .2} x trait_contrast
   in {2, 4, 6, 8, 10} on ``--grid-seeds`` and ``--days`` (coherence only, the
   objective below), then the full protocol on ``--cal-seeds`` for the best
   ``--top``; the first that holds every bound is chosen. The written profiles'
   own correlation (E-N -0.56, C-E -0.40, mean -0.04) caps the mismatched
   figure near -0.34 in the simulator (step 4).

1. *Coarse grid* over (w_trait, trait_contrast, trait_partial) with the other
   parts at their defaults, on ``--grid-seeds`` (default 10: held out from the
   validation seeds 0-2) and ``--days`` days: the two coherence figures only.
   The objective is the sum over the two of ((ours - paper) / bound)^2.
2. *Check*: the best ``--top`` grid points are evaluated on the full protocol
   (20 days, every figure) on ``--cal-seeds`` (default 10,11); the first whose
   figures all hold their bounds (0.1 coherence, 0.05 the rest) on every
   calibration seed is chosen.
3. *Sensitivity*: around the chosen point each parameter is moved by -/+ its
   ``STEP`` and every figure re-measured (first calibration seed, full protocol);
   the table gives d(figure) per step.

    .venv/bin/python scripts/calibrate_person.py --population     # step 0 (trait population)
    .venv/bin/python scripts/calibrate_person.py                  # grid, check, sensitivity
    .venv/bin/python scripts/calibrate_person.py --skip-grid      # sensitivity at the defaults
    .venv/bin/python scripts/calibrate_person.py --ceiling        # how far mismatched can go
    .venv/bin/python scripts/calibrate_person.py --task-id --workers 2   # step 5 (task id)
    .venv/bin/python scripts/calibrate_person.py --habits --workers 2    # step 6 (habits)

4. *Ceiling* (``--ceiling``): how negative the mismatched figure can be at all.
   (a) Analytically, from the ten profiles alone: the most negative mismatched
   figure any behaviour score can reach while the aligned one stays within its
   bound (the optimum lies in the span of a trait and the sum of the others);
   and, for people with uncorrelated traits, aligned^2 + 4 mismatched^2 <= 1
   for any behaviour, which the paper's pair (0.342, -0.497) exceeds.
   (b) Empirically: the coherence of the simulator with its person-specific,
   trait-free parts removed one after another (day noise and off-routine hours;
   hobbies and tidiness; the profiles' anchors), on the shipped vocabulary and
   on a decorrelated one (:func:`decorrelated_vocabulary`), then the full
   protocol on the decorrelated one.

5. *Task identifiability* (``--task-id``; run after steps 0-2, since it only
   moves the object choice within a slot and leaves the intents nearly as they
   are): person identification from the day's task objects (paper 0.830) is
   set by ``substitute_prob``, the chance that a slot also admits objects of the
   same category as its listed kinds. Each value of its grid (``TASK_ID_GRID``)
   is run on the full protocol on every seed of ``--id-seeds`` (default 10-14,
   held out from the validation seeds); the value chosen is the one whose mean
   is closest to 0.830 among those whose other six figures hold their bounds on
   every seed. Naming more parameters
   (``--task-id substitute_prob,object_preference``) reports their sensitivity
   too; only the first is chosen.

   Result (seeds 10-14, 20 days; the grid run as ``--task-id`` in two parts,
   ``--id-values`` 0.25,0.3,0.4 and the rest; each evaluation is deterministic):

   ======  ========  =====  ==========================  ======================
   value   id tasks  s.e.   per seed (10..14)           temporal acc / aligned
   ======  ========  =====  ==========================  ======================
   0.0     0.947     0.006  .967 .933 .950 .933 .950    0.801 / 0.319
   0.175   0.860     0.018  .817 .833 .917 .850 .883    0.809 / 0.324
   0.25    0.877     0.007  .900 .867 .867 .867 .883    0.811 / 0.323
   0.3     0.843     0.011  .833 .850 .817 .883 .833    0.811 / 0.325
   0.35    0.813     0.008  .800 .833 .800 .833 .800    0.809 / 0.324
   0.4     0.810     0.008  .783 .817 .800 .833 .817    0.811 / 0.325
   0.5     0.793     0.014  .767 .767 .783 .817 .833    0.811 / 0.326
   0.75    0.767     0.031  .883 .767 .700 .733 .750    0.818 / 0.327
   1.0     0.773     0.030  .783 .733 .717 .883 .750    0.820 / 0.326
   ======  ========  =====  ==========================  ======================

   Chosen: substitute_prob 0.3 (mean 0.843, the closest to 0.830; 0.35 gives
   0.813). Every value keeps the other six figures in bound on every seed:
   id intents 0.993-0.997, Big-Five std 0.978, temporal acc 0.801-0.820 and F1
   0.792-0.812, aligned 0.319-0.327, mismatched -0.428 to -0.431; the per-hour
   overlap rises 0.614 -> 0.645 and the set overlap 0.827 -> 0.850 from 0 to 1.
   Sensitivity: task id falls by about 0.04 per 0.1 from 0 to 0.35
   (0.947 -> 0.813) and flattens beyond 0.5 at about 0.77 (the category
   substitutes are then always admitted, and what is left is which intents a
   person does). Its seed-to-seed spread at one value (s.e. 0.01-0.02 of the
   five-seed mean, one test day = 0.017) is as large as the step between
   neighbouring grid values from 0.175 to 0.4, so neighbouring values are not
   resolved (0.175 vs 0.25). At 0.3 one calibration seed of five (13) is at
   0.883, above the per-seed bound 0.88. The profiles' preferred objects
   (``object_preference``, 0 / 0.1 / 0.25 / 0.5) move it by noise only:
   0.867 / 0.877 / 0.860 / 0.897, other six figures unchanged.

6. *Habit frontier* (``--habits``; sensitivity, nothing chosen): a person with
   habits does an intent their usual way with probability ``habit_strength``
   (human/habits.py), which makes their needs learnable from history and their
   days' objects more their own. For each habit strength of ``HABIT_GRID`` the
   ``substitute_prob`` of ``SUBSTITUTE_GRID`` that step 5's rule would choose is
   reported, with its task id (full protocol, ``--id-seeds``). The paper has no
   figure for habits, so the default stays 0; the frontier says how habitual a
   person can be made while person id from tasks stays on the paper's 0.830
   (``human.habits`` in a scenario; docs/person_calibration.md has the table).

The chosen values are then written by hand into :class:`human.simulator.HumanConfig`
and ``scripts.person_traits.SHIPPED_RHO`` (the script prints them; ``python -m
scripts.person_traits --write`` rewrites the profiles' traits) and validated
on seeds 0-2 with benchmarks/human_validity.py.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import sys
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from pact_drake.human.profiles import Profile, load_profiles  # noqa: E402
from pact_drake.human.simulator import HumanConfig  # noqa: E402
from pact_drake.human.vocabulary import TRAITS, Vocabulary, load_vocabulary  # noqa: E402

from benchmarks.human_validity import (  # noqa: E402
    BOUND,
    PAPER,
    evaluate,
    figures,
    generate,
    trait_coherence,
)
from scripts.person_traits import population_traits, written_matrix  # noqa: E402

ALIGNED, MISMATCHED = "trait coherence: aligned corr", "trait coherence: mismatched corr"
GRID = {
    "w_trait": (4.0, 8.0),
    "trait_contrast": (1.0, 6.0, 10.0, 20.0),
    "trait_partial": (0.0, 1.0, 1.5),
}
STEP = {
    "w_trait": 2.0,
    "trait_contrast": 4.0,
    "trait_partial": 0.5,
    "w_hobby": 0.6,
    "day_noise": 0.3,
    "off_routine": 0.1,
    "substitute_prob": 0.1,
    "object_preference": 0.25,
    "routine.slide_prob": 0.1,
    "routine.one_off_prob": 0.1,
}
SHOWN = (
    *PAPER,
    "intent overlap between days: per hour",
    "intent overlap between days: set (Jaccard)",
)


def coherence(config: HumanConfig, seeds: list[int], days: int) -> tuple[float, float]:
    """Mean (aligned, mismatched) over ``seeds``."""
    profiles = load_profiles()
    out = []
    for seed in seeds:
        records, _ = generate(days, seed, config, profiles, progress=False)
        out.append(trait_coherence(records, profiles))
    return float(np.mean([a for a, _ in out])), float(np.mean([m for _, m in out]))


def objective(aligned: float, mismatched: float) -> float:
    return ((aligned - PAPER[ALIGNED]) / BOUND[ALIGNED]) ** 2 + (
        (mismatched - PAPER[MISMATCHED]) / BOUND[MISMATCHED]
    ) ** 2


def holds(figures: dict[str, float]) -> bool:
    return all(abs(figures[k] - p) <= BOUND[k] for k, p in PAPER.items())


def grid_search(base: HumanConfig, seeds: list[int], days: int) -> list[tuple[float, dict]]:
    rows = []
    for values in itertools.product(*GRID.values()):
        params = dict(zip(GRID, values, strict=True))
        a, m = coherence(dataclasses.replace(base, **params), seeds, days)
        rows.append((objective(a, m), params))
        print(f"  {params}  aligned {a:+.3f}  mismatched {m:+.3f}  objective {rows[-1][0]:.2f}",
              flush=True)  # fmt: skip
    return sorted(rows, key=lambda r: r[0])


def sensitivity(config: HumanConfig, seed: int) -> None:
    center = evaluate(config, seed, progress=False)
    print(f"\nsensitivity at {_params(config)} (seed {seed}); d(figure) per -/+ step")
    print(f"{'parameter':16s} {'step':>5s}  " + "  ".join(f"{_short(k):>13s}" for k in SHOWN))
    print(f"{'(center)':16s} {'':5s}  " + "  ".join(f"{center[k]:13.3f}" for k in SHOWN))
    for name, step in STEP.items():
        value = _get(config, name)
        res = []
        for sign in (-1, 1):
            moved = _set(config, name, min(max(0.0, value + sign * step), _MAX.get(name, 1e9)))
            res.append(evaluate(moved, seed, progress=False))
        deltas = "  ".join(f"{res[0][k] - center[k]:+6.3f}/{res[1][k] - center[k]:+6.3f}"
                           for k in SHOWN)  # fmt: skip
        print(f"{name:16s} {step:5.2f}  {deltas}", flush=True)


_MAX = {"substitute_prob": 1.0, "routine.slide_prob": 1.0, "routine.one_off_prob": 1.0}

TASK_ID = "person id from tasks (accuracy)"
TASK_ID_GRID = {  # step 5: object-choice parameters (they leave the intents nearly as they are)
    "substitute_prob": (0.0, 0.175, 0.25, 0.3, 0.35, 0.4, 0.5, 0.75, 1.0),
    "object_preference": (0.0, 0.1, 0.25, 0.5),
}


def _evaluate_job(job: tuple[HumanConfig, int]) -> dict[str, float]:
    config, seed = job
    return evaluate(config, seed, progress=False)


def evaluate_many(configs: list[HumanConfig], seeds: list[int], workers: int) -> list[list[dict]]:
    """The full protocol for every config on every seed (``workers`` processes)."""
    jobs = [(c, s) for c in configs for s in seeds]
    if workers > 1:
        import multiprocessing

        with multiprocessing.get_context("fork").Pool(workers) as pool:
            flat = pool.map(_evaluate_job, jobs, chunksize=1)
    else:
        flat = [_evaluate_job(j) for j in jobs]
    return [flat[k * len(seeds) : (k + 1) * len(seeds)] for k in range(len(configs))]


def task_id_row(figs: list[dict[str, float]]) -> tuple[np.ndarray, float, bool]:
    """One grid value's task id per seed, its standard error over seeds, and whether the
    other six figures hold their bounds on every seed."""
    ids = np.array([f[TASK_ID] for f in figs])
    others = all(abs(f[k] - p) <= BOUND[k] for f in figs for k, p in PAPER.items()
                 if k != TASK_ID)  # fmt: skip
    se = float(ids.std(ddof=1) / np.sqrt(len(ids))) if len(ids) > 1 else float("nan")
    return ids, se, others


def task_id_search(config: HumanConfig, names: list[str], seeds: list[int], workers: int,
                   values: tuple[float, ...] | None = None) -> HumanConfig:  # fmt: skip
    """Step 5: task identifiability, one object-choice parameter at a time.

    Each value of ``TASK_ID_GRID[name]`` is run on the full protocol on every seed; the
    table gives every figure's mean (task id also per seed and its standard error) and
    the slope of task id between neighbouring values. The value chosen is the
    one whose mean task id is closest to the paper's, among those whose other six
    figures hold their bounds on every seed; the first parameter of ``names`` is the
    one calibrated, the others are reported (sensitivity only). ``values`` replaces
    the grid of every parameter (to run part of it).
    """
    chosen = config
    for n, name in enumerate(names):
        grid = TASK_ID_GRID[name] if values is None else values
        configs = [_set(config, name, v) for v in grid]
        runs = evaluate_many(configs, seeds, workers)
        print(f"\n5. {name} on seeds {seeds} (full protocol), mean over seeds:")
        print(f"{'value':>6s}  {'id tasks':>8s} {'s.e.':>6s}  " + "  ".join(
            f"{_short(k):>13s}" for k in SHOWN if k != TASK_ID)
            + "  others hold   id tasks per seed")  # fmt: skip
        rows = []
        for v, figs in zip(grid, runs, strict=True):
            ids, se, others = task_id_row(figs)
            rows.append((v, float(ids.mean()), others))
            print(f"{v:6.3f}  {ids.mean():8.3f} {se:6.3f}  " + "  ".join(
                f"{np.mean([f[k] for f in figs]):13.3f}" for k in SHOWN if k != TASK_ID
            ) + f"  {'yes' if others else 'no ':11s}  " + " ".join(f"{x:.3f}" for x in ids),
                  flush=True)  # fmt: skip
        local = ", ".join(f"{a[0]:g}-{b[0]:g}: {(b[1] - a[1]) / (b[0] - a[0]):+.2f}"
                          for a, b in itertools.pairwise(rows))  # fmt: skip
        print(f"  d(id tasks)/d({name}) between neighbouring values: {local}")
        ok = [r for r in rows if r[2]]
        if n == 0 and ok:
            v, mean, _ = min(ok, key=lambda r: (abs(r[1] - PAPER[TASK_ID]), r[0]))
            chosen = _set(config, name, v)
            print(f"  chosen: {name} = {v} (mean id tasks {mean:.3f}, paper {PAPER[TASK_ID]:.3f})")
        elif n == 0:
            print("  no value keeps the other six figures in bound; nothing chosen")
    return chosen


HABIT_GRID = (0.0, 0.25, 0.5, 0.75, 1.0)
SUBSTITUTE_GRID = (0.3, 0.5, 0.75, 1.0)


def habit_frontier(config: HumanConfig, seeds: list[int], workers: int) -> None:
    """Step 6: for each habit strength, step 5's choice of substitute_prob and its task id."""
    pairs = [(h, v) for h in HABIT_GRID for v in SUBSTITUTE_GRID]
    configs = [dataclasses.replace(config, habit_strength=h, substitute_prob=v) for h, v in pairs]
    runs = dict(zip(pairs, evaluate_many(configs, seeds, workers), strict=True))
    print(f"\n6. habit frontier on seeds {seeds} (full protocol), mean over seeds "
          "(*: another figure misses its bound on some seed):")
    print(f"{'habit':>6s}  " + "  ".join(f"id tasks @{v:<5g}" for v in SUBSTITUTE_GRID)
          + "   chosen substitute_prob  id tasks  s.e.   others hold")  # fmt: skip
    for h in HABIT_GRID:
        rows = []
        for v in SUBSTITUTE_GRID:
            ids, se, others = task_id_row(runs[(h, v)])
            rows.append((v, float(ids.mean()), se, others))
        ok = [r for r in rows if r[3]] or rows
        v, mean, se, others = min(ok, key=lambda r: (abs(r[1] - PAPER[TASK_ID]), r[0]))
        print(f"{h:6.2f}  " + "  ".join(f"{r[1]:13.3f}{' ' if r[3] else '*'}" for r in rows)
              + f"   {v:22g}  {mean:8.3f}  {se:5.3f}  {'yes' if others else 'no'}", flush=True)


def _get(config: HumanConfig, name: str) -> float:
    if name.startswith("routine."):
        return float(getattr(config.routine, name.split(".", 1)[1]))
    return float(getattr(config, name))


def _set(config: HumanConfig, name: str, value: float) -> HumanConfig:
    if name.startswith("routine."):
        routine = dataclasses.replace(config.routine, **{name.split(".", 1)[1]: value})
        return dataclasses.replace(config, routine=routine)
    return dataclasses.replace(config, **{name: value})


def _short(name: str) -> str:
    return {
        "person id from intents (accuracy)": "id intents",
        "person id from tasks (accuracy)": "id tasks",
        "Big-Five std across people": "Big-Five std",
        "temporal: current intent (accuracy)": "temporal acc",
        "temporal: current intent (weighted F1)": "temporal F1",
        ALIGNED: "aligned",
        MISMATCHED: "mismatched",
        "intent overlap between days: per hour": "overlap/hour",
        "intent overlap between days: set (Jaccard)": "overlap set",
    }[name]


def _params(config: HumanConfig) -> dict[str, float]:
    return {k: _get(config, k) for k in STEP}


def coherence_ceiling(traits: np.ndarray, aligned_min: float) -> float:
    """Most negative mismatched figure of any behaviour with aligned >= ``aligned_min``.

    ``traits``: people x traits. For behaviour column t the mismatched mean is
    linear in the standardized score, so with its aligned correlation fixed the
    best score lies in the span of z_t and the sum of the other z's: each
    column's frontier is traced on that plane (a fine grid of angles) and the
    columns are combined through a Lagrange multiplier on the mean aligned figure.
    """
    z = (traits - traits.mean(0)) / traits.std(0)
    n_traits = z.shape[1]
    angles = np.linspace(0.0, 2.0 * np.pi, 3601)
    fronts = []
    for t in range(n_traits):
        others = [k for k in range(n_traits) if k != t]
        basis, _ = np.linalg.qr(np.column_stack([z[:, t], z[:, others].sum(1)]))
        scores = basis @ np.vstack([np.cos(angles), np.sin(angles)])  # centred, unit norm
        corr = z.T @ scores / np.sqrt(len(z))
        fronts.append((corr[t], corr[others].mean(0)))
    best = 0.0
    for lam in np.linspace(0.0, 20.0, 4001):
        picks = [int(np.argmax(lam * al - mi)) for al, mi in fronts]
        aligned = np.mean([al[k] for (al, _), k in zip(fronts, picks, strict=True)])
        mism = np.mean([mi[k] for (_, mi), k in zip(fronts, picks, strict=True)])
        if aligned >= aligned_min:
            best = min(best, float(mism))
    return best


def decorrelated_vocabulary(vocab: Vocabulary) -> Vocabulary:
    """The vocabulary with its trait affinities made uncorrelated across intents.

    Symmetric (Loewdin) orthogonalization of the centred affinity columns, the
    closest uncorrelated set to the original in least squares, each column
    rescaled to the mean of the original variances, the column means kept.
    """
    a = np.array([[s.traits.get(t, 0.0) for t in TRAITS] for s in vocab.intents])
    mean = a.mean(0)
    w, u = np.linalg.eigh((a - mean).T @ (a - mean))
    b = (a - mean) @ u @ np.diag(w**-0.5) @ u.T * np.sqrt(len(a) * a.var(0).mean()) + mean
    intents = tuple(
        dataclasses.replace(s, traits=dict(zip(TRAITS, map(float, row), strict=True)))
        for s, row in zip(vocab.intents, b, strict=True)
    )
    return dataclasses.replace(vocab, intents=intents)


_QUIET = {"day_noise": 0.0, "off_routine": 0.0}
_PLAIN = {**_QUIET, "w_hobby": 0.0, "w_tidy": 0.0}
ABLATION = (  # (what is removed, config changes, drop the profiles' anchors), cumulative
    ("full model", {}, False),
    ("- day noise, off-routine", _QUIET, False),
    ("- hobbies, tidiness", _PLAIN, False),
    ("- anchors", _PLAIN, True),
)


def ceiling(config: HumanConfig, seed: int, days: int) -> None:
    profiles = load_profiles()
    traits = np.array([[p.traits[t] for t in TRAITS] for p in profiles])
    lo, hi = PAPER[ALIGNED] - BOUND[ALIGNED], PAPER[ALIGNED] + BOUND[ALIGNED]
    a, m = PAPER[ALIGNED], PAPER[MISMATCHED]
    print("\n4a. analytic ceiling (ten profiles): most negative mismatched with aligned >=")
    for a_min in (lo, PAPER[ALIGNED], hi):
        print(f"  {a_min:+.3f}: {coherence_ceiling(traits, a_min):+.3f}")
    print(f"  paper's pair: aligned^2 + 4 mismatched^2 = {a * a + 4 * m * m:.3f} "
          "(<= 1 for any behaviour when traits are uncorrelated)")  # fmt: skip
    shipped = load_vocabulary()
    flat = decorrelated_vocabulary(shipped)
    print(f"\n4b. simulated ceiling (seed {seed}, {days} days): aligned / mismatched")
    print(f"  {'removed':28s} {'shipped vocabulary':>20s} {'decorrelated':>20s}")
    for name, params, no_anchors in ABLATION:
        people = [dataclasses.replace(p, anchors={}) for p in profiles] if no_anchors else profiles
        cells = []
        for vocab, partial in ((shipped, config.trait_partial), (flat, 0.0)):
            cfg = dataclasses.replace(config, trait_partial=partial, **params)
            records, _ = generate(days, seed, cfg, people, progress=False, vocabulary=vocab)
            al, mi = trait_coherence(records, profiles, vocab)
            cells.append(f"{al:+.3f} / {mi:+.3f}")
        print(f"  {name:28s} {cells[0]:>20s} {cells[1]:>20s}", flush=True)
    figs = evaluate_with(dataclasses.replace(config, trait_partial=0.0), seed, flat)
    print("  full protocol, decorrelated vocabulary: "
          + ", ".join(f"{_short(k)} {figs[k]:.3f}" for k in PAPER)
          + f"  -> {'holds' if holds(figs) else 'fails'}")  # fmt: skip


def evaluate_with(config: HumanConfig, seed: int, vocab: Vocabulary) -> dict[str, float]:
    """:func:`benchmarks.human_validity.evaluate` with another vocabulary."""
    profiles = load_profiles()
    records, _ = generate(20, seed, config, profiles, progress=False, vocabulary=vocab)
    figs = figures(records, 20, 0.7, profiles)
    figs[ALIGNED], figs[MISMATCHED] = trait_coherence(records, profiles, vocab)
    return figs


POPULATION_GRID = {
    "rho": (0.0, 0.05, 0.1, 0.15, 0.2),
    "trait_contrast": (2.0, 4.0, 6.0, 8.0, 10.0),
}


def population(rho: float) -> list[Profile]:
    """The shipped people with traits re-coloured from their written ones to R(rho)."""
    profiles = load_profiles()
    traits = population_traits(written_matrix(), rho)
    return [
        dataclasses.replace(p, traits=dict(zip(TRAITS, map(float, row), strict=True)))
        for p, row in zip(profiles, traits, strict=True)
    ]


def population_search(config: HumanConfig, grid_seeds: list[int], cal_seeds: list[int],
                      days: int, top: int) -> tuple[float, HumanConfig]:  # fmt: skip
    """Step 0: grid over (rho, trait_contrast) on coherence, then the full check of the best."""
    rows = []
    for rho, contrast in itertools.product(*POPULATION_GRID.values()):
        people = population(rho)
        cfg = dataclasses.replace(config, trait_contrast=contrast)
        out = []
        for seed in grid_seeds:
            records, _ = generate(days, seed, cfg, people, progress=False)
            out.append(trait_coherence(records, people))
        a, m = float(np.mean([x for x, _ in out])), float(np.mean([y for _, y in out]))
        rows.append((objective(a, m), rho, contrast))
        print(f"  rho {rho:.2f}  trait_contrast {contrast:4.1f}  aligned {a:+.3f}  "
              f"mismatched {m:+.3f}  objective {rows[-1][0]:.2f}", flush=True)  # fmt: skip
    rows.sort()
    print(f"  full-protocol check of the best {top} on seeds {cal_seeds}:")
    for score, rho, contrast in rows[:top]:
        cfg = dataclasses.replace(config, trait_contrast=contrast)
        figs = [evaluate(cfg, s, progress=False, people=population(rho)) for s in cal_seeds]
        ok = all(holds(f) for f in figs)
        print(f"  rho {rho:.2f} trait_contrast {contrast:.1f} objective {score:.2f}: " + ", ".join(
            f"{_short(k)} {np.mean([f[k] for f in figs]):.3f}" for k in PAPER
        ) + f"  -> {'holds' if ok else 'fails'}", flush=True)  # fmt: skip
        if ok:
            return rho, cfg
    _, rho, contrast = rows[0]
    print("  no candidate holds every bound; keeping the best objective")
    return rho, dataclasses.replace(config, trait_contrast=contrast)


def _seeds(text: str) -> list[int]:
    if "-" in text and "," not in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cal-seeds", default="10,11")
    parser.add_argument("--grid-seeds", default="10", help="seeds of the coarse grid")
    parser.add_argument("--days", type=int, default=10, help="days per person in the grid")
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--skip-grid", action="store_true")
    parser.add_argument("--skip-sensitivity", action="store_true")
    parser.add_argument("--ceiling", action="store_true", help="only step 4 (the ceiling)")
    parser.add_argument("--population", action="store_true",
                        help="only step 0 (the trait population rho with trait_contrast)")
    parser.add_argument("--task-id", nargs="?", const="substitute_prob",
                        default=None, metavar="PARAMS",
                        help="only step 5 (task identifiability): the first of the comma-separated "
                        "parameters is calibrated, the others reported (default %(const)s)")
    parser.add_argument("--id-seeds", default="10-14", help="seeds of step 5 (a range or a list)")
    parser.add_argument("--id-values", default=None,
                        help="comma-separated values instead of step 5's grid")
    parser.add_argument("--habits", action="store_true",
                        help="only step 6 (the habit frontier, on --id-seeds)")
    parser.add_argument("--workers", type=int, default=1, help="processes for steps 5 and 6")
    args = parser.parse_args()
    seeds = [int(s) for s in args.cal_seeds.split(",")]
    config = HumanConfig()
    if args.ceiling:
        ceiling(config, seeds[0], args.days)
        return
    if args.task_id:
        id_seeds = _seeds(args.id_seeds)
        values = None if args.id_values is None else tuple(map(float, args.id_values.split(",")))
        config = task_id_search(config, args.task_id.split(","), id_seeds, args.workers, values)
        print(f"chosen: {_params(config)}")
        return
    if args.habits:
        habit_frontier(config, _seeds(args.id_seeds), args.workers)
        return
    if args.population:
        grid_seeds = [int(s) for s in args.grid_seeds.split(",")]
        print(f"0. population grid on seeds {grid_seeds}, {args.days} days:")
        rho, config = population_search(config, grid_seeds, seeds, args.days, args.top)
        print(f"chosen: rho {rho} (scripts/person_traits.py --rho {rho} --write), "
              f"trait_contrast {config.trait_contrast}")
        return
    if not args.skip_grid:
        grid_seeds = [int(s) for s in args.grid_seeds.split(",")]
        print(f"1. coarse grid on seeds {grid_seeds}, {args.days} days:")
        ranked = grid_search(config, grid_seeds, args.days)
        print(f"2. full-protocol check of the best {args.top}:")
        for score, params in ranked[: args.top]:
            candidate = dataclasses.replace(config, **params)
            figs = [evaluate(candidate, s, progress=False) for s in seeds]
            ok = all(holds(f) for f in figs)
            print(f"  {params} objective {score:.2f}: " + ", ".join(
                f"{_short(k)} {np.mean([f[k] for f in figs]):.3f}" for k in PAPER
            ) + f"  -> {'holds' if ok else 'fails'}", flush=True)  # fmt: skip
            if ok:
                config = candidate
                break
        else:
            config = dataclasses.replace(config, **ranked[0][1])
            print("  no candidate holds every bound; keeping the best objective")
        print(f"chosen: {_params(config)}")
    if not args.skip_sensitivity:
        sensitivity(config, seeds[0])


if __name__ == "__main__":
    main()
