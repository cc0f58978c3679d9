"""ShadowHand: a dexterous hand rotates a cube to random goal orientations (IsaacGymEnvs ShadowHand).

The model is gymnasium-robotics' Shadow Hand with the cube, edited for MuJoCo Warp in `shadow_hand_model.py` (the
goal marker a mocap body, no floor, primitive colliders only, fingertip frame sensors). Control at 60 Hz with 8
substeps (a 2.08 ms physics step, the cheapest that converges: docs/tasks.md#shadowhand has the measurements).
Contact and constraint buffers default to the model's worst case, so no world can overflow.

After the substeps the simulation recomputes kinematics, velocities and the frame sensors
(`refresh_after_physics = "kinematics"`), not a whole forward pass: the touch sensors keep the contact forces of the
last substep (2.08 ms earlier).

Stale data after a reset: `reset_idx` writes qpos/qvel of the reset worlds, but derived quantities (fingertip
sensors, touch) are recomputed only by the next control step's refresh. The object's pose and velocity are
read from its free joint's qpos/qvel, which are always current; fingertip observations of a world that was just
reset are the zeros the reset leaves in `sensordata`, for one step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import mujoco
import torch

from isaacgym_envs.config import EnvConfig, IsaacGymEnvsTranslation, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.tasks.shadow_hand_model import FINGERTIPS, shadow_hand_buffer_sizes, shadow_hand_spec
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.rotations import quat_conjugate, quat_from_angle_axis, quat_mul, quat_rotate

NUM_DOFS = 24  # hand joints (wrist 2, fingers 4+4+4+5, thumb 5); 20 are actuated, 4 distal joints are coupled
NUM_ACTIONS = 20

# Named observation terms and their widths; each observationType is an ordered selection of them.
OBSERVATION_TERMS: dict[str, int] = {
    "dof_pos": NUM_DOFS,  # joint positions scaled to [-1, 1] over the joint limits
    "dof_vel": NUM_DOFS,  # joint velocities (rad/s) x dofVelocityScale
    "object_pos": 3,  # cube position (m), world frame
    "object_quat": 4,  # cube orientation, wxyz, body -> world
    "object_lin_vel": 3,  # cube linear velocity (m/s), world frame
    "object_ang_vel": 3,  # cube angular velocity (rad/s), world frame, x dofVelocityScale
    "goal_pos": 3,  # goal position (m), world frame
    "goal_quat": 4,  # goal orientation, wxyz
    "object_goal_rot": 4,  # object_quat * conj(goal_quat): the rotation still to do, wxyz
    "fingertip_pos": 3 * len(FINGERTIPS),  # fingertip site positions (m), world frame, per finger in FINGERTIPS order
    "fingertip_quat": 4 * len(FINGERTIPS),  # distal-link orientations, wxyz
    "fingertip_lin_vel": 3 * len(FINGERTIPS),  # fingertip site linear velocities (m/s), world frame
    "fingertip_ang_vel": 3 * len(FINGERTIPS),  # fingertip angular velocities (rad/s), world frame
    "fingertip_touch": len(FINGERTIPS),  # fingertip touch sensors (N, normal force) x touchForceScale
    "actions": NUM_ACTIONS,  # the previous (clipped) actions
}
OBSERVATION_TYPES: dict[str, tuple[str, ...]] = {
    "full_state": tuple(OBSERVATION_TERMS),
    "full_no_vel": ("dof_pos", "object_pos", "object_quat", "goal_pos", "goal_quat", "object_goal_rot",
                    "fingertip_pos", "actions"),
    "openai": ("fingertip_pos", "object_pos", "object_goal_rot", "actions"),
}


def observation_layout(observation_type: str) -> dict[str, slice]:
    """Columns of each named term in the observation vector of `observation_type`."""
    layout, start = {}, 0
    for name in OBSERVATION_TYPES[observation_type]:
        layout[name] = slice(start, start + OBSERVATION_TERMS[name])
        start += OBSERVATION_TERMS[name]
    return layout


def observation_size(observation_type: str) -> int:
    """full_state 162, full_no_vel 77, openai 42."""
    return sum(OBSERVATION_TERMS[name] for name in OBSERVATION_TYPES[observation_type])


@dataclass
class ShadowHandEnvConfig(EnvConfig):
    numEnvs: int = 16384
    numActions: int = NUM_ACTIONS
    episodeLength: int = 600  # control steps (10 s at 60 Hz)
    observationType: str = "full_state"  # one of OBSERVATION_TYPES: full_state (162), full_no_vel (77), openai (42)
    asymmetric_observations: bool = False  # True: the critic gets full_state in `states`
    meshCollision: bool = False  # True: keep the forearm's convex-mesh collider instead of its bounding box
    actionsMovingAverage: float = 1.0  # targets = a * scaled action + (1 - a) * previous targets; 1: no smoothing
    distRewardScale: float = -10.0  # per metre of object-to-goal distance
    rotRewardScale: float = 1.0  # x 1 / (|rot_dist| + rotEps)
    rotEps: float = 0.1
    actionPenaltyScale: float = -0.0002  # x sum(action^2)
    reachGoalBonus: float = 250.0  # added when |rot_dist| <= successTolerance
    fallPenalty: float = 0.0  # added when the object falls (goal distance >= fallDistance)
    successTolerance: float = 0.1  # rad
    fallDistance: float = 0.24  # m from the goal position: the object fell and the env resets
    maxConsecutiveSuccesses: int = 0  # > 0: the episode ends after this many goals (and each goal restarts the clock)
    successAveragingFactor: float = 0.1  # weight of each step's finished episodes in the consecutive_successes mean
    printNumSuccesses: bool = False  # print consecutive successes whenever episodes finish (syncs the host)
    dofVelocityScale: float = 0.2
    touchForceScale: float = 1.0
    resetPositionNoise: float = 0.01  # object start position += U(-noise, noise) m per axis
    resetDofPosRandomInterval: float = 0.2  # joint positions: fraction of the way to a uniform point in the limits
    resetDofVelRandomInterval: float = 0.0  # joint velocities U(-v, v) rad/s
    goalOffset: list[float] = field(default_factory=lambda: [0.0, 0.0, -0.04])  # goal pos = object start + offset
    goalMarkerDisplacement: list[float] = field(default_factory=lambda: [-0.2, -0.06, 0.12])  # where the marker shows

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.observationType not in OBSERVATION_TYPES:
            raise ConfigError(f"task.env.observationType={self.observationType!r} is not allowed; allowed: "
                              f"{', '.join(OBSERVATION_TYPES)}")
        if not 0.0 < self.actionsMovingAverage <= 1.0:
            raise ConfigError(f"task.env.actionsMovingAverage={self.actionsMovingAverage} is not allowed: "
                              f"it must be in (0, 1]")
        if not 0.0 < self.successAveragingFactor <= 1.0:
            raise ConfigError(f"task.env.successAveragingFactor={self.successAveragingFactor} is not allowed: "
                              f"it must be in (0, 1]")
        if self.maxConsecutiveSuccesses < 0:
            raise ConfigError(f"task.env.maxConsecutiveSuccesses={self.maxConsecutiveSuccesses} is not allowed: "
                              f"it must be >= 0 (0: no limit)")
        for name in ("goalOffset", "goalMarkerDisplacement"):
            if len(getattr(self, name)) != 3:
                raise ConfigError(f"task.env.{name}={getattr(self, name)} is not allowed: it must be [x, y, z]")


@dataclass
class ShadowHandSimConfig(SimConfig):
    dt: float = 1.0 / 60.0
    substeps: int = 8


@dataclass
class ShadowHandTaskConfig(TaskConfig):
    name: str = "ShadowHand"
    env: ShadowHandEnvConfig = field(default_factory=ShadowHandEnvConfig)
    sim: ShadowHandSimConfig = field(default_factory=ShadowHandSimConfig)
    # IsaacGymEnvs' dof stiffness is the PD servo's kp here: its randomization randomizes actuator_gain
    isaacgymenvs = IsaacGymEnvsTranslation(stiffness_is_servo_gain=True)


# -- reward ------------------------------------------------------------------------------------------------------
def rotation_distance(object_quat: torch.Tensor, goal_quat: torch.Tensor) -> torch.Tensor:
    """Angle (rad, in [0, pi]) of the rotation between unit quaternions (N, 4) wxyz: 2 asin(min(1, |q_diff.xyz|))."""
    quat_diff = quat_mul(object_quat, quat_conjugate(goal_quat))
    return 2.0 * torch.asin(torch.clamp(torch.linalg.norm(quat_diff[:, 1:4], dim=-1), max=1.0))


def shadow_hand_reward(
    object_pos: torch.Tensor,
    object_quat: torch.Tensor,
    goal_pos: torch.Tensor,
    goal_quat: torch.Tensor,
    actions: torch.Tensor,
    cfg: ShadowHandEnvConfig,
) -> tuple[dict[str, torch.Tensor], torch.Tensor, torch.Tensor]:
    """IsaacGymEnvs' ShadowHand reward as named (N,) terms, goals reached (N,) bool and falls (N,) bool.

    object_pos, goal_pos: (N, 3) m, world frame; object_quat, goal_quat: (N, 4) wxyz; actions: (N, 20).
    """
    goal_dist = torch.linalg.norm(object_pos - goal_pos, dim=-1)
    rot_dist = rotation_distance(object_quat, goal_quat)
    reached = rot_dist.abs() <= cfg.successTolerance
    fell = goal_dist >= cfg.fallDistance
    terms = {
        "distance": cfg.distRewardScale * goal_dist,
        "rotation": cfg.rotRewardScale / (rot_dist.abs() + cfg.rotEps),
        "action_penalty": cfg.actionPenaltyScale * (actions**2).sum(-1),
        "goal_bonus": cfg.reachGoalBonus * reached.float(),
        "fall_penalty": cfg.fallPenalty * fell.float(),
    }
    return terms, reached, fell


def random_rotation(rand_x: torch.Tensor, rand_y: torch.Tensor) -> torch.Tensor:
    """IsaacGymEnvs' randomize_rotation: rotate by rand_x * pi about x, then by rand_y * pi about y; rand in [-1, 1]."""
    x_axis = torch.zeros(rand_x.shape[0], 3, device=rand_x.device)
    x_axis[:, 0] = 1.0
    y_axis = torch.zeros_like(x_axis)
    y_axis[:, 1] = 1.0
    return quat_mul(quat_from_angle_axis(rand_x * math.pi, x_axis), quat_from_angle_axis(rand_y * math.pi, y_axis))


