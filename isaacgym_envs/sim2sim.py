"""Sim-to-sim, the check a deployer runs before hardware: `python -m isaacgym_envs.sim2sim exported/Anymal.onnx`.

Plays the exported ONNX actor (onnxruntime, not the torch policy) as a robot's controller would, on MuJoCo C in
float64, driven only by the ONNX file and the JSON beside it (`python -m isaacgym_envs.export`): the observation is
built from plain `mujoco.MjData` worlds by the JSON's recipe (order, offsets, clips, scales; the height scan by ray
casts at its points), the actuators become torque motors fed the JSON's PD law (kp, kd, torque limits) in every
physics step of a control period, with the training observation noise, action latency and action noise. A mistake
in the JSON (a scale, the joint order, a gain) shows here as tracking lost.

`pd=servo` (the default) runs that law as MuJoCo position servos built from the JSON's kp, kd and torque limits,
which the MJCF's `implicitfast` integrator integrates with the damping implicit, as training did and as a drive's
kHz PD loop approximates; `pd=explicit` feeds torque motors the law once per physics step, what a controller
closing the loop at the physics rate would do: ANYmal's policy, trained at 100 Hz physics, loses its turn in place
that way (docs/legged.md).

The same actor then runs on the training engine (the task itself, `physics` as trained, or `physics=`) with the same
commands, noise and latency and no other randomization, both on flat ground. The report gives, per fixed command,
the mean |v_xy - command_xy| (m/s, base frame) and |yaw rate - command| (rad/s) of each, after `warmup_s`, their
ratios, and the falls (episodes ended by a termination contact). `max_ratio=R` exits 1 when the MuJoCo C errors
averaged over the commands exceed R x the training engine's (a 0.05 m/s / 0.05 rad/s floor keeps tiny errors from
failing it).
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.utils.errors import ConfigError

DEFAULT_COMMANDS = [[1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.0], [-0.5, 0.0, 0.0]]  # [vx m/s, vy m/s, yaw rad/s]
RATIO_FLOOR = 0.05  # m/s and rad/s: errors below this count as this in `max_ratio`
FALL_FORCE = 1.0  # N: a termination sensor's net contact force above this ends the episode (the tasks' threshold)
RAY_START_ABOVE = 10.0  # m above the base: where the height scan's rays start, pointing down
USAGE = ("usage: python -m isaacgym_envs.sim2sim POLICY.onnx [commands=[[vx,vy,yaw],...]] [steps=500] [worlds=2] "
         "[warmup_s=1.0] [seed=0] [engine=true] [physics=auto|warp|mujoco] [pd=servo|explicit] [max_ratio=R]")
PD_MODES = ("servo", "explicit")


@dataclass
class Tracking:
    """Mean tracking errors of one command over its worlds and counted steps, and the falls."""

    lin_vel_error: float  # m/s
    yaw_rate_error: float  # rad/s
    falls: int


class Controller:
    """The JSON's controller recipe in float64: `observation(raw)` -> (num_obs,), `targets(actions)`, `torques(...)`."""

    def __init__(self, meta: dict) -> None:
        if "deployment" not in meta:
            raise ConfigError(f"{meta.get('task')}: the export's JSON has no 'deployment' section (observation "
                              f"recipe, PD gains); sim2sim runs tasks that declare one (Anymal, AnymalTerrain, Go1, "
                              f"G1)")
        d = meta["deployment"]
        self.spec = d
        self.num_obs, self.num_actions = int(meta["num_obs"]), int(meta["num_actions"])
        self.joint_names = list(d["joint_names"])
        self.default = np.asarray(d["default_joint_angles"], dtype=np.float64)
        # action_scale, kp, kd: one number for every joint or one per joint (joint_names order)
        self.action_scale = np.asarray(d["action_scale"], dtype=np.float64)
        self.action_clip = float(d["action_clip"])
        pd = d["pd"]
        self.kp, self.kd = np.asarray(pd["kp"], dtype=np.float64), np.asarray(pd["kd"], dtype=np.float64)
        self.torque_limit = np.asarray(pd["torque_limit"], dtype=np.float64)
        self.control_dt, self.physics_dt, self.decimation = (float(d["control_dt_s"]), float(d["physics_dt_s"]),
                                                             int(d["decimation"]))
        self.obs_clip = float(meta["observation_clip"])
        self.terms = d["observation"]
        scan = d.get("height_scan")
        self.scan_points = None if scan is None else np.stack(
            np.meshgrid(scan["points_x"], scan["points_y"], indexing="ij"), -1).reshape(-1, 2)  # (P, 2), x-major
        noise = meta["training_noise"]
        self.uniform = np.asarray(noise["observation_uniform_halfwidth"], dtype=np.float64)
        self.gaussian = np.asarray(noise["observation_gaussian_std"], dtype=np.float64)
        self.latency, self.action_noise = int(noise["action_latency_steps"]), float(noise["action_noise_std"])

    def observation(self, raw: dict[str, np.ndarray]) -> np.ndarray:
        """(num_obs,) from the named raw quantities: clip(raw - offset, clip) x scale per term, in JSON order."""
        parts = []
        for term in self.terms:
            value = np.asarray(raw[term["name"]], dtype=np.float64) - np.asarray(term.get("offset", 0.0))
            if "clip" in term:
                value = np.clip(value, *term["clip"])
            parts.append(value * np.asarray(term["scale"], dtype=np.float64))
        obs = np.concatenate(parts)
        if obs.shape != (self.num_obs,):
            raise ConfigError(f"the JSON's observation recipe gives {obs.shape[0]} values, its num_obs is "
                              f"{self.num_obs}")
        return obs

    def noisy(self, obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Observations (W, num_obs) with the training noise added, then clipped to +-observation_clip."""
        noise = rng.uniform(-1.0, 1.0, obs.shape) * self.uniform + rng.standard_normal(obs.shape) * self.gaussian
        return np.clip(obs + noise, -self.obs_clip, self.obs_clip)

    def targets(self, actions: np.ndarray) -> np.ndarray:
        """Joint-position targets (rad) of applied actions (..., J)."""
        return self.default + self.action_scale * actions

    def torques(self, target: np.ndarray, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """The PD law: clip(kp (target - q) - kd dq, +-torque_limit), N m."""
        return np.clip(self.kp * (target - q) - self.kd * dq, -self.torque_limit, self.torque_limit)


class MujocoWorld:
    """One plain MjData world of the JSON's robot on flat ground (the MJCF's floor; or `model`, e.g. a task's
    compiled model with its heightfield, changed in place), its actuators rebuilt from the JSON's PD law (`pd`:
    position servos, or torque motors fed the law each physics step), stepped at the JSON's physics rate;
    `raw(command, prev_actions)` gives the named quantities."""

    def __init__(self, controller: Controller, model: mujoco.MjModel | None = None, pd: str = "servo") -> None:
        if pd not in PD_MODES:
            raise ConfigError(f"pd={pd!r} is not allowed: one of {', '.join(PD_MODES)}")
        self.c, self.pd = controller, pd
        m = model or mujoco.MjModel.from_xml_path(str(ASSETS_DIR / controller.spec["model"]))
        m.opt.timestep = controller.physics_dt
        limits = np.stack([-controller.torque_limit, controller.torque_limit], -1)
        m.actuator_gaintype[:] = mujoco.mjtGain.mjGAIN_FIXED
        m.actuator_gainprm[:] = 0.0
        m.actuator_biasprm[:] = 0.0
        if pd == "servo":  # force = kp (ctrl - q) - kd dq, clipped to the torque limits
            m.actuator_biastype[:] = mujoco.mjtBias.mjBIAS_AFFINE
            m.actuator_gainprm[:, 0] = controller.kp
            m.actuator_biasprm[:, 1], m.actuator_biasprm[:, 2] = -controller.kp, -controller.kd
            m.actuator_ctrllimited[:] = 0
            m.actuator_forcerange[:], m.actuator_forcelimited[:] = limits, 1
        else:
            m.actuator_biastype[:] = mujoco.mjtBias.mjBIAS_NONE
            m.actuator_gainprm[:, 0] = 1.0
            m.actuator_ctrlrange[:], m.actuator_ctrllimited[:] = limits, 1
        m.geom_group[m.geom_bodyid != 0] = 3  # the robot's own geoms: invisible to the height scan's rays
        self.m, self.d = m, mujoco.MjData(m)
        actuated = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, m.actuator_trnid[i, 0]) for i in range(m.nu)]
        if actuated != controller.joint_names:
            raise ConfigError(f"the JSON's joint_names {controller.joint_names} are not the model's actuator order "
                              f"{actuated}")
        joints = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) for name in controller.joint_names]
        self.qadr, self.vadr = m.jnt_qposadr[joints], m.jnt_dofadr[joints]
        sensors = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)
                   for name in controller.spec["termination_sensors"]]
        self.fall_adr = np.array([m.sensor_adr[s] for s in sensors], dtype=int)
        self.gravity_dir = m.opt.gravity / np.linalg.norm(m.opt.gravity)
        self.ground_only = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
        self.reset()

    def reset(self) -> None:
        """The base `base_init_height_m` above the floor, level, at rest; the joints at the default pose."""
        mujoco.mj_resetData(self.m, self.d)
        self.d.qpos[2] = self.c.spec["base_init_height_m"]
        self.d.qpos[self.qadr] = self.c.default
        mujoco.mj_forward(self.m, self.d)

    def base_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """(linear m/s, angular rad/s) of the base, base frame (MuJoCo's free joint: world linear, body angular)."""
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, self.d.qpos[3:7])
        return rot.reshape(3, 3).T @ self.d.qvel[0:3], self.d.qvel[3:6].copy()

    def raw(self, command: np.ndarray, prev_actions: np.ndarray) -> dict[str, np.ndarray]:
        """The quantities the observation recipe names, from the state (float64)."""
        d = self.d
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, d.qpos[3:7])
        rot = rot.reshape(3, 3)
        lin, ang = self.base_velocity()
        raw = {"root_lin_vel_b": lin, "root_ang_vel_b": ang, "projected_gravity_b": rot.T @ self.gravity_dir,
               "commands": command, "dof_pos": d.qpos[self.qadr].copy(), "dof_vel": d.qvel[self.vadr].copy(),
               "prev_actions": prev_actions}
        if self.c.scan_points is not None:
            raw["height_scan"] = self.height_scan()
        return raw

    def height_scan(self) -> np.ndarray:
        """(P,) m, base z minus the ground's z under each scan point, by ray casts. The points turn with the base's
        yaw as the recipe says: the rotation of the quaternion's w and z parts alone (IsaacGymEnvs' quat_apply_yaw),
        by 2 atan2(z, w)."""
        w, z = self.d.qpos[3], self.d.qpos[6]
        norm2 = max(w * w + z * z, 1e-18)
        cos, sin = (w * w - z * z) / norm2, 2 * w * z / norm2
        px, py = self.c.scan_points[:, 0], self.c.scan_points[:, 1]
        base = self.d.qpos[0:3]
        start_z = base[2] + RAY_START_ABOVE
        down, geom = np.array([0.0, 0.0, -1.0]), np.zeros(1, dtype=np.int32)
        ground = np.empty(len(px))
        for i, (x, y) in enumerate(zip(base[0] + cos * px - sin * py, base[1] + sin * px + cos * py)):
            dist = mujoco.mj_ray(self.m, self.d, np.array([x, y, start_z]), down, self.ground_only, 1, -1, geom)
            ground[i] = start_z - dist if dist >= 0 else base[2] - RAY_START_ABOVE
        return base[2] - ground

    def step(self, actions: np.ndarray) -> bool:
        """One control period with applied `actions` (J,): the PD law in each physics step. True: it fell."""
        target = self.c.targets(actions)
        for _ in range(self.c.decimation):
            self.d.ctrl[:] = target if self.pd == "servo" else self.c.torques(target, self.d.qpos[self.qadr],
                                                                              self.d.qvel[self.vadr])
            mujoco.mj_step(self.m, self.d)
        force = np.stack([self.d.sensordata[a + 1:a + 4] for a in self.fall_adr])
        return bool((np.linalg.norm(force, axis=-1) > FALL_FORCE).any())


