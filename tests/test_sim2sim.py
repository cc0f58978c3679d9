"""The deployment check: the export's JSON carries what a robot's controller needs, its recipe rebuilt from plain
MjData reproduces the task's observation (height scan by ray casts included), its PD law is the servos', and
`python -m isaacgym_envs.sim2sim` plays a tiny trained Anymal's ONNX actor on MuJoCo C next to the training engine
(the mechanics, not the policy's quality)."""

from __future__ import annotations

import copy
import json
import math
import re
import subprocess
import sys

import mujoco
import numpy as np
import pytest
import torch

from conftest import ROOT, make_task, run_train

SMALL_MAP = ["task.terrain.numLevels=2", "task.terrain.numTerrains=5", "task.terrain.mapLength=4.0",
             "task.terrain.mapWidth=4.0", "task.terrain.borderSize=1.0"]


def _meta(task_name: str, overrides: list[str] = ()) -> dict:
    """The JSON's task-dependent part, as the export writes it, from a config (no checkpoint needed)."""
    from isaacgym_envs import compose
    from isaacgym_envs.export import training_noise

    config = compose([f"task={task_name}", *overrides])
    cls = config.task_class
    return {"task": task_name, "num_obs": cls.num_obs, "num_actions": 12,
            "observation_clip": config.task.env.clipObservations, "deployment": cls.deployment(config.task),
            "training_noise": training_noise(config, cls, cls.num_obs)}


def test_deployment_records_recipe_pose_gains_and_rates():
    anymal, terrain = _meta("Anymal", ["randomize=True"]), _meta("AnymalTerrain")
    d = anymal["deployment"]
    assert [t["name"] for t in d["observation"]] == ["root_lin_vel_b", "root_ang_vel_b", "projected_gravity_b",
                                                     "commands", "dof_pos", "dof_vel", "prev_actions"]
    assert [(t["start"], t["stop"]) for t in d["observation"]][3:5] == [(9, 12), (12, 24)]
    assert d["observation"][3]["scale"] == [2.0, 2.0, 0.25] and d["observation"][4]["offset"][:3] == [0.03, 0.4, -0.8]
    assert d["joint_names"][:4] == ["LF_HAA", "LF_HFE", "LF_KFE", "LH_HAA"] and d["default_joint_angles"][3] == 0.03
    assert d["pd"]["kp"] == 85.0 and d["pd"]["kd"] == 2.0 and d["pd"]["torque_limit"] == [80.0] * 12
    assert (d["action_scale"], d["control_dt_s"], d["physics_dt_s"], d["decimation"]) == (0.5, 0.02, 0.01, 2)
    noise = anymal["training_noise"]
    assert noise["action_latency_steps"] == 1 and noise["action_noise_std"] == 0.01
    assert noise["observation_uniform_halfwidth"] == [0.0] * 48
    t = terrain["deployment"]
    assert t["observation"][6] == {"name": "height_scan", "start": 36, "stop": 176, "offset": 0.5, "clip": [-1.0, 1.0],
                                   "scale": 5.0, "source": t["observation"][6]["source"]}
    assert (t["pd"]["kp"], t["control_dt_s"], t["physics_dt_s"], t["decimation"]) == (80.0, 0.02, 0.005, 4)
    assert len(t["height_scan"]["points_x"]) * len(t["height_scan"]["points_y"]) == 140
    assert t["termination_sensors"] == ["base_contact"]
    assert terrain["training_noise"]["observation_uniform_halfwidth"][36] == pytest.approx(0.3)
    assert d["command_ranges"] == {"linear_x": [-2.0, 2.0], "linear_y": [-1.0, 1.0], "yaw_rate": [-1.0, 1.0]}


def test_default_commands_stay_inside_the_trained_ranges():
    """Go1 learned yaw rates of +-0.5 rad/s: the default turn-in-place command is 0.5, not 1 (at 1 it measured
    0.98 rad/s of error on both engines, a command it never saw); a JSON without ranges keeps the defaults."""
    from isaacgym_envs.sim2sim import DEFAULT_COMMANDS, default_commands

    go1 = _meta("Go1")
    assert go1["deployment"]["command_ranges"]["yaw_rate"] == [-0.5, 0.5]
    assert default_commands(go1) == [[1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.5], [-0.5, 0.0, 0.0]]
    assert default_commands({"deployment": {}}) == DEFAULT_COMMANDS


def _copy_world(world, task, i: int) -> None:
    world.d.qpos[:] = task.sim.qpos[i].double().numpy()
    world.d.qvel[:] = task.sim.qvel[i].double().numpy()
    mujoco.mj_forward(world.m, world.d)


