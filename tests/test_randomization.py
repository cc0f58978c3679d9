"""Domain randomization: per-world physics drawn on reset, pushes, observation noise, action latency, bad configs.

One randomized Ant (friction, mass, damping and gravity batched: one extra compiled model configuration) serves
every test that steps; config checks need only the host MuJoCo model.
"""

from __future__ import annotations

import dataclasses

import mujoco
import pytest
import torch

from isaacgym_envs import ASSETS_DIR, compose
from isaacgym_envs.api import build_task, compose_config
from isaacgym_envs.config import (
    ObservationNoiseConfig,
    PushConfig,
    RandomizationConfig,
    RandomParamConfig,
    validate_config,
)
from isaacgym_envs.randomization import batch_sizes
from isaacgym_envs.utils.errors import ConfigError

from conftest import run_train
from test_no_host_sync import host_syncs_forbidden

N = 6
LATENCY = 2
OBS_STD = {(0, 12): 0.1, (12, 20): 0.3}
RANDOMIZATION = {
    "physics": {
        "friction": {"range": [0.5, 1.5]},
        "mass": {"range": [0.8, 1.2]},
        "damping": {"range": [0.5, 2.0], "distribution": "loguniform"},
        "gravity": {"range": [-1.0, 1.0], "operation": "additive", "resample_interval": 2, "schedule_steps": 8},
    },
    "push": {"enabled": True, "body": "torso", "force_range": [20.0, 50.0], "interval": 1000000, "duration": 3},
    "observation_noise": {"ranges": [[a, b, std] for (a, b), std in OBS_STD.items()]},
    "action_latency": LATENCY,
}


def ant_config(randomization: dict, randomize: bool = True, num_envs: int = N, physics: str = "warp"):
    """Ant's config with exactly `randomization` (built in Python: YAML physics entries merge into the defaults)."""
    config = compose(["task=Ant", f"num_envs={num_envs}", f"physics={physics}"])
    cfg = config.task
    values = dict(randomization, push=PushConfig(**randomization.get("push", {"enabled": False})),
                  observation_noise=ObservationNoiseConfig(**randomization.get("observation_noise", {})),
                  physics={k: RandomParamConfig(**v) for k, v in randomization.get("physics", {}).items()})
    values.setdefault("action_noise_std", 0.0)
    values.setdefault("action_latency", 0)
    task = dataclasses.replace(cfg, randomize=randomize, randomization=RandomizationConfig(**values))
    return dataclasses.replace(config, task=task)


@pytest.fixture(scope="module", params=["warp", "mujoco"])
def rant(request):
    """The randomized Ant on each engine (MuJoCo C: one MjModel per world)."""
    task = build_task(ant_config(RANDOMIZATION, physics=request.param), "cpu", "cpu", seed=0)
    task.reset()
    yield task
    task.close()


def randomizer_state(randomizer) -> dict[str, torch.Tensor]:
    """Every tensor of randomizer state that evolves over steps."""
    return {"step_count": randomizer.sampler.step_count, "push_force": randomizer.pushes.force,
            "push_left": randomizer.pushes.left, "push_since": randomizer.pushes.since,
            "action_history": randomizer.actions.history,
            **{f"drawn/{p.name}": p.drawn for p in randomizer.physics.params}}


def field(task, name: str) -> torch.Tensor:
    return task.sim.model_field(name).clone()


def test_friction_and_mass_differ_across_worlds_within_range(rant):
    m = rant.mj_model
    friction = field(rant, "geom_friction")[..., 0]
    mass, inertia = field(rant, "body_mass"), field(rant, "body_inertia")
    assert friction.shape == (N, m.ngeom) and mass.shape == (N, m.nbody)
    f_factor = friction / torch.tensor(m.geom_friction[:, 0], dtype=torch.float32)
    m_factor = mass[:, 1:] / torch.tensor(m.body_mass[1:], dtype=torch.float32)
    assert (f_factor >= 0.5 - 1e-6).all() and (f_factor <= 1.5 + 1e-6).all()
    assert (m_factor >= 0.8 - 1e-6).all() and (m_factor <= 1.2 + 1e-6).all()
    for values in (friction, mass[:, 1:], field(rant, "dof_damping")[:, 6:]):
        assert len({tuple(row.tolist()) for row in values}) == N  # every world has its own values
    nominal_inertia = torch.tensor(m.body_inertia[1:], dtype=torch.float32)
    torch.testing.assert_close(inertia[:, 1:], nominal_inertia * m_factor.unsqueeze(-1))  # scaled with the mass
    assert (mass[:, 0] == 0).all()  # the world body is left alone
    damping_free = field(rant, "dof_damping")[:, :6]
    assert (damping_free == 0).all()  # free-joint dofs are not damped


