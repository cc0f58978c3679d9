"""What `step` and `reset` hand the learner: the obs dict and its spaces, from the state vector and the cameras.

`task.env.observations` lists the entries ("state", "<camera>/rgb", ...). With the state alone the dict is IsaacGymEnvs'
`{"obs": (N, num_obs)}`; with images each entry is one part of a dict observation (rl_games reads both). Images are
the renderer's own tensors, not copies, unless the RL device differs.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import gymnasium
import numpy as np
import torch


def layout_slices(layout: tuple[tuple[str, int], ...]) -> Mapping[str, slice]:
    """Read-only name -> columns of consecutive (name, size) blocks."""
    slices, start = {}, 0
    for name, size in layout:
        slices[name] = slice(start, start + size)
        start += size
    return MappingProxyType(slices)


class ObservationAssembler:
    """Builds the obs dict (clipped, on the RL device) and its gymnasium spaces; `cameras` is the task's
    CameraSensors, or None without cameras."""

    def __init__(self, entries: list[str], num_obs: int, num_states: int, clip_obs: float, cameras,
                 rl_device: torch.device) -> None:
        self.entries = list(entries)
        self.clip_obs = clip_obs
        self.cameras = cameras
        self.rl_device = rl_device
        self.num_states = num_states
        self._keys = None if self.entries == ["state"] else self.keys()  # obs-dict key -> entry, fixed for the run
        self.state_observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (num_obs,), np.float32)
        self.state_space = gymnasium.spaces.Box(-np.inf, np.inf, (num_states,), np.float32)
        self.observation_space = self._observation_space()

    def obs_dict(self, obs_buf: torch.Tensor, states_buf: torch.Tensor) -> dict[str, torch.Tensor]:
        """New tensors each call: a learner may keep the last ones while it steps."""
        if self.entries == ["state"]:
            obs = {"obs": torch.clamp(obs_buf, -self.clip_obs, self.clip_obs).to(self.rl_device)}
        else:
            parts = {key: self._entry(entry, obs_buf) for key, entry in self._keys.items()}
            obs = {"obs": next(iter(parts.values())) if len(parts) == 1 else parts}
        if self.num_states > 0:
            obs["states"] = torch.clamp(states_buf, -self.clip_obs, self.clip_obs).to(self.rl_device)
        return obs

    def keys(self) -> dict[str, str]:
        """obs-dict key -> `task.env.observations` entry."""
        from isaacgym_envs.cameras import observation_key  # only camera tasks load the renderer's kernels

        return {observation_key(entry, self.entries): entry for entry in self.entries}

    def _entry(self, entry: str, obs_buf: torch.Tensor) -> torch.Tensor:
        """One part of the policy's observation: the clipped state vector or a camera image (the renderer's own
        tensor, not a copy, on the simulation device; copied only when the RL device differs)."""
        if entry == "state":
            return torch.clamp(obs_buf, -self.clip_obs, self.clip_obs).to(self.rl_device)
        camera, _, modality = entry.partition("/")
        return self.cameras.observation(camera, modality).to(self.rl_device)

    def _observation_space(self) -> gymnasium.spaces.Space:
        """A Box for one observation entry, a Dict of them for several (rl_games reads both)."""
        if self.entries == ["state"]:
            return self.state_observation_space
        spaces = {}
        for key, entry in self._keys.items():
            if entry == "state":
                spaces[key] = self.state_observation_space
            else:
                spaces[key] = self.cameras.observation_space(*entry.partition("/")[::2])
        return next(iter(spaces.values())) if len(spaces) == 1 else gymnasium.spaces.Dict(spaces)
