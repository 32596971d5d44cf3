"""Adam and AdamW for the heads' and policies' small CPU models.

:class:`ForeachAdam` performs ``torch.optim.Adam`` / ``AdamW``'s multi-tensor update
(``foreach=True``; no amsgrad, maximize, capturable or fused), op for op, so the
parameters and moments are the same bits. It leaves out ``torch.optim``'s wrappers:
their first call imports ``torch._dynamo`` (about 1.3 s in every episode process),
and their bookkeeping costs more than the update of these models. Its
``state_dict`` has ``torch.optim``'s layout, so either loads the other's.
"""

from __future__ import annotations

from collections.abc import Iterable
from copy import deepcopy
from typing import Any

import torch

UNSUPPORTED = ("amsgrad", "maximize", "capturable", "differentiable", "fused")


class ForeachAdam:
    """Adam (``decoupled_weight_decay=False``) or AdamW (True) on one parameter group."""

    def __init__(self, params: Iterable[torch.Tensor], *, lr: float = 1e-3,
                 betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8,
                 weight_decay: float = 0.0, decoupled_weight_decay: bool = False) -> None:
        params = list(params)
        if not params:
            raise ValueError("optimizer got an empty parameter list")
        for name, value, ok in (("learning rate", lr, lr >= 0.0), ("epsilon", eps, eps >= 0.0),
                                ("betas[0]", betas[0], 0.0 <= betas[0] < 1.0),
                                ("betas[1]", betas[1], 0.0 <= betas[1] < 1.0),
                                ("weight_decay", weight_decay, weight_decay >= 0.0)):
            if not ok:
                raise ValueError(f"Invalid {name}: {value}")
        self.param_groups = [{
            "lr": lr, "betas": (float(betas[0]), float(betas[1])), "eps": eps,
            "weight_decay": weight_decay, "amsgrad": False, "maximize": False,
            "foreach": True, "capturable": False, "differentiable": False, "fused": None,
            "decoupled_weight_decay": decoupled_weight_decay, "params": params}]
        self.state: dict[torch.Tensor, dict[str, torch.Tensor]] = {}

    @property
    def params(self) -> list[torch.Tensor]:
        """The parameters, in order (the one group's)."""
        return self.param_groups[0]["params"]

    def zero_grad(self) -> None:
        for p in self.params:
            p.grad = None

    @torch.no_grad()
    def step(self) -> None:
        """One update of every parameter that has a gradient (as ``torch.optim``)."""
        group = self.param_groups[0]
        params, grads, exp_avgs, exp_avg_sqs, steps = [], [], [], [], []
        for p in group["params"]:
            if p.grad is None:
                continue
            state = self.state.get(p)
            if state is None:
                state = self.state[p] = {
                    "step": torch.tensor(0.0, dtype=torch.float32),
                    "exp_avg": torch.zeros_like(p, memory_format=torch.preserve_format),
                    "exp_avg_sq": torch.zeros_like(p, memory_format=torch.preserve_format)}
            params.append(p)
            grads.append(p.grad)
            exp_avgs.append(state["exp_avg"])
            exp_avg_sqs.append(state["exp_avg_sq"])
            steps.append(state["step"])
        if not params:
            return
        lr, eps, weight_decay = group["lr"], group["eps"], group["weight_decay"]
        beta1, beta2 = group["betas"]
        torch._foreach_add_(steps, torch.tensor(1.0), alpha=1.0)
        if weight_decay != 0:
            if group["decoupled_weight_decay"]:
                torch._foreach_mul_(params, 1 - lr * weight_decay)
            else:
                grads = torch._foreach_add(grads, params, alpha=weight_decay)
        torch._foreach_lerp_(exp_avgs, grads, 1 - beta1)
        torch._foreach_mul_(exp_avg_sqs, beta2)
        torch._foreach_addcmul_(exp_avg_sqs, grads, grads, 1 - beta2)
        counts = [s.item() for s in steps]
        step_size = [(lr / (1 - beta1 ** t)) * -1 for t in counts]
        correction2_sqrt = [(1 - beta2 ** t) ** 0.5 for t in counts]
        denom = torch._foreach_sqrt(exp_avg_sqs)
        torch._foreach_div_(denom, correction2_sqrt)
        torch._foreach_add_(denom, eps)
        torch._foreach_addcdiv_(params, exp_avgs, denom, step_size)

    def state_dict(self) -> dict[str, Any]:
        """``torch.optim``'s layout: per-parameter state by index, the group's options."""
        index = {id(p): i for i, p in enumerate(self.params)}
        group = {k: v for k, v in self.param_groups[0].items() if k != "params"}
        return {"state": {index[id(p)]: s for p, s in self.state.items()},
                "param_groups": [{**group, "params": list(range(len(self.params)))}]}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        """Restore a :meth:`state_dict` (or ``torch.optim.Adam``'s) of the same parameters;
        its tensors are copied, never shared."""
        groups = deepcopy(state_dict["param_groups"])
        if len(groups) != 1:
            raise ValueError("loaded state dict has a different number of parameter groups")
        if len(groups[0]["params"]) != len(self.params):
            raise ValueError("loaded state dict contains a parameter group that doesn't match "
                             "the size of optimizer's group")
        unsupported = [k for k in UNSUPPORTED if groups[0].get(k)]
        if unsupported:
            raise ValueError(f"loaded state dict uses {', '.join(unsupported)}, which this "
                             "optimizer does not perform")
        by_id = dict(zip(groups[0]["params"], self.params, strict=True))
        state = {}
        for key, saved in state_dict["state"].items():
            p = by_id[key]
            state[p] = {k: v.clone() if k == "step" else v.to(dtype=p.dtype, device=p.device,
                                                             copy=True)
                        for k, v in saved.items()}
        options = {k: v for k, v in groups[0].items() if k != "params"}
        self.param_groups = [{**self.param_groups[0], **options, "params": self.params}]
        self.state = state
