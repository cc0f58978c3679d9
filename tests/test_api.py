"""One path from config to task: `isaacgym_envs.compose` / `make`, one source of defaults, tasks from outside the
package, IsaacGymEnvs' command-line keys, and the mistakes train.py reports before it makes a run dir."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf

from conftest import ROOT, run_train

PENDULUM_CFG = ROOT / "examples" / "pendulum" / "cfg"


# -- one source of defaults -------------------------------------------------------------------------------------------
def schema_drift(path: Path, default: object) -> list[str]:
    """Keys of the YAML at `path` whose value differs from the schema default `default` (a dataclass instance), unless
    their line says `# override`. Interpolations (`${...}`) and keys the schema's dicts do not name are skipped."""
    text = path.read_text()
    lines = text.splitlines()
    found: list[str] = []

    def walk(node: yaml.MappingNode, values: dict, default: object, prefix: str) -> None:
        for key_node, value_node in node.value:
            key = key_node.value
            if key in ("defaults", "hydra", "class"):
                continue
            where = f"{path.name}:{key_node.start_mark.line + 1} {prefix}{key}"
            if dataclasses.is_dataclass(default):
                if not hasattr(default, key):
                    found.append(f"{where}: not in the schema")
                    continue
                expected = getattr(default, key)
            elif key in default:
                expected = default[key]
            else:
                continue
            value = values[key]
            if isinstance(value_node, yaml.MappingNode) and (dataclasses.is_dataclass(expected)
                                                            or isinstance(expected, dict)):
                walk(value_node, value, expected, f"{prefix}{key}.")
            elif not (isinstance(value, str) and "${" in value) and "# override" not in lines[key_node.start_mark.line]:
                if isinstance(expected, list):  # lists of dataclasses (task.env.cameras) compare as dicts
                    expected = [dataclasses.asdict(e) if dataclasses.is_dataclass(e) else e for e in expected]
                if value != expected:
                    found.append(f"{where}: YAML {value!r}, schema {expected!r}")

    walk(yaml.compose(text), OmegaConf.to_container(OmegaConf.load(path), resolve=False), default, "")
    return found


def shipped_yamls():
    import isaacgym_envs.tasks  # noqa: F401  (registers the shipped tasks)
    from isaacgym_envs.config import TopLevelConfig
    from isaacgym_envs.registry import TASKS, task_class

    yield ROOT / "cfg" / "config.yaml", TopLevelConfig()
    for name in TASKS:
        yield ROOT / "cfg" / "task" / f"{name}.yaml", task_class(name).config_class()
    from examples.pendulum.pendulum import PendulumTaskConfig

    yield PENDULUM_CFG / "task" / "Pendulum.yaml", PendulumTaskConfig()


def test_yaml_values_equal_their_schema_defaults_unless_marked_override():
    drift = [line for path, default in shipped_yamls() for line in schema_drift(path, default)]
    assert drift == []


def test_drift_check_catches_a_changed_default_and_honours_the_marker(tmp_path):
    from isaacgym_envs.tasks.ant import AntTaskConfig

    drifted = tmp_path / "Ant.yaml"
    drifted.write_text("name: Ant\nsim:\n  dt: 0.016666666666666666\n  substeps: 2\n")  # the old SimConfig value
    assert schema_drift(drifted, AntTaskConfig()) == ["Ant.yaml:3 sim.dt: YAML 0.016666666666666666, schema 0.0166"]
    drifted.write_text("name: Ant\nsim:\n  dt: 0.016666666666666666  # override: 60 Hz\n")
    assert schema_drift(drifted, AntTaskConfig()) == []


def test_shipped_configs_run_isaacgymenvs_dt():
    from isaacgym_envs import compose

    assert compose(["task=Ant"]).task.sim.dt == compose(["task=Cartpole"]).task.sim.dt == 0.0166
    assert compose(["task=Humanoid"]).task.sim.dt == 1 / 60  # HumanoidSimConfig: its shipped policy's rate


# -- the API ----------------------------------------------------------------------------------------------------------
def test_import_is_light():
    code = "import sys, isaacgym_envs; print(sorted(m for m in ('torch', 'hydra', 'warp') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_one_module_composes_configs():
    sources = [p for p in ROOT.rglob("*.py") if ".venv" not in p.parts and p.name != "test_api.py"]
    users = sorted(str(p.relative_to(ROOT)) for p in sources if "initialize_config_dir" in p.read_text())
    assert users == ["isaacgym_envs/api.py"]


