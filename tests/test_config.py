"""Bad configs stop before any work with one line naming the value and what is allowed."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from isaacgym_envs.api import compose_config
from isaacgym_envs.config import EnvConfig, TaskConfig, validate_config
from isaacgym_envs.config.validation import merge_into_schema
from isaacgym_envs.rl.rlgames import derive_minibatch_size
from isaacgym_envs.utils.errors import ConfigError

from conftest import make_task, run_train


def compose_cfg(*overrides: str):
    return compose_config(list(overrides))


def error_of(*overrides: str) -> str:
    with pytest.raises(ConfigError) as info:
        validate_config(compose_cfg(*overrides))
    return str(info.value)


def test_defaults_validate_for_every_task():
    for task in ("Cartpole", "Ant"):
        config = validate_config(compose_cfg(f"task={task}"))
        assert config.task.name == task
        assert config.train["params"]["config"]["name"] == task


def test_num_envs_overrides_task():
    assert validate_config(compose_cfg("task=Ant", "num_envs=12")).task.env.numEnvs == 12


@pytest.mark.parametrize("value", ["0", "-3"])
def test_non_positive_num_envs(value):
    assert error_of(f"num_envs={value}") == f"num_envs={value} is not allowed: it must be > 0"


def test_non_integer_num_envs():
    message = error_of("num_envs=abc")
    assert "num_envs" in message and "abc" in message


def test_non_positive_dt_and_substeps():
    # The range checks name the task file the values came from (the default task, Cartpole).
    assert error_of("task.sim.dt=0") == "task.sim.dt=0.0 is not allowed: it must be > 0 (cfg/task/Cartpole.yaml)"
    assert error_of("task.sim.substeps=-1") == ("task.sim.substeps=-1 is not allowed: it must be > 0 "
                                                "(cfg/task/Cartpole.yaml)")


def test_range_errors_name_a_task_file_outside_the_package(tmp_path):
    from isaacgym_envs import ASSETS_DIR, compose

    (tmp_path / "task").mkdir()
    shipped = ASSETS_DIR.parent / "cfg" / "task" / "Cartpole.yaml"
    (tmp_path / "task" / "MyCartpole.yaml").write_text(shipped.read_text())
    with pytest.raises(ConfigError) as info:
        compose(["task=MyCartpole", "train=CartpolePPO", "task.sim.dt=0"], config_dirs=[tmp_path])
    assert str(info.value).startswith("task.sim.dt=0.0 is not allowed: it must be > 0 ("), info.value
    assert "MyCartpole.yaml" in str(info.value), info.value


def test_misspelled_task_key_names_it_and_suggests():
    message = error_of("task=Ant", "+task.env.headingWieght=0.3")
    assert message.startswith("Unknown config key 'task.env.headingWieght' (cfg/task/Ant.yaml).")
    assert "Did you mean 'headingWeight'?" in message


def test_misspelled_top_level_key():
    assert "Unknown config key 'num_env'" in error_of("+num_env=5")


def test_misspelled_train_key():
    message = error_of("+train.params.config.learning_rat=1e-3")
    assert message == ("Unknown config key 'train.params.config.learning_rat' (cfg/train/CartpolePPO.yaml). "
                       "Did you mean 'learning_rate'?")


def test_unknown_task_lists_available():
    from isaacgym_envs.tasks import task_class

    available = ("Ant, Anymal, AnymalTerrain, Cartpole, CartpoleCamera, FrankaCabinet, FrankaCubeStack, G1, Go1, "
                 "Humanoid, ShadowHand")
    with pytest.raises(ConfigError, match=rf"^Unknown task 'Antt'. Did you mean 'Ant'\? Available: {available}$"):
        task_class("Antt")


def test_action_dim_must_match_actuators():
    with pytest.raises(ConfigError, match=r"task.env.numActions=3 does not match the 8 actuators .* allowed: 8"):
        make_task("Ant", 2, numActions=3)


def test_train_py_prints_one_line_and_exits_2():
    proc = run_train("num_envs=0")
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["error: num_envs=0 is not allowed: it must be > 0"]


def test_train_py_unknown_task():
    proc = run_train("task=Antt")
    assert proc.returncode == 2
    expected = ("error: Unknown task 'Antt'. Did you mean 'Ant'? Available: Ant, Anymal, AnymalTerrain, Cartpole, "
                "CartpoleCamera, FrankaCabinet, FrankaCubeStack, G1, Go1, Humanoid, ShadowHand")
    assert proc.stderr.strip().splitlines() == [expected]


@pytest.mark.parametrize("num_envs", [1, 7, 64, 100, 4096, 12345])
def test_minibatch_auto_divides_batch_for_any_num_envs(num_envs):
    size = derive_minibatch_size(num_envs, 16, "auto", 4)
    assert (num_envs * 16) % size == 0
    assert size <= num_envs * 16


def test_minibatch_auto_matches_isaacgymenvs_at_4096():
    assert derive_minibatch_size(4096, 16, "auto", 2) == 32768


def test_explicit_minibatch_that_does_not_divide_is_rejected():
    with pytest.raises(ConfigError, match="minibatch_size=1000 must divide num_envs \\* horizon_length = 1024"):
        derive_minibatch_size(64, 16, 1000, 2)


@dataclass
class _MyEnvConfig(EnvConfig):
    """A task's env schema with its own check, which forgets super().__post_init__()."""

    weight: float = 1.0

    def __post_init__(self) -> None:
        if self.weight < 0:
            raise ValueError(f"task.env.weight={self.weight} must be >= 0")  # a plain exception, not a ConfigError


@dataclass
class _MyTaskConfig(TaskConfig):
    name: str = "MyTask"
    env: _MyEnvConfig = field(default_factory=_MyEnvConfig)


def test_a_plain_exception_in_a_task_schemas_check_is_one_line():
    with pytest.raises(ConfigError) as info:
        merge_into_schema(_MyTaskConfig, {"env": {"weight": -1}}, "task", "cfg/task/MyTask.yaml")
    assert str(info.value) == "task (cfg/task/MyTask.yaml): task.env.weight=-1.0 must be >= 0"


def test_the_shared_env_checks_run_even_when_a_task_forgets_super_post_init():
    with pytest.raises(ConfigError, match=r"^task.env.episodeLength=0 is not allowed: it must be > 0"):
        merge_into_schema(_MyTaskConfig, {"env": {"episodeLength": 0}}, "task", "cfg/task/MyTask.yaml")
    assert merge_into_schema(_MyTaskConfig, {"env": {"weight": 2}}, "task", "x.yaml").env.weight == 2.0


def test_a_range_check_of_ones_own_task_stops_train_py_with_one_line(tmp_path):
    from conftest import ROOT

    cfg = ROOT / "examples" / "pendulum" / "cfg"
    done = run_train("task=Pendulum", "task.env.angleWeight=-1", f"hydra.run.dir={tmp_path / 'run'}",
                     flags=("-cd", str(cfg)), timeout=120)
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().splitlines() == ["error: task.env.angleWeight=-1.0 is not allowed: it must be >= 0 "
                                                "(examples/pendulum/cfg/task/Pendulum.yaml)"]
    assert not (tmp_path / "run").exists()
