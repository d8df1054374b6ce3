"""MJCF models generated from the kinematic robots' own parameters (snake_dqn.robots).

The n-link swimmer: capsules joined end to end by hinges about z, free to slide and turn in the
plane (two slide joints and a hinge at the first link), no gravity, no contacts. Each joint is
driven by a servo tracking the commanded joint trajectory: a position actuator (gain kp) and a
velocity actuator (gain kv) on the same joint, each limited to +-torque_limit. One model can hold
K independent swimmers (one kinematic tree each), so that K seeds step in one mj_step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PhysicsParams:
    """What the kinematic model leaves out. Defaults: light links (the Stokes limit is massless),
    stiff servos; `snake_dqn.physics.validation` measures how the motion departs as these grow."""

    link_mass: float = 0.1  #: kg per link (uniform capsule)
    link_radius: float = 0.1  #: capsule radius (length units); drawn, and in the inertia
    timestep: float = 0.01  #: MuJoCo's step (s)
    servo_kp: float = 2000.0  #: position gain (N m / rad)
    servo_kv: float = 200.0  #: velocity gain (N m s / rad), on the commanded joint velocity
    torque_limit: float = 1000.0  #: each actuator's force range (N m)

    def __post_init__(self):
        for name in ("link_mass", "link_radius", "timestep", "servo_kp", "servo_kv", "torque_limit"):
            value = getattr(self, name)
            if isinstance(value, bool) or not np.isfinite(value) or value <= 0:
                raise ValueError(f"physics.{name} must be a positive number, got {value!r}")


def _swimmer_tree(
    k: int, n_links: int, length: float, limits: np.ndarray, params: PhysicsParams
) -> list[str]:
    lines, close = [], []
    for i in range(n_links):
        indent = "  " * (i + 2)
        if i == 0:
            lines.append(f'{indent}<body name="s{k}_link0" pos="{-length / 2} 0 0">')
            for name, kind, axis in (
                ("x", "slide", "1 0 0"),
                ("y", "slide", "0 1 0"),
                ("yaw", "hinge", "0 0 1"),
            ):
                lines.append(f'{indent}  <joint name="s{k}_root_{name}" type="{kind}" axis="{axis}"/>')
        else:
            lo, hi = limits[i - 1]
            lines.append(f'{indent}<body name="s{k}_link{i}" pos="{length} 0 0">')
            lines.append(
                f'{indent}  <joint name="s{k}_alpha{i}" type="hinge" axis="0 0 1" limited="true" '
                f'range="{lo} {hi}"/>'
            )
        lines.append(
            f'{indent}  <geom fromto="0 0 0 {length} 0 0" size="{params.link_radius}" '
            f'mass="{params.link_mass}"/>'
        )
        close.append(f"{indent}</body>")
    return lines + close[::-1]


def swimmer_xml(
    n_links: int, link_length: float, joint_limits: np.ndarray, params: PhysicsParams, n_swimmers: int = 1
) -> str:
    """MJCF of `n_swimmers` swimmers: in swimmer k, body `s{k}_link0` carries the planar root joints
    and body `s{k}_link{i}` hangs from the far end of link i-1 on hinge `s{k}_alpha{i}`. Each body's
    frame sits at its link's proximal end, its centre of mass at the link's centre. Actuators in
    order: per swimmer, per joint, the position servo then the velocity servo."""
    limit = f'forcelimited="true" forcerange="{-params.torque_limit} {params.torque_limit}"'
    bodies, actuators = [], []
    for k in range(n_swimmers):
        bodies += _swimmer_tree(k, n_links, float(link_length), np.asarray(joint_limits), params)
        for j in range(1, n_links):
            actuators.append(f'    <position joint="s{k}_alpha{j}" kp="{params.servo_kp}" {limit}/>')
            actuators.append(f'    <velocity joint="s{k}_alpha{j}" kv="{params.servo_kv}" {limit}/>')
    return "\n".join(
        [
            '<mujoco model="snake_dqn swimmer">',
            '  <compiler angle="radian"/>',
            f'  <option timestep="{params.timestep}" gravity="0 0 0" integrator="implicitfast"/>',
            '  <default><geom type="capsule" contype="0" conaffinity="0" rgba="0.2 0.4 0.8 1"/></default>',
            "  <worldbody>",
            *bodies,
            "  </worldbody>",
            "  <actuator>",
            *actuators,
            "  </actuator>",
            "</mujoco>",
        ]
    )
