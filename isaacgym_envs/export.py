"""Export a trained policy for deployment: `python -m isaacgym_envs.export checkpoint=runs/<run>/nn/<Task>.pth`.

Writes the deterministic actor (observation normalizer folded in, actions clipped to [-1, 1] as rl_games' player
does) as ONNX and TorchScript, plus a JSON with the task, sizes and observation/action names, into
`<run_dir>/exported/` (or `export_dir=DIR`). For tasks that declare one (`deployment(cfg)`: Anymal, AnymalTerrain)
the JSON also holds what a robot's controller needs (observation recipe, default pose, PD gains, control period and
decimation), and for every task the noise and latency it was trained with: `python -m isaacgym_envs.sim2sim` reads
both. Input: `obs` (batch, num_obs), the observations the task returns
(already clipped to +-clipObservations). Output: `actions` (batch, num_actions).

The network comes from the run's own `config.yaml` (beside `nn/`) when there is one, else from `cfg/` composed with
`task=<the checkpoint's task>`; further `key=value` overrides apply to either.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import gymnasium
import numpy as np
import torch
from omegaconf import OmegaConf

from isaacgym_envs.api import compose
from isaacgym_envs.config import ValidatedConfig, validate_config
from isaacgym_envs.utils.errors import ConfigError

NORMALIZED_OBS_CLIP = 5.0  # rl_games' RunningMeanStd clamps normalized observations to +-5


class DeterministicActor(torch.nn.Module):
    """obs (B, num_obs) -> actions (B, num_actions): clamp((obs - mean) / sqrt(var + eps), +-5) -> MLP -> mu, clamped
    to [-1, 1] when the run clamped (rl_games' `clip_actions`, true unless the train config says false: Go1).

    The same float32 arithmetic as rl_games' `RunningMeanStd` (eval mode) and `PpoPlayerContinuous.get_action`
    with `is_deterministic=True`.
    """

    def __init__(self, model: torch.nn.Module, clip_unit: bool = True) -> None:
        super().__init__()
        self.clip_unit = clip_unit
        self.a2c_network = model.a2c_network
        num_obs = int(model.a2c_network.actor_mlp[0].in_features) if hasattr(model.a2c_network, "actor_mlp") else 0
        self.normalize = bool(getattr(model, "normalize_input", False))
        if self.normalize:
            rms = model.running_mean_std
            mean, var, eps = rms.running_mean.float(), rms.running_var.float(), rms.epsilon
            self.register_buffer("obs_mean", mean.clone())
            self.register_buffer("obs_std", torch.sqrt(var + eps))
        else:
            self.register_buffer("obs_mean", torch.zeros(num_obs))
            self.register_buffer("obs_std", torch.ones(num_obs))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        if self.normalize:
            obs = torch.clamp((obs - self.obs_mean) / self.obs_std, -NORMALIZED_OBS_CLIP, NORMALIZED_OBS_CLIP)
        mu = self.a2c_network({"obs": obs, "rnn_states": None})[0]
        return torch.clamp(mu, -1.0, 1.0) if self.clip_unit else mu


@dataclass
class ExportResult:
    onnx_path: str
    torchscript_path: str
    json_path: str
    max_abs_diff_torchscript: float  # vs rl_games' player on random observations
    max_abs_diff_onnx: float  # vs rl_games' player; nan without onnxruntime


def _layout_names(layout) -> list[str]:
    names = []
    for name, size in layout:
        names += [name] if size == 1 else [f"{name}[{i}]" for i in range(size)]
    return names


def observation_names(task_cls: type, num_obs: int) -> list[str]:
    """Named slices (`obs_layout` = ((name, size), ...)) where the task declares them, else `obs[i]`."""
    layout = getattr(task_cls, "obs_layout", None)
    if layout:
        names = _layout_names(layout)
        if len(names) == num_obs:
            return names
    return [f"obs[{i}]" for i in range(num_obs)]


def action_names(task_cls: type, num_actions: int) -> list[str]:
    """The actuated joints (`joint_names`, in actuator order) where the task declares them, else `action[i]`."""
    names = getattr(task_cls, "joint_names", None)
    if isinstance(names, (list, tuple)) and len(names) == num_actions:
        return list(names)
    return [f"action[{i}]" for i in range(num_actions)]


def training_noise(config: ValidatedConfig, task_cls: type, num_obs: int) -> dict:
    """The observation noise, action noise and latency the policy was trained with, per observation column: the
    task's own uniform noise (`observation_noise(cfg)`, AnymalTerrain's addNoise) and, with `randomize` on, the
    randomization's gaussian noise, action noise and latency."""
    from isaacgym_envs.randomization.perturbations import observation_std

    task = config.task
    rand = task.randomization
    uniform = task_cls.observation_noise(task) if hasattr(task_cls, "observation_noise") else [0.0] * num_obs
    gaussian = observation_std(rand.observation_noise, getattr(task_cls, "obs_slices", {}), num_obs, "cpu") \
        if task.randomize else None
    return {
        "observation_uniform_halfwidth": [float(v) for v in uniform],  # U(-w, w) added to each column
        "observation_gaussian_std": [0.0] * num_obs if gaussian is None else gaussian.tolist(),
        "action_latency_steps": rand.action_latency if task.randomize else 0,
        "action_noise_std": rand.action_noise_std if task.randomize else 0.0,  # gaussian, then clipped again
    }


