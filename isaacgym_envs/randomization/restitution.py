"""The coefficient of restitution as MuJoCo's contacts give it: a table measured by dropping a sphere, and the
damping ratio (`geom_solref[1]`) that gives each drawn coefficient.

MuJoCo has no restitution parameter: a contact is a damped spring in the constraint's reference acceleration, so
`physics.restitution` draws the coefficient and maps it through this table to a per-world damping ratio.
"""

from __future__ import annotations

import math

import mujoco
import torch

from isaacgym_envs.config import RandomParamConfig
from isaacgym_envs.utils.errors import ConfigError

_BOUNCE_XML = """<mujoco><option timestep="{timestep}"/><worldbody>
<geom type="plane" size="1 1 0.1" solref="{timeconst} {ratio}" solimp="{solimp}"/>
<body pos="0 0 {start}"><freejoint/><geom type="sphere" size="0.05" mass="1" solref="{timeconst} {ratio}"
 solimp="{solimp}"/></body></worldbody></mujoco>"""
_KEY = "task.randomization.physics.restitution"


def _bounce(timestep: float, timeconst: float, solimp: str, ratio: float, drop: float = 0.3) -> float:
    """sqrt(apex after the first bounce / drop height) of a sphere dropped on a plane: the restitution MuJoCo gives."""
    model = mujoco.MjModel.from_xml_string(_BOUNCE_XML.format(timestep=timestep, timeconst=timeconst, ratio=ratio,
                                                              solimp=solimp, start=drop + 0.05))
    data = mujoco.MjData(model)
    touched, apex = False, 0.0
    for _ in range(int(4.0 / timestep)):
        mujoco.mj_step(model, data)
        touched |= data.ncon > 0
        if touched and data.ncon == 0:
            apex = max(apex, float(data.qpos[2]) - 0.05)
            if data.qvel[2] < 0:
                break
    return math.sqrt(max(apex, 0.0) / drop)


def restitution_table(timestep: float, timeconst: float, solimp: tuple[float, ...]) -> tuple[list[float],
                                                                                                list[float]]:
    """(restitutions ascending, damping ratios) that MuJoCo's contact gives at this timestep and solref time
    constant, measured by dropping a sphere (MuJoCo C, ~0.1 s once per task).

    A contact is a damped spring in the constraint's reference acceleration (solref = (timeconst, dampratio)); it
    leaves the surface once its force would pull, so the bounce is not the textbook exp(-zeta pi / sqrt(1 - zeta^2))
    and is measured instead. Damping ratios go down from 1 (critical: no bounce) only while the bounce rises
    smoothly and stays below 1: lower ratios make the contact too stiff for the timestep and it gains energy.
    """
    solimp_text = " ".join(f"{v:g}" for v in solimp)
    restitutions, ratios = [0.0], [1.0]
    for ratio in [1.0 - 0.025 * k for k in range(1, 40)]:
        e = _bounce(timestep, timeconst, solimp_text, ratio)
        if e == 0.0:  # still no bounce near critical damping
            continue
        rise = e - restitutions[-1]
        if rise <= 0.0 or e >= 0.98 or (len(restitutions) > 3 and rise > 3.0 * (restitutions[-1] - restitutions[-2])):
            break  # no longer smooth: the contact starts to gain energy
        restitutions.append(e)
        ratios.append(ratio)
    return restitutions, ratios


def restitution_curve(param: RandomParamConfig, mj_model: mujoco.MjModel,
                      device: torch.device) -> tuple[torch.Tensor, torch.Tensor]:
    """(restitutions, damping ratios) of `mj_model`'s contacts on `device`, for `interpolate`; one-line ConfigErrors
    for a model without (timeconst, dampratio) solrefs and for a range its timestep cannot bounce."""
    m = mj_model
    if (m.geom_solref <= 0).any():
        raise ConfigError(f"{_KEY}: the model sets a direct (negative) geom solref; restitution needs "
                          f"solref = (timeconst, dampratio) > 0 on every geom")
    restitutions, ratios = restitution_table(float(m.opt.timestep), float(m.geom_solref[:, 0].max()),
                                             tuple(m.geom_solimp[0]))
    if param.range[1] > restitutions[-1]:
        raise ConfigError(f"{_KEY}.range={param.range} is not allowed: at this timestep "
                          f"({m.opt.timestep:.4g} s) MuJoCo's contacts bounce with restitution up to "
                          f"{restitutions[-1]:.2f}; more needs a smaller task.sim.dt or more substeps")
    return torch.tensor(restitutions, device=device), torch.tensor(ratios, device=device)


def interpolate(x: torch.Tensor, xs: torch.Tensor, ys: torch.Tensor) -> torch.Tensor:
    """Piecewise-linear y(x) through the points (xs ascending, ys), clamped at the ends."""
    i = torch.searchsorted(xs, x.contiguous()).clamp(1, xs.numel() - 1)
    x0, x1, y0, y1 = xs[i - 1], xs[i], ys[i - 1], ys[i]
    t = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
    return y0 + t * (y1 - y0)
