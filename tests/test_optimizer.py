"""``reasoning.optimizer.ForeachAdam``: torch.optim's Adam and AdamW, bit for bit."""

from __future__ import annotations

import copy
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import torch
from pact_drake.reasoning.optimizer import ForeachAdam
from torch import nn

ROOT = Path(__file__).resolve().parents[1]


def _train(make_optimizer, steps: int = 120, clip: bool = True, state=None):
    """A small dropout MLP trained on seeded data; (parameters, optimizer)."""
    torch.manual_seed(3)
    model = nn.Sequential(nn.Linear(12, 16), nn.ReLU(), nn.Dropout(0.2), nn.Linear(16, 1))
    optimizer = make_optimizer(model.parameters())
    if state is not None:  # copies: torch.optim's loader shares the tensors it is given
        model.load_state_dict(copy.deepcopy(state[0]))
        optimizer.load_state_dict(copy.deepcopy(state[1]))
    data = torch.Generator().manual_seed(5)
    x = torch.randn(96, 12, generator=data)
    y = (torch.rand(96, generator=data) > 0.5).float()
    for _ in range(steps):
        idx = torch.randint(0, 96, (32,), generator=data)
        optimizer.zero_grad()
        loss = nn.functional.binary_cross_entropy_with_logits(model(x[idx]).squeeze(-1), y[idx])
        loss.backward()
        if clip:
            nn.utils.clip_grad_norm_(model.parameters(), 0.5)
        optimizer.step()
    return model, optimizer


def _same(a: nn.Module, b: nn.Module) -> bool:
    return all(torch.equal(p, q) for p, q in zip(a.parameters(), b.parameters(), strict=True))


@pytest.mark.parametrize("weight_decay, decoupled", [(0.01, True), (0.0, False), (0.05, False)])
@pytest.mark.parametrize("foreach", [True, False])
def test_the_same_bits_as_torch_optim(weight_decay, decoupled, foreach):
    torch_class = torch.optim.AdamW if decoupled else torch.optim.Adam
    ours, ours_opt = _train(lambda p: ForeachAdam(
        p, lr=3e-3, eps=1e-7, weight_decay=weight_decay, decoupled_weight_decay=decoupled))
    theirs, theirs_opt = _train(lambda p: torch_class(
        p, lr=3e-3, eps=1e-7, weight_decay=weight_decay, foreach=foreach))
    assert _same(ours, theirs)
    a, b = ours_opt.state_dict(), theirs_opt.state_dict()
    assert {k: v for k, v in a["param_groups"][0].items() if k != "foreach"} == {
        k: v for k, v in b["param_groups"][0].items() if k != "foreach"}
    assert a["state"].keys() == b["state"].keys()
    for i, s in b["state"].items():
        assert s.keys() == a["state"][i].keys()
        assert all(torch.equal(s[k], a["state"][i][k]) for k in s)
    # Positive control: another learning rate gives other weights.
    other, _ = _train(lambda p: torch_class(p, lr=2e-3, eps=1e-7, weight_decay=weight_decay))
    assert not _same(other, theirs)


def test_each_loads_the_others_state_and_goes_on_the_same():
    """A checkpoint written with torch.optim loads into ForeachAdam (and back), and the
    training that follows is the same."""
    first, first_opt = _train(lambda p: torch.optim.AdamW(p, lr=3e-3, weight_decay=0.01,
                                                          foreach=True), steps=40)
    state = (first.state_dict(), first_opt.state_dict())
    ours, ours_opt = _train(lambda p: ForeachAdam(p, lr=1.0, weight_decay=0.01,
                                                  decoupled_weight_decay=True),
                            steps=40, state=state)
    theirs, _ = _train(lambda p: torch.optim.AdamW(p, lr=1.0, weight_decay=0.01),
                       steps=40, state=state)
    assert ours_opt.param_groups[0]["lr"] == 3e-3  # the saved options are restored
    assert _same(ours, theirs)
    back, _ = _train(lambda p: torch.optim.AdamW(p, lr=1.0, weight_decay=0.01), steps=40,
                     state=(ours.state_dict(), ours_opt.state_dict()))
    again, _ = _train(lambda p: ForeachAdam(p, lr=1.0, weight_decay=0.01,
                                            decoupled_weight_decay=True), steps=40,
                      state=(ours.state_dict(), ours_opt.state_dict()))
    assert _same(back, again)


def test_a_state_of_other_parameters_is_refused():
    small = ForeachAdam(nn.Linear(3, 2).parameters())
    large = ForeachAdam(nn.Sequential(nn.Linear(3, 2), nn.Linear(2, 1)).parameters())
    with pytest.raises(ValueError, match="doesn't match the size"):
        small.load_state_dict(large.state_dict())
    amsgrad = torch.optim.Adam(nn.Linear(3, 2).parameters(), amsgrad=True).state_dict()
    with pytest.raises(ValueError, match="uses amsgrad"):
        small.load_state_dict(amsgrad)
    with pytest.raises(ValueError, match="empty parameter list"):
        ForeachAdam([])
    with pytest.raises(ValueError, match="betas"):
        ForeachAdam(nn.Linear(2, 1).parameters(), betas=(0.9, 1.0))


def test_a_parameter_without_a_gradient_is_left_alone():
    model = nn.Sequential(nn.Linear(3, 2), nn.Linear(3, 1))
    optimizer = ForeachAdam(model.parameters(), lr=0.1)
    before = [p.detach().clone() for p in model[1].parameters()]
    model[0](torch.ones(1, 3)).sum().backward()
    optimizer.step()
    assert all(torch.equal(a, b) for a, b in zip(before, model[1].parameters(), strict=True))
    assert len(optimizer.state) == 2  # only the first layer's weight and bias


def test_training_does_not_import_torch_dynamo():
    """torch.optim's wrappers import torch._dynamo (about a second per episode process)
    on first use; ForeachAdam does not (positive control: torch.optim.Adam does)."""
    script = textwrap.dedent("""
        import sys, torch
        from torch import nn
        from pact_drake.reasoning.optimizer import ForeachAdam
        model = nn.Linear(3, 1)
        opt = (torch.optim.Adam if sys.argv[1] == "torch" else ForeachAdam)(model.parameters())
        model(torch.ones(2, 3)).sum().backward()
        opt.step()
        print("torch._dynamo" in sys.modules)
    """)
    seen = {}
    for which in ("ours", "torch"):
        out = subprocess.run([sys.executable, "-c", script, which], cwd=ROOT, check=True,
                             capture_output=True, text=True)
        seen[which] = out.stdout.strip()
    assert seen == {"ours": "False", "torch": "True"}


def test_a_loaded_state_is_copied_not_shared():
    model = nn.Linear(3, 1)
    source = ForeachAdam(model.parameters(), lr=0.1)
    model(torch.ones(2, 3)).sum().backward()
    source.step()
    saved = source.state_dict()
    step_before = saved["state"][0]["step"].clone()
    target = ForeachAdam(model.parameters(), lr=0.1)
    target.load_state_dict(saved)
    target.step()  # the gradients are still there
    assert torch.equal(saved["state"][0]["step"], step_before)
    assert target.state[model.weight]["step"].item() == step_before.item() + 1
