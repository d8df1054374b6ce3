"""Exact steps remembered: a kinematic snake is SE(2)-invariant, so one action's motion relative to
the frame it starts in depends on the joint state, the joint velocity and the duration alone.

Training visits a small lattice of joint states (9 for the swimmer, 8 for the wheeled robot at
Table 1's settings), so after the first visit of each (joint state, action) a step is one SE(2)
composition. The remembered value is the exact step's own (`KinematicRobot.relative_step`), and the
composition is the one `KinematicRobot.step` uses, so a remembered step equals a computed one to the
bit. A step not seen before is computed alone (a batch of one): the quadrature's matrix products
can differ in the last bit with the batch they are computed in, so computing each value alone makes
every step independent of which other seeds share the batch (seed k of a K-seed run is then the
one-seed run exactly). Off-lattice joint states (random starts) are computed and remembered like any
other; the table is bounded (`max_entries`; when full it starts again empty).
"""

from __future__ import annotations

import numpy as np

from .base import KinematicRobot, RelativeStep, StepResult


class StepMemo:
    """`step` with `KinematicRobot.step`'s signature and results, for a batch (K,) of steps."""

    def __init__(self, robot: KinematicRobot, max_entries: int = 65536):
        if max_entries < 1:
            raise ValueError(f"max_entries must be >= 1, got {max_entries!r}")
        self.robot, self.max_entries = robot, int(max_entries)
        self._table: dict[bytes, np.ndarray] = {}
        self.hits = self.misses = 0

    def __len__(self) -> int:
        return len(self._table)

    def step(self, pose, alpha, alpha_dot, duration) -> StepResult:
        robot = self.robot
        pose, alpha, alpha_dot, duration = robot.prepare_step(pose, alpha, alpha_dot, duration)
        if duration.ndim != 1:  # only flat batches are remembered
            return robot.compose_step(pose, robot.relative_step(alpha, alpha_dot, duration))
        return robot.compose_step(pose, self.relative(alpha, alpha_dot, duration))

    def relative(self, alpha, alpha_dot, duration) -> RelativeStep:
        """`KinematicRobot.relative_step` for a flat batch (K,) of prepared arguments
        (`KinematicRobot.prepare_step`), each row remembered or computed alone and remembered."""
        robot, n = self.robot, self.robot.n_joints
        keys = np.concatenate([alpha, alpha_dot, duration[:, None]], axis=1)
        raw, width = keys.tobytes(), keys.shape[1] * keys.itemsize
        rows = [raw[i * width : (i + 1) * width] for i in range(len(keys))]
        found = [self._table.get(row) for row in rows]
        missing = [i for i, value in enumerate(found) if value is None]
        self.hits += len(rows) - len(missing)
        self.misses += len(missing)
        if len(self._table) + len(missing) > self.max_entries:
            self._table.clear()
        for i in missing:  # one row at a time: a value never depends on the batch it came in
            fresh = robot.relative_step(alpha[i : i + 1], alpha_dot[i : i + 1], duration[i : i + 1])
            packed = np.concatenate(
                [fresh.motion, fresh.alpha, fresh.rejected[:, None], fresh.at_limit], axis=1
            )
            self._table[rows[i]] = found[i] = packed[0]
        table = np.stack(found)
        return RelativeStep(
            motion=table[:, :3],
            alpha=table[:, 3 : 3 + n],
            rejected=table[:, 3 + n] != 0,
            at_limit=table[:, 4 + n :] != 0,
        )
