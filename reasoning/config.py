"""The robot's one config dataclass: heads, history, filtering, ask costs.

Every number the robot's mind uses lives here, documented, so a YAML variant
or a command-line override can set it (``RobotConfig(**overrides)``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any


@dataclass(frozen=True)
class RobotConfig:
    """Configuration of the robot's reasoning (heads, history, policies)."""

    # --- candidate generation -------------------------------------------
    n_intent_candidates: int = 5
    """N_I: intents proposed per step (the top of the vocabulary by prior)."""
    n_task_candidates: int = 8
    """N_T: task candidates proposed per step (over all final intents)."""
    type1_remaining_tasks: int = 2
    """Public protocol fact: a Type 1 need has 3 tasks, the first is observed."""
    type2_remaining_tasks: int = 4
    """Public protocol fact: a Type 2 need has 5 activities, the first is observed."""

    # --- filtering (kept set) -------------------------------------------
    intent_keep_threshold: float = 0.5
    """An intent candidate is kept if its score is at least this (top-1 always kept)."""
    task_keep_threshold: float = 0.3
    """A task candidate is kept if its score is at least this (top-1 always kept)."""
    intent_keep_ratio: float = 0.8
    """A second intent is kept only if it scores at least this fraction of the best
    (the judge wants every kept intent right: conflicting intents are an error)."""
    max_kept_intents: int = 3
    """At most this many intents survive the filter (the task head grounds each)."""
    max_kept_tasks: int = 6
    """At most this many tasks survive the filter (and never more than the expected
    number of remaining tasks of the collaboration type)."""

    # --- prior scores (before and beside the learned model) ---------------
    intent_prior_temperature: float = 0.05
    """Softmax temperature over the vocabulary's prior logits (cosine units)."""
    task_prior_temperature: float = 0.05
    """Softmax temperature sharing a template slot's probability among its groundings."""
    history_weight: float = 0.6
    """Weight of the retrieved-history vote in the intent prior logit."""
    persona_weight: float = 0.3
    """Weight of the persona (whole-history intent frequency) in the intent prior logit."""
    prior_pseudo_count: float = 60.0
    """With < 40 labelled rows the learned-model weight is w = n / (n + this); from 40
    rows on, w is fitted each night on a held-out fifth of the rows."""
    max_learned_weight: float = 0.85
    """Upper bound on w: the prior never vanishes entirely."""

    # --- history ----------------------------------------------------------
    history_top_k: int = 8
    """Retrieved records per step."""
    history_decay: float = 0.95
    """Retrieval score = cosine x history_decay ** (awake hours back) x routine kernel."""
    history_hour_weight: float = 0.8
    """Routine kernel: a record at another hour of day counts (1 - this) + this x a Gaussian
    of the hour difference (0: no time-of-day preference)."""
    history_hour_sigma: float = 1.0
    """Routine kernel width in hours."""
    hours_per_day: int = 12
    """Awake hours per day (9 am .. 8 pm) used to count hours back across days."""

    # --- learned heads ------------------------------------------------------
    intent_hidden: int = 32
    """Hidden units of the intent head's scoring MLP."""
    task_hidden: int = 32
    """Hidden units of the task head's scoring MLP."""
    lr: float = 3e-3
    """AdamW learning rate of the nightly head training."""
    weight_decay: float = 0.01
    """AdamW weight decay."""
    epochs: int = 60
    """Most epochs per nightly retrain (on all data since day 0)."""
    min_epochs: int = 15
    """Fewest epochs per nightly retrain."""
    train_row_passes: int = 30000
    """Compute cap: epochs = clamp(train_row_passes / rows, min_epochs, epochs)."""
    batch_size: int = 64
    """Minibatch size of the nightly retrain (shuffled by a seeded generator)."""
    dropout: float = 0.1
    """Dropout in the scoring MLPs during training."""
    min_training_examples: int = 8
    """A head trains only once it has at least this many labelled candidates."""

    # --- pi_act and grounding ----------------------------------------------
    handover_excluded_kinds: tuple[str, ...] = ("sink", "bed", "shelf", "wardrobe_top",
                                                "display_case")
    """Receptacle kinds never used to hand an object to the person (Type 2)."""
    unreachable_receptacle_kinds: tuple[str, ...] = ("wardrobe_top", "display_case")
    """Kinds outside the Fetch arm's workspace: never proposed as task targets."""
    template_weight: float = 2.0
    """Weight of the template-slot match with the observed first task in the intent prior."""
    prior_object_kinds: int = 6
    """Generic prior: object kinds per intent (nearest by MiniLM similarity to its text)."""
    prior_receptacle_kinds: int = 2
    """Generic prior: receptacle kinds per intent (nearest to its text, rooms included)."""
    prior_slot_weight: float = 0.35
    """Belief in a generic-prior slot relative to a learned one seen once (weight 0.5)."""
    learned_slots: int = 8
    """Learned slots kept per intent and collaboration type (most often seen first)."""
    repeat_prior_pairs: float = 4.0
    """Pseudo-pairs of the generic prior on repeated kinds/categories among remaining tasks."""
    repeat_prior_kind: float = 0.05
    """Prior chance that two remaining tasks move objects of one kind."""
    repeat_prior_category: float = 0.2
    """Prior chance that two remaining tasks move different kinds of one category."""

    # --- ask costs (shared with the ask policies) ---------------------------
    c_ask: float = 0.3
    """Cost of one clarification question (ASK-RL reward, ASK-L2D loss)."""
    c_err: float = 1.0
    """Cost of acting wrongly without asking (ASK-L2D; threshold c_ask / c_err)."""
    conformal_coverage: float = 0.9
    """ASK-Conformal: target coverage 1 - epsilon of the prediction set."""
    policy_hidden: int = 64
    """Hidden units of the learned ask policies' networks."""
    policy_lr: float = 3e-3
    """Learning rate of the learned ask policies."""
    policy_epochs: int = 100
    """Epochs of the learned ask policies' nightly update."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                if value != value:  # NaN
                    raise ValueError(f"RobotConfig.{f.name} is NaN")
                if value < 0:
                    raise ValueError(f"RobotConfig.{f.name} must be >= 0, got {value}")
        if self.n_intent_candidates < 1 or self.n_task_candidates < 1:
            raise ValueError("RobotConfig: n_intent_candidates and n_task_candidates must be >= 1")
        if not 0.0 < self.history_decay <= 1.0:
            raise ValueError(
                f"RobotConfig.history_decay must be in (0, 1], got {self.history_decay}")
        if not 0.0 <= self.history_hour_weight <= 1.0 or self.history_hour_sigma <= 0.0:
            raise ValueError(
                "RobotConfig.history_hour_weight must be in [0, 1] and history_hour_sigma "
                f"> 0, got {self.history_hour_weight} and {self.history_hour_sigma}")
        if self.c_err <= 0:
            raise ValueError(f"RobotConfig.c_err must be > 0, got {self.c_err}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def with_overrides(self, **overrides: Any) -> RobotConfig:
        """A copy with fields replaced; unknown names raise a clear error."""
        names = {f.name for f in fields(self)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise ValueError(f"RobotConfig has no field(s) {unknown}; valid: {sorted(names)}")
        return replace(self, **overrides)
