"""Contact forces of named bodies or geoms, from MuJoCo contact sensors, for any floating-base task (base contact
that ends an episode, knee collisions, foot contacts), and each foot's air time (`FeetAirTime`).

The model declares one sensor per body or geom, `<contact name=... body1=... data="found force" reduce="netforce"/>`:
the number of its contacts and their net force. Both engines compute contact sensors inside the physics step (from
the state before the last substep's integration, as IsaacGym's contact_collection "last substep"), so reading them
costs no extra pass and no host sync. The views are zero-copy slices of the simulation's `sensordata`, resolved once
by name.
"""

from __future__ import annotations

import mujoco
import torch

FOUND_FORCE = (1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND)) | (1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE))
NETFORCE = 3  # mjtConDataReduce: none, mindist, maxforce, netforce


class ContactSensors:
    """K named contact sensors of N worlds, adjacent in the model's sensor list, each `data="found force"
    reduce="netforce"`.

    found: (N, K) the number of contacts of each (float, 0 without contact); force: (N, K, 3) N, their net contact
    force (its norm is frame-independent).
    """

    def __init__(self, mj_model: mujoco.MjModel, sensordata: torch.Tensor, names: list[str], owner: str) -> None:
        ids = [self._sensor_id(mj_model, name, owner) for name in names]
        adr = [int(mj_model.sensor_adr[i]) for i in ids]
        if adr != list(range(adr[0], adr[0] + 4 * len(adr), 4)):
            raise ValueError(f"{owner}: contact sensors {names} must follow each other in the model's <sensor> list")
        self.names = list(names)
        block = sensordata[:, adr[0]:adr[0] + 4 * len(adr)].unflatten(1, (len(adr), 4))  # (N, K, 4) view
        self.found = block[..., 0]
        self.force = block[..., 1:]

    @staticmethod
    def _sensor_id(mj_model: mujoco.MjModel, name: str, owner: str) -> int:
        sensor = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_SENSOR, name)
        contact = int(mujoco.mjtSensor.mjSENS_CONTACT)
        if sensor < 0 or int(mj_model.sensor_type[sensor]) != contact:
            listed = [mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_SENSOR, i) for i in range(mj_model.nsensor)
                      if int(mj_model.sensor_type[i]) == contact]
            raise ValueError(f"{owner}: the model has no contact sensor named {name!r}; its contact sensors: "
                             f"{', '.join(n or '?' for n in listed) or 'none'}")
        data, reduce = int(mj_model.sensor_intprm[sensor, 0]), int(mj_model.sensor_intprm[sensor, 1])
        if data != FOUND_FORCE or reduce != NETFORCE or int(mj_model.sensor_dim[sensor]) != 4:
            raise ValueError(f"{owner}: contact sensor {name!r} must be data=\"found force\" reduce=\"netforce\"")
        return sensor

    def force_norm(self) -> torch.Tensor:
        """(N, K) N, the magnitude of each sensor's net contact force."""
        return torch.linalg.vector_norm(self.force, dim=-1)

    def any_above(self, threshold: float) -> torch.Tensor:
        """(N,) bool: some sensor's net contact force exceeds `threshold` N (IsaacGymEnvs' base/knee termination)."""
        return (self.force_norm() > threshold).any(-1)

    def force_on_w(self) -> torch.Tensor:
        """(N, K, 3) N, world frame: the net contact force the rest of the world exerts on each sensor's body or
        geom, as IsaacGym's net contact forces give it (+z: the ground pushes a foot up). MuJoCo's `netforce` is
        the subject's force on the others, its negative (its normal points away from the subject)."""
        return -self.force


class FeetAirTime:
    """Each foot's time in the air since it last touched the ground, for a reward on the first contact after a swing
    (IsaacGymEnvs' AnymalTerrain, legged_gym): air_time (N, F) s, updated in place once per control step."""

    def __init__(self, num_envs: int, num_feet: int, device: torch.device) -> None:
        self.air_time = torch.zeros(num_envs, num_feet, device=device)

    def update(self, contact: torch.Tensor, dt: float) -> tuple[torch.Tensor, torch.Tensor]:
        """One control step of `dt` s with `contact` (N, F) bool (a foot on the ground now). Returns (first_contact
        (N, F) bool: the foot lands this step after a swing; swing_time (N, F) s: its air time including this
        step, read where first_contact), then zeroes the air time of the feet on the ground (IsaacGymEnvs' order)."""
        first_contact = (self.air_time > 0.0) & contact
        self.air_time += dt
        swing_time = self.air_time.clone()
        self.air_time.masked_fill_(contact, 0.0)
        return first_contact, swing_time

    def reset(self, env_mask: torch.Tensor) -> None:
        """Every foot of the worlds where `env_mask` (N,) is True starts on the ground (air time 0)."""
        self.air_time.masked_fill_(env_mask.unsqueeze(-1), 0.0)


def sensor_view(mj_model: mujoco.MjModel, sensordata: torch.Tensor, name: str) -> torch.Tensor:
    """(N, dim) zero-copy view of sensor `name`'s columns of `sensordata`."""
    sensor_id = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_SENSOR, name)
    if sensor_id < 0:
        raise ValueError(f"the model has no sensor {name!r}")
    adr, dim = int(mj_model.sensor_adr[sensor_id]), int(mj_model.sensor_dim[sensor_id])
    return sensordata[:, adr:adr + dim]