class OnnxPolicy:
    """The exported actor: obs (B, num_obs) -> actions (B, num_actions), float32 in and out (as deployed)."""

    def __init__(self, path: str) -> None:
        import onnxruntime

        self.session = onnxruntime.InferenceSession(path, providers=["CPUExecutionProvider"])

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.session.run(["actions"], {"obs": obs.astype(np.float32)})[0].astype(np.float64)


def run_mujoco(controller: Controller, policy: OnnxPolicy, commands: list[list[float]], worlds: int, steps: int,
               warmup: int, seed: int, pd: str = "servo") -> list[Tracking]:
    """Every (command, world) pair as one MjData world, stepped in lockstep with one batched policy call."""
    rng = np.random.default_rng(seed)
    pairs = [(np.asarray(cmd, dtype=np.float64), MujocoWorld(controller, pd=pd))
             for cmd in commands for _ in range(worlds)]
    n, a = len(pairs), controller.num_actions
    prev = np.zeros((n, a))
    history = np.zeros((controller.latency + 1, n, a))  # the newest first: what the robot applies lags by latency
    errors, falls = np.zeros((n, 2)), np.zeros(n, dtype=int)
    for step in range(steps):
        obs = np.stack([controller.observation(world.raw(cmd, prev[i])) for i, (cmd, world) in enumerate(pairs)])
        actions = np.clip(policy(controller.noisy(obs, rng)), -controller.action_clip, controller.action_clip)
        history = np.roll(history, 1, axis=0)
        history[0] = actions
        applied = history[-1]
        if controller.action_noise > 0:
            applied = np.clip(applied + controller.action_noise * rng.standard_normal(applied.shape),
                              -controller.action_clip, controller.action_clip)
        prev = actions
        for i, (cmd, world) in enumerate(pairs):
            fell = world.step(applied[i])
            lin, ang = world.base_velocity()
            if step >= warmup:
                errors[i] += [np.linalg.norm(lin[:2] - cmd[:2]), abs(ang[2] - cmd[2])]
            if fell:  # a new episode: the start pose, an empty action history
                falls[i] += 1
                world.reset()
                prev[i] = 0.0
                history[:, i] = 0.0
    errors /= max(steps - warmup, 1)
    return _per_command(errors, falls, len(commands), worlds)


