"""skrl 1.4's own IsaacGymEnvs wrapper drives our VecTask unchanged (run by tests/test_rl_libraries.py).

Runs in a subprocess with skrl 1.4.x first on PYTHONPATH (skrl 2, which dropped the wrapper, stays in the venv).
Prints one line `contract ok ...` on success; any failed check raises.

The one difference it bridges: skrl 1.4 converts an IsaacGymEnvs env's spaces with `import gym` and accepts legacy gym
spaces only (IsaacGymEnvs builds gym 0.23 ones); ours are gymnasium's (rl_games 1.6.5, rsl_rl and skrl 2 use
gymnasium), so gymnasium stands in for `gym` here, as it would for a user of skrl 1.4 without legacy gym.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium
import torch

sys.modules["gym"] = gymnasium  # see the module docstring
sys.path[:0] = [str(Path(__file__).resolve().parent.parent), str(Path(__file__).resolve().parent)]

import skrl  # noqa: E402
from skrl.agents.torch.ppo import PPO, PPO_DEFAULT_CONFIG  # noqa: E402
from skrl.envs.wrappers.torch import wrap_env  # noqa: E402
from skrl.memories.torch import RandomMemory  # noqa: E402
from skrl.trainers.torch import SequentialTrainer  # noqa: E402
from skrl.utils.model_instantiators.torch import deterministic_model, gaussian_model  # noqa: E402

from conftest import make_task  # noqa: E402

N, EPISODE = 8, 20  # short episodes, so that time-outs happen within the test


def main() -> None:
    assert skrl.__version__.startswith("1.4"), f"this test needs skrl 1.4.x first on the path, got {skrl.__version__}"
    task = make_task("Cartpole", N, episodeLength=EPISODE)
    env = wrap_env(task, wrapper="isaacgym-preview4", verbose=False)
    assert type(env).__name__ == "IsaacGymPreview3Wrapper"  # skrl maps preview 4 to its preview 3 wrapper
    assert env.num_envs == N and env.num_agents == 1 and env.device == torch.device("cpu")
    assert env.observation_space.shape == (4,) and env.action_space.shape == (1,) and env.state_space is None

    obs, info = env.reset()
    torch.manual_seed(0)  # the random actions below: the same rollout in every process
    assert obs.shape == (N, 4) and obs.dtype == torch.float32 and isinstance(info, dict)
    seen_timeout = seen_termination = False
    previous = obs
    for _ in range(3 * EPISODE):
        actions = torch.rand(N, 1) * 2 - 1
        obs, reward, terminated, truncated, info = env.step(actions)
        assert obs.shape == (N, 4) and reward.shape == (N, 1) and terminated.shape == truncated.shape == (N, 1)
        assert terminated.dtype == truncated.dtype == torch.bool
        assert obs.data_ptr() != previous.data_ptr(), "a step must return new observation tensors"
        assert bool((terminated | ~truncated).all()), "IsaacGymEnvs' dones include the time-outs"
        seen_timeout |= bool(truncated.any())
        seen_termination |= bool((terminated & ~truncated).any())
        previous = obs
    assert seen_timeout and seen_termination
    assert env.reset()[0] is env.reset()[0], "skrl resets an IsaacGymEnvs env once; later resets return the last obs"

    # skrl 1.4's PPO and trainer on the wrapped task: a few updates run and change the policy.
    models = {
        "policy": gaussian_model(env.observation_space, env.action_space, env.device, network=[
            {"name": "net", "input": "STATES", "layers": [16], "activations": "elu"}], output="ACTIONS"),
        "value": deterministic_model(env.observation_space, env.action_space, env.device, network=[
            {"name": "net", "input": "STATES", "layers": [16], "activations": "elu"}], output="ONE"),
    }
    for role, model in models.items():
        model.init_state_dict(role=role)  # skrl's instantiated models are lazy
    cfg = PPO_DEFAULT_CONFIG.copy()
    cfg.update(rollouts=8, learning_epochs=2, mini_batches=1)
    cfg["experiment"] = {**cfg["experiment"], "write_interval": 0, "checkpoint_interval": 0}
    agent = PPO(models=models, memory=RandomMemory(memory_size=8, num_envs=N, device=env.device), cfg=cfg,
                observation_space=env.observation_space, action_space=env.action_space, device=env.device)
    before = [p.detach().clone() for p in models["policy"].parameters()]
    trainer = SequentialTrainer(env=env, agents=agent, cfg={"timesteps": 32, "headless": True,
                                                             "disable_progressbar": True})
    trainer.train()
    after = list(models["policy"].parameters())
    assert any(not torch.equal(a, b) for a, b in zip(before, after)), "PPO did not update the policy"
    assert all(torch.isfinite(p).all() for p in after)
    task.close()
    print(f"contract ok: skrl {skrl.__version__} isaacgym-preview4 wrapper, {N} envs, PPO updates ran")


if __name__ == "__main__":
    main()