def sizes_from_checkpoint(state: dict) -> tuple[int, int]:
    """(num_obs, num_actions) from the stored task identity, else from the weights' shapes."""
    info = state.get("task_info") or {}
    if "num_obs" in info and "num_actions" in info:
        return int(info["num_obs"]), int(info["num_actions"])
    weights = state["model"]
    try:
        num_obs = weights["running_mean_std.running_mean"].shape[0] if "running_mean_std.running_mean" in weights \
            else next(v for k, v in weights.items() if k.startswith("a2c_network.actor_mlp.") and v.ndim == 2).shape[1]
        num_actions = weights["a2c_network.mu.weight"].shape[0]
    except (KeyError, StopIteration):
        raise ConfigError("cannot tell the observation/action sizes of this checkpoint (no task_info, unknown "
                          "network layout)") from None
    return int(num_obs), int(num_actions)


def load_config(checkpoint: str, overrides: list[str], task_name: str | None) -> ValidatedConfig:
    """The run's saved config (+ overrides), or `cfg/` composed with the checkpoint's task (+ overrides)."""
    run_config = Path(checkpoint).resolve().parent.parent / "config.yaml"
    selects_task = any(o.split("=", 1)[0].lstrip("+~") in ("task", "train") for o in overrides)
    if run_config.is_file() and not selects_task:
        saved = OmegaConf.load(run_config)
        saved.pop("task_name", None)  # written by runs made before the key was dropped (it was never read)
        return validate_config(OmegaConf.merge(saved, OmegaConf.from_dotlist(overrides)))
    return compose(([f"task={task_name}"] if task_name and not selects_task else []) + overrides)


def build_player(checkpoint: str, config: ValidatedConfig, num_obs: int, num_actions: int):
    """rl_games' continuous player with the checkpoint's weights and normalizer, on the CPU, without an env."""
    from isaacgym_envs.rl.rlgames import TaskObserver, build_rlgames_params, make_runner

    with tempfile.TemporaryDirectory() as scratch:
        params = build_rlgames_params(config.train, task_name=config.task.name, num_envs=config.task.env.numEnvs,
                                      rl_device="cpu", seed=config.top.seed, run_dir=os.path.join(scratch, "run"),
                                      max_epochs=None, multi_gpu=False)
        runner = make_runner(params, TaskObserver())
    runner.params["config"]["env_info"] = {
        "observation_space": gymnasium.spaces.Box(-np.inf, np.inf, (num_obs,), np.float32),
        "action_space": gymnasium.spaces.Box(-1.0, 1.0, (num_actions,), np.float32),
        "agents": 1,
        "value_size": 1,
    }
    player = runner.create_player()
    player.restore(checkpoint)
    player.has_batch_dimension = True
    if player.is_rnn:
        raise ConfigError("exporting recurrent (RNN) policies is not supported")
    return player


def _export_onnx(actor: torch.nn.Module, example: torch.Tensor, path: str) -> None:
    """torch.export-based ONNX exporter with a dynamic batch; the legacy TorchScript exporter if that fails."""
    registration_log = logging.getLogger("torch.onnx._internal.exporter._registration")
    level = registration_log.level
    registration_log.setLevel(logging.ERROR)  # "torchvision is not installed. Skipping torchvision::nms" x4
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                batch = torch.export.Dim("batch", min=1)
                program = torch.onnx.export(actor, (example,), dynamo=True, input_names=["obs"],
                                            output_names=["actions"], dynamic_shapes=({0: batch},),
                                            external_data=False, verbose=False)
                program.save(path, external_data=False)
                return
            except Exception as error:  # exporter gaps differ between torch releases
                dynamo_error = error
            try:
                torch.onnx.export(actor, (example,), path, dynamo=False, input_names=["obs"], output_names=["actions"],
                                  dynamic_axes={"obs": {0: "batch"}, "actions": {0: "batch"}})
            except Exception as error:
                raise RuntimeError(f"ONNX export failed (torch.export: {dynamo_error}; legacy: {error})") from error
    finally:
        registration_log.setLevel(level)


def onnx_actions(path: str, obs: np.ndarray) -> np.ndarray:
    import onnxruntime

    session = onnxruntime.InferenceSession(path, providers=["CPUExecutionProvider"])
    return session.run(["actions"], {"obs": obs.astype(np.float32)})[0]