def _per_command(errors: np.ndarray, falls: np.ndarray, count: int, worlds: int) -> list[Tracking]:
    errors, falls = errors.reshape(count, worlds, 2).mean(1), falls.reshape(count, worlds).sum(1)
    return [Tracking(float(e[0]), float(e[1]), int(f)) for e, f in zip(errors, falls)]


def engine_config(meta: dict, commands: list[list[float]], worlds: int, physics: str | None, overrides: list[str]):
    """The task's config as trained (the run's config.yaml when the checkpoint is still there, else cfg/ with the
    task), for `worlds` x len(commands) worlds on flat ground, without physics randomization and pushes, keeping
    the observation noise, action noise and latency."""
    from isaacgym_envs.config import TerrainConfig
    from isaacgym_envs.export import load_config

    config = load_config(meta["checkpoint"], overrides, meta["task"])
    task = config.task
    env, rand = task.env, task.randomization
    learn = env.learn
    if hasattr(learn, "pushRobots"):  # AnymalTerrain's push and friction keys set those entries
        learn = replace(learn, pushRobots=False, randomizeFriction=False)
    rand = replace(rand, physics={name: replace(p, enabled=False) for name, p in rand.physics.items()},
                   push=replace(rand.push, enabled=False), terrain=replace(rand.terrain, slope_deg=[0.0, 0.0]))
    env = replace(env, numEnvs=worlds * len(commands), learn=learn,
                  commands=replace(env.commands, fixed=list(commands[0]), resampling_time=0.0))
    sim = replace(task.sim, physics=physics or task.sim.physics)
    return replace(config, task=replace(task, env=env, sim=sim, terrain=TerrainConfig(), randomization=rand))