def test_physics_change_on_that_worlds_reset_only(rant):
    names = ("geom_friction", "body_mass", "body_inertia", "dof_damping")
    before = {name: field(rant, name) for name in names}
    mask = torch.zeros(N, dtype=torch.bool)
    mask[2] = True
    rant.reset_envs(mask)
    for name in names:
        after = field(rant, name)
        assert torch.equal(after[~mask], before[name][~mask]), name
        assert not torch.equal(after[mask], before[name][mask]), name


def test_off_keeps_the_nominal_shared_model():
    ant = build_task(ant_config(RANDOMIZATION, randomize=False), "cpu", "cpu", seed=0)  # MuJoCo Warp's batching
    assert ant.randomizer is None
    for name in ("geom_friction", "body_mass", "body_inertia", "dof_damping", "body_ipos", "gravity"):
        values = ant.sim.model_field(name)
        assert values.shape[0] == 1, name
        nominal = ant.mj_model.opt.gravity if name == "gravity" else getattr(ant.mj_model, name)
        torch.testing.assert_close(values[0], torch.tensor(nominal, dtype=torch.float32), rtol=0, atol=0)
    ant.close()


MODEL_FIELDS = ("geom_friction", "body_mass", "body_inertia", "dof_damping", "gravity")


def snapshot(task) -> dict:
    state = {name: field(task, name) for name in MODEL_FIELDS}
    state.update(qpos=task.sim.qpos.clone(), qvel=task.sim.qvel.clone(), ctrl=task.sim.ctrl.clone(),
                 generator=task.generator.get_state(), progress=task.progress_buf.clone())
    state.update({k: v.clone() for k, v in randomizer_state(task.randomizer).items()})
    return state


def restore(task, state: dict) -> None:
    task.sim.qpos.copy_(state["qpos"])
    task.sim.qvel.copy_(state["qvel"])
    task.sim.ctrl.copy_(state["ctrl"])
    task.generator.set_state(state["generator"])
    task.progress_buf.copy_(state["progress"])
    for k, v in randomizer_state(task.randomizer).items():
        v.copy_(state[k])
    for name in MODEL_FIELDS:
        task.sim.model_field(name).copy_(state[name])
    task.sim.forward()


def test_push_changes_only_the_pushed_worlds_velocity(rant):
    rant.reset()
    state = snapshot(rant)
    zeros = torch.zeros(N, rant.num_actions)
    pushed = torch.tensor([True, False, True, False, False, False])
    velocities = []
    for push in (False, True):
        restore(rant, state)
        rant.randomizer.pushes.start(pushed if push else torch.zeros_like(pushed))  # same random draws either way
        for _ in range(3):
            rant.step(zeros)
            assert not rant.reset_buf.any()
            force = rant.sim.xfrc_applied[:, rant.body_id("torso"), :3]
            assert (force[~pushed] == 0).all() and (force[pushed].norm(dim=-1) >= 20.0 if push else force == 0).all()
        velocities.append(rant.robot.root_lin_vel_w.clone())
    plain, with_push = velocities
    assert torch.equal(with_push[~pushed], plain[~pushed])
    assert ((with_push[pushed] - plain[pushed]).norm(dim=-1) > 0.1).all()
    rant.step(zeros)  # the 3-step push is over: no force left
    assert (rant.sim.xfrc_applied == 0).all()


def test_observation_noise_has_the_configured_std(rant):
    obs = torch.zeros(4000 * N, rant.num_obs)
    for chunk in obs.split(N):
        rant.randomizer.noise_observations(chunk)
    std = obs.std(dim=0)
    for (start, stop), expected in OBS_STD.items():
        torch.testing.assert_close(std[start:stop], torch.full((stop - start,), expected), rtol=0.05, atol=0)
    assert (std[20:] == 0).all() and obs.mean(0).abs().max() < 0.02


def test_action_latency_delays_by_exactly_k_steps(rant):
    rant.reset()
    actions = [torch.full((N, rant.num_actions), 0.1 * (t + 1)) for t in range(6)]
    for t, action in enumerate(actions):
        rant.step(action)
        expected = actions[t - LATENCY] if t >= LATENCY else torch.zeros_like(action)
        assert torch.equal(rant.sim.ctrl, expected), t
        assert torch.equal(rant.actions, action)  # observations and rewards see the policy's own actions
    mask = torch.zeros(N, dtype=torch.bool)
    mask[1] = True
    rant.reset_envs(mask)  # a reset world starts with an empty history
    rant.step(actions[0])
    assert (rant.sim.ctrl[1] == 0).all() and torch.equal(rant.sim.ctrl[0], actions[-LATENCY][0])


