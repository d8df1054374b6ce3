"""MJCF models generated from the kinematic robots' own parameters (snake_dqn.robots).

The n-link swimmer: capsules joined end to end by hinges about z, free to slide and turn in the
plane (two slide joints and a hinge at the first link), no gravity, no contacts. The wheeled snake:
three capsules on a floor under gravity, the first on a free joint, each carrying a pair of
passive wheels at its centre (spheres on their own axle hinges, so each rolls freely along the link
and its friction with the floor resists sliding across it: the no-slip constraint of Eq. 4, held
only as far as friction and MuJoCo's soft contacts hold it). In both, each joint is driven by a
servo tracking the commanded joint trajectory: a position actuator (gain kp) and a velocity
actuator (gain kv) on the same joint, each limited to +-torque_limit. One model can hold K
independent robots (one kinematic tree each, no contacts between them), so that K seeds step in
one mj_step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PhysicsParams:
    """What the kinematic model leaves out. Defaults: light links (the Stokes limit is massless),
    stiff servos; `snake_dqn.apps.physics_validation` measures how the motion departs as these grow."""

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


@dataclass(frozen=True)
class WheeledPhysicsParams(PhysicsParams):
    """The wheeled snake's: links heavy enough for its contacts to be stable at the default step
    (at 0.1 kg and dt 0.01 the soft contacts let the chain skid), wheels that roll freely but grip
    across the link. Friction 5, not a rubber-on-floor 1: where the commanded joint velocity jumps
    between actions the body must change speed within the servos' lag, and at friction 1 those
    forces leave the friction cone (random actions from random starts, dt 0.01: 7.7% of a step's
    displacement lost to skidding far from the singular lines, 30-40% within 0.5 rad of them; at 5,
    1.7% and 6%). `snake_dqn.apps.physics_validation` measures the departure as friction, mass and
    servos vary."""

    link_mass: float = 1.0
    link_radius: float = 0.05
    wheel_radius: float = 0.1  #: sphere radius of each wheel; the links ride at this height
    wheel_mass: float = 0.01  #: kg per wheel
    wheel_track: float = 0.6  #: distance between the two wheels of a pair, across the link
    friction: float = 5.0  #: sliding friction of wheel on floor (both geoms carry it)

    def __post_init__(self):
        super().__post_init__()
        for name in ("wheel_radius", "wheel_mass", "wheel_track", "friction"):
            value = getattr(self, name)
            if isinstance(value, bool) or not np.isfinite(value) or value <= 0:
                raise ValueError(f"physics.{name} must be a positive number, got {value!r}")
        if self.link_radius >= self.wheel_radius:
            raise ValueError(
                f"physics.link_radius={self.link_radius!r} must be below wheel_radius={self.wheel_radius!r}"
                " (the links ride above the floor on their wheels)"
            )


def physics_params_class(robot_name: str) -> type[PhysicsParams]:
    """The parameter set of a robot's MuJoCo model (`robot.physics` holds its fields)."""
    return WheeledPhysicsParams if robot_name == "wheeled" else PhysicsParams


def _servos(prefix: str, n_joints: int, params: PhysicsParams) -> list[str]:
    limit = f'forcelimited="true" forcerange="{-params.torque_limit} {params.torque_limit}"'
    lines = []
    for j in range(1, n_joints + 1):
        lines.append(f'    <position joint="{prefix}_alpha{j}" kp="{params.servo_kp}" {limit}/>')
        lines.append(f'    <velocity joint="{prefix}_alpha{j}" kv="{params.servo_kv}" {limit}/>')
    return lines


def _document(name: str, option: str, default: str, worldbody: list[str], actuators: list[str]) -> str:
    return "\n".join(
        [
            f'<mujoco model="snake_dqn {name}">',
            '  <compiler angle="radian"/>',
            f"  <option {option}/>",
            f"  <default>{default}</default>",
            "  <worldbody>",
            *worldbody,
            "  </worldbody>",
            "  <actuator>",
            *actuators,
            "  </actuator>",
            "</mujoco>",
        ]
    )


