"""The learned part of a head: a small MLP that scores (context, candidate) rows.

Rows are built by :mod:`reasoning.candidates` from MiniLM embeddings and
structured features. The model starts untrained; each night it is retrained
from scratch on all labelled rows since day 0 (as COOPERA retrains its
adapter). Its probability is mixed with the candidate prior: score = (1 - w) prior + w P(yes). The
weight w is fitted each night on a held-out fifth of the rows (the w of a
grid that minimises held-out log loss; w = n / (n + pseudo_count) while
there are fewer than 40 rows), so the prior keeps its say until the
learned model beats it. Plain BCE keeps P(yes) calibrated for the
threshold filter.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from .optimizer import ForeachAdam


class ScoringMLP(nn.Module):
    """features (n, d) -> logit (n,)."""

    def __init__(self, input_dim: int, hidden: int, dropout: float) -> None:
        super().__init__()
        self.net = nn.Sequential(
            nn.Linear(input_dim, hidden), nn.ReLU(), nn.Dropout(dropout), nn.Linear(hidden, 1)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        # The layers' own operations, called directly (the same as ``self.net(x)``,
        # without four module calls at every minibatch).
        first, _, dropout, last = self.net
        hidden = F.dropout(F.relu(F.linear(x, first.weight, first.bias)), dropout.p,
                           self.training)
        return F.linear(hidden, last.weight, last.bias).squeeze(-1)


def check_finite(features: np.ndarray, what: str) -> None:
    """NaN or inf features are an error at their source, never a silent score."""
    if not np.all(np.isfinite(features)):
        rows, cols = np.nonzero(~np.isfinite(features))
        raise ValueError(f"{what}: non-finite feature at row {int(rows[0])}, column {int(cols[0])}")


@dataclass(frozen=True)
class HeadHyper:
    hidden: int
    lr: float
    weight_decay: float
    epochs: int
    dropout: float
    pseudo_count: float
    max_learned_weight: float
    min_examples: int
    batch_size: int = 64
    row_passes: int = 30000  # epochs = clamp(row_passes / n, min_epochs, epochs)
    min_epochs: int = 15


class LearnedScorer:
    """An MLP plus its growing buffer of labelled rows."""

    def __init__(self, name: str, input_dim: int, hyper: HeadHyper, seed: int,
                 prior_column: int | None = None) -> None:
        self.name = name
        self.input_dim = input_dim
        self.hyper = hyper
        self.seed = seed
        self.prior_column = prior_column  # where each row carries its prior score
        self.rows: list[np.ndarray] = []
        self.labels: list[float] = []
        self.trained_on = 0  # rows the current weights were fitted on
        self.weight = 0.0  # the fitted mixing weight w
        self.model = self._fresh_model(0)

    def _fresh_model(self, round_index: int) -> ScoringMLP:
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.seed * 1000 + round_index)
            return ScoringMLP(self.input_dim, self.hyper.hidden, self.hyper.dropout)

    @property
    def learned_weight(self) -> float:
        return self.weight if self.trained_on else 0.0

    def _count_weight(self, n: int) -> float:
        return min(self.hyper.max_learned_weight, n / (n + self.hyper.pseudo_count))

    def _holdout_weight(self, x: torch.Tensor, y: torch.Tensor, round_index: int
                        ) -> tuple[float, float]:
        """Mixing weight w that minimises held-out log loss (20 % of rows), capped."""
        n = len(y)
        perm = torch.randperm(n, generator=torch.Generator().manual_seed(
            self.seed * 31 + round_index))
        hold, fit = perm[: n // 5], perm[n // 5:]
        if y[fit].sum() == 0 or y[fit].sum() == len(fit) or len(hold) == 0:
            return self._count_weight(n), float("nan")
        model, *_ = self._fit(x[fit], y[fit], round_index, salt=17)
        with torch.no_grad():
            p = torch.sigmoid(model(x[hold])).double().numpy()
        p0 = x[hold, self.prior_column].double().numpy()
        t = y[hold].double().numpy()
        best_w, best_loss = 0.0, float("inf")
        for w in np.linspace(0.0, self.hyper.max_learned_weight, 9):
            q = np.clip((1 - w) * p0 + w * p, 0.02, 0.98)
            loss = float(-np.mean(t * np.log(q) + (1 - t) * np.log(1 - q)))
            if loss < best_loss - 1e-9:
                best_w, best_loss = float(w), loss
        return best_w, best_loss

    def add(self, rows: np.ndarray, labels: np.ndarray) -> None:
        rows = np.asarray(rows, dtype=np.float32)
        labels = np.asarray(labels, dtype=np.float32)
        if rows.ndim != 2 or rows.shape[1] != self.input_dim:
            raise ValueError(f"{self.name}: rows must be (n, {self.input_dim}), got {rows.shape}")
        if labels.shape != (rows.shape[0],):
            raise ValueError(f"{self.name}: {labels.shape[0] if labels.ndim else 0} labels for "
                             f"{rows.shape[0]} rows")
        check_finite(rows, f"{self.name} training rows")
        self.rows.extend(rows)
        self.labels.extend(float(v) for v in labels)

    def probabilities(self, rows: np.ndarray) -> np.ndarray:
        """P(yes) per row (0.5 everywhere before any training)."""
        check_finite(rows, f"{self.name} features")
        if self.trained_on == 0:
            return np.full(rows.shape[0], 0.5)
        self.model.eval()
        with torch.no_grad():
            logits = self.model(torch.from_numpy(np.ascontiguousarray(rows, dtype=np.float32)))
        return torch.sigmoid(logits).double().numpy()

    def mix(self, prior: np.ndarray, rows: np.ndarray) -> np.ndarray:
        w = self.learned_weight
        if w == 0.0:
            return prior.astype(np.float64)
        return (1.0 - w) * prior + w * self.probabilities(rows)

    def _fit(self, x: torch.Tensor, y: torch.Tensor, round_index: int, salt: int
             ) -> tuple[ScoringMLP, float, float, int]:
        """Minibatch AdamW on (x, y) from a seeded fresh model; plain (calibrated) BCE."""
        n = len(y)
        epochs = int(min(self.hyper.epochs, max(self.hyper.min_epochs,
                                                self.hyper.row_passes // max(n, 1))))
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.seed * 1000 + round_index * 10 + salt)
            model = ScoringMLP(self.input_dim, self.hyper.hidden, self.hyper.dropout)
            # AdamW's multi-tensor update (reasoning.optimizer: the bits of torch.optim's).
            optim = ForeachAdam(model.parameters(), lr=self.hyper.lr,
                                weight_decay=self.hyper.weight_decay, decoupled_weight_decay=True)
            shuffle = torch.Generator().manual_seed(self.seed * 7919 + round_index * 10 + salt)
            model.train()
            first = last = float("nan")
            for epoch in range(epochs):
                order = torch.randperm(n, generator=shuffle)
                total = 0.0
                for start in range(0, n, self.hyper.batch_size):
                    idx = order[start:start + self.hyper.batch_size]
                    optim.zero_grad()
                    loss = F.binary_cross_entropy_with_logits(model(x[idx]), y[idx])
                    loss.backward()
                    optim.step()
                    total += float(loss.detach()) * len(idx)
                if epoch == 0:
                    first = total / n
                last = total / n
        model.eval()
        return model, first, last, epochs

    def train(self, round_index: int) -> dict[str, float]:
        """Retrain from scratch on every row so far; returns loss and size."""
        t0 = time.perf_counter()
        n = len(self.rows)
        stats = {f"{self.name}/examples": float(n),
                 f"{self.name}/positives": float(sum(self.labels))}
        if n < self.hyper.min_examples or len(set(self.labels)) < 2:
            stats[f"{self.name}/trained"] = 0.0
            stats[f"{self.name}/seconds"] = time.perf_counter() - t0
            return stats
        x = torch.from_numpy(np.stack(self.rows).astype(np.float32))
        y = torch.tensor(self.labels, dtype=torch.float32)
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # tiny model: one thread is fastest and deterministic
        try:
            holdout_loss = float("nan")
            if self.prior_column is not None and n >= 40:
                weight, holdout_loss = self._holdout_weight(x, y, round_index)
            else:
                weight = self._count_weight(n)
            model, first, last, epochs = self._fit(x, y, round_index, salt=1)
        finally:
            torch.set_num_threads(threads)
        self.weight = weight
        model.eval()
        with torch.no_grad():
            acc = float(((model(x) > 0).float() == y).float().mean())
        self.model = model
        self.trained_on = n
        stats.update({
            f"{self.name}/holdout_loss": holdout_loss,
            f"{self.name}/trained": 1.0,
            f"{self.name}/loss_first": first,
            f"{self.name}/loss": last,
            f"{self.name}/train_accuracy": acc,
            f"{self.name}/learned_weight": self.learned_weight,
            f"{self.name}/epochs": float(epochs),
            f"{self.name}/seconds": time.perf_counter() - t0,
        })
        return stats

    # --- checkpointing ----------------------------------------------------------
    def state_dict(self) -> dict:
        rows = np.stack(self.rows).astype(np.float32) if self.rows else \
            np.zeros((0, self.input_dim), dtype=np.float32)
        return {
            "input_dim": self.input_dim,
            "hidden": self.hyper.hidden,
            "model": self.model.state_dict(),
            "rows": torch.from_numpy(rows),
            "labels": torch.tensor(self.labels, dtype=torch.float32),
            "trained_on": self.trained_on,
            "weight": self.weight,
        }

    def load_state_dict(self, state: dict) -> None:
        from .checkpoint import CheckpointError

        for key in ("input_dim", "hidden", "model", "rows", "labels", "trained_on"):
            if key not in state:
                raise CheckpointError(f"{self.name}: checkpoint lacks '{key}'")
        if int(state["input_dim"]) != self.input_dim or int(state["hidden"]) != self.hyper.hidden:
            raise CheckpointError(
                f"{self.name}: checkpoint has input_dim={state['input_dim']}, "
                f"hidden={state['hidden']}; this model has input_dim={self.input_dim}, "
                f"hidden={self.hyper.hidden}")
        model = ScoringMLP(self.input_dim, self.hyper.hidden, self.hyper.dropout)
        try:
            model.load_state_dict(state["model"])
        except RuntimeError as err:
            raise CheckpointError(f"{self.name}: weights do not match the model: {err}") from err
        self.model = model
        rows = state["rows"].numpy()
        self.rows = list(rows)
        self.labels = [float(v) for v in state["labels"].tolist()]
        self.trained_on = int(state["trained_on"])
        self.weight = float(state.get("weight", self._count_weight(self.trained_on)))