def test_interval_resampling_and_schedule(rant):
    nominal = torch.tensor(rant.mj_model.opt.gravity, dtype=torch.float32)
    if int(rant.randomizer.sampler.step_count) % 2 == 0:  # start after an odd step (whatever ran before): 2 redraws
        rant.step(torch.zeros(N, rant.num_actions))
    seen = set()
    for _ in range(4):
        rant.step(torch.zeros(N, rant.num_actions))
        count = int(rant.randomizer.sampler.step_count)
        offset = field(rant, "gravity") - nominal
        width = min(1.0, (count - count % 2) / 8)  # drawn at the last even step, range widened by its progress
        assert offset.abs().max() <= width + 1e-6
        seen.add(tuple(offset.flatten().tolist()))
    assert len(seen) == 2  # redrawn every 2 steps, for all worlds at once


def test_a_resumed_run_carries_on_the_schedule(rant):
    """The step count is in the task's env state (rl_games' checkpoint), so a resumed run's schedule goes on widening
    from where it stopped instead of starting again at nominal."""
    for _ in range(3):
        rant.step(torch.zeros(N, rant.num_actions))
    state = rant.get_env_state()
    assert set(state) == {"randomization"} and int(state["randomization"]["step_count"]) >= 3
    resumed = build_task(ant_config(RANDOMIZATION, physics="mujoco"), "cpu", "cpu", seed=1)
    try:
        assert int(resumed.randomizer.sampler.step_count) == 0
        resumed.set_env_state(state)
        assert int(resumed.randomizer.sampler.step_count) == int(state["randomization"]["step_count"])
        low, high = resumed.randomizer.sampler.range(resumed.randomizer.physics.param("gravity").cfg)
        assert float(high) == pytest.approx(min(1.0, int(state["randomization"]["step_count"]) / 8))
    finally:
        resumed.close()


def test_step_makes_no_host_sync_when_randomized(rant):
    rant.reset()
    rant.progress_buf[0] = rant.max_episode_length - 1  # include a reset and physics draws in the guarded steps
    rant.randomizer.pushes.since[3] = 10**7  # and a push start
    with host_syncs_forbidden():
        for _ in range(3):
            rant.step(torch.rand(N, rant.num_actions) * 2 - 1)
    assert rant.progress_buf[0] == 2


def test_randomized_physics_agree_between_engines():
    """The same seed draws the same per-world parameters on both engines, and they reach the physics: from the same
    state one step agrees (MuJoCo C's per-world MjModels against MuJoCo Warp's batched Model), and differs from the
    unrandomized model's step."""
    config = {**RANDOMIZATION, "push": {"enabled": False}, "action_latency": 0}
    tasks = [build_task(ant_config(config, randomize=r, physics=p), "cpu", "cpu", seed=0)
             for p, r in (("warp", True), ("mujoco", True), ("mujoco", False))]
    try:
        for task in tasks:
            task.reset()
        warp, mujoco_c, plain = tasks
        for name in ("geom_friction", "body_mass", "dof_damping", "gravity"):
            torch.testing.assert_close(mujoco_c.sim.model_field(name), warp.sim.model_field(name), rtol=0, atol=0)
        for task in (mujoco_c, plain):
            task.sim.qpos.copy_(warp.sim.qpos)
            task.sim.qvel.copy_(warp.sim.qvel)
        actions = torch.full((N, 8), 0.5)
        for task in tasks:
            task.step(actions)
        torch.testing.assert_close(mujoco_c.sim.qvel, warp.sim.qvel, rtol=0, atol=1e-3)
        assert (mujoco_c.sim.qvel - plain.sim.qvel).abs().max() > 1e-2
    finally:
        for task in tasks:
            task.close()


def test_sampled_values_are_logged(rant):
    scalars = rant.pop_log_scalars()
    for name, (low, high) in (("friction", (0.5, 1.5)), ("mass", (0.8, 1.2)), ("damping", (0.5, 2.0))):
        assert low <= scalars[f"randomization/{name}_min"] <= scalars[f"randomization/{name}_mean"]
        assert scalars[f"randomization/{name}_mean"] <= scalars[f"randomization/{name}_max"] <= high
    assert "randomization/gravity_mean" in scalars and scalars["randomization/pushes"] >= 1


@pytest.fixture(scope="module")
def ant_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "ant.xml"))