def test_docs_api_example_steps_an_env():
    """The example of docs/api.md, run as written (on the CPU)."""
    text = (ROOT / "docs" / "api.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    scope: dict = {}
    exec(compile(code, "docs/api.md", "exec"), scope)
    assert scope["total_reward"].shape == (16,)


def test_readme_python_example_steps_an_env():
    """The README's "From Python" block, run as written (on the CPU here: sim_device auto finds no CUDA)."""
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert scope["obs"].shape == (64, 60) and scope["rewards"].shape == (64,)  # a tensor, from step()'s obs dict
    assert scope["obs"] is scope["obs_dict"]["obs"]
    scope["env"].close()


def test_make_matches_isaacgymenvs_signature_and_overrides():
    import isaacgym_envs

    env = isaacgym_envs.make(task="Cartpole", num_envs=4, sim_device="cpu", rl_device="cpu", seed=3,
                             overrides=["task.env.episodeLength=50"])
    try:
        assert env.num_envs == 4 and env.max_episode_length == 50 and env.num_obs == 4
        assert env.obs_slices["pole_angle"] == slice(2, 3)
    finally:
        env.close()


# -- tasks from outside the package -----------------------------------------------------------------------------------
def test_example_task_outside_the_package_trains_and_plays_back(tmp_path):
    run_dir = tmp_path / "pendulum"
    cd = ("-cd", str(PENDULUM_CFG))
    proc = run_train("task=Pendulum", "num_envs=16", "max_iterations=3", "task.env.episodeLength=20",
                     "train.params.config.save_best_after=1", f"hydra.run.dir={run_dir}", flags=cd)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    best = run_dir / "nn" / "Pendulum.pth"
    assert best.is_file()
    play = run_train("task=Pendulum", "num_envs=4", "test=True", f"checkpoint={best}", "test_steps=40",
                     "task.env.episodeLength=20", f"hydra.run.dir={tmp_path / 'play'}", flags=cd)
    assert play.returncode == 0, play.stderr[-3000:]
    line = next(line for line in play.stdout.splitlines() if line.startswith("playback:"))
    assert line.startswith("playback: 8 episodes finished in 40 steps x 4 envs"), line
    assert not (tmp_path / "play").exists()  # a playback without videos writes nothing


def test_task_class_errors_are_one_line(tmp_path):
    from isaacgym_envs.api import compose
    from isaacgym_envs.utils.errors import ConfigError

    (tmp_path / "task").mkdir()
    for name, header in (("NoClass", ""), ("BadClass", "class: no_such_module:Task\n")):
        (tmp_path / "task" / f"{name}.yaml").write_text(f"{header}name: {name}\n")
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(tmp_path))}/task/NoClass.yaml names no task class: add "
                                          r"class: 'pkg.module:"):  # the file itself, outside the package
        compose(["task=NoClass", "train=CartpolePPO"], [tmp_path])
    with pytest.raises(ConfigError, match=r"^task.class='no_such_module:Task' .*: cannot import no_such_module"):
        compose(["task=BadClass", "train=CartpolePPO"], [tmp_path])
    with pytest.raises(ConfigError, match=r"^Unknown task 'Antt'. Did you mean 'Ant'\? Available: Ant, Anymal, "
                                          r"AnymalTerrain, BadClass, Cartpole, CartpoleCamera, FrankaCabinet, "
                                          r"FrankaCubeStack, G1, Go1, Humanoid, NoClass, ShadowHand$"):
        compose(["task=Antt"], [tmp_path])