def run_engine(meta: dict, policy: OnnxPolicy, commands: list[list[float]], worlds: int, steps: int, warmup: int,
               seed: int, physics: str | None, overrides: list[str]) -> tuple[list[Tracking], str]:
    """The same policy on the training engine (CPU), each world's fixed command its own; returns the engine too."""
    import torch

    from isaacgym_envs.api import build_task

    config = engine_config(meta, commands, worlds, physics, overrides)
    task = build_task(config, "cpu", "cpu", seed)
    try:
        per_world = torch.tensor([cmd for cmd in commands for _ in range(worlds)], dtype=torch.float32)
        task.commands.fixed = per_world  # one fixed command per world (VelocityCommands broadcasts (N, 3) as (3,))
        obs = task.reset()["obs"]
        errors = torch.zeros(task.num_envs, 2, dtype=torch.float64)
        falls = torch.zeros(task.num_envs, dtype=torch.long)
        for step in range(steps):
            actions = torch.from_numpy(policy(obs.numpy())).float()
            obs, _, done, extras = task.step(actions)
            obs = obs["obs"]
            if step >= warmup:
                lin, ang = task.base_lin_vel_b(), task.robot.root_ang_vel_b
                errors += torch.stack([torch.linalg.vector_norm(lin[:, :2] - per_world[:, :2], dim=-1),
                                       (ang[:, 2] - per_world[:, 2]).abs()], -1).double()
            falls += (done & ~extras["time_outs"]).long()
        errors /= max(steps - warmup, 1)
        return _per_command(errors.numpy(), falls.numpy(), len(commands), worlds), task.physics
    finally:
        task.close()


