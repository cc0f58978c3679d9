"""IsaacGymEnvs 1.5.1's own files (tests/isaacgymenvs_1_5_1/, unchanged) work here as a user moving over brings them:
its train and task YAMLs dropped into `cfg/` under new names, `experiment=` names, `make()` calls and its README
example (docs/coming-from-isaacgymenvs.md). Command-line overrides only shrink the runs to CPU sizes, as a user
trying a config on a laptop would."""

from __future__ import annotations

import inspect
import re
import shutil
from pathlib import Path

import pytest
import torch

from conftest import ROOT, run_train

IGE = ROOT / "tests" / "isaacgymenvs_1_5_1"
IGE_TRAIN = ["AntPPO", "HumanoidPPO", "ShadowHandPPO", "ShadowHandPPOLSTM", "ShadowHandPPOAsymm",
             "ShadowHandPPOAsymmLSTM", "CartpolePPO", "AnymalPPO", "FrankaCabinetPPO", "FrankaCubeStackPPO",
             "AnymalTerrainPPO"]
IGE_TASKS = ["Ant", "Humanoid", "ShadowHand", "Anymal"]  # Anymal's two: tests/test_anymal.py trains with them
# no randomization_params (AnymalTerrain: its friction, pushes and noise are env.learn keys); tests/test_franka*.py and
# tests/test_anymal_terrain.py run them
IGE_TASKS_UNRANDOMIZED = ["FrankaCabinet", "FrankaCubeStack", "AnymalTerrain"]


def ige_config_dir(tmp_path: Path) -> Path:
    """A user's config folder outside the package: IsaacGymEnvs' files under new names (train/IgeAntPPO.yaml,
    task/IgeAnt.yaml), a copy that a test may edit."""
    cfg = tmp_path / "my_cfg"
    shutil.copytree(IGE / "cfg", cfg)
    return cfg


def test_the_copies_are_isaacgymenvs_1_5_1_files():
    import hashlib

    sums = dict(reversed(line.split()) for line in (IGE / "SHA256SUMS").read_text().splitlines())
    assert len(sums) == len(IGE_TRAIN) + len(IGE_TASKS) + len(IGE_TASKS_UNRANDOMIZED) + 1
    for path, digest in sums.items():  # unchanged since they were compared with IsaacGymEnvs' own
        assert hashlib.sha256((IGE / path).read_bytes()).hexdigest() == digest, path
    readme = (IGE / "README.md").read_text()
    assert "aeed298638a1f7b5421b38f5f3cc2d1079b6d9c3" in readme and "BSD 3-Clause" in readme
    assert (IGE / "LICENSE.txt").read_text().startswith("BSD 3-Clause License")
    for name in IGE_TRAIN:  # IsaacGymEnvs' own checkpoint plumbing and names, as shipped there
        text = (IGE / "cfg" / "train" / f"Ige{name}.yaml").read_text()
        assert "load_checkpoint: ${if:${...checkpoint},True,False}" in text and "${resolve_default:" in text, name
    for name in IGE_TASKS:
        text = (IGE / "cfg" / "task" / f"Ige{name}.yaml").read_text()
        assert "numEnvs: ${resolve_default:" in text and "physx:" in text and "randomization_params:" in text, name
    for name in IGE_TASKS_UNRANDOMIZED:
        text = (IGE / "cfg" / "task" / f"Ige{name}.yaml").read_text()
        assert "numEnvs: ${resolve_default:" in text and "physx:" in text, name


