"""Regression guard: the control step never synchronises host and device (no .item(), .cpu(), nonzero(), bool())
and copies nothing from the host (no torch.tensor(...) of Python data): either would also break CUDA-graph capture.
"""

from __future__ import annotations

import contextlib

import pytest
import torch


@contextlib.contextmanager
def host_syncs_forbidden():
    """Make every tensor->host transfer raise while inside the block (the CPU stand-in for CUDA sync debug mode)."""
    def forbid(name):
        def raiser(*args, **kwargs):
            raise AssertionError(f"host sync in the step: Tensor.{name}")
        return raiser

    names = ["item", "cpu", "numpy", "tolist", "nonzero", "__bool__", "__int__", "__float__"]
    saved = {name: getattr(torch.Tensor, name) for name in names}
    module_names = ["nonzero", "tensor", "as_tensor", "from_numpy"]
    saved_module = {name: getattr(torch, name) for name in module_names}
    try:
        for name in names:
            setattr(torch.Tensor, name, forbid(name))
        for name in module_names:
            setattr(torch, name, forbid(name))
        yield
    finally:
        for name, fn in saved.items():
            setattr(torch.Tensor, name, fn)
        for name, fn in saved_module.items():
            setattr(torch, name, fn)


def test_guard_catches_a_sync():
    with pytest.raises(AssertionError, match="Tensor.item"):
        with host_syncs_forbidden():
            torch.zeros(2).sum().item()


@pytest.mark.parametrize("fixture", ["ant", "cartpole", "humanoid"])
def test_step_makes_no_host_sync(fixture, request):
    task = request.getfixturevalue(fixture)
    task.reset()
    actions = torch.rand(task.num_envs, task.num_actions) * 2 - 1
    task.progress_buf[0] = task.max_episode_length - 1  # include a reset in the guarded steps
    with host_syncs_forbidden():
        for _ in range(3):
            task.step(actions)
    assert task.progress_buf[0] == 2