def _parse(args: list[str]) -> dict:
    options = {"onnx": "", "commands": None, "steps": 500, "worlds": 2, "warmup_s": 1.0, "seed": 0,
               "engine": True, "physics": None, "pd": "servo", "max_ratio": None, "overrides": []}
    for arg in args:
        key, sep, value = arg.partition("=")
        if not sep and not options["onnx"]:
            options["onnx"] = arg
        elif key in ("commands", "steps", "worlds", "warmup_s", "seed", "max_ratio"):
            try:
                options[key] = json.loads(value)
            except json.JSONDecodeError:
                raise ConfigError(f"{key}={value!r} is not allowed: it must be a number (commands: a list of "
                                  f"[vx, vy, yaw_rate] lists)") from None
        elif key == "engine":
            options[key] = value.lower() in ("true", "1", "yes")
        elif key in ("physics", "pd"):
            options[key] = value
        else:
            options["overrides"].append(arg)
    commands = options["commands"]
    if not options["onnx"]:
        raise ConfigError(USAGE)
    well_formed = isinstance(commands, list) and commands and all(isinstance(c, list) and len(c) == 3 for c in commands)
    if commands is not None and not well_formed:
        raise ConfigError(f"commands={commands} is not allowed: it must be a list of [vx, vy, yaw_rate] lists")
    if options["steps"] <= 0 or options["worlds"] <= 0 or options["warmup_s"] < 0:
        raise ConfigError(f"steps={options['steps']} and worlds={options['worlds']} must be > 0, warmup_s="
                          f"{options['warmup_s']} >= 0")
    return options


def default_commands(meta: dict) -> list[list[float]]:
    """DEFAULT_COMMANDS, each part clipped into the ranges the policy was trained on (the JSON's command_ranges:
    Go1's yaw rates span +-0.5 rad/s, so it turns in place at 0.5 rather than 1)."""
    ranges = meta.get("deployment", {}).get("command_ranges")
    if not ranges:
        return [list(c) for c in DEFAULT_COMMANDS]
    bounds = [ranges["linear_x"], ranges["linear_y"], ranges["yaw_rate"]]
    return [[float(np.clip(v, lo, hi)) for v, (lo, hi) in zip(c, bounds)] for c in DEFAULT_COMMANDS]


