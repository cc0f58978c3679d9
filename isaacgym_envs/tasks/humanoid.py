"""Humanoid: a 21-DoF humanoid walks forward (world +x) at a target speed; observations, reward and resets.

The model is `assets/humanoid.xml` (its header lists the joints). Actions in [-1, 1] are motor controls; the MJCF
gears turn them into joint torques (N m). Everything is computed from qpos, qvel and actuator forces, so no extra
`mjw.forward` runs per control step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import ClassVar

import mujoco
import torch

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.config import EnvConfig, IsaacGymEnvsTranslation, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.rotations import quat_rotate_inverse

FALL_REWARD = -10.0  # the total reward of a step whose torso ends below the fall threshold (every term is then 0)
REWARD_COMPONENTS = ("alive_bonus", "velocity_reward", "energy_penalty", "height_reward", "angular_penalty")


@dataclass
class HumanoidRewardConfig:
    """The keyword arguments of `compute_locomotion_reward`, name for name."""

    target_velocity: float = 1.0  # m/s, forward (world +x)
    target_height: float = 0.9  # m, torso frame height (0.95 standing straight)
    # The function's 2 / 1.5 train a policy that stands still (standing earns 3.2 of walking's 4.5 per step);
    # 0.5 / 3 walks at the target speed (README "Humanoid, 4096 envs").
    alive_bonus: float = 0.5
    velocity_weight: float = 3.0
    # Per (N m)^2 summed over the 21 motors. The function's default 0.01 would cost ~600 per step for the initial
    # random policy (sum of squared torques ~6e4), drowning every other term; 1e-5 makes that ~0.6.
    energy_weight: float = 1.0e-5
    height_weight: float = 1.0
    angular_penalty_weight: float = 0.1  # per rad/s of torso angular speed
    fall_threshold: float = 0.4  # m: a torso below this height has fallen (episode ends)

    def __post_init__(self) -> None:
        for name in ("alive_bonus", "velocity_weight", "energy_weight", "height_weight", "angular_penalty_weight",
                     "fall_threshold"):
            value = getattr(self, name)
            if value < 0:
                raise ConfigError(f"task.env.reward.{name}={value} is not allowed: it must be >= 0 (the reward "
                                  f"applies the sign)")
        if self.target_height <= self.fall_threshold:
            raise ConfigError(f"task.env.reward.target_height={self.target_height} is not allowed: it must be above "
                              f"fall_threshold={self.fall_threshold}")


@dataclass
class HumanoidEnvConfig(EnvConfig):
    numEnvs: int = 4096
    numActions: int = 21
    episodeLength: int = 1000
    # Raw joint velocities reach ~50 rad/s under random torques; rl_games' input normalizer does the scaling, so
    # this clip only guards against a diverging simulation.
    clipObservations: float = 100.0
    startHeight: float = 0.96  # torso height (m) at reset: the standing pose with the feet 5 mm above the floor
    resetPositionNoise: float = 0.1  # joint positions = U(-noise, noise) rad at reset (clamped to the limits)
    resetVelocityNoise: float = 0.1  # joint velocities = U(-noise, noise) rad/s at reset
    reward: HumanoidRewardConfig = field(default_factory=HumanoidRewardConfig)

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("resetPositionNoise", "resetVelocityNoise"):
            if getattr(self, name) < 0:
                raise ConfigError(f"task.env.{name}={getattr(self, name)} is not allowed: it must be >= 0")
        if self.startHeight <= self.reward.fall_threshold:
            raise ConfigError(f"task.env.startHeight={self.startHeight} is not allowed: it must be above "
                              f"reward.fall_threshold={self.reward.fall_threshold}")


@dataclass
class HumanoidSimConfig(SimConfig):
    dt: float = 1.0 / 60.0  # the rate the shipped policy (assets/policies/Humanoid.pth) was trained at


@dataclass
class HumanoidTaskConfig(TaskConfig):
    has_floor: ClassVar[bool] = True  # assets/*.xml floor: task.terrain may replace it
    name: str = "Humanoid"
    env: HumanoidEnvConfig = field(default_factory=HumanoidEnvConfig)
    sim: HumanoidSimConfig = field(default_factory=HumanoidSimConfig)
    # IsaacGymEnvs Humanoid's reward keys: dropped with one note, this reward being another function
    isaacgymenvs = IsaacGymEnvsTranslation(
        dropped_env_keys=("headingWeight", "upWeight", "actionsCost", "energyCost", "dofVelocityScale",
                          "angularVelocityScale", "contactForceScale", "jointsAtLimitCost", "deathCost",
                          "terminationHeight"),
        dropped_why="IsaacGymEnvs Humanoid's reward weights; this Humanoid's reward is another function, weighted by "
                    "task.env.reward.*")


def compute_locomotion_reward(
    linear_velocity: torch.Tensor,
    angular_velocity: torch.Tensor,
    torso_height: torch.Tensor,
    joint_torques: torch.Tensor,
    target_velocity: float = 1.0,
    target_height: float = 0.9,
    alive_bonus: float = 2.0,
    velocity_weight: float = 1.5,
    energy_weight: float = 0.01,
    height_weight: float = 1.0,
    angular_penalty_weight: float = 0.1,
    fall_threshold: float = 0.4,
) -> dict[str, torch.Tensor]:
    """Walking reward as named (N,) tensors: `total_reward`, the five components, and bool `fallen` and `done`.

    linear_velocity: (N, 3) m/s torso velocity, world frame (x is forward); angular_velocity: (N, 3) rad/s (only
    its Euclidean norm is used, so any frame); torso_height: (N,) m; joint_torques: (N, 21) N m applied this step.
    A fallen env (torso_height < fall_threshold) gets total_reward = FALL_REWARD, every component 0 and done; the
    others get the sum of the components, in the order returned.
    """
    fallen = torso_height < fall_threshold
    components = {
        "alive_bonus": torch.full_like(torso_height, alive_bonus),
        "velocity_reward": velocity_weight * torch.exp(-2.0 * (linear_velocity[:, 0] - target_velocity).abs()),
        "energy_penalty": -energy_weight * joint_torques.square().sum(-1),
        "height_reward": height_weight * torch.exp(-5.0 * (torso_height - target_height).abs()),
        "angular_penalty": -angular_penalty_weight * torch.linalg.vector_norm(angular_velocity, dim=-1),
    }
    stacked = torch.where(fallen, 0.0, torch.stack(list(components.values())))  # (5, N): one op for every term
    total = torch.where(fallen, FALL_REWARD, stacked.sum(0))
    components = dict(zip(components, stacked.unbind(0)))
    return {"total_reward": total, **components, "fallen": fallen, "done": fallen.clone()}


class Humanoid(VecTask):
    """Walk along world +x at `reward.target_velocity`. Observations follow `obs_layout` (76 values); actions (21)
    are motor controls in [-1, 1] (torque = gear x action), in the order of `joint_names`.
    """

    config_class = HumanoidTaskConfig
    refresh_after_physics = "none"  # observations and reward need only qpos, qvel and actuator forces
    joint_names = [
        "abdomen_z", "abdomen_y", "abdomen_x",
        "right_shoulder_x", "right_shoulder_y", "right_elbow",
        "left_shoulder_x", "left_shoulder_y", "left_elbow",
        "right_hip_x", "right_hip_z", "right_hip_y", "right_knee", "right_ankle_y", "right_ankle_x",
        "left_hip_x", "left_hip_z", "left_hip_y", "left_knee", "left_ankle_y", "left_ankle_x",
    ]
    # (name, size) in observation order (VecTask.obs_layout); `obs_slices[name]` is that name's columns of `obs_buf`.
    obs_layout: tuple[tuple[str, int], ...] = (
        ("joint_pos", 21),  # rad, `joint_names` order
        ("joint_vel", 21),  # rad/s
        ("root_quat_w", 4),  # torso orientation, wxyz, body -> world
        ("root_ang_vel_b", 3),  # rad/s, torso frame
        ("root_lin_vel_b", 3),  # m/s, torso frame
        ("gravity_b", 3),  # unit gravity direction in the torso frame ((0, 0, -1) when upright, on a slope too)
        ("prev_actions", 21),  # the clipped actions of the last step (0 after a reset)
    )

    def __init__(self, cfg: HumanoidTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        self.env_cfg: HumanoidEnvConfig = cfg.env
        if self.actuated_joint_names() != self.joint_names:
            raise ValueError(f"humanoid.xml actuators drive {self.actuated_joint_names()}, expected {self.joint_names}")
        dev = self.device
        self.bind_floating_base("root", self.joint_names, cfg.env.startHeight)  # self.robot: 21 joints
        # (21,) N m per unit of actuator force. MuJoCo's `actuator_force` is in actuator space (= ctrl for these
        # unit-gain motors); a hinge transmission applies gear * actuator_force to its joint.
        self.actuator_gear = torch.tensor(self.mj_model.actuator_gear[:, 0], dtype=torch.float32, device=dev)
        self._reward_kwargs = dataclasses.asdict(cfg.env.reward)
        # Sum over steps of the mean |vx - target| of standing worlds, and the step count: `tracking/vx_abs_error`.
        self._vx_error_sum = torch.zeros((), device=dev)
        self._vx_error_steps = torch.zeros((), device=dev)

    def create_model(self) -> mujoco.MjModel:
        return self.load_model(ASSETS_DIR / "humanoid.xml")  # with task.terrain's ground

    def joint_torques(self) -> torch.Tensor:
        """(N, 21) N m: the torques the motors applied this control step (ctrl is held over the substeps)."""
        return self.sim.actuator_force * self.actuator_gear

    def observation_terms(self) -> dict[str, torch.Tensor]:
        """The observation's named parts, each (N, size) as in `obs_layout`."""
        return {
            "joint_pos": self.robot.dof_pos,
            "joint_vel": self.robot.dof_vel,
            "root_quat_w": self.robot.root_quat_w,
            "root_ang_vel_b": self.robot.root_ang_vel_b,
            "root_lin_vel_b": quat_rotate_inverse(self.robot.root_quat_w, self.robot.root_lin_vel_w),
            "gravity_b": quat_rotate_inverse(self.robot.root_quat_w, self.gravity_dir_w()),
            "prev_actions": self.actions,
        }

    # -- hooks -------------------------------------------------------------------------------------------------------
    def compute_observations(self) -> None:
        self.write_observations(self.observation_terms())

    def compute_reward(self) -> None:
        out = compute_locomotion_reward(self.robot.root_lin_vel_w, self.robot.root_ang_vel_b, self.robot.height(),
                                        self.joint_torques(), **self._reward_kwargs)
        self.reward_terms = {name: out[name] for name in REWARD_COMPONENTS}
        self.reward_terms["fall"] = torch.where(out["fallen"], FALL_REWARD, 0.0)  # so the terms sum to rew_buf
        self.rew_buf.copy_(out["total_reward"])
        self.reset_buf.copy_(out["done"])
        standing = (~out["fallen"]).float()
        vx_error = (self.robot.root_lin_vel_w[:, 0] - self.env_cfg.reward.target_velocity).abs()
        self._vx_error_sum += (vx_error * standing).sum() / standing.sum().clamp(min=1.0)
        self._vx_error_steps += 1

    def pop_log_scalars(self) -> dict[str, float]:
        """The base's scalars plus `tracking/vx_abs_error`: mean |vx - target velocity| (m/s) of standing worlds."""
        scalars = super().pop_log_scalars()
        total, steps = torch.stack([self._vx_error_sum, self._vx_error_steps]).tolist()
        self._vx_error_sum.zero_()
        self._vx_error_steps.zero_()
        scalars["tracking/vx_abs_error"] = total / max(steps, 1.0)
        return scalars

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        self.robot.reset(env_mask, self.env_cfg.resetPositionNoise, self.env_cfg.resetVelocityNoise, self.generator)