# -- train YAMLs, task YAMLs, experiment names: train, play back ------------------------------------------------------
def test_ant_files_train_and_play_back_from_runs_experiment_nn_experiment_pth(tmp_path):
    """IsaacGymEnvs' AntPPO.yaml dropped into the package's cfg/train/ and its Ant.yaml into a `-cd` folder, both
    under new names; `experiment=my_ant` gives runs/my_ant/nn/my_ant.pth, which its playback line plays."""
    cd = ("-cd", str(ige_config_dir(tmp_path)))
    dropped = ROOT / "cfg" / "train" / "IgeTestAntPPO.yaml"
    shutil.copy(IGE / "cfg" / "train" / "IgeAntPPO.yaml", dropped)
    runs = tmp_path / "runs"
    tiny = ["num_envs=8", "task.env.episodeLength=8", "train.params.config.minibatch_size=64"]
    try:
        proc = run_train("task=IgeAnt", "train=IgeTestAntPPO", "experiment=my_ant", "max_iterations=3",
                         "train.params.config.save_best_after=1", *tiny, f"hydra.run.dir={runs / 'my_ant_1'}",
                         flags=cd)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
        assert "training finished: 3 epochs" in proc.stdout
        task_file = str(tmp_path / "my_cfg" / "task" / "IgeAnt.yaml")
        assert f"note: task.sim.physx ({task_file}) is ignored here: PhysX only" in proc.stdout
        assert f"note: task.env.asset ({task_file}) is ignored here" in proc.stdout
        assert "load_checkpoint" not in proc.stdout  # derived from checkpoint='', as there: nothing to say
        best = runs / "my_ant" / "nn" / "my_ant.pth"  # IsaacGymEnvs' layout, through the runs/<experiment> link
        assert best.is_file() and (runs / "my_ant").is_symlink()
        assert (runs / "my_ant_1" / "nn" / "last_my_ant_ep_3.pth").exists() or any(
            p.name.startswith("last_my_ant_ep_3") for p in (runs / "my_ant_1" / "nn").iterdir())
        play = run_train("task=IgeAnt", "train=IgeTestAntPPO", "test=True", f"checkpoint={best}", "test_steps=16",
                         *tiny, f"hydra.run.dir={tmp_path / 'play'}", flags=cd)
        assert play.returncode == 0, play.stderr[-3000:]
        assert re.search(r"^playback: \d+ episodes finished in 16 steps x 8 envs", play.stdout, re.M), play.stdout
        assert "load_checkpoint" not in play.stdout and "load_path" not in play.stdout  # both = checkpoint
    finally:
        dropped.unlink()


@pytest.mark.parametrize("task,train,extra", [
    ("IgeHumanoid", "IgeHumanoidPPO", ["train.params.config.minibatch_size=64"]),
    ("IgeShadowHand", "IgeShadowHandPPO", ["train.params.config.minibatch_size=32"]),
    ("ShadowHand", "IgeShadowHandPPOLSTM", ["train.params.config.minibatch_size=64"]),
    ("ShadowHand", "IgeShadowHandPPOAsymm", ["task.env.asymmetric_observations=True",
                                             "train.params.config.minibatch_size=32",
                                             "train.params.config.central_value_config.minibatch_size=32"]),
    ("ShadowHand", "IgeShadowHandPPOAsymmLSTM", ["task.env.asymmetric_observations=True",
                                                 "train.params.config.minibatch_size=64",
                                                 "train.params.config.central_value_config.minibatch_size=64"]),
])
@pytest.mark.slow
def test_humanoid_and_shadow_hand_files_train(tmp_path, task, train, extra):
    """IsaacGymEnvs' Humanoid and ShadowHand train YAMLs (PPO, LSTM, asymmetric, asymmetric LSTM) train a few epochs,
    with its task YAMLs or ours; the recurrent policies play back (their LSTM state kept per world)."""
    run_dir, cd = tmp_path / "run", ("-cd", str(ige_config_dir(tmp_path)))
    proc = run_train(f"task={task}", f"train={train}", "num_envs=4", "max_iterations=2", *extra,
                     f"hydra.run.dir={run_dir}", flags=cd)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "training finished: 2 epochs" in proc.stdout
    checkpoint = next(run_dir.glob("nn/last_*_ep_2*.pth"))
    if "LSTM" in train:
        play = run_train(f"task={task}", f"train={train}", "num_envs=4", *extra, "test=True", "test_steps=12",
                         f"checkpoint={checkpoint}", "task.env.episodeLength=5", flags=cd)
        assert play.returncode == 0, play.stderr[-3000:]
        assert re.search(r"^playback: \d+ episodes finished in 12 steps x 4 envs; mean episode reward", play.stdout,
                         re.M), play.stdout[-2000:]
        assert re.search(r"^note: train.params.config.player.games_num=\d+ \(.*IgeShadowHandPPO\w*LSTM.yaml\) is "
                         r"ignored here: playback runs test_steps control steps", play.stdout, re.M), play.stdout