class ShadowHand(VecTask):
    """Shadow Hand in-hand cube reorientation. Observations: `observationType` (see OBSERVATION_TYPES and
    `observation_layout`); actions (20): joint position targets in [-1, 1] mapped onto the actuator ranges.

    Task state (N = num_envs): goal_pos_w (N, 3) m and goal_quat_w (N, 4) wxyz, world frame; successes (N,) goals
    reached in the current episode; prev_targets (N, 20) rad, the last actuator targets; consecutive_successes ()
    the running mean of successes per finished episode (IsaacGymEnvs' definition).
    """

    config_class = ShadowHandTaskConfig
    # Fingertip frame sensors describe the state after the substeps; touch keeps the last substep's contact forces.
    refresh_after_physics = "kinematics"
    obs_config_keys = (*VecTask.obs_config_keys, "observationType", "asymmetric_observations")

    def __init__(self, cfg: ShadowHandTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        self.env_cfg: ShadowHandEnvConfig = cfg.env
        self.obs_type = cfg.env.observationType
        self.obs_layout = tuple((name, OBSERVATION_TERMS[name]) for name in OBSERVATION_TYPES[self.obs_type])
        self.num_states = observation_size("full_state") if cfg.env.asymmetric_observations else 0
        self._model = shadow_hand_spec(cfg.env.meshCollision).compile()
        bound = shadow_hand_buffer_sizes(self._model)
        cfg = replace(cfg, sim=replace(cfg.sim, nconmax=cfg.sim.nconmax or bound.nconmax,
                                       njmax=cfg.sim.njmax or bound.njmax))
        super().__init__(cfg, sim_device, rl_device, seed)
        m, sim, dev, n = self.mj_model, self.sim, self.device, self.num_envs

        joint_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)
                       if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        if len(joint_names) != NUM_DOFS:
            raise ValueError(f"ShadowHand: expected {NUM_DOFS} hand joints in the model, found {len(joint_names)}")
        self.dof_pos = sim.qpos[:, self.joint_qpos_slice(joint_names)]  # (N, 24) rad
        self.dof_vel = sim.qvel[:, self.joint_qvel_slice(joint_names)]  # (N, 24) rad/s
        limits = torch.tensor(m.jnt_range[[self._joint_id(j) for j in joint_names]], dtype=torch.float32, device=dev)
        self.dof_lower, self.dof_upper = limits[:, 0], limits[:, 1]  # (24,) rad
        self.default_dof_pos = torch.zeros(NUM_DOFS, device=dev).clamp(self.dof_lower, self.dof_upper)  # (24,) rad
        actuated = self.actuated_joint_names()
        self.actuated_dof_ids = torch.tensor([joint_names.index(j) for j in actuated], device=dev)  # (20,)
        ctrl_range = torch.tensor(m.actuator_ctrlrange, dtype=torch.float32, device=dev)
        self.ctrl_lower, self.ctrl_upper = ctrl_range[:, 0], ctrl_range[:, 1]  # (20,) rad

        obj = self._joint_id("object:joint")
        qadr, vadr = int(m.jnt_qposadr[obj]), int(m.jnt_dofadr[obj])
        self.object_pos_w = sim.qpos[:, qadr:qadr + 3]  # (N, 3) m, world frame (free joint: always current)
        self.object_quat_w = sim.qpos[:, qadr + 3:qadr + 7]  # (N, 4) wxyz, body -> world
        self.object_lin_vel_w = sim.qvel[:, vadr:vadr + 3]  # (N, 3) m/s, world frame
        self.object_ang_vel_b = sim.qvel[:, vadr + 3:vadr + 6]  # (N, 3) rad/s, body frame (MuJoCo free joint)
        self.object_start_pos_w = torch.tensor(m.body_pos[self.body_id("object")], dtype=torch.float32, device=dev)

        self.fingertip_pos_w = self._sensor_view("pos", 3)  # (N, 15) m, world frame
        self.fingertip_quat_w = self._sensor_view("quat", 4)  # (N, 20) wxyz
        self.fingertip_lin_vel_w = self._sensor_view("linvel", 3)  # (N, 15) m/s, world frame
        self.fingertip_ang_vel_w = self._sensor_view("angvel", 3)  # (N, 15) rad/s, world frame
        self.fingertip_touch = self._sensor_slice([f"robot0:ST_Tch_{f}tip" for f in FINGERTIPS])  # (N, 5) N
        self.fingertip_site_ids = [m.site(f"robot0:S_{f}tip").id for f in FINGERTIPS]

        mocap_id = int(m.body_mocapid[self.body_id("target")])
        self.goal_marker_pos_w = sim.mocap_pos[:, mocap_id]  # (N, 3) view, rendering only
        self.goal_marker_quat_w = sim.mocap_quat[:, mocap_id]  # (N, 4) view, rendering only
        self.goal_marker_offset = torch.tensor(cfg.env.goalMarkerDisplacement, device=dev)

        goal_pos = self.object_start_pos_w + torch.tensor(cfg.env.goalOffset, device=dev)
        self.goal_pos_w = goal_pos.expand(n, 3).clone()  # (N, 3) m, world frame
        self.goal_quat_w = torch.zeros(n, 4, device=dev)  # (N, 4) wxyz
        self.goal_quat_w[:, 0] = 1.0
        self.successes = torch.zeros(n, device=dev)  # (N,) goals reached this episode
        # (N,) goals reached in each world's last finished episode: PBT's objective (docs/pbt.md), so that PBT may
        # mutate the reward weights. Updated in place at each reset; rl_games' PBT reads it at the done worlds.
        self.episode_successes = torch.zeros(n, device=dev)
        self.extras["true_objective"] = self.episode_successes
        self.prev_targets = torch.zeros(n, NUM_ACTIONS, device=dev)  # (N, 20) rad
        self.consecutive_successes = torch.zeros((), device=dev)
        self._finished_episodes = torch.zeros((), device=dev)  # since construction, for printNumSuccesses
        self._finished_successes = torch.zeros((), device=dev)
        self._episodes_printed = 0

    def create_model(self) -> mujoco.MjModel:
        return self._model  # compiled in __init__, where the buffer sizes are derived from it

    # -- named views -------------------------------------------------------------------------------------------------
    def _sensor_slice(self, names: list[str]) -> torch.Tensor:
        m = self.mj_model
        adr = [int(m.sensor_adr[m.sensor(name).id]) for name in names]
        dims = {int(m.sensor_dim[m.sensor(name).id]) for name in names}
        dim = dims.pop()
        if dims or adr != list(range(adr[0], adr[0] + dim * len(adr), dim)):
            raise ValueError(f"sensors {names} are not contiguous in sensordata: {adr}")
        return self.sim.sensordata[:, adr[0]:adr[0] + dim * len(adr)]

    def _sensor_view(self, suffix: str, dim: int) -> torch.Tensor:
        view = self._sensor_slice([f"task:{f}tip_{suffix}" for f in FINGERTIPS])
        if view.shape[1] != dim * len(FINGERTIPS):
            raise ValueError(f"fingertip {suffix} sensors have {view.shape[1]} values, expected {dim * 5}")
        return view

    def _dof_pos_scaled(self) -> torch.Tensor:
        return 2.0 * (self.dof_pos - self.dof_lower) / (self.dof_upper - self.dof_lower) - 1.0

    # -- observations ------------------------------------------------------------------------------------------------
    def observation_terms(self) -> dict[str, torch.Tensor]:
        """Every named observation term, (N, OBSERVATION_TERMS[name]) each."""
        cfg = self.env_cfg
        return {
            "dof_pos": self._dof_pos_scaled(),
            "dof_vel": self.dof_vel * cfg.dofVelocityScale,
            "object_pos": self.object_pos_w,
            "object_quat": self.object_quat_w,
            "object_lin_vel": self.object_lin_vel_w,
            "object_ang_vel": quat_rotate(self.object_quat_w, self.object_ang_vel_b) * cfg.dofVelocityScale,
            "goal_pos": self.goal_pos_w,
            "goal_quat": self.goal_quat_w,
            "object_goal_rot": quat_mul(self.object_quat_w, quat_conjugate(self.goal_quat_w)),
            "fingertip_pos": self.fingertip_pos_w,
            "fingertip_quat": self.fingertip_quat_w,
            "fingertip_lin_vel": self.fingertip_lin_vel_w,
            "fingertip_ang_vel": self.fingertip_ang_vel_w,
            "fingertip_touch": self.fingertip_touch * cfg.touchForceScale,
            "actions": self.actions,
        }

    def observations_of(self, observation_type: str, terms: dict[str, torch.Tensor] | None = None,
                        out: torch.Tensor | None = None) -> torch.Tensor:
        """The (N, observation_size(observation_type)) observation vector of `observation_type`."""
        terms = self.observation_terms() if terms is None else terms
        return torch.cat([terms[name] for name in OBSERVATION_TYPES[observation_type]], dim=-1, out=out)

    def compute_observations(self) -> None:
        terms = self.observation_terms()
        self.observations_of(self.obs_type, terms, out=self.obs_buf)
        if self.num_states > 0:
            self.observations_of("full_state", terms, out=self.states_buf)

    # -- actions -----------------------------------------------------------------------------------------------------
    def pre_physics_step(self, actions: torch.Tensor) -> None:
        targets = self.ctrl_lower + 0.5 * (actions + 1.0) * (self.ctrl_upper - self.ctrl_lower)
        alpha = self.env_cfg.actionsMovingAverage
        targets = alpha * targets + (1.0 - alpha) * self.prev_targets
        targets = torch.clamp(targets, self.ctrl_lower, self.ctrl_upper)
        self.prev_targets.copy_(targets)
        self.sim.ctrl.copy_(targets)

    # -- reward, goals and resets ------------------------------------------------------------------------------------
    def compute_reward(self) -> None:
        cfg = self.env_cfg
        self.reward_terms, reached, fell = shadow_hand_reward(
            self.object_pos_w, self.object_quat_w, self.goal_pos_w, self.goal_quat_w, self.actions, cfg
        )
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)
        self.successes += reached.float()
        self.reset_buf.copy_(fell)
        if cfg.maxConsecutiveSuccesses > 0:
            self.progress_buf.masked_fill_(reached, 0)  # IsaacGymEnvs: each goal gets a full episodeLength
            self.reset_buf |= self.successes >= cfg.maxConsecutiveSuccesses
        self._resample_goals(reached)

    def _resample_goals(self, env_mask: torch.Tensor) -> None:
        """New random goal orientations in the worlds where `env_mask` (N,) is True; the goal position stays."""
        n = self.num_envs
        new_quat = random_rotation(self.uniform(-1.0, 1.0, (n,)), self.uniform(-1.0, 1.0, (n,)))
        self.goal_quat_w.copy_(torch.where(env_mask.unsqueeze(-1), new_quat, self.goal_quat_w))
        self.goal_marker_pos_w.copy_(self.goal_pos_w + self.goal_marker_offset)
        self.goal_marker_quat_w.copy_(self.goal_quat_w)

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        cfg, n = self.env_cfg, self.num_envs
        self._record_finished_episodes(env_mask)
        mask = env_mask.unsqueeze(-1)

        noise = self.uniform(-cfg.resetPositionNoise, cfg.resetPositionNoise, (n, 3))
        start_quat = random_rotation(self.uniform(-1.0, 1.0, (n,)), self.uniform(-1.0, 1.0, (n,)))
        self.object_pos_w.copy_(torch.where(mask, self.object_start_pos_w + noise, self.object_pos_w))
        self.object_quat_w.copy_(torch.where(mask, start_quat, self.object_quat_w))
        self.object_lin_vel_w.masked_fill_(mask, 0.0)
        self.object_ang_vel_b.masked_fill_(mask, 0.0)

        towards = self.uniform(0.0, 1.0, (n, NUM_DOFS)) * (self.dof_upper - self.dof_lower) + self.dof_lower
        dof_pos = self.default_dof_pos + cfg.resetDofPosRandomInterval * (towards - self.default_dof_pos)
        dof_vel = self.uniform(-cfg.resetDofVelRandomInterval, cfg.resetDofVelRandomInterval, (n, NUM_DOFS))
        self.dof_pos.copy_(torch.where(mask, dof_pos, self.dof_pos))
        self.dof_vel.copy_(torch.where(mask, dof_vel, self.dof_vel))
        targets = dof_pos[:, self.actuated_dof_ids].clamp(self.ctrl_lower, self.ctrl_upper)
        self.prev_targets.copy_(torch.where(mask, targets, self.prev_targets))

        self.episode_successes.copy_(torch.where(env_mask, self.successes, self.episode_successes))
        self.successes.masked_fill_(env_mask, 0.0)
        self._resample_goals(env_mask)

    # -- success statistics ------------------------------------------------------------------------------------------
    def _record_finished_episodes(self, env_mask: torch.Tensor) -> None:
        """Fold the successes of the episodes ending now into `consecutive_successes`, on the device.

        A world with no step and no success since its last reset (the first `reset()`) has no episode to count.
        """
        finished = (env_mask & ((self.progress_buf > 0) | (self.successes > 0))).float()
        count = finished.sum()
        total = (self.successes * finished).sum()
        factor = self.env_cfg.successAveragingFactor
        updated = factor * total / count.clamp(min=1.0) + (1.0 - factor) * self.consecutive_successes
        self.consecutive_successes.copy_(torch.where(count > 0, updated, self.consecutive_successes))
        self._finished_episodes += count
        self._finished_successes += total

    def step(self, actions: torch.Tensor) -> tuple[dict[str, torch.Tensor], torch.Tensor, torch.Tensor, dict]:
        result = super().step(actions)
        if self.env_cfg.printNumSuccesses:  # outside the (captured) step body: it reads device counters
            self._print_successes()
        return result

    def _print_successes(self) -> None:
        episodes, successes, running = torch.stack(
            [self._finished_episodes, self._finished_successes, self.consecutive_successes]).tolist()
        if episodes > self._episodes_printed:
            self._episodes_printed = int(episodes)
            print(f"consecutive successes: {successes / episodes:.2f} per episode over {int(episodes)} finished "
                  f"episodes (running mean {running:.2f})")

    def pop_log_scalars(self) -> dict[str, float]:
        """The base's reward terms and health counts, plus `successes/consecutive_successes`."""
        scalars = super().pop_log_scalars()
        scalars["successes/consecutive_successes"] = float(self.consecutive_successes)
        return scalars
