"""K MuJoCo robots driven like the kinematic ones: joint velocities held for t_interval seconds.

`MujocoSnakes` holds what both robots share: servos tracking the commanded joint path, the
reference link's pose and the joint angles read from the simulated bodies, and the kinematic
robot's singularity guard applied to the command (a step whose commanded joint path comes within the
margin is not executed: the servos hold, as the kinematic step rejects it). K swimmers share one
model (no contacts between them, so one mj_step serves every seed); K wheeled snakes are K one-snake
states rolled out together (mujoco.rollout), since one model would join their contacts in one
constraint solve and seed k would then depend, at the solver's tolerance, on the other seeds.

The swimmer's fluid is resistive-force theory, applied by hand: MuJoCo's own fluid models are not
(their linear, viscous drag is isotropic). Each link of length L moving at (v_parallel, v_perp) and
turning at omega in its own frame feels -k (L v_parallel, r L v_perp) at its centre and the moment
-k r L^3 / 12 omega: the drag wrench of the kinematic swimmer (snake_dqn.robots.Swimmer, Eq. 5),
here with the links' inertia and the servos' lag on top. Velocities are read after mj_step1, the
wrench is written to xfrc_applied, and mj_step2 integrates. The wheeled snake needs no force of
ours: its wheels' contacts with the floor carry the constraint (snake_dqn.physics.model), so its
whole action's control sequence is known in advance and runs in MuJoCo's own loop.
"""

from __future__ import annotations

import numpy as np

from ..robots import Swimmer, WheeledSnake
from ..robots.base import KinematicRobot, wrap_angle
from .model import PhysicsParams, WheeledPhysicsParams, swimmer_xml, wheeled_xml


def _mujoco():
    try:
        import mujoco
    except ImportError as error:  # an optional extra
        raise ImportError("the physics backend needs MuJoCo: pip install -e '.[physics]'") from error
    return mujoco