def test_recurrent_playback_zeroes_the_state_of_finished_worlds():
    from types import SimpleNamespace

    from isaacgym_envs.rl.playback import RnnStateReset

    class Env:
        task = SimpleNamespace(num_envs=3)

        def reset(self):
            return {"obs": torch.zeros(3, 1)}

        def step(self, actions):
            return {"obs": torch.zeros(3, 1)}, torch.zeros(3), torch.tensor([True, False, True]), {}

    player = SimpleNamespace(init_rnn=lambda: setattr(player, "states", [torch.ones(1, 3, 2), torch.ones(1, 3, 2)]))
    env = RnnStateReset(Env(), player)
    env.reset()
    assert player.batch_size == 3 and player.states[0].shape == (1, 3, 2)
    env.step(torch.zeros(3, 1))
    for state in player.states:
        assert state[0, :, 0].tolist() == [0.0, 1.0, 0.0]


def test_cartpole_file_trains_and_resumes_through_checkpoint(tmp_path):
    """IsaacGymEnvs' CartpolePPO.yaml: load_checkpoint/load_path follow `checkpoint=` as there, so a resume works;
    a load_path set by hand to another file is noted as ignored (rl_games 1.6 reads neither)."""
    cd = ("-cd", str(ige_config_dir(tmp_path)))
    tiny = ["task=Cartpole", "train=IgeCartpolePPO", "num_envs=16", "train.params.config.minibatch_size=128"]
    first = run_train(*tiny, "max_iterations=2", f"hydra.run.dir={tmp_path / 'first'}", flags=cd)
    assert first.returncode == 0, first.stderr[-3000:]
    checkpoint = next((tmp_path / "first" / "nn").glob("last_Cartpole_ep_2*.pth"))
    again = run_train(*tiny, "max_iterations=4", f"checkpoint={checkpoint}", "train.params.load_path=elsewhere.pth",
                      f"hydra.run.dir={tmp_path / 'again'}", flags=cd)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "epoch 3/4 |" in again.stdout and "epoch 1/4 |" not in again.stdout
    assert "note: train.params.load_path=elsewhere.pth (" in again.stdout and "pass checkpoint=PATH" in again.stdout


# -- task YAMLs: what maps ---------------------------------------------------------------------------------------------
def test_task_yaml_keys_map_onto_the_schema(tmp_path):
    from isaacgym_envs.api import compose

    cfg = ige_config_dir(tmp_path)
    text = (cfg / "task" / "IgeAnt.yaml").read_text()
    for old, new in (("headingWeight: 0.5", "headingWeight: 0.7"), ("episodeLength: 1000", "episodeLength: 321"),
                     ("clipActions: 1.0", "clipActions: 0.9"), ("controlFrequencyInv: 1", "controlFrequencyInv: 2"),
                     ("dt: 0.0166", "dt: 0.01"), ("substeps: 2", "substeps: 3"),
                     ("deathCost: -2.0", "deathCost: -3.0")):
        assert old in text
        text = text.replace(old, new)
    (cfg / "task" / "IgeAnt.yaml").write_text(text)
    ant = compose(["task=IgeAnt", "randomize=True"], [cfg])
    env, sim = ant.task.env, ant.task.sim
    assert (env.headingWeight, env.episodeLength, env.clipActions, env.controlFrequencyInv, env.deathCost) == (
        0.7, 321, 0.9, 2, -3.0)
    assert (sim.dt, sim.substeps, env.numEnvs, ant.task.randomize) == (0.01, 3, 4096, True)
    rand = ant.task.randomization
    on = {name for name, p in rand.physics.items() if p.enabled}
    assert on == {"mass", "damping"}  # what Ant.yaml lists; our other defaults are off
    assert rand.physics["mass"].range == [0.5, 1.5] and rand.physics["mass"].distribution == "uniform"
    assert not rand.push.enabled and rand.action_latency == 0
    assert rand.observation_noise.std == 0.002 and rand.action_noise_std == 0.02
    assert compose(["task=IgeAnt"], [cfg]).task.randomize is False  # its `task.randomize: False`

    humanoid = compose(["task=IgeHumanoid", "num_envs=4"], [cfg]).task
    gravity, friction = humanoid.randomization.physics["gravity"], humanoid.randomization.physics["friction"]
    # gaussian [mean 0, std 0.4] -> our [low, high] = mean -+ 2 std; linear schedule; redrawn every `frequency`
    assert (gravity.range, gravity.distribution, gravity.operation) == ([-0.8, 0.8], "gaussian", "additive")
    assert (gravity.schedule_steps, gravity.resample_interval) == (3000, 600)
    assert friction.range == [0.7, 1.3] and friction.schedule_steps == 3000 and humanoid.env.numEnvs == 4
    hand = compose(["task=IgeShadowHand", "num_envs=4"], [cfg]).task
    assert hand.sim.substeps == 2 and hand.env.episodeLength == 600 and hand.env.reachGoalBonus == 250
    gain = hand.randomization.physics["actuator_gain"]  # dof stiffness = the position servos' kp
    assert gain.enabled and gain.range == [0.75, 1.5] and gain.distribution == "loguniform"


