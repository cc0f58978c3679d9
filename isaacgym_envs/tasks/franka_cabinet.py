"""FrankaCabinet: a Franka Panda opens a cabinet's top drawer by its handle (IsaacGymEnvs FrankaCabinet).

Observations, reward terms and scales, resets and actions follow IsaacGymEnvs' `franka_cabinet.py` and
`FrankaCabinet.yaml` (tests/test_franka.py checks them against its formulas written out):
- actions (9) move joint position targets: targets += speed scale (fingers 0.1) x dt x action x actionScale,
  clamped to the joint limits; the MJCF's position servos (kp 400, kd 80) track them;
- the grasp frames are IsaacGymEnvs': the fingers' midpoint in panda_link7, moved 0.04 m along link7's y, with the
  hand's orientation (site `panda_grasp`), and (0.3, 0.01, 0) in the drawer (site `drawer_grasp`);
- an episode ends when the drawer is open past 0.39 m (a termination, as there) or after `episodeLength` steps.

The scene is assets/franka_panda/franka_cabinet.xml: one drawer on a slide (the drawer_top joint of IsaacGymEnvs'
cabinet, its 4th dof there), `numProps` loose boxes in it, the cabinet a mocap body so that `startPositionNoise` moves
it per world. Poses come from frame sensors, recomputed after the substeps (`refresh_after_physics`); a world that
was just reset reads the zeros the reset leaves in `sensordata` for one step (IsaacGymEnvs' rigid-body states are
as stale there).

Logged per epoch besides the reward terms: `drawer/opening_m` (mean drawer opening over worlds and steps), and over
the worlds that have finished an episode, from each one's last: `drawer/final_opening_m` and `drawer/success_rate`
(ended with the drawer open >= successOpening, as an episode ended by the 0.39 m termination always is). Each world
counts once: time-outs come in waves (every world starts together), so between waves the episodes that finish are
the early successes, and a rate over the episodes finished in an epoch swings between them (read 0.87 at 200 s on
the H200 while the per-world rate was lower).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import torch

from isaacgym_envs.config import EnvConfig, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.contacts import sensor_view
from isaacgym_envs.tasks.base.last_episode import LastEpisode
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.tasks.franka_arm import JOINTS, FrankaArm, scene_spec
from isaacgym_envs.utils.errors import ConfigError

DEFAULT_DOF_POS = [1.157, -1.066, -0.155, -2.239, -1.841, 1.003, 0.469, 0.035, 0.035]  # IsaacGymEnvs' start pose
OPENED = 0.39  # m: IsaacGymEnvs' "drawer is open" (the episode ends, the last bonus is paid)
PROP_SIZE = 0.08  # m, the edge of IsaacGymEnvs' prop boxes (density 400)
PROP_SPACING = 0.09  # m between their centres


@dataclass
class FrankaCabinetEnvConfig(EnvConfig):
    numEnvs: int = 4096
    numActions: int = 9
    episodeLength: int = 500
    startPositionNoise: float = 0.0  # m: each world's cabinet moves by x, y ~ U(-n/2, n/2), z ~ U(0, n/2), once
    numProps: int = 16  # loose 8 cm boxes in the drawer (IsaacGymEnvs' props); 0: none
    actionScale: float = 7.5  # rad/s of joint target per unit action (fingers: x 0.1, m/s)
    dofVelocityScale: float = 0.1
    distRewardScale: float = 2.0
    rotRewardScale: float = 0.5
    aroundHandleRewardScale: float = 0.25
    openRewardScale: float = 7.5
    fingerDistRewardScale: float = 5.0
    actionPenaltyScale: float = 0.01
    resetPositionNoise: float = 0.25  # rad: joint positions = default + U(-n/2, n/2) at reset (IsaacGymEnvs' 0.25)
    successOpening: float = 0.3  # m: an episode that ends with the drawer open this far counts as a success

    def __post_init__(self) -> None:
        if self.numProps < 0:
            raise ConfigError(f"task.env.numProps={self.numProps} is not allowed: it must be >= 0")
        if self.startPositionNoise < 0 or self.resetPositionNoise < 0:
            raise ConfigError(f"task.env.startPositionNoise={self.startPositionNoise} and resetPositionNoise="
                              f"{self.resetPositionNoise} are not allowed: they must be >= 0")
        if not 0.0 < self.successOpening <= 0.4:
            raise ConfigError(f"task.env.successOpening={self.successOpening} is not allowed: it must be in "
                              f"(0, 0.4] m (the drawer's travel)")


@dataclass
class FrankaCabinetTaskConfig(TaskConfig):
    name: str = "FrankaCabinet"
    env: FrankaCabinetEnvConfig = field(default_factory=FrankaCabinetEnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)


def franka_cabinet_reward(
    franka_grasp_pos: torch.Tensor,
    drawer_grasp_pos: torch.Tensor,
    gripper_forward: torch.Tensor,
    drawer_inward: torch.Tensor,
    gripper_up: torch.Tensor,
    drawer_up: torch.Tensor,
    lfinger_pos: torch.Tensor,
    rfinger_pos: torch.Tensor,
    drawer_pos: torch.Tensor,
    actions: torch.Tensor,
    cfg: FrankaCabinetEnvConfig,
) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    """IsaacGymEnvs' `compute_franka_reward` as named (N,) terms, and terminations (N,) bool (drawer open > 0.39 m).

    Positions (N, 3) m and unit axes (N, 3), world frame: the grasp points, the gripper's forward (z) and up (y) axes,
    the drawer's inward (-x) and up (z) axes, the finger bodies; drawer_pos (N,) m open; actions (N, 9).
    Fingers behind the handle (x below its x - 0.04 m: "bad style") replace every term by `bad_style` = -1, so the
    terms always sum to the reward.
    """
    d = torch.linalg.vector_norm(franka_grasp_pos - drawer_grasp_pos, dim=-1)
    dist_reward = (1.0 / (1.0 + d**2)) ** 2
    dist_reward = torch.where(d <= 0.02, dist_reward * 2.0, dist_reward)
    dot1 = (gripper_forward * drawer_inward).sum(-1)  # approach along the drawer's inward axis
    dot2 = (gripper_up * drawer_up).sum(-1)  # fingers open vertically
    rot_reward = 0.5 * (torch.sign(dot1) * dot1**2 + torch.sign(dot2) * dot2**2)
    handle_z = drawer_grasp_pos[:, 2]
    around = (lfinger_pos[:, 2] > handle_z) & (rfinger_pos[:, 2] < handle_z)  # left finger above, right below
    around_reward = 0.5 * around.float()
    finger_dist = (0.04 - (lfinger_pos[:, 2] - handle_z).abs()) + (0.04 - (rfinger_pos[:, 2] - handle_z).abs())
    finger_dist_reward = torch.where(around, finger_dist, torch.zeros_like(finger_dist))
    open_reward = drawer_pos * around_reward + drawer_pos
    bonus = (0.5 * (drawer_pos > 0.01).float() + around_reward * (drawer_pos > 0.2).float()
             + 2.0 * around_reward * (drawer_pos > OPENED).float())
    terms = {
        "distance": cfg.distRewardScale * dist_reward,
        "rotation": cfg.rotRewardScale * rot_reward,
        "around_handle": cfg.aroundHandleRewardScale * around_reward,
        "open": cfg.openRewardScale * open_reward,
        "finger_distance": cfg.fingerDistRewardScale * finger_dist_reward,
        "action_penalty": -cfg.actionPenaltyScale * (actions**2).sum(-1),
        "open_bonus": bonus,
    }
    behind = drawer_grasp_pos[:, 0] - 0.04  # IsaacGymEnvs' distX_offset
    bad_style = (lfinger_pos[:, 0] < behind) | (rfinger_pos[:, 0] < behind)
    kept = (~bad_style).float()
    terms = {name: term * kept for name, term in terms.items()}
    terms["bad_style"] = -bad_style.float()
    return terms, drawer_pos > OPENED


def prop_positions(num_props: int, drawer_pos_w: list[float]) -> list[list[float]]:
    """IsaacGymEnvs' prop grid: ceil(sqrt(n)) per row, 0.09 m apart, centred on the drawer's origin (world, m)."""
    per_row = math.ceil(math.sqrt(num_props))
    start = -0.5 * PROP_SPACING * (per_row - 1)
    x0, y0, z0 = drawer_pos_w
    return [[x0 + start + (i % per_row) * PROP_SPACING, y0 + start + (i // per_row) * PROP_SPACING, z0]
            for i in range(num_props)]


class FrankaCabinet(VecTask):
    """Observations follow `obs_layout` (23 values, IsaacGymEnvs' order). Actions (9): joint target velocities in
    [-1, 1] x actionScale, in `JOINTS` order (arm joints 1-7, left and right finger).

    Task state (N = num_envs): targets (N, 9) the joint position targets; cabinet_offset_w (N, 3) m, each world's
    cabinet displacement (startPositionNoise); last_episode.values["success"] (N,) 1.0 where the world's last
    finished episode succeeded (PBT's `true_objective`), and ["final_opening"] m, its drawer opening at the end.
    """

    config_class = FrankaCabinetTaskConfig
    refresh_after_physics = "kinematics"  # the frame sensors describe the state after the substeps
    task_measures = (*VecTask.task_measures, "drawer/")
    obs_layout: tuple[tuple[str, int], ...] = (
        ("dof_pos_scaled", 9),  # joint positions mapped from their limits to [-1, 1], `JOINTS` order
        ("dof_vel_scaled", 9),  # joint velocities x dofVelocityScale
        ("to_target", 3),  # m, world frame: drawer grasp point - Franka grasp point
        ("drawer_pos", 1),  # m the drawer is open
        ("drawer_vel", 1),  # m/s
    )

    def __init__(self, cfg: FrankaCabinetTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        self.env_cfg: FrankaCabinetEnvConfig = cfg.env
        m, sim, dev, n = self.mj_model, self.sim, self.device, self.num_envs
        owner = type(self).__name__
        self.arm = FrankaArm(m, sim.qpos, sim.qvel, owner, cfg.name)
        drawer = self._joint_id("drawer_top_joint")
        self.drawer_pos = sim.qpos[:, int(m.jnt_qposadr[drawer])]  # (N,) m open, view
        self.drawer_vel = sim.qvel[:, int(m.jnt_dofadr[drawer])]  # (N,) m/s, view
        sensor = lambda name: sensor_view(m, sim.sensordata, name)  # noqa: E731  (N, 3) world-frame views
        self.franka_grasp_pos_w = sensor("franka_grasp_pos")
        self.gripper_forward_w = sensor("franka_grasp_forward")  # the grasp frame's z axis
        self.gripper_up_w = sensor("franka_grasp_up")  # its y axis
        self.drawer_grasp_pos_w = sensor("drawer_grasp_pos")
        self.drawer_outward_w = sensor("drawer_grasp_outward")  # the drawer's x axis (inward is -x)
        self.drawer_up_w = sensor("drawer_grasp_up")
        self.lfinger_pos_w = sensor("lfinger_pos")
        self.rfinger_pos_w = sensor("rfinger_pos")
        self.default_dof_pos = torch.tensor(DEFAULT_DOF_POS, device=dev)  # (9,)
        self.speed_scales = torch.tensor([1.0] * 7 + [0.1] * 2, device=dev)  # (9,) IsaacGymEnvs' dof speed scales
        self.targets = self.default_dof_pos.expand(n, 9).clone()  # (N, 9) joint position targets
        self.cabinet_offset_w = torch.zeros(n, 3, device=dev)
        noise = cfg.env.startPositionNoise
        if noise > 0:  # IsaacGymEnvs draws it once per env, when the envs are created
            offset = torch.stack([self.uniform(-0.5, 0.5, (n,)), self.uniform(-0.5, 0.5, (n,)),
                                  self.uniform(0.0, 0.5, (n,))], dim=-1)
            self.cabinet_offset_w.copy_(noise * offset)
        cabinet_mocap = int(m.body_mocapid[self.body_id("cabinet")])
        sim.mocap_pos[:, cabinet_mocap] = torch.as_tensor(m.body_pos[self.body_id("cabinet")], dtype=torch.float32,
                                                          device=dev) + self.cabinet_offset_w
        self.props_pos_w = None  # (N, numProps, 3) views of the props' free-joint positions
        if cfg.env.numProps:
            start = int(m.jnt_qposadr[self._joint_id("prop0")])
            props = sim.qpos[:, start:start + 7 * cfg.env.numProps].unflatten(1, (cfg.env.numProps, 7))
            self.props_pos_w = props[..., :3]
        self.last_episode = LastEpisode(n, dev, ("success", "final_opening"))
        self.extras["true_objective"] = self.last_episode.values["success"]
        self._opening = torch.zeros(n, device=dev)  # the drawer opening of the last step (the final one at a reset)
        self._log = torch.zeros(2, device=dev)  # opening sum, steps

    def create_model(self) -> mujoco.MjModel:
        spec = scene_spec("franka_cabinet.xml")
        drawer_w = [0.0515, 0.0, 0.4 + 0.3172]  # the drawer_top body's origin, world frame, cabinet in place
        for i, pos in enumerate(prop_positions(self.cfg.env.numProps, drawer_w)):
            body = spec.worldbody.add_body(name=f"prop{i}", pos=pos)
            body.add_freejoint(name=f"prop{i}")
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[PROP_SIZE / 2] * 3, density=400.0,
                          rgba=[0.9, 0.6, 0.2, 1.0])
        return spec.compile()

    # -- hooks -------------------------------------------------------------------------------------------------------
    def observation_terms(self) -> dict[str, torch.Tensor]:
        """The observation's named parts, each (N, size) as in `obs_layout`."""
        return {
            "dof_pos_scaled": self.arm.dof_pos_scaled(),
            "dof_vel_scaled": self.arm.dof_vel * self.env_cfg.dofVelocityScale,
            "to_target": self.drawer_grasp_pos_w - self.franka_grasp_pos_w,
            "drawer_pos": self.drawer_pos.unsqueeze(-1),
            "drawer_vel": self.drawer_vel.unsqueeze(-1),
        }

    def compute_observations(self) -> None:
        self.write_observations(self.observation_terms())

    def pre_physics_step(self, actions: torch.Tensor) -> None:
        step = self.speed_scales * (self.dt * self.env_cfg.actionScale) * actions
        torch.clamp(self.targets + step, self.arm.dof_lower, self.arm.dof_upper, out=self.targets)
        self.sim.ctrl.copy_(self.targets)

    def compute_reward(self) -> None:
        self.reward_terms, opened = franka_cabinet_reward(
            self.franka_grasp_pos_w, self.drawer_grasp_pos_w, self.gripper_forward_w, -self.drawer_outward_w,
            self.gripper_up_w, self.drawer_up_w, self.lfinger_pos_w, self.rfinger_pos_w, self.drawer_pos,
            self.actions, self.env_cfg)
        self.reset_buf.copy_(opened)
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)
        self._opening.copy_(self.drawer_pos)
        self._log[:2] += torch.stack([self.drawer_pos.mean(), torch.ones((), device=self.device)])

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        mask = env_mask.unsqueeze(-1)
        finished = env_mask & (self.progress_buf > 0)  # the first reset() ends no episode
        self.last_episode.record(finished, success=self._opening >= self.env_cfg.successOpening,
                                 final_opening=self._opening)
        noise = self.env_cfg.resetPositionNoise
        pos = self.default_dof_pos + noise * (self.uniform(0.0, 1.0, (self.num_envs, len(JOINTS))) - 0.5)
        pos = torch.clamp(pos, self.arm.dof_lower, self.arm.dof_upper)
        self.arm.dof_pos.copy_(torch.where(mask, pos, self.arm.dof_pos))
        self.arm.dof_vel.masked_fill_(mask, 0.0)
        self.targets.copy_(torch.where(mask, pos, self.targets))
        # The drawer is closed and at rest, the props back at their start: qpos0, which `sim.reset_worlds` wrote.
        if self.props_pos_w is not None:
            moved = self.props_pos_w + self.cabinet_offset_w.unsqueeze(1)
            self.props_pos_w.copy_(torch.where(mask.unsqueeze(-1), moved, self.props_pos_w))

    def pop_log_scalars(self) -> dict[str, float]:
        """The base's reward terms and health counts, plus the `drawer/*` opening and success figures."""
        scalars = super().pop_log_scalars()
        opening_sum, steps = self._log.tolist()
        self._log.zero_()
        scalars["drawer/opening_m"] = opening_sum / max(steps, 1.0)
        means = self.last_episode.means()
        if means:
            scalars["drawer/final_opening_m"] = means["final_opening"]
            scalars["drawer/success_rate"] = means["success"]
        return scalars