@pytest.mark.parametrize(("physics", "message"), [
    ({"fricton": {"range": [0.5, 1.5]}}, ("task.randomization.physics.fricton: unknown parameter. Did you mean "
                                         "'friction'?")),
    ({"friction": {"range": [1.5, 0.5]}}, ("task.randomization.physics.friction.range=[1.5, 0.5] is not allowed: "
                                          "it must be [low, high], low <= high")),
    ({"mass": {"range": [-0.2, 1.2]}}, ("task.randomization.physics.mass.range=[-0.2, 1.2] is not allowed: a "
                                       "scaling range for mass must have low > 0")),
    ({"mass": {"range": [-0.05, 0.0], "operation": "additive"}}, ("task.randomization.physics.mass.range=[-0.05, "
                                                                 "0.0] (additive) is not allowed: it makes mass")),
    ({"geom_type": {"range": [0.0, 1.0]}}, ("task.randomization.physics.geom_type: Model field 'geom_type' cannot "
                                           "be batched per world")),
    ({"com": {"range": [-0.01, 0.01]}}, "task.randomization.physics.com.operation='scaling' is not allowed"),
    ({"damping": {"range": [0.5, 1.0], "distribution": "normal"}}, ("task.randomization.physics.damping."
                                                                   "distribution='normal' is not allowed")),
])
def test_bad_configs_stop_with_one_line_naming_the_parameter(ant_model, physics, message):
    with pytest.raises(ConfigError) as info:
        cfg = ant_config({"physics": physics}).task
        batch_sizes(cfg, ant_model, N)
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


def test_only_named_fields_are_batched(ant_model):
    cfg = ant_config({"physics": {"friction": {"range": [0.5, 1.5]}, "actuator_gain": {"range": [0.9, 1.1]},
                                     "geom_solref": {"range": [0.9, 1.1]}}}).task
    assert batch_sizes(cfg, ant_model, N) == {"geom_friction": N, "actuator_gainprm": N, "geom_solref": N}
    some = ant_config({"physics": {"friction": {"range": [0.5, 1.5]}, "mass": {"enabled": False}}}).task
    assert batch_sizes(some, ant_model, N) == {"geom_friction": N}
    off = ant_config({"physics": {"friction": {"range": [0.5, 1.5]}}}, randomize=False).task
    assert batch_sizes(off, ant_model, N) == {}


def compose_cfg(*overrides: str):
    return compose_config(list(overrides))


@pytest.mark.parametrize("task", ["Ant", "Humanoid", "ShadowHand"])
def test_task_yaml_examples_are_off_by_default_and_validate(task):
    assert validate_config(compose_cfg(f"task={task}")).task.randomize is False
    for override in ("task.randomize=True", "randomize=True"):
        cfg = validate_config(compose_cfg(f"task={task}", override)).task
        assert cfg.randomize is True and cfg.randomization.push.enabled
    no_com = "task.randomization.physics.com.enabled=false"
    dropped = validate_config(compose_cfg(f"task={task}", "randomize=True", no_com)).task
    assert not dropped.randomization.physics["com"].enabled
    if task != "ShadowHand":  # (its model comes from gymnasium-robotics; its YAML uses no task-specific names)
        model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / f"{task.lower()}.xml"))
        assert "body_mass" in batch_sizes(cfg, model, N)
        body = cfg.randomization.push.body
        assert not body or mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body) > 0


@pytest.mark.parametrize("overrides, randomize, note", [
    (["task.randomization.terrain.slope_deg=[0,15]"], False,
     "note: task.randomization.terrain.slope_deg has no effect while domain randomization is off: add randomize=True "
     "to apply it"),
    (["task.randomization.push.interval=50"], True, None),  # Ant's push is on
    (["task.randomization.camera.position.range=[0,1]"], True,
     "note: task.randomization.camera.position.range has no effect while task.randomization.camera.enabled=false: "
     "add task.randomization.camera.enabled=true to apply it"),
    (["task.randomization.physics.restitution.range=[0.1,0.2]"], True,
     "note: task.randomization.physics.restitution.range has no effect while "
     "task.randomization.physics.restitution.enabled=false: add task.randomization.physics.restitution.enabled=true "
     "to apply it"),
    (["task.randomization.camera.enabled=true", "num_envs=4"], True, None),  # the switch itself
])
def test_a_randomization_override_that_changes_nothing_says_what_turns_it_on(overrides, randomize, note):
    from isaacgym_envs import compose
    from isaacgym_envs.config.validation import inert_randomization_overrides

    config = compose(["task=Ant"])  # camera jitter off by default
    assert inert_randomization_overrides(config.task, randomize, overrides) == ([note] if note else [])


def test_train_py_notes_a_randomization_override_that_changes_nothing_once(tmp_path):
    """The note comes from the one place the command line is composed (train.py's validation), on stderr, once,
    before training starts."""
    proc = run_train("task=Ant", "num_envs=4", "max_iterations=1", "task.randomization.terrain.slope_deg=[0,15]",
                     f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    note = ("note: task.randomization.terrain.slope_deg has no effect while domain randomization is off: add "
            "randomize=True to apply it")
    assert proc.stderr.splitlines().count(note) == 1, proc.stderr[-3000:]
    assert note not in proc.stdout