def test_task_yaml_values_without_an_equivalent_are_errors_naming_the_file(tmp_path):
    from isaacgym_envs.api import compose
    from isaacgym_envs.utils.errors import ConfigError

    cfg = ige_config_dir(tmp_path)
    hand = cfg / "task" / "IgeShadowHand.yaml"
    where = re.escape(str(hand))
    for old, new, message in (
            ("useRelativeControl: False", "useRelativeControl: True",
             rf"^task.env.useRelativeControl=True \({where}\) is not supported here: only False"),
            ('objectType: "block"', 'objectType: "pen"', rf"^task.env.objectType=pen \({where}\) is not supported"),
            ("gravity: [0.0, 0.0, -9.81]", "gravity: [0.0, 0.0, -3.7]", rf"^task.sim.gravity=\[0.0, 0.0, -3.7\] "
                                                                       rf"\({where}\) is not supported here")):
        original = hand.read_text()
        hand.write_text(original.replace(old, new))
        with pytest.raises(ConfigError, match=message):
            compose(["task=IgeShadowHand"], [cfg])
        hand.write_text(original)


def test_randomized_isaacgymenvs_ant_varies_mass_per_world(tmp_path):
    from isaacgym_envs.api import make

    env = make(0, "IgeAnt", 4, "cpu", "cpu", overrides=["randomize=True"], config_dirs=[ige_config_dir(tmp_path)])
    try:
        env.reset()
        mass = env.sim.model_field("body_mass")  # (worlds, bodies): batched because Ant.yaml randomizes it
        assert mass.shape[0] == 4 and not torch.allclose(mass[0], mass[1])
        friction = env.sim.model_field("geom_friction")  # not listed there: one shared row
        assert friction.shape[0] == 1 or torch.equal(friction[0], friction[-1])
    finally:
        env.close()


def test_randomized_isaacgymenvs_shadow_hand_scales_servo_gains_per_world():
    """Its dof stiffness range becomes the position servos' gain; its mass range passes the model check although
    the hand model has a massless static body (floor0), which scaling leaves at 0."""
    from isaacgym_envs.api import make

    env = make(0, "IgeShadowHand", 2, "cpu", "cpu", overrides=["randomize=True"], config_dirs=[IGE / "cfg"])
    try:
        env.reset()
        gain = env.sim.model_field("actuator_gainprm")[..., 0]  # (worlds, actuators)
        assert gain.shape[0] == 2 and not torch.allclose(gain[0], gain[1])
        assert env.mj_model.body_mass[1:].min() == 0.0
    finally:
        env.close()


