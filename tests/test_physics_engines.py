"""The two physics engines behind `Simulation`: MuJoCo Warp (Warp's CPU device here) and MuJoCo C (`physics=mujoco`).

Every task steps through the same interface on both; from the same state and controls one step agrees to float32
precision except where a contact appears in one engine a step before the other (see `agreement`), and so do the
observations and rewards. MuJoCo C's own behaviour (determinism across thread counts, masked resets, pushes,
one-line errors for what it lacks) is pinned to `physics=mujoco`.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import torch
import warp as wp

from isaacgym_envs import make
from isaacgym_envs.sim import resolve_physics, resolve_threads
from isaacgym_envs.utils.errors import ConfigError
from tests.conftest import ROOT, run_train

N = 16
PENDULUM_CFG = ROOT / "examples" / "pendulum" / "cfg"


def build(task: str, physics: str, num_envs: int = N, *overrides: str, seed: int = 0):
    config_dirs = [PENDULUM_CFG] if task == "Pendulum" else []
    return make(task=task, num_envs=num_envs, sim_device="cpu", rl_device="cpu", seed=seed,
                overrides=[f"physics={physics}", *overrides], config_dirs=config_dirs)


@pytest.fixture(scope="module", params=[(task, engine) for task in ("Cartpole", "Ant", "Humanoid", "Pendulum")
                                        for engine in ("batch", "rollout")], ids=lambda p: "-".join(p))
def engine_pair(request):
    """(task, (MuJoCo Warp, MuJoCo C)): MuJoCo C on each of its engines (`mujoco_engine`)."""
    name, engine = request.param
    pair = build(name, "warp"), build(name, "mujoco", N, f"mujoco_engine={engine}")
    assert pair[1].sim.mujoco_engine == engine
    yield name, pair
    for task in pair:
        task.close()


def test_each_engine_builds_its_own_simulation(engine_pair):
    _, (warp, mujoco_c) = engine_pair
    assert (warp.sim.engine, mujoco_c.sim.engine) == ("warp", "mujoco")
    assert warp.physics == "warp" and mujoco_c.physics == "mujoco"
    for name in ("qpos", "qvel", "ctrl", "sensordata", "xfrc_applied"):
        a, b = getattr(warp.sim, name), getattr(mujoco_c.sim, name)
        assert a.shape == b.shape and a.dtype == b.dtype == torch.float32, name


def test_one_step_from_the_same_state_agrees_between_engines(engine_pair):
    """20 control steps, each started from the Warp world's state copied into the MuJoCo C world (and the task's own
    state: progress, last actions, potentials). Worlds whose qpos agree to 1e-5 must also agree in observations and
    rewards; the others are contact onsets (one engine finds the contact a step earlier), bounded and rare."""
    name, (warp, mujoco_c) = engine_pair
    obs_w, obs_c = warp.reset(), mujoco_c.reset()
    torch.testing.assert_close(obs_w["obs"], obs_c["obs"], rtol=0, atol=0)  # same seed: the same reset draws
    generator = torch.Generator().manual_seed(1)
    agreeing, total = 0, 0
    for _ in range(20):
        for attribute in ("progress_buf", "actions", "potentials", "prev_potentials"):
            if hasattr(warp, attribute):
                getattr(mujoco_c, attribute).copy_(getattr(warp, attribute))
        mujoco_c.sim.qpos.copy_(warp.sim.qpos)
        mujoco_c.sim.qvel.copy_(warp.sim.qvel)
        if hasattr(mujoco_c.sim, "qacc_warmstart"):  # the batch engine keeps the solver's warm start: copied too
            mujoco_c.sim.qacc_warmstart.copy_(wp.to_torch(warp.sim.data.qacc_warmstart))
        actions = torch.rand(N, warp.num_actions, generator=generator) * 2 - 1
        obs_w, rew_w, done_w, _ = warp.step(actions)
        obs_c, rew_c, done_c, _ = mujoco_c.step(actions)
        qpos_error = (warp.sim.qpos - mujoco_c.sim.qpos).abs().amax(-1)
        agree = (qpos_error < 1e-5) & (done_w == done_c)
        # A contact onset: up to 0.062 measured (Humanoid on the batch engine, whose solver starts warm as Warp's)
        assert qpos_error.max() < 0.1, f"{name}: worlds diverged by {qpos_error.max():.3g} in one step"
        assert (obs_w["obs"] - obs_c["obs"])[agree].abs().max() < 1e-3, name
        assert (rew_w - rew_c)[agree].abs().max() < 1e-4, name
        agreeing, total = agreeing + int(agree.sum()), total + N
    contacts = name in ("Ant", "Humanoid")
    assert agreeing / total >= (0.8 if contacts else 1.0), f"{name}: {agreeing}/{total} world-steps agree"


@pytest.mark.parametrize("engine", ["batch", "rollout"])
def test_shadow_hand_steps_alike_on_both_engines(engine):
    """ShadowHand (a kinematics refresh after the substeps) from the same state and controls: every observation term
    agrees. The touch sensors too on the batch engine, whose refresh is the step's own (mjSTAGE_VEL: as on MuJoCo
    Warp, they keep the last substep's contact forces); the rollout engine's refresh is a full forward pass, which
    computes them for the current state."""
    warp, mujoco_c = build("ShadowHand", "warp", 4), build("ShadowHand", "mujoco", 4, f"mujoco_engine={engine}")
    try:
        warp.reset(), mujoco_c.reset()
        generator = torch.Generator().manual_seed(2)
        for _ in range(2):
            for attribute in ("progress_buf", "actions", "prev_targets", "goal_pos_w", "goal_quat_w", "successes"):
                getattr(mujoco_c, attribute).copy_(getattr(warp, attribute))
            mujoco_c.sim.qpos.copy_(warp.sim.qpos)
            mujoco_c.sim.qvel.copy_(warp.sim.qvel)
            actions = torch.rand(4, warp.num_actions, generator=generator) * 2 - 1
            obs_w, rew_w, _, _ = warp.step(actions)
            obs_c, rew_c, _, _ = mujoco_c.step(actions)
            for name, columns in warp.obs_slices.items():
                if name != "fingertip_touch" or engine == "batch":
                    error = (obs_w["obs"][:, columns] - obs_c["obs"][:, columns]).abs().max()
                    assert error < 1e-3, f"{name}: {error:.3g}"
            assert (rew_w - rew_c).abs().max() < 1e-4
    finally:
        warp.close()
        mujoco_c.close()


@pytest.mark.parametrize("engine", ["batch", "rollout"])
def test_same_seed_runs_are_bit_identical_whatever_the_thread_count(engine):
    runs = []
    for threads in (1, 2):
        task = build("Ant", "mujoco", 8, f"physics_threads={threads}", f"mujoco_engine={engine}")
        assert task.sim.mujoco_engine == engine
        assert task.sim.threads == threads
        task.reset()
        task.progress_buf[:3] = task.max_episode_length - 2  # a time-out reset inside the run
        generator = torch.Generator().manual_seed(3)
        trajectory = []
        for _ in range(30):  # the legs reach the floor: contacts, where a solver's warm start would matter
            obs, rew, done, _ = task.step(torch.rand(8, 8, generator=generator) * 2 - 1)
            trajectory.append(torch.cat([obs["obs"].flatten(), rew, done.float(), task.sim.qpos.flatten()]))
        runs.append(torch.stack(trajectory))
        task.close()
    assert torch.equal(runs[0], runs[1])


@pytest.fixture(scope="module")
def twins():
    pair = build("Ant", "mujoco", 8), build("Ant", "mujoco", 8)
    yield pair
    for task in pair:
        task.close()


def _reset_both(twins) -> None:
    """Both at the same start (an earlier test may have drawn more reset noise from one twin's generator)."""
    a, b = twins
    a.reset(), b.reset()
    a.sim.qpos.copy_(b.sim.qpos)
    a.sim.qvel.copy_(b.sim.qvel)


def _step_both(twins, steps: int) -> None:
    for _ in range(steps):
        for task in twins:
            task.step(torch.full((8, 8), 0.3))


def test_masked_reset_leaves_the_other_worlds_bit_identical(twins):
    a, b = twins
    _reset_both(twins)
    _step_both(twins, 5)
    mask = torch.zeros(8, dtype=torch.bool)
    mask[[2, 5]] = True
    before = a.sim.qpos.clone()
    a.reset_envs(mask)
    assert torch.equal(a.sim.qpos[~mask], before[~mask])
    torch.testing.assert_close(a.robot.root_pos_w[mask], a.robot.start_pos_w[mask], rtol=0, atol=0)
    assert (a.progress_buf[mask] == 0).all()
    _step_both(twins, 3)  # the untouched worlds go on exactly as their twins that saw no reset
    assert torch.equal(a.sim.qpos[~mask], b.sim.qpos[~mask])
    assert torch.equal(a.sim.sensordata[~mask], b.sim.sensordata[~mask])
    assert not torch.equal(a.sim.qpos[mask], b.sim.qpos[mask])


def test_a_push_through_xfrc_applied_moves_only_the_pushed_world(twins):
    a, b = twins
    _reset_both(twins)
    torso = a.body_id("torso")
    a.sim.xfrc_applied[3, torso, 1] = 200.0  # N along world y at the torso's centre of mass
    _step_both(twins, 1)
    a.sim.xfrc_applied.zero_()
    assert a.robot.root_lin_vel_w[3, 1] > b.robot.root_lin_vel_w[3, 1] + 0.1
    others = torch.arange(8) != 3
    assert torch.equal(a.sim.qpos[others], b.sim.qpos[others])


def test_non_finite_worlds_are_reset_and_counted_on_mujoco_c(twins):
    task, _ = twins
    task.reset()
    task.pop_log_scalars()
    task.health.max_unstable_fraction = 1.0
    try:
        task.robot.root_lin_vel_w[4, 0] = float("nan")
        obs, rew, done, extras = task.step(torch.zeros(8, 8))
        assert done[4] and extras["time_outs"][4] and done.sum() == 1
        assert torch.isfinite(obs["obs"]).all() and torch.isfinite(task.sim.qvel).all()
        assert task.pop_log_scalars()["health/nonfinite_worlds"] == 1.0
    finally:
        task.health.max_unstable_fraction = task.cfg.sim.max_unstable_fraction


def test_auto_is_mujoco_c_on_the_cpu_with_a_notice(capsys):
    task = make(task="Cartpole", num_envs=4, sim_device="cpu", rl_device="cpu")
    try:
        assert task.sim.engine == "mujoco" and task.sim.threads == resolve_threads(None)
    finally:
        task.close()
    assert "note: physics=auto on the CPU: MuJoCo C" in capsys.readouterr().out
    assert resolve_physics("auto", "cuda:0") == "warp"


def test_mujoco_c_with_a_cuda_sim_device_is_a_one_line_error():
    with pytest.raises(ConfigError, match=r"^physics=mujoco runs on the CPU but sim_device=cuda:0; allowed: "
                                          r"sim_device=cpu .*physics=warp or auto"):
        resolve_physics("mujoco", "cuda:0")


@pytest.mark.parametrize(("override", "message"), [
    ("physics=bullet", "error: physics='bullet' is not allowed; allowed: auto, warp, mujoco"),
    ("physics_threads=0", "error: physics_threads=0 is not allowed: it must be a positive integer, or null for "
                          "every core"),
    ("+task.sim.physics=mjc", "error: task.sim.physics='mjc' is not allowed; allowed: auto, warp, mujoco "
                              "(cfg/task/Cartpole.yaml)"),
])
def test_bad_physics_values_stop_train_py_with_one_line(override, message):
    proc = run_train("task=Cartpole", "num_envs=4", override)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [message]


def test_a_non_integer_thread_count_is_one_line():
    proc = run_train("task=Cartpole", "physics_threads=abc")
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: Bad value for 'physics_threads'"), lines


@pytest.mark.parametrize(("task", "overrides", "feature"), [
    ("CartpoleCamera", ("randomize=True", "+task.randomization.camera.enabled=true"),
     r"randomized cameras \(task.randomization.camera\) are not supported on physics=mujoco"),
])
def test_features_mujoco_c_lacks_are_one_line_errors(task, overrides, feature):
    with pytest.raises(ConfigError, match=rf"^{feature}.*allowed: physics=warp") as error:
        build(task, "mujoco", 2, *overrides)
    assert "\n" not in str(error.value)


def test_camera_images_agree_between_engines():
    """CartpoleCamera on MuJoCo C: MuJoCo Warp's ray tracer on Warp's CPU device renders the C state, the same
    pixels as on MuJoCo Warp after the same reset, and nearly the same after a step (1e-7 apart in qpos)."""
    warp, mujoco_c = build("CartpoleCamera", "warp", 2), build("CartpoleCamera", "mujoco", 2)
    try:
        assert mujoco_c.sim.engine == "mujoco" and mujoco_c.cameras is not None
        # The front camera's images, (N, 3, H, W): the renderer's own tensors, so copied before the next render.
        first_w, first_c = warp.reset()["obs"].clone(), mujoco_c.reset()["obs"].clone()
        assert torch.equal(first_w, first_c) and first_c.float().std() > 0
        actions = torch.full((2, 1), 0.5)
        for _ in range(3):
            obs_w, obs_c = warp.step(actions)[0]["obs"], mujoco_c.step(actions)[0]["obs"]
        assert (obs_w != obs_c).float().mean() < 0.01 and not torch.equal(obs_c, first_c)
    finally:
        warp.close()
        mujoco_c.close()


def test_warp_only_views_name_the_engine(twins):
    for name in ("xpos", "xquat", "data", "model"):
        with pytest.raises(ConfigError, match=r"not available on physics=mujoco.*allowed: physics=warp"):
            getattr(twins[0].sim, name)


# The Warp playback is about a minute on the 2-core CPU: slow, so that CI stays under 30 minutes (MuJoCo C's runs).
@pytest.mark.parametrize("physics", [pytest.param("warp", marks=pytest.mark.slow), "mujoco"])
def test_shipped_humanoid_policy_walks_on_both_engines(physics, tmp_path):
    """assets/policies/Humanoid.pth, trained on MuJoCo Warp, plays back on either engine (a sim-to-sim check):
    episodes last >= 900 of their 1000 steps on average and |vx - 1 m/s| < 0.25."""
    played = subprocess.run(
        [sys.executable, "train.py", "task=Humanoid", "headless=True", "sim_device=cpu", "rl_device=cpu",
         f"physics={physics}", "test=True", f"checkpoint={Path('assets') / 'policies' / 'Humanoid.pth'}",
         "num_envs=16", "test_steps=1000", f"hydra.run.dir={tmp_path / 'play'}"],
        cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert played.returncode == 0, (played.stdout + played.stderr)[-4000:]
    line = next(line for line in played.stdout.splitlines() if line.startswith("playback:"))
    match = re.search(r"mean episode length ([\d.]+); tracking/vx_abs_error ([\d.]+)", line)
    assert match, line
    assert float(match[1]) >= 900 and float(match[2]) < 0.25, line


def test_batched_video_renderer_draws_the_mujoco_c_state():
    """Video without OpenGL on MuJoCo C: MuJoCo Warp's ray tracer on Warp's CPU device, fed the C state, draws the
    same pixels as on MuJoCo Warp for the same pose, and a moved pole changes them."""
    from isaacgym_envs.render import BatchedFrameRenderer

    frames = {}
    for physics in ("warp", "mujoco"):
        task = build("Cartpole", physics, 2)
        renderer = BatchedFrameRenderer(task, width=64, height=48)
        for angle in (0.0, 0.8):
            task.sim.qpos[:] = torch.tensor([0.3, angle])
            frames[physics, angle] = renderer.render().copy()  # render() returns its own buffer
        renderer.close()
        task.close()
    assert (frames["mujoco", 0.0] == frames["warp", 0.0]).all() and (frames["mujoco", 0.8] == frames["warp", 0.8]).all()
    assert (frames["mujoco", 0.0] != frames["mujoco", 0.8]).any()