# -- IsaacGymEnvs command lines ---------------------------------------------------------------------------------------
def test_isaacgymenvs_keys_seed_minus_one_and_seq_len(tmp_path):
    from isaacgym_envs.config import IGNORED_ISAACGYM_KEYS

    run_dir = tmp_path / "ige"
    ige = ["pipeline=gpu", "physics_engine=physx", "force_render=False", "graphics_device_id=0", "num_threads=4",
           "solver_type=1", "num_subscenes=4"]
    proc = run_train("task=Cartpole", "num_envs=16", "max_iterations=1", "seed=-1", "sigma=0.5",
                     "wandb_tags=[a,b]", "wandb_logcode_dir=.", "+train.params.config.seq_len=8", *ige,
                     f"hydra.run.dir={run_dir}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    for key, why in IGNORED_ISAACGYM_KEYS.items():
        assert f"is ignored here: {why}" in proc.stdout and f"note: {key}=" in proc.stdout, key
    picked = re.search(r"^seed=-1: picked seed (\d+) \(pass seed=\1 to repeat this run\)$", proc.stdout, re.M)
    assert picked, proc.stdout[-2000:]
    saved = OmegaConf.load(run_dir / "config.yaml")
    assert saved.seed == saved.train.params.seed == int(picked.group(1))
    assert saved.train.params.config.seq_length == 8 and "seq_len" not in saved.train.params.config
    assert list(saved.wandb_tags) == ["a", "b"] and saved.sigma == 0.5


def test_sigma_reaches_rl_games_and_is_noted_unused_in_playback():
    from isaacgym_envs.config import TopLevelConfig

    assert TopLevelConfig(sigma=0.5).notes() == []
    assert TopLevelConfig(sigma=0.5, test=True, checkpoint="x.pth").notes() == [
        "note: sigma=0.5 is ignored by test=True: playback uses the policy's mean action"]
    job = (ROOT / "isaacgym_envs" / "job.py").read_text()
    assert '"sigma": top.sigma' in job  # rl_games' Runner.run applies it (override_sigma) before training


def test_wandb_tags_and_logcode_dir_reach_wandb(tmp_path, monkeypatch):
    from isaacgym_envs.config import TopLevelConfig
    from isaacgym_envs.rl.wandb_logger import start_from_config

    calls: dict = {}

    class FakeRun:
        def log_code(self, root):
            calls["log_code"] = root

    fake = types.ModuleType("wandb")
    fake.init = lambda **kwargs: calls.update(init=kwargs) or FakeRun()
    monkeypatch.setitem(sys.modules, "wandb", fake)
    monkeypatch.setenv("WANDB_MODE", "offline")
    top = TopLevelConfig(wandb_activate=True, wandb_tags=["sweep", "ant"], wandb_logcode_dir=str(tmp_path))
    assert start_from_config(top, str(tmp_path / "run"), {}) is not None
    assert calls["init"]["tags"] == ["sweep", "ant"] and calls["log_code"] == str(tmp_path)


def test_config_errors_are_reported_before_any_run_dir(tmp_path):
    """Typos with and without `+`, and bad values: one line, exit 2, and no run dir under the working dir."""
    cases = {
        "max_iteration=2": "error: Unknown config key 'max_iteration' (command line or cfg/config.yaml). Did you mean "
                           "'max_iterations'? Allowed here: capture_video,",
        "+max_iteration=2": "error: Unknown config key 'max_iteration' (command line or cfg/config.yaml). Did you mean "
                            "'max_iterations'? Allowed here: capture_video,",
        "task.env.episodeLenght=100": "error: Unknown config key 'task.env.episodeLenght' (cfg/task/Cartpole.yaml). "
                                      "Did you mean 'episodeLength'? Allowed here: ",
        "num_envs=-5": "error: num_envs=-5 is not allowed: it must be > 0",
        "task=Antt": "error: Unknown task 'Antt'. Did you mean 'Ant'? Available: Ant, Anymal, "
                     "AnymalTerrain, Cartpole, CartpoleCamera, FrankaCabinet, FrankaCubeStack, G1, Go1, Humanoid, "
                     "ShadowHand",
        "test=True": "error: test=True needs checkpoint=PATH",
        "sim_device=gpu0": "error: sim_device='gpu0' is not a device; allowed: auto, cpu, cuda, cuda:N",
    }
    for arg, expected in cases.items():
        proc = subprocess.run([sys.executable, str(ROOT / "train.py"), arg], cwd=tmp_path, capture_output=True,
                              text=True, timeout=120)
        assert proc.returncode == 2, (arg, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(expected), (arg, lines)
    assert list(tmp_path.iterdir()) == []
    # The same one line for the typo with and without `+`.
    first, second = (subprocess.run([sys.executable, str(ROOT / "train.py"), arg], cwd=tmp_path,
                                    capture_output=True, text=True).stderr for arg in ("max_iteration=2",
                                                                                      "+max_iteration=2"))
    assert first == second