# -- errors name the file ---------------------------------------------------------------------------------------------
def test_errors_name_the_chosen_file_in_and_outside_the_package(tmp_path):
    from isaacgym_envs.api import compose
    from isaacgym_envs.utils.errors import ConfigError

    cfg = ige_config_dir(tmp_path)
    train = cfg / "train" / "IgeAntPPO.yaml"
    train.write_text(train.read_text().replace("gamma: 0.99", "gama: 0.99"))
    with pytest.raises(ConfigError, match=rf"^Unknown config key 'train.params.config.gama' \({re.escape(str(train))}"
                                          r"\). Did you mean 'gamma'\?$"):
        compose(["task=Ant", "train=IgeAntPPO"], [cfg])
    task = cfg / "task" / "IgeAnt.yaml"
    task.write_text(task.read_text().replace("headingWeight: 0.5", "headingWeight: fast"))
    with pytest.raises(ConfigError, match=rf"^Bad value for 'task.env.headingWeight' \({re.escape(str(task))}\)"):
        compose(["task=IgeAnt", "train=AntPPO"], [cfg])
    task.write_text(task.read_text().replace("headingWeight: fast", "headingWeight: ${no_such_resolver:1}"))
    with pytest.raises(ConfigError, match=rf"^Bad value for 'task.env.headingWeight' \({re.escape(str(task))}\): "
                                          r"Unsupported interpolation type no_such_resolver"):
        compose(["task=IgeAnt", "train=AntPPO"], [cfg])
    with pytest.raises(ConfigError, match=rf"^Unknown config key 'task.env.speed' \({re.escape(str(task))}\)"):
        compose(["task=IgeAnt", "train=AntPPO", "task.env.speed=3"], [cfg])
    dropped = ROOT / "cfg" / "train" / "IgeTestBadPPO.yaml"  # in the package: named as the user sees it there
    dropped.write_text(train.read_text())
    try:
        with pytest.raises(ConfigError, match=r"^Unknown config key 'train.params.config.gama' "
                                              r"\(cfg/train/IgeTestBadPPO.yaml\)"):
            compose(["task=Ant", "train=IgeTestBadPPO"])
        proc = run_train("task=Cartpole", "train=IgeTestBadPPO")
        assert proc.returncode == 2 and proc.stderr.strip().splitlines() == [
            "error: Unknown config key 'train.params.config.gama' (cfg/train/IgeTestBadPPO.yaml). Did you mean "
            "'gamma'?"], proc.stderr[-2000:]
    finally:
        dropped.unlink()


# -- make() ------------------------------------------------------------------------------------------------------------
def test_make_has_isaacgymenvs_signature_plus_our_keywords():
    import isaacgym_envs

    ige = ["seed", "task", "num_envs", "sim_device", "rl_device", "graphics_device_id", "headless", "multi_gpu",
           "virtual_screen_capture", "force_render", "cfg"]
    params = inspect.signature(isaacgym_envs.make).parameters
    assert list(params)[:11] == ige and list(params)[11:] == ["overrides", "config_dirs"]
    defaults = {name: params[name].default for name in ige[5:]}
    assert defaults == {"graphics_device_id": -1, "headless": False, "multi_gpu": False,
                        "virtual_screen_capture": False, "force_render": True, "cfg": None}
    assert all(params[name].kind is inspect.Parameter.KEYWORD_ONLY for name in ("overrides", "config_dirs"))


def test_make_positional_call_cfg_and_ignored_arguments(capsys):
    import isaacgym_envs
    from isaacgym_envs.api import compose_config

    env = isaacgym_envs.make(3, "Cartpole", 4, "cpu", "cpu", 0, True, False, True, False)
    try:
        assert env.num_envs == 4 and env.num_obs == 4
    finally:
        env.close()
    out = capsys.readouterr().out
    for key in ("graphics_device_id=0", "virtual_screen_capture=True", "force_render=False"):
        assert f"note: make({key}) is ignored here: " in out, out
    assert "make(multi_gpu" not in out  # given its default: nothing to say
    for hydra_node in (False, True):
        composed = compose_config(["task=Cartpole", "task.env.episodeLength=50"], return_hydra_config=hydra_node)
        env = isaacgym_envs.make(seed=0, task="Cartpole", num_envs=2, sim_device="cpu", rl_device="cpu", cfg=composed)
        try:
            assert env.num_envs == 2 and env.max_episode_length == 50
        finally:
            env.close()


def test_isaacgymenvs_readme_example_runs_with_only_the_import_changed():
    """Its README's block with `import isaacgym` / `import isaacgymenvs` replaced by `import isaacgym_envs as
    isaacgymenvs`. Without CUDA here, its "cuda:0" devices become "cpu" (on a GPU machine it runs as it is)."""
    code = (IGE / "readme_example.txt").read_text()
    assert code.startswith("import isaacgym\nimport isaacgymenvs\n")
    code = code.replace("import isaacgym\nimport isaacgymenvs\n", "import isaacgym_envs as isaacgymenvs\n")
    if not torch.cuda.is_available():
        code = code.replace("cuda:0", "cpu")
    scope: dict = {}
    exec(compile(code, "isaacgymenvs README", "exec"), scope)
    envs = scope["envs"]
    try:
        assert envs.num_envs == 2000 and scope["random_actions"].shape == (2000, 8)
        assert scope["obs"]["obs"].shape == (2000, 60)
    finally:
        envs.close()