def export_policy(checkpoint: str, overrides: list[str] | None = None, export_dir: str | None = None,
                  check_samples: int = 256) -> ExportResult:
    """Write `<name>.onnx`, `<name>.pt` (TorchScript) and `<name>.json` for `checkpoint`; returns the paths and the
    largest action difference against rl_games' player on `check_samples` random observations."""
    from isaacgym_envs.rl.checkpoints import load_checkpoint

    loaded = load_checkpoint(checkpoint)  # one-line errors for missing / truncated / foreign files
    num_obs, num_actions = sizes_from_checkpoint(loaded.state)
    config = load_config(checkpoint, list(overrides or []), (loaded.identity or {}).get("name"))
    loaded.check_task(config.task.name)
    if list(config.task.env.observations) != ["state"]:
        raise ConfigError(f"export handles policies of state vectors; task {config.task.name} observes "
                          f"{', '.join(config.task.env.observations)} (task.env.observations)")
    player = build_player(checkpoint, config, num_obs, num_actions)
    clip_unit = bool(config.train.get("params", {}).get("config", {}).get("clip_actions", True))
    actor = DeterministicActor(player.model, clip_unit).eval()

    ckpt = Path(checkpoint).resolve()
    out = Path(export_dir) if export_dir else (ckpt.parent.parent / "exported" if ckpt.parent.name == "nn"
                                               else ckpt.parent / "exported")
    out.mkdir(parents=True, exist_ok=True)
    stem = ckpt.stem
    onnx_path, ts_path, json_path = (str(out / f"{stem}{ext}") for ext in (".onnx", ".pt", ".json"))

    generator = torch.Generator().manual_seed(0)
    obs = torch.randn(check_samples, num_obs, generator=generator) * 2.0
    with torch.no_grad():
        reference = player.get_action(obs.clone(), is_deterministic=True)
        with warnings.catch_warnings():  # torch 2.13 marks TorchScript deprecated; it is still the C++ deploy path
            warnings.simplefilter("ignore", DeprecationWarning)
            traced = torch.jit.trace(actor, obs[:1], check_trace=False)
            traced.save(ts_path)
            ts_diff = float((torch.jit.load(ts_path)(obs) - reference).abs().max())
    _export_onnx(actor, obs[:2], onnx_path)
    try:
        onnx_diff = float(np.abs(onnx_actions(onnx_path, obs.numpy()) - reference.numpy()).max())
    except ImportError:
        onnx_diff = float("nan")

    cls = config.task_class
    env = config.task.env
    meta = {
        "task": config.task.name,
        "checkpoint": str(ckpt),
        "num_obs": num_obs,
        "num_actions": num_actions,
        "observation_names": observation_names(cls, num_obs),
        "action_names": action_names(cls, num_actions),
        "inputs": {"obs": ["batch", num_obs]},
        "outputs": {"actions": ["batch", num_actions]},
        "observation_clip": env.clipObservations,  # the task clips observations to +-this before the policy
        # what the actor outputs; the task then clips to +-clipActions (deployment.action_clip)
        "action_range": [-1.0, 1.0] if clip_unit else [-env.clipActions, env.clipActions],
        "normalization": "folded in" if actor.normalize else "none",
        "control_dt_s": config.task.sim.dt * env.controlFrequencyInv,
        "files": {"onnx": os.path.basename(onnx_path), "torchscript": os.path.basename(ts_path)},
        "observation_slices": {name: [cut.start, cut.stop] for name, cut in getattr(cls, "obs_slices", {}).items()},
        "training_physics": config.task.sim.physics,
        "training_noise": training_noise(config, cls, num_obs),
    }
    if hasattr(cls, "deployment"):
        meta["deployment"] = cls.deployment(config.task)
    tmp = json_path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(meta, f, indent=2)
    os.replace(tmp, json_path)
    return ExportResult(onnx_path, ts_path, json_path, ts_diff, onnx_diff)


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    checkpoint, export_dir, overrides = "", None, []
    for arg in args:
        key, _, value = arg.partition("=")
        if key == "checkpoint":
            checkpoint = value
        elif key == "export_dir":
            export_dir = value
        else:
            overrides.append(arg)
    try:
        if not checkpoint:
            raise ConfigError("usage: python -m isaacgym_envs.export checkpoint=PATH [export_dir=DIR] [overrides]")
        result = export_policy(checkpoint, overrides, export_dir)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(f"exported: {result.onnx_path}\nexported: {result.torchscript_path}\nexported: {result.json_path}")
    print(f"max |action difference| vs the rl_games player on random observations: "
          f"TorchScript {result.max_abs_diff_torchscript:.2e}, ONNX {result.max_abs_diff_onnx:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
