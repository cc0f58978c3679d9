"""Rank, seed and device assignment under torchrun (logic only: runs on the CPU)."""

from __future__ import annotations

import pytest

from isaacgym_envs.distributed import assign_rank
from isaacgym_envs.utils.errors import ConfigError


def torchrun_env(rank: int, local_rank: int, world_size: int) -> dict[str, str]:
    return {"RANK": str(rank), "LOCAL_RANK": str(local_rank), "WORLD_SIZE": str(world_size)}


def test_single_process_keeps_seed_and_logs():
    a = assign_rank(42, multi_gpu=False, env={})
    assert (a.rank, a.world_size, a.seed, a.is_logger, a.device) == (0, 1, 42, True, "auto")


def test_two_nodes_of_two_gpus():
    ranks = [assign_rank(42, True, torchrun_env(r, r % 2, 4), num_visible_gpus=2) for r in range(4)]
    assert [a.device for a in ranks] == ["cuda:0", "cuda:1", "cuda:0", "cuda:1"]
    assert [a.seed for a in ranks] == [42, 43, 44, 45]  # distinct seeds: the ranks simulate different worlds
    assert [a.is_logger for a in ranks] == [True, False, False, False]


def test_missing_torchrun_variables():
    with pytest.raises(ConfigError, match="multi_gpu=True needs torchrun's RANK, LOCAL_RANK, WORLD_SIZE"):
        assign_rank(0, True, env={})


def test_more_processes_than_gpus():
    with pytest.raises(ConfigError, match="LOCAL_RANK=2 but only 2 GPUs are visible"):
        assign_rank(0, True, torchrun_env(2, 2, 3), num_visible_gpus=2)
