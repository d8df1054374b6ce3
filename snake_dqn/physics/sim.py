"""K MuJoCo swimmers driven like the kinematic one: joint velocities held for t_interval seconds.

The fluid is resistive-force theory, applied by hand: MuJoCo's own fluid models are not (their
linear, viscous drag is isotropic). Each link of length L moving at (v_parallel, v_perp) and turning
at omega in its own frame feels -k (L v_parallel, r L v_perp) at its centre and the moment
-k r L^3 / 12 omega: the drag wrench of the kinematic swimmer (snake_dqn.robots.Swimmer, Eq. 5),
here with the links' inertia and the servos' lag on top. Velocities are read after mj_step1, the
wrench is written to xfrc_applied, and mj_step2 integrates. All K swimmers live in one model (no
contacts between them), so one mj_step and one vectorised drag evaluation serve every seed.
"""

from __future__ import annotations

import numpy as np

from ..robots import Swimmer
from ..robots.base import wrap_angle
from .model import PhysicsParams, swimmer_xml


def _mujoco():
    try:
        import mujoco
    except ImportError as error:  # an optional extra
        raise ImportError("the physics backend needs MuJoCo: pip install -e '.[physics]'") from error
    return mujoco


class MujocoSwimmers:
    """K simulated swimmers. `pose()` (K, 3) is each reference link's centre and angle, `alpha()`
    (K, n_joints) the joint angles; `act(alpha_dot, duration)` tracks the commanded joint paths
    command + alpha_dot t, each joint's command stopping at its limit as the kinematic step's joints do."""

    def __init__(self, robot: Swimmer, n: int = 1, params: PhysicsParams | None = None):
        mujoco = _mujoco()
        self.robot, self.n, self.params = robot, int(n), params or PhysicsParams()
        self._mj = mujoco
        xml = swimmer_xml(robot.n_links, robot.link_length, robot.joint_limits, self.params, self.n)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        names = [[f"s{k}_link{i}" for i in range(robot.n_links)] for k in range(self.n)]
        self._bodies = np.array([[self.model.body(b).id for b in row] for row in names])  # (K, n_links)
        self._roots = self.model.body_rootid[self._bodies]
        self._ref = self._bodies[:, robot.reference_index]
        flat = self._bodies.reshape(-1)
        if not np.array_equal(flat, np.arange(flat[0], flat[0] + len(flat))):
            raise AssertionError("the swimmers' bodies are expected to be numbered consecutively")
        self._span = slice(int(flat[0]), int(flat[0]) + len(flat))  # a view, not a copy, of every link
        self._views()
        self._width = 3 + robot.n_joints  # qpos and qvel entries per swimmer
        self.command = np.zeros((self.n, robot.n_joints))

    def _q(self, array: np.ndarray) -> np.ndarray:
        return array.reshape(self.n, self._width)

    def reset(
        self, alpha: np.ndarray, pose: np.ndarray | None = None, which: np.ndarray | None = None
    ) -> None:
        """Swimmers `which` (all by default) at rest with joint angles alpha (K, n_joints) and the
        reference link's centre and angle at pose (K, 3; the origin by default)."""
        which = np.arange(self.n) if which is None else np.flatnonzero(which)
        alpha = np.asarray(alpha, dtype=float).reshape(self.n, -1)[which]
        pose = np.zeros((self.n, 3)) if pose is None else np.asarray(pose, dtype=float).reshape(self.n, 3)
        links = self.robot.link_poses(pose[which], alpha)  # (k, n_links, 3) centres and angles
        half = self.robot.link_length / 2.0
        first = links[:, 0]
        qpos, qvel = self._q(self.data.qpos), self._q(self.data.qvel)
        qpos[which, 0] = first[:, 0] - half * np.cos(first[:, 2]) + half  # link0's frame starts at -L/2
        qpos[which, 1] = first[:, 1] - half * np.sin(first[:, 2])
        qpos[which, 2] = first[:, 2]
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

    def _views(self) -> None:
        """(K, n_links, .) views of the MjData buffers the drag reads and writes (they never move)."""
        d, b, k = self.data, self._span, self.n
        shape = (k, self.robot.n_links)
        self._cvel = d.cvel[b].reshape(*shape, 6)
        self._xipos = d.xipos[b].reshape(*shape, 3)
        self._xmat = d.xmat[b].reshape(*shape, 9)
        self._xfrc = d.xfrc_applied[b].reshape(*shape, 6)
        self._com = d.subtree_com[b].reshape(*shape, 3)[:, :1]  # each tree's root: the whole swimmer
        self._ctrl = d.ctrl.reshape(k, self.robot.n_joints, 2)

    def _apply_drag(self) -> None:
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

    def act(self, alpha_dot: np.ndarray, duration: float) -> np.ndarray:
        """Hold joint velocities alpha_dot (K, n_joints) for `duration` seconds; returns the unwrapped
        change of each reference angle (K,), followed step by step."""
        mj, m, d = self._mj, self.model, self.data
        lower, upper = self.robot.joint_limits[:, 0], self.robot.joint_limits[:, 1]
        alpha_dot = np.asarray(alpha_dot, dtype=float).reshape(self.n, -1)
        steps = max(1, int(round(duration / m.opt.timestep)))
        times = (np.arange(1, steps + 1) * (duration / steps))[:, None, None]
        # the commanded joint path of every step: position, and velocity while inside the limits
        targets = np.minimum(np.maximum(self.command + alpha_dot * times, lower), upper)
        velocities = np.where((targets > lower) & (targets < upper), alpha_dot, 0.0)
        ctrl = self._ctrl
        previous = self.pose()[:, 2]
        turned = np.zeros(self.n)
        for n in range(steps):
            mj.mj_step1(m, d)
            self._apply_drag()
            ctrl[..., 0] = targets[n]
            ctrl[..., 1] = velocities[n]
            mj.mj_step2(m, d)
            if (n + 1) % 16 == 0 or n + 1 == steps:  # no reference link turns by pi in 16 steps
                theta = self.pose()[:, 2]
                turned += wrap_angle(theta - previous)
                previous = theta
        self.command = targets[-1]
        return turned
