"""Which GPU, seed and duties a process gets under `torchrun --nproc_per_node=N train.py multi_gpu=True`."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Mapping

from isaacgym_envs.utils.errors import ConfigError


@dataclass(frozen=True)
class RankAssignment:
    rank: int  # global rank across nodes
    local_rank: int  # rank on this node: the GPU index
    world_size: int
    device: str  # sim and RL device of this rank
    seed: int  # distinct per rank so the ranks' worlds differ
    is_logger: bool  # only rank 0 writes tensorboard, checkpoints, videos and the run config


def assign_rank(base_seed: int, multi_gpu: bool, env: Mapping[str, str] | None = None,
                num_visible_gpus: int | None = None) -> RankAssignment:
    """The assignment of this process from torchrun's RANK / LOCAL_RANK / WORLD_SIZE variables."""
    env = os.environ if env is None else env
    if not multi_gpu:
        return RankAssignment(0, 0, 1, "auto", base_seed, True)
    missing = [name for name in ("RANK", "LOCAL_RANK", "WORLD_SIZE") if name not in env]
    if missing:
        raise ConfigError(f"multi_gpu=True needs torchrun's {', '.join(missing)}; launch with "
                          f"`torchrun --nproc_per_node=<gpus> train.py multi_gpu=True ...`")
    rank, local_rank, world_size = int(env["RANK"]), int(env["LOCAL_RANK"]), int(env["WORLD_SIZE"])
    if num_visible_gpus is None:
        import torch

        num_visible_gpus = torch.cuda.device_count()
    if local_rank >= num_visible_gpus:
        raise ConfigError(f"LOCAL_RANK={local_rank} but only {num_visible_gpus} GPUs are visible; "
                          f"allowed: --nproc_per_node <= {num_visible_gpus}")
    return RankAssignment(rank, local_rank, world_size, f"cuda:{local_rank}", base_seed + rank, rank == 0)