class MujocoSnakes:
    """K simulated robots. `pose()` (K, 3) is each reference link's centre and angle, `alpha()`
    (K, n_joints) the joint angles; `act(alpha_dot, duration)` tracks the commanded joint paths
    command + alpha_dot t, each joint's command stopping at its limit as the kinematic step's joints
    do. Subclasses hold the simulation: `reset`, `pose`, `alpha`, and `_run`, which drives it along
    the commanded path of every MuJoCo step and returns the unwrapped turn of each reference link."""

    params_class = PhysicsParams

    def __init__(self, robot: KinematicRobot, n: int = 1, params: PhysicsParams | None = None):
        self._mj = _mujoco()
        self.robot, self.n, self.params = robot, int(n), params or self.params_class()
        self.command = np.zeros((self.n, robot.n_joints))

    def reset(self, alpha, pose=None, which=None) -> None:
        raise NotImplementedError

    def pose(self) -> np.ndarray:
        raise NotImplementedError

    def alpha(self) -> np.ndarray:
        raise NotImplementedError

    def _run(self, targets: np.ndarray, velocities: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _starts(self, alpha, pose, which):
        """Robots `which`, their joint angles, and where their first link's body frame (its proximal
        end) goes: origin (k, 2) and heading (k,), for the reference link's centre at `pose`."""
        which = np.arange(self.n) if which is None else np.flatnonzero(which)
        alpha = np.asarray(alpha, dtype=float).reshape(self.n, -1)[which]
        pose = np.zeros((self.n, 3)) if pose is None else np.asarray(pose, dtype=float).reshape(self.n, 3)
        first = self.robot.link_poses(pose[which], alpha)[:, 0]  # (k, 3) link 0's centre and angle
        half = self.robot.link_length / 2.0
        origin = first[:, :2] - half * np.stack([np.cos(first[:, 2]), np.sin(first[:, 2])], 1)
        return which, alpha, origin, first[:, 2]

    def guarded(self, alpha_dot: np.ndarray, duration: float) -> np.ndarray:
        """(K,) bool: the commanded joint paths that come within the robot's singularity margin."""
        return self.robot.path_rejected(self.robot.joint_path(self.command, alpha_dot, duration))

    def act(self, alpha_dot: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray]:
        """Hold joint velocities alpha_dot (K, n_joints) for `duration` seconds. Returns the unwrapped
        change of each reference angle (K,), followed step by step, and which commands the
        singularity guard refused (K,; those robots' servos hold their joints)."""
        lower, upper = self.robot.joint_limits[:, 0], self.robot.joint_limits[:, 1]
        alpha_dot = np.asarray(alpha_dot, dtype=float).reshape(self.n, -1)
        refused = self.guarded(alpha_dot, duration)
        alpha_dot = np.where(refused[:, None], 0.0, alpha_dot)
        steps = max(1, int(round(duration / self.params.timestep)))
        times = (np.arange(1, steps + 1) * (duration / steps))[:, None, None]
        # the commanded joint path of every step: position, and velocity while inside the limits
        targets = np.minimum(np.maximum(self.command + alpha_dot * times, lower), upper)
        velocities = np.where((targets > lower) & (targets < upper), alpha_dot, 0.0)
        turned = self._run(targets, velocities)
        self.command = targets[-1]
        return turned, refused


#: the reference angle is read every this many MuJoCo steps to unwrap it (no link turns by pi in 16)
UNWRAP_EVERY = 16


class MujocoSwimmers(MujocoSnakes):
    """K swimmers in a resistive fluid (the drag of Eq. 5 applied to every link), all in one model:
    one mj_step serves every seed."""

    def __init__(self, robot: Swimmer, n: int = 1, params: PhysicsParams | None = None):
        super().__init__(robot, n, params)
        mj = self._mj
        self.model = mj.MjModel.from_xml_string(
            swimmer_xml(robot.n_links, robot.link_length, robot.joint_limits, self.params, self.n)
        )
        self.data = mj.MjData(self.model)
        m, d, k = self.model, self.data, self.n
        names = [[f"s{i}_link{j}" for j in range(robot.n_links)] for i in range(k)]
        self._bodies = np.array([[m.body(b).id for b in row] for row in names])  # (K, n_links)
        self._ref = self._bodies[:, robot.reference_index]
        flat = self._bodies.reshape(-1)
        if not np.array_equal(flat, np.arange(flat[0], flat[0] + len(flat))):
            raise AssertionError("the swimmers' bodies are expected to be numbered consecutively")
        self._width = 3 + robot.n_joints  # qpos and qvel entries per swimmer: x, y, yaw, joints
        b, shape = slice(int(flat[0]), int(flat[0]) + len(flat)), (k, robot.n_links)  # views, not copies
        self._cvel = d.cvel[b].reshape(*shape, 6)
        self._xipos = d.xipos[b].reshape(*shape, 3)
        self._xmat = d.xmat[b].reshape(*shape, 9)
        self._xfrc = d.xfrc_applied[b].reshape(*shape, 6)
        self._com = d.subtree_com[b].reshape(*shape, 3)[:, :1]  # each tree's root: the whole swimmer
        self._ctrl = d.ctrl.reshape(k, robot.n_joints, 2)

    def _q(self, array: np.ndarray) -> np.ndarray:
        return array.reshape(self.n, self._width)

    def reset(self, alpha, pose=None, which=None) -> None:
        """Swimmers `which` (all by default) at rest with joint angles alpha (K, n_joints) and the
        reference link's centre and angle at pose (K, 3; the origin by default)."""
        which, alpha, origin, heading = self._starts(alpha, pose, which)
        qpos, qvel = self._q(self.data.qpos), self._q(self.data.qvel)
        qpos[which, 0] = origin[:, 0] + self.robot.link_length / 2.0  # link0's frame starts at -L/2
        qpos[which, 1] = origin[:, 1]
        qpos[which, 2] = heading
        qpos[which, 3:] = alpha
        qvel[which] = 0.0
        self.command[which] = alpha
        self.data.qacc_warmstart[:] = 0.0
        self._mj.mj_forward(self.model, self.data)

    def pose(self) -> np.ndarray:
        d = self.data
        centre = d.xipos[self._ref]
        return np.stack(
            [centre[:, 0], centre[:, 1], np.arctan2(d.xmat[self._ref, 3], d.xmat[self._ref, 0])], 1
        )

    def alpha(self) -> np.ndarray:
        return self._q(self.data.qpos)[:, 3:].copy()

    def _drag(self) -> None:
        """RFT drag of every link from this step's velocities. Planar: each body's rotation is about z,
        so xmat's first column is (cos, sin) of its angle."""
        cvel, xmat, xfrc = self._cvel, self._xmat, self._xfrc
        lever = self._xipos - self._com
        wz = cvel[..., 2]
        vx = cvel[..., 3] - wz * lever[..., 1]
        vy = cvel[..., 4] + wz * lever[..., 0]
        c, s = xmat[..., 0], xmat[..., 3]
        k_par, k_perp, k_rot = self.robot._drag
        f_par = -k_par * (c * vx + s * vy)
        f_perp = -k_perp * (c * vy - s * vx)
        xfrc[..., 0] = c * f_par - s * f_perp
        xfrc[..., 1] = s * f_par + c * f_perp
        xfrc[..., 5] = -k_rot * wz

    def _run(self, targets: np.ndarray, velocities: np.ndarray) -> np.ndarray:
        mj, m, d, ctrl = self._mj, self.model, self.data, self._ctrl
        previous = self.pose()[:, 2]
        turned = np.zeros(self.n)
        for n in range(len(targets)):
            mj.mj_step1(m, d)
            self._drag()
            ctrl[..., 0] = targets[n]
            ctrl[..., 1] = velocities[n]
            mj.mj_step2(m, d)
            if (n + 1) % UNWRAP_EVERY == 0 or n + 1 == len(targets):
                theta = self.pose()[:, 2]
                turned += wrap_angle(theta - previous)
                previous = theta
        return turned


class MujocoWheeledSnakes(MujocoSnakes):
    """K wheeled snakes, each link on a pair of passive wheels (Eq. 4's constraint held by friction).
    Each snake is its own one-snake simulation (a row of `state`), all K rolled out together by
    mujoco.rollout: their contacts' constraint solves stay separate, so seed k of K moves exactly as
    it does alone. The first link's free joint starts level at axle height."""

    params_class = WheeledPhysicsParams

    def __init__(self, robot: WheeledSnake, n: int = 1, params: WheeledPhysicsParams | None = None):
        super().__init__(robot, n, params)
        from mujoco import rollout

        mj = self._mj
        self._rollout = rollout.rollout
        self.model = mj.MjModel.from_xml_string(
            wheeled_xml(robot.link_length, robot.joint_limits, self.params)
        )
        self.data = mj.MjData(self.model)
        self._spec = mj.mjtState.mjSTATE_FULLPHYSICS
        m = self.model
        self._alpha_qpos = np.array([m.jnt_qposadr[m.joint(f"w0_alpha{j}").id] for j in (1, 2)])
        self._root = int(m.jnt_qposadr[m.joint("w0_root").id])  # x, y, z, then the quaternion w, x, y, z
        self.state = np.zeros((self.n, mj.mj_stateSize(m, self._spec)))
        for k in range(self.n):  # at rest in the model's own start until reset
            mj.mj_getState(m, self.data, self.state[k], self._spec)

    def _qpos(self, state: np.ndarray) -> np.ndarray:
        return state[..., 1 : 1 + self.model.nq]  # the state is time, qpos, qvel

    def reset(self, alpha, pose=None, which=None) -> None:
        """Snakes `which` (all by default) at rest with joint angles alpha (K, 2) and the reference
        link's centre and angle at pose (K, 3; the origin by default)."""
        mj, m, d = self._mj, self.model, self.data
        which, alpha, origin, heading = self._starts(alpha, pose, which)
        for i, k in enumerate(which):
            mj.mj_resetData(m, d)
            d.qpos[self._root : self._root + 2] = origin[i]
            d.qpos[self._root + 3], d.qpos[self._root + 6] = np.cos(heading[i] / 2), np.sin(heading[i] / 2)
            d.qpos[self._alpha_qpos] = alpha[i]
            mj.mj_getState(m, d, self.state[k], self._spec)
        self.command[which] = alpha

    def _frame(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The first link's origin (..., 2) and its x axis in the plane (..., 2), from its quaternion."""
        w, x, y, z = (qpos[..., self._root + 3 + i] for i in range(4))
        axis = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y + w * z)], axis=-1)
        return qpos[..., self._root : self._root + 2], axis

    def pose(self) -> np.ndarray:
        origin, axis = self._frame(self._qpos(self.state))
        centre = origin + (self.robot.link_length / 2.0) * axis / np.linalg.norm(axis, axis=-1, keepdims=True)
        return np.concatenate([centre, np.arctan2(axis[:, 1], axis[:, 0])[:, None]], axis=1)

    def alpha(self) -> np.ndarray:
        return self._qpos(self.state)[:, self._alpha_qpos].copy()

    def _run(self, targets: np.ndarray, velocities: np.ndarray) -> np.ndarray:
        control = np.stack([targets, velocities], axis=-1).reshape(len(targets), self.n, -1)  # per joint
        states, _ = self._rollout(
            self.model,
            self.data,
            self.state,
            control.transpose(1, 0, 2),
            initial_warmstart=np.zeros((self.n, self.model.nv)),
        )
        marks = np.unique(
            np.append(np.arange(UNWRAP_EVERY - 1, len(targets), UNWRAP_EVERY), len(targets) - 1)
        )
        _, axis = self._frame(self._qpos(states[:, marks]))
        theta = np.concatenate([self.pose()[:, 2:], np.arctan2(axis[..., 1], axis[..., 0])], axis=1)
        self.state = states[:, -1].copy()
        return wrap_angle(np.diff(theta, axis=1)).sum(axis=1)


def simulator_for(robot: KinematicRobot) -> type[MujocoSnakes]:
    """The MuJoCo model of a kinematic robot."""
    if isinstance(robot, Swimmer):
        return MujocoSwimmers
    if isinstance(robot, WheeledSnake):
        return MujocoWheeledSnakes
    raise ValueError(f"no MuJoCo model of robot {type(robot).__name__} (swimmer and wheeled have one)")
