"""A small tanh MLP over ask features with seeded orthogonal initialization."""

from __future__ import annotations

import math

import torch
from torch import nn


def make_mlp(
    in_dim: int,
    hidden: int,
    n_hidden: int,
    out_dim: int,
    generator: torch.Generator,
    out_gain: float = 1.0,
) -> nn.Sequential:
    """``n_hidden`` tanh layers of width ``hidden`` then a linear output.

    Weights are orthogonal (gain sqrt(2) inside, ``out_gain`` at the output),
    biases zero, drawn from ``generator`` so the global torch RNG is untouched.
    """
    layers: list[nn.Module] = []
    width = in_dim
    for _ in range(n_hidden):
        layers += [_linear(width, hidden, math.sqrt(2.0), generator), nn.Tanh()]
        width = hidden
    layers.append(_linear(width, out_dim, out_gain, generator))
    return nn.Sequential(*layers)


def _linear(n_in: int, n_out: int, gain: float, generator: torch.Generator) -> nn.Linear:
    layer = nn.Linear(n_in, n_out)
    with torch.no_grad():
        nn.init.orthogonal_(layer.weight, gain, generator=generator)
        layer.bias.zero_()
    return layer


def as_batch(features) -> torch.Tensor:
    """A (n, d) float32 tensor from one feature vector or a stack of them."""
    x = torch.as_tensor(features, dtype=torch.float32)
    return x.unsqueeze(0) if x.dim() == 1 else x