def sim2sim(onnx: str, commands: list[list[float]] | None = None, steps: int = 500, worlds: int = 2,
            warmup_s: float = 1.0, seed: int = 0, engine: bool = True, physics: str | None = None,
            overrides: list[str] | None = None, pd: str = "servo") -> dict:
    """Run the check; returns {"mujoco": [Tracking per command], "engine": [...] or None, "engine_physics": ...}."""
    path = Path(onnx)
    meta_path = path.with_suffix(".json")
    if not path.is_file() or not meta_path.is_file():
        raise ConfigError(f"{onnx}: needs the exported ONNX file and its JSON beside it ({meta_path.name}); write "
                          f"them with python -m isaacgym_envs.export checkpoint=PATH")
    meta = json.loads(meta_path.read_text())
    controller = Controller(meta)
    commands = commands if commands is not None else default_commands(meta)
    policy = OnnxPolicy(str(path))
    warmup = min(int(round(warmup_s / controller.control_dt)), steps - 1)
    result = {"meta": meta, "warmup_steps": warmup, "commands": commands, "pd": pd,
              "mujoco": run_mujoco(controller, policy, commands, worlds, steps, warmup, seed, pd),
              "engine": None, "engine_physics": None}
    if engine:
        result["engine"], result["engine_physics"] = run_engine(meta, policy, commands, worlds, steps, warmup, seed,
                                                                physics, list(overrides or []))
    return result


def report(result: dict, commands: list[list[float]], steps: int, worlds: int) -> list[str]:
    """The report's lines: one per command, then the means over the commands."""
    meta, dt = result["meta"], float(result["meta"]["deployment"]["control_dt_s"])
    noise = meta["training_noise"]
    lines = [f"sim2sim {meta['task']}: {len(commands)} commands x {worlds} worlds, {steps} control steps "
             f"({steps * dt:.1f} s; the first {result['warmup_steps'] * dt:.1f} s not counted), flat ground; "
             f"training noise, action latency {noise['action_latency_steps']} steps, action noise "
             f"{noise['action_noise_std']}; PD law as {result['pd']}",
             "command [vx, vy, yaw] | MuJoCo C float64: lin_vel_error yaw_rate_error falls"
             + (f" | training engine ({result['engine_physics']}): lin_vel_error yaw_rate_error falls | ratio lin yaw"
                if result["engine"] else "")]
    rows = list(zip(commands, result["mujoco"], result["engine"] or [None] * len(commands)))
    for cmd, mine, theirs in rows + [("mean", _mean(result["mujoco"]), _mean(result["engine"]))]:
        label = "mean" if cmd == "mean" else "[" + ", ".join(f"{v:g}" for v in cmd) + "]"
        line = f"{label:>21} | {mine.lin_vel_error:.3f} m/s {mine.yaw_rate_error:.3f} rad/s {mine.falls}"
        if theirs is not None:
            ratio_lin, ratio_yaw = _ratios(mine, theirs)
            line += (f" | {theirs.lin_vel_error:.3f} m/s {theirs.yaw_rate_error:.3f} rad/s {theirs.falls} | "
                     f"{ratio_lin:.2f} {ratio_yaw:.2f}")
        lines.append(line)
    return lines


def _mean(tracking: list[Tracking] | None) -> Tracking | None:
    if not tracking:
        return None
    return Tracking(float(np.mean([t.lin_vel_error for t in tracking])),
                    float(np.mean([t.yaw_rate_error for t in tracking])), sum(t.falls for t in tracking))


def _ratios(mine: Tracking, theirs: Tracking) -> tuple[float, float]:
    """MuJoCo C's errors over the training engine's, each at least RATIO_FLOOR."""
    return (max(mine.lin_vel_error, RATIO_FLOOR) / max(theirs.lin_vel_error, RATIO_FLOOR),
            max(mine.yaw_rate_error, RATIO_FLOOR) / max(theirs.yaw_rate_error, RATIO_FLOOR))


def main(argv: list[str] | None = None) -> int:
    try:
        options = _parse(list(sys.argv[1:] if argv is None else argv))
        result = sim2sim(options["onnx"], options["commands"], options["steps"], options["worlds"],
                         options["warmup_s"], options["seed"], options["engine"], options["physics"],
                         options["overrides"], options["pd"])
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    for line in report(result, result["commands"], options["steps"], options["worlds"]):
        print(line)
    limit = options["max_ratio"]
    if limit is not None and result["engine"]:
        ratios = _ratios(_mean(result["mujoco"]), _mean(result["engine"]))
        if max(ratios) > limit:
            print(f"FAILED: MuJoCo C's mean tracking errors are {ratios[0]:.2f}x / {ratios[1]:.2f}x the training "
                  f"engine's, over max_ratio={limit}")
            return 1
        print(f"passed: within max_ratio={limit} of the training engine ({ratios[0]:.2f}x, {ratios[1]:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