@pytest.mark.parametrize("task_name, extra", [
    ("Anymal", []), ("AnymalTerrain", ["task.terrain.type=flat", "task.env.learn.addNoise=false"])])
def test_the_recipe_rebuilds_the_task_observation_from_mjdata(task_name, extra):
    from isaacgym_envs.sim2sim import Controller, MujocoWorld

    controller = Controller(_meta(task_name, extra))
    task = make_task(task_name, 4, "physics=mujoco", *extra)
    try:
        task.reset()
        for _ in range(5):
            task.step(torch.rand(4, 12, generator=torch.Generator().manual_seed(0)) * 2 - 1)
        world = MujocoWorld(controller)
        for i in range(4):
            _copy_world(world, task, i)
            obs = controller.observation(world.raw(task.commands.command[i].double().numpy(),
                                                   task.actions[i].double().numpy()))
            np.testing.assert_allclose(obs, task.obs_buf[i].double().numpy(), atol=2e-5, rtol=1e-5)
    finally:
        task.close()


def test_ray_cast_height_scan_matches_the_task_scan_on_the_map():
    """On the mixed map, the JSON's scan points read by ray casts give the task's scan of MuJoCo's surface."""
    from isaacgym_envs.sim2sim import Controller, MujocoWorld
    from isaacgym_envs.terrain import MEASURED_POINTS_X, MEASURED_POINTS_Y

    task = make_task("AnymalTerrain", 4, "physics=mujoco", *SMALL_MAP)
    try:
        task.reset()
        robot = task.robot
        robot.root_quat_w.copy_(torch.nn.functional.normalize(torch.randn(4, 4, generator=torch.Generator()
                                                                          .manual_seed(3)), dim=-1))
        robot.root_pos_w[:, :2] += torch.tensor([[1.3, -0.4], [0.2, 1.1], [-1.0, 0.5], [0.6, 0.6]])
        world = MujocoWorld(Controller(_meta("AnymalTerrain")), copy.deepcopy(task.mj_model))
        exact = task.terrain.height_scan(robot.root_pos_w, robot.root_quat_w, MEASURED_POINTS_X, MEASURED_POINTS_Y,
                                         sampling="exact")
        for i in range(4):
            _copy_world(world, task, i)
            np.testing.assert_allclose(world.height_scan(), exact[i].double().numpy(), atol=1e-4)
        assert float(exact.std()) > 0.01  # the points lie on varied ground
    finally:
        task.close()