def _chain(
    name: str,
    n_links: int,
    length: float,
    limits: np.ndarray,
    params,
    root: list[str],
    height=0.0,
    extra=None,
):
    """The nested bodies of one chain of links: `{name}_link0` at the origin (its proximal end at
    -length/2, at `height`) carrying the `root` joints, `{name}_link{i}` on hinge `{name}_alpha{i}`
    at the far end of link i-1, each a capsule from its frame along x; `extra(i)` adds lines to link i."""
    lines, close = [], []
    for i in range(n_links):
        indent = "  " * (i + 2)
        if i == 0:
            lines.append(f'{indent}<body name="{name}_link0" pos="{-length / 2} 0 {height}">')
            lines += [f"{indent}  {joint}" for joint in root]
        else:
            lo, hi = limits[i - 1]
            lines.append(f'{indent}<body name="{name}_link{i}" pos="{length} 0 0">')
            lines.append(
                f'{indent}  <joint name="{name}_alpha{i}" type="hinge" axis="0 0 1" limited="true" '
                f'range="{lo} {hi}"/>'
            )
        lines.append(
            f'{indent}  <geom fromto="0 0 0 {length} 0 0" size="{params.link_radius}" '
            f'mass="{params.link_mass}"/>'
        )
        lines += [f"{indent}  {line}" for line in (extra(i) if extra else [])]
        close.append(f"{indent}</body>")
    return lines + close[::-1]


def _swimmer_tree(
    k: int, n_links: int, length: float, limits: np.ndarray, params: PhysicsParams
) -> list[str]:
    root = [
        f'<joint name="s{k}_root_{name}" type="{kind}" axis="{axis}"/>'
        for name, kind, axis in (("x", "slide", "1 0 0"), ("y", "slide", "0 1 0"), ("yaw", "hinge", "0 0 1"))
    ]
    return _chain(f"s{k}", n_links, length, limits, params, root)


def swimmer_xml(
    n_links: int, link_length: float, joint_limits: np.ndarray, params: PhysicsParams, n_swimmers: int = 1
) -> str:
    """MJCF of `n_swimmers` swimmers: in swimmer k, body `s{k}_link0` carries the planar root joints
    and body `s{k}_link{i}` hangs from the far end of link i-1 on hinge `s{k}_alpha{i}`. Each body's
    frame sits at its link's proximal end, its centre of mass at the link's centre. Actuators in
    order: per swimmer, per joint, the position servo then the velocity servo."""
    bodies, actuators = [], []
    for k in range(n_swimmers):
        bodies += _swimmer_tree(k, n_links, float(link_length), np.asarray(joint_limits), params)
        actuators += _servos(f"s{k}", n_links - 1, params)
    option = f'timestep="{params.timestep}" gravity="0 0 0" integrator="implicitfast"'
    default = '<geom type="capsule" contype="0" conaffinity="0" rgba="0.2 0.4 0.8 1"/>'
    return _document("swimmer", option, default, bodies, actuators)


def _wheeled_tree(k: int, length: float, limits: np.ndarray, params: WheeledPhysicsParams) -> list[str]:
    grip = f'friction="{params.friction} 0.005 0.0001"'

    def wheels(i: int) -> list[str]:
        return [
            f'<body name="w{k}_wheel{i}{side}" pos="{length / 2} {y} 0">'
            f'<joint name="w{k}_spin{i}{side}" type="hinge" axis="0 1 0"/>'
            f'<geom class="wheel" size="{params.wheel_radius}" mass="{params.wheel_mass}" {grip}/></body>'
            for side, y in (("l", params.wheel_track / 2), ("r", -params.wheel_track / 2))
        ]

    root = [f'<freejoint name="w{k}_root"/>']
    return _chain(f"w{k}", 3, length, limits, params, root, params.wheel_radius, wheels)


def wheeled_xml(
    link_length: float, joint_limits: np.ndarray, params: WheeledPhysicsParams, n_snakes: int = 1
) -> str:
    """MJCF of `n_snakes` wheeled snakes on one floor: in snake k, body `w{k}_link0` carries the
    free joint and body `w{k}_link{i}` hangs from the far end of link i-1 on hinge `w{k}_alpha{i}`;
    each link's wheel pair `w{k}_wheel{i}l/r` sits at its centre. Body frames at the links' proximal
    ends, at axle height. Wheels touch only the floor (not each other, not other snakes)."""
    bodies = [
        f'    <geom name="floor" type="plane" size="0 0 1" contype="0" conaffinity="1" '
        f'friction="{params.friction} 0.005 0.0001" rgba="0.9 0.9 0.9 1"/>'
    ]
    actuators = []
    for k in range(n_snakes):
        bodies += _wheeled_tree(k, float(link_length), np.asarray(joint_limits), params)
        actuators += _servos(f"w{k}", 2, params)
    option = (
        f'timestep="{params.timestep}" gravity="0 0 -9.81" integrator="implicitfast" '
        'cone="elliptic" impratio="10"'
    )
    default = (
        '<geom type="capsule" contype="0" conaffinity="0" rgba="0.8 0.4 0.2 1"/>'
        '<default class="wheel"><geom type="sphere" contype="1" conaffinity="0" rgba="0.1 0.1 0.1 1"/>'
        "</default>"
    )
    return _document("wheeled snake", option, default, bodies, actuators)
