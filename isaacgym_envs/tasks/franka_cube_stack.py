"""FrankaCubeStack: a Franka Panda picks cube A off a table and places it on cube B (IsaacGymEnvs FrankaCubeStack).

Observations, reward stages (distance, lift, align, stack) with their scales, resets and actions follow IsaacGymEnvs'
`franka_cube_stack.py` and `FrankaCubeStack.yaml` (tests/test_franka_cube_stack.py checks them against its formulas
written out), with `task.env.controlType`:
- `osc` (its default): actions (7) are an end-effector pose offset, x [0.1 m, 0.5 rad] per step, and a gripper
  command; operational-space control (tasks/base/osc.py, kp 150, kp_null 10) turns the offset into joint torques from
  the engine's Jacobian and mass matrix;
- `joint_tor`: actions (8) are the 7 arm joint torques, x their effort limits, and the gripper command.
The gripper command opens both fingers fully (>= 0) or closes them (< 0), through position servos.

Deliberate differences: quaternions are wxyz (MuJoCo's) where IsaacGymEnvs' are xyzw; the OSC's Jacobian is the
grip site's, whose velocity it damps (IsaacGymEnvs takes the hand body's Jacobian with the grip site's velocity);
cube B starts resting on the table (IsaacGymEnvs places it at cube A's height, 1 cm into the table); cube A's
rejection sampling away from cube B draws a fixed 20 candidates per reset instead of looping on the host.

The scene is assets/franka_panda/franka_cube_stack.xml. Cube poses come from their free joints (always current), the
end effector and fingertips from frame sensors recomputed after the substeps; a world that was just reset reads the
zeros the reset leaves in `sensordata` for one step. Logged per epoch: `stack/success_rate`, over the worlds that
have finished an episode, the share whose last one ended stacked. Each world counts once: time-outs come in waves
(every world starts together), and between waves the episodes that finish are the early successes, so a rate over
an epoch's finished episodes swings from 0 to 1 (it read >= 0.5 at epoch 46 on the H200 while about 5% stacked).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import torch

from isaacgym_envs.config import EnvConfig, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.contacts import sensor_view
from isaacgym_envs.tasks.base.last_episode import LastEpisode
from isaacgym_envs.tasks.base.osc import OperationalSpaceController
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.tasks.franka_arm import ARM_JOINTS, FrankaArm, scene_spec
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.rotations import quat_from_angle_axis

DEFAULT_DOF_POS = [0.0, 0.1963, 0.0, -2.6180, 0.0, 2.9416, 0.7854, 0.035, 0.035]  # IsaacGymEnvs' start pose
EFFORT_LIMITS = [87.0] * 4 + [12.0] * 3  # N m, the arm joints' (franka_panda_gripper.urdf)
OSC_LIMITS = [0.1] * 3 + [0.5] * 3  # m and rad per step: IsaacGymEnvs' cmd_limit for osc
TABLE_SURFACE = (0.0, 0.0, 1.025)  # m, the table top's centre
CUBE_A_SIZE, CUBE_B_SIZE = 0.05, 0.07  # m
CONTROL_TYPES = ("osc", "joint_tor")


@dataclass
class FrankaCubeStackEnvConfig(EnvConfig):
    numEnvs: int = 8192
    numActions: int = 7  # osc: 7 (pose offset 6, gripper 1); joint_tor: 8 (arm torques 7, gripper 1)
    episodeLength: int = 300
    startPositionNoise: float = 0.25  # m: cube centres ~ table centre + U(-n, n) in x and y
    startRotationNoise: float = 0.785  # rad: cube yaw ~ U(-n, n)
    frankaDofNoise: float = 0.25  # rad: arm joints = default + U(-n, n) at reset (fingers: default)
    actionScale: float = 1.0  # actions are divided by it (IsaacGymEnvs' u_arm * cmd_limit / action_scale)
    distRewardScale: float = 0.1
    liftRewardScale: float = 1.5
    alignRewardScale: float = 2.0
    stackRewardScale: float = 16.0
    controlType: str = "osc"  # one of CONTROL_TYPES: osc (end-effector pose offsets) or joint_tor (torques)
    frankaPositionNoise: float = 0.0  # IsaacGymEnvs' base position noise: the base is fixed here, only 0
    frankaRotationNoise: float = 0.0  # IsaacGymEnvs' base yaw noise: the base is fixed here, only 0

    def __post_init__(self) -> None:
        if self.controlType not in CONTROL_TYPES:
            raise ConfigError(f"task.env.controlType={self.controlType!r} is not allowed; allowed: "
                              f"{', '.join(CONTROL_TYPES)}")
        expected = 7 if self.controlType == "osc" else 8
        if self.numActions != expected:
            raise ConfigError(f"task.env.numActions={self.numActions} does not match controlType="
                              f"{self.controlType}; allowed: {expected}")
        if self.frankaPositionNoise != 0.0 or self.frankaRotationNoise != 0.0:
            raise ConfigError(f"task.env.frankaPositionNoise={self.frankaPositionNoise} and frankaRotationNoise="
                              f"{self.frankaRotationNoise} are not supported: the robot's base is fixed in the MJCF; "
                              f"allowed: 0.0")


@dataclass
class FrankaCubeStackSimConfig(SimConfig):
    dt: float = 0.01667  # IsaacGymEnvs' 1/60


@dataclass
class FrankaCubeStackTaskConfig(TaskConfig):
    name: str = "FrankaCubeStack"
    env: FrankaCubeStackEnvConfig = field(default_factory=FrankaCubeStackEnvConfig)
    sim: FrankaCubeStackSimConfig = field(default_factory=FrankaCubeStackSimConfig)


def franka_cube_stack_reward(
    eef_pos: torch.Tensor,
    eef_lf_pos: torch.Tensor,
    eef_rf_pos: torch.Tensor,
    cube_a_pos: torch.Tensor,
    cube_b_pos: torch.Tensor,
    cfg: FrankaCubeStackEnvConfig,
) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    """IsaacGymEnvs' `compute_franka_reward` (cube stack) as named (N,) terms, and stacked (N,) bool.

    Positions (N, 3) m, world frame: the grip site, the fingertips, the cubes' centres. The stages: distance (hand
    to cube A, or cube A to its place on B once lifted, whichever is higher), lift (cube A 4 cm above its own
    height), align (cube A above B, while lifted), stack (on B, released): a stacked world earns `stack` only.
    """
    table_height = TABLE_SURFACE[2]
    d = torch.linalg.vector_norm(cube_a_pos - eef_pos, dim=-1)
    d_lf = torch.linalg.vector_norm(cube_a_pos - eef_lf_pos, dim=-1)
    d_rf = torch.linalg.vector_norm(cube_a_pos - eef_rf_pos, dim=-1)
    dist_reward = 1.0 - torch.tanh(10.0 * (d + d_lf + d_rf) / 3.0)
    cube_a_height = cube_a_pos[:, 2] - table_height
    lifted = ((cube_a_height - CUBE_A_SIZE) > 0.04).float()
    a_to_b = cube_b_pos - cube_a_pos
    offset = torch.tensor([0.0, 0.0, (CUBE_A_SIZE + CUBE_B_SIZE) / 2.0], device=a_to_b.device)
    align_reward = (1.0 - torch.tanh(10.0 * torch.linalg.vector_norm(a_to_b + offset, dim=-1))) * lifted
    dist_reward = torch.maximum(dist_reward, align_reward)
    aligned = torch.linalg.vector_norm(a_to_b[:, :2], dim=-1) < 0.02
    on_b = (cube_a_height - (CUBE_B_SIZE + CUBE_A_SIZE / 2.0)).abs() < 0.02
    stacked = aligned & on_b & (d > 0.04)  # and the gripper away from cube A
    kept = (~stacked).float()
    terms = {
        "distance": cfg.distRewardScale * dist_reward * kept,
        "lift": cfg.liftRewardScale * lifted * kept,
        "align": cfg.alignRewardScale * align_reward * kept,
        "stack": cfg.stackRewardScale * stacked.float(),
    }
    return terms, stacked


def yaw_quats(angle: torch.Tensor) -> torch.Tensor:
    """(N, 4) wxyz rotations by `angle` (N,) rad about world z."""
    axis = torch.zeros(angle.shape[0], 3, device=angle.device)
    axis[:, 2] = 1.0
    return quat_from_angle_axis(angle, axis)


class FrankaCubeStack(VecTask):
    """Observations follow `obs_layout` (19 with controlType osc, 26 with joint_tor, IsaacGymEnvs' order). Actions
    (7 or 8): see the module docstring.

    Task state (N = num_envs): finger_targets (N, 2) m; last_episode.values["success"] (N,) 1.0 where the world's
    last finished episode ended stacked (PBT's `true_objective`).
    """

    config_class = FrankaCubeStackTaskConfig
    refresh_after_physics = "kinematics"  # the end-effector sensors describe the state after the substeps
    task_measures = (*VecTask.task_measures, "stack/")
    obs_config_keys = (*VecTask.obs_config_keys, "controlType")

    def __init__(self, cfg: FrankaCubeStackTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        self.env_cfg: FrankaCubeStackEnvConfig = cfg.env
        self.control_type = cfg.env.controlType
        self.obs_layout = (
            ("cube_a_quat", 4),  # wxyz, world frame
            ("cube_a_pos", 3),  # m, world frame
            ("cube_a_to_cube_b_pos", 3),  # m: cube B's centre - cube A's
            ("eef_pos", 3),  # m, the grip site, world frame
            ("eef_quat", 4),  # wxyz
            ("q_gripper", 2) if self.control_type == "osc" else ("q", 9),  # m (and rad): finger (all) joint positions
        )
        super().__init__(cfg, sim_device, rl_device, seed)
        m, sim, dev, n = self.mj_model, self.sim, self.device, self.num_envs
        self.arm = FrankaArm(m, sim.qpos, sim.qvel, type(self).__name__, cfg.name)
        self.cube_a_pose, self.cube_a_vel = self._free_joint("cubeA")
        self.cube_b_pose, self.cube_b_vel = self._free_joint("cubeB")
        self.eef_pos_w = sensor_view(m, sim.sensordata, "eef_pos")  # (N, 3) m
        self.eef_quat_w = sensor_view(m, sim.sensordata, "eef_quat")  # (N, 4) wxyz
        self.eef_lf_pos_w = sensor_view(m, sim.sensordata, "eef_lf_pos")
        self.eef_rf_pos_w = sensor_view(m, sim.sensordata, "eef_rf_pos")
        self.default_dof_pos = torch.tensor(DEFAULT_DOF_POS, device=dev)
        self.effort_limits = torch.tensor(EFFORT_LIMITS, device=dev)
        limits = OSC_LIMITS if self.control_type == "osc" else EFFORT_LIMITS
        self.cmd_limit = torch.tensor(limits, device=dev)
        self.finger_targets = self.default_dof_pos[7:].expand(n, 2).clone()
        self.osc = OperationalSpaceController(
            sim, m, "panda_grip_site", ARM_JOINTS, kp=150.0, kp_null=10.0, rest_pos=self.default_dof_pos[:7],
            effort_limit=self.effort_limits) if self.control_type == "osc" else None
        self.last_episode = LastEpisode(n, dev, ("success",))
        self.extras["true_objective"] = self.last_episode.values["success"]
        self._stacked = torch.zeros(n, dtype=torch.bool, device=dev)

    def action_size(self) -> int:
        """7 (pose offset, gripper) with osc, 8 (arm torques, gripper) with joint_tor; the model has 9 actuators."""
        return 7 if self.control_type == "osc" else 8

    def _free_joint(self, name: str) -> tuple[torch.Tensor, torch.Tensor]:
        """(N, 7) pose [pos, wxyz] and (N, 6) velocity views of free joint `name`."""
        joint = self._joint_id(name)
        qadr, vadr = int(self.mj_model.jnt_qposadr[joint]), int(self.mj_model.jnt_dofadr[joint])
        return self.sim.qpos[:, qadr:qadr + 7], self.sim.qvel[:, vadr:vadr + 6]

    def create_model(self) -> mujoco.MjModel:
        return scene_spec("franka_cube_stack.xml").compile()

    # -- hooks -------------------------------------------------------------------------------------------------------
    def observation_terms(self) -> dict[str, torch.Tensor]:
        """The observation's named parts, each (N, size) as in `obs_layout`."""
        return {
            "cube_a_quat": self.cube_a_pose[:, 3:],
            "cube_a_pos": self.cube_a_pose[:, :3],
            "cube_a_to_cube_b_pos": self.cube_b_pose[:, :3] - self.cube_a_pose[:, :3],
            "eef_pos": self.eef_pos_w,
            "eef_quat": self.eef_quat_w,
            "q_gripper": self.arm.dof_pos[:, 7:],
            "q": self.arm.dof_pos,
        }

    def compute_observations(self) -> None:
        self.write_observations(self.observation_terms())

    def pre_physics_step(self, actions: torch.Tensor) -> None:
        u_arm = actions[:, :-1] * self.cmd_limit / self.env_cfg.actionScale
        if self.osc is not None:
            u_arm = self.osc.torques(u_arm)
        opened = (actions[:, -1:] >= 0.0).expand(-1, 2)
        torch.where(opened, self.arm.dof_upper[7:], self.arm.dof_lower[7:], out=self.finger_targets)
        self.sim.ctrl.copy_(torch.cat([u_arm, self.finger_targets], dim=-1))

    def compute_reward(self) -> None:
        self.reward_terms, stacked = franka_cube_stack_reward(
            self.eef_pos_w, self.eef_lf_pos_w, self.eef_rf_pos_w, self.cube_a_pose[:, :3], self.cube_b_pose[:, :3],
            self.env_cfg)
        self.reset_buf.copy_(stacked)
        self._stacked.copy_(stacked)
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)

    def _cube_xy(self, n: int) -> torch.Tensor:
        """(n, 2) cube centres ~ the table's centre + U(-noise, noise) in x and y."""
        noise = self.env_cfg.startPositionNoise
        centre = torch.tensor(TABLE_SURFACE[:2], device=self.device)
        return centre + 2.0 * noise * (self.uniform(0.0, 1.0, (n, 2)) - 0.5)

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        cfg, n, mask = self.env_cfg, self.num_envs, env_mask.unsqueeze(-1)
        finished = env_mask & (self.progress_buf > 0)  # the first reset() ends no episode
        self.last_episode.record(finished, success=self._stacked)
        # Cube B first, then cube A at least (a + b) / sqrt(2) from it (IsaacGymEnvs' 2x effective radii).
        b_xy = self._cube_xy(n)
        a_xy = self._cube_xy(n)
        min_dist = (CUBE_A_SIZE + CUBE_B_SIZE) * math.sqrt(2.0) / 2.0 * 2.0
        for _ in range(19):
            candidate = self._cube_xy(n)
            too_close = torch.linalg.vector_norm(a_xy - b_xy, dim=-1, keepdim=True) < min_dist
            a_xy = torch.where(too_close, candidate, a_xy)
        for pose, vel, xy, size in ((self.cube_b_pose, self.cube_b_vel, b_xy, CUBE_B_SIZE),
                                    (self.cube_a_pose, self.cube_a_vel, a_xy, CUBE_A_SIZE)):
            yaw = 2.0 * cfg.startRotationNoise * (self.uniform(0.0, 1.0, (n,)) - 0.5)
            height = torch.full((n, 1), TABLE_SURFACE[2] + size / 2.0, device=self.device)
            new_pose = torch.cat([xy, height, yaw_quats(yaw)], dim=-1)
            pose.copy_(torch.where(mask, new_pose, pose))
            vel.masked_fill_(mask, 0.0)
        noise = 2.0 * cfg.frankaDofNoise * (self.uniform(0.0, 1.0, (n, 9)) - 0.5)
        pos = torch.clamp(self.default_dof_pos + noise, self.arm.dof_lower, self.arm.dof_upper)
        pos[:, 7:] = self.default_dof_pos[7:]  # the fingers start at their default, without noise
        self.arm.dof_pos.copy_(torch.where(mask, pos, self.arm.dof_pos))
        self.arm.dof_vel.masked_fill_(mask, 0.0)
        self.finger_targets.copy_(torch.where(mask, pos[:, 7:], self.finger_targets))

    def pop_log_scalars(self) -> dict[str, float]:
        """The base's reward terms and health counts, plus `stack/success_rate` over the worlds' last episodes."""
        scalars = super().pop_log_scalars()
        means = self.last_episode.means()
        if means:
            scalars["stack/success_rate"] = means["success"]
        return scalars