@pytest.mark.parametrize("pd", ["servo", "explicit"])
def test_pd_law_is_the_servos(pd):
    """The JSON's PD law gives the MJCF position servos' force for the same state and target, and the sim2sim
    world applies it: as servos rebuilt from the JSON's gains (pd=servo) or as torque motors fed the law."""
    from isaacgym_envs.sim2sim import Controller, MujocoWorld

    controller = Controller(_meta("Anymal"))
    servo_model = mujoco.MjModel.from_xml_path(str(ROOT / "assets" / "anymal_c" / "anymal_c.xml"))
    servo_model.actuator_ctrlrange[:] = [-10, 10]
    servo = mujoco.MjData(servo_model)
    world = MujocoWorld(controller, pd=pd)
    rng = np.random.default_rng(0)
    for d in (servo, world.d):
        d.qpos[world.qadr] = controller.default + np.linspace(-0.5, 0.5, 12)
        d.qvel[world.vadr] = np.linspace(10, -10, 12)
    actions = rng.uniform(-3, 3, 12)  # large enough that some torques reach the 80 N m limit
    target = controller.targets(actions)
    servo.ctrl[:] = target
    tau = controller.torques(target, world.d.qpos[world.qadr], world.d.qvel[world.vadr])
    world.d.ctrl[:] = target if pd == "servo" else tau
    mujoco.mj_forward(servo_model, servo)
    mujoco.mj_forward(world.m, world.d)
    np.testing.assert_allclose(servo.actuator_force, tau, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(world.d.actuator_force, tau, rtol=1e-12, atol=1e-9)
    assert (np.abs(tau) == 80.0).any() and (np.abs(tau) < 80.0).any()


def test_servo_gains_come_from_the_json_not_the_mjcf():
    """A wrong kp in the JSON must change what the sim-to-sim robot feels, or the check could not catch it."""
    from isaacgym_envs.sim2sim import Controller, MujocoWorld

    meta = _meta("Anymal")
    meta["deployment"]["pd"]["kp"] = 10.0
    world = MujocoWorld(Controller(meta))
    assert (world.m.actuator_gainprm[:, 0] == 10.0).all() and (world.m.actuator_biasprm[:, 1] == -10.0).all()
    assert (world.m.actuator_biasprm[:, 2] == -2.0).all() and (world.m.actuator_forcerange[:, 1] == 80.0).all()


# -- the command on a tiny trained Anymal --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def exported_anymal(tmp_path_factory):
    """A 2-epoch Anymal checkpoint trained with randomize=True (latency and noise) and its export."""
    root = tmp_path_factory.mktemp("sim2sim")
    proc = run_train("task=Anymal", "num_envs=8", "max_iterations=2", "randomize=True",
                     f"hydra.run.dir={root / 'run'}", timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    checkpoint = next((root / "run" / "nn").glob("*.pth"))
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.export", f"checkpoint={checkpoint}",
                           f"export_dir={root / 'exported'}"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return root / "exported" / f"{checkpoint.stem}.onnx"


def test_export_json_of_a_trained_anymal(exported_anymal):
    meta = json.loads(exported_anymal.with_suffix(".json").read_text())
    assert meta["observation_slices"]["dof_vel"] == [24, 36] and meta["deployment"]["decimation"] == 2
    assert meta["training_noise"]["action_latency_steps"] == 1 and meta["training_physics"] == "auto"


def test_sim2sim_reports_tracking_per_command_next_to_the_training_engine(exported_anymal):
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.sim2sim", str(exported_anymal), "steps=30",
                           "worlds=1", "warmup_s=0.2", "commands=[[1.0,0.0,0.0],[0.0,0.0,1.0]]", "max_ratio=1000"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    out = proc.stdout
    assert "sim2sim Anymal: 2 commands x 1 worlds, 30 control steps (0.6 s; the first 0.2 s not counted)" in out
    assert "action latency 1 steps, action noise 0.01" in out and "training engine (mujoco)" in out
    rows = re.findall(r"^\s*(\[1, 0, 0\]|\[0, 0, 1\]|mean) \| ([\d.]+) m/s ([\d.]+) rad/s (\d+) \| ([\d.]+) m/s "
                      r"([\d.]+) rad/s (\d+) \| ([\d.]+) ([\d.]+)$", out, re.M)
    assert [row[0] for row in rows] == ["[1, 0, 0]", "[0, 0, 1]", "mean"]
    assert all(math.isfinite(float(v)) for row in rows for v in row[1:])
    assert "passed: within max_ratio=1000" in out


def test_sim2sim_mistakes_are_one_line(tmp_path, exported_anymal):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "isaacgym_envs.sim2sim", *args], cwd=ROOT, capture_output=True,
                              text=True, timeout=300)

    missing = run(str(tmp_path / "none.onnx"))
    assert missing.returncode == 2 and missing.stderr.startswith(f"error: {tmp_path / 'none.onnx'}: needs the "
                                                                 f"exported ONNX file and its JSON beside it")
    bad = run(str(exported_anymal), "commands=[[1.0,0.0]]")
    assert bad.returncode == 2 and "commands=[[1.0, 0.0]] is not allowed" in bad.stderr
    (tmp_path / "plain.onnx").write_bytes(exported_anymal.read_bytes())
    meta = json.loads(exported_anymal.with_suffix(".json").read_text())
    del meta["deployment"]
    (tmp_path / "plain.json").write_text(json.dumps(meta))
    plain = run(str(tmp_path / "plain.onnx"))
    assert plain.returncode == 2 and "has no 'deployment' section" in plain.stderr


@pytest.mark.parametrize("task_name", ["Anymal", "AnymalTerrain", "Go1"])
def test_shipped_policy_passes_sim2sim(task_name, tmp_path):
    """The deployment check on the shipped policies (#38, #39): the exported ONNX actor on plain MuJoCo C worlds
    built from the JSON alone stays within 1.5x of the task's own tracking errors, with the training noise and
    latency (AnymalTerrain: 1 step, 0.01). Measured against MuJoCo Warp: 1.00x / 1.10x, 1.01x / 0.99x, 1.00x / 1.02x;
    with pd=explicit Anymal's turn in place failed (0.88 rad/s, 4 falls)."""
    policy = ROOT / "assets" / "policies" / f"{task_name}.pth"
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.export", f"checkpoint={policy}",
                           f"export_dir={tmp_path}"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    proc = subprocess.run([sys.executable, "-m", "isaacgym_envs.sim2sim", str(tmp_path / f"{task_name}.onnx"),
                           "max_ratio=1.5"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0 and "passed: within max_ratio=1.5" in proc.stdout, proc.stdout + proc.stderr[-2000:]
    mean = next(line for line in proc.stdout.splitlines() if line.strip().startswith("mean |"))
    assert re.findall(r"rad/s (\d+)", mean) == ["0", "0"], proc.stdout  # no falls on either side
