"""The interface shared by every kinematic snake robot, and the exact reconstruction step.

A kinematic robot is described by its local connection A(alpha) alone: the body velocity of the
reference frame is xi = -A(alpha) alpha_dot (paper Eq. 4). Everything else here, the exterior
derivative, the singularity guard and the reconstruction of the motion over one action, is written
once for all robots in terms of `connection`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import NamedTuple

import numpy as np
from numpy.polynomial import chebyshev

#: Chebyshev-Lobatto nodes per constant-velocity segment of a step. With 25, every step of both
#: robots, including those that pass the wheeled robot's singularity at the default margin, matches
#: a DOP853 reference at rtol = atol = 1e-12 to about 1e-11 (tests/test_step.py asks for 1e-9);
#: 13 nodes already give errors of 1e-8.
QUADRATURE_NODES = 25

#: Complex-step size for derivatives of the connection: exact to machine precision, no cancellation.
_COMPLEX_STEP = 1e-30


@dataclass(frozen=True)
class StepResult:
    """The outcome of `KinematicRobot.step` (all arrays carry the input's leading batch shape).

    pose: (..., 3) world (x, y, theta) of the reference frame, theta wrapped to (-pi, pi].
    alpha: (..., n_joints) joint angles at the end of the step.
    dtheta: (...,) unwrapped change in theta over the step.
    rejected: (...,) True where the path came within the singularity margin; pose and alpha unchanged.
    at_limit: (..., n_joints) True where a joint was stopped by its limit during the step.
    """

    pose: np.ndarray
    alpha: np.ndarray
    dtheta: np.ndarray
    rejected: np.ndarray
    at_limit: np.ndarray


class RelativeStep(NamedTuple):
    """The pose-independent part of a step (leading batch shape as the input's).

    motion: (..., 3) net (x, y, theta) in the frame at the step's start, theta unwrapped.
    alpha: (..., n_joints) joint angles at the end (the start's where rejected).
    rejected: (...,) the path came within the singularity margin.
    at_limit: (..., n_joints) a joint was stopped by its limit (never where rejected).
    """

    motion: np.ndarray
    alpha: np.ndarray
    rejected: np.ndarray
    at_limit: np.ndarray


class JointPath(NamedTuple):
    """Constant-velocity segments of one action's joint path (see KinematicRobot.joint_path)."""

    start: np.ndarray  #: (..., n_segments, n_joints) joint angles where each segment starts
    end: np.ndarray  #: (..., n_segments, n_joints) and where it ends
    velocity: np.ndarray  #: (..., n_segments, n_joints) joint velocity during it (0 once pinned)
    duration: np.ndarray  #: (..., n_segments) its length in seconds (0 for an empty segment)
    at_limit: np.ndarray  #: (..., n_joints) joints stopped by their limit during the action


def wrap_angle(theta: np.ndarray) -> np.ndarray:
    """Wrap angles to (-pi, pi]."""
    wrapped = np.remainder(np.asarray(theta) + np.pi, 2.0 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def se2_compose(pose: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Pose g * h for (x, y, theta) arrays: `local` is expressed in the frame of `pose`."""
    c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
    return np.stack(
        [
            pose[..., 0] + c * local[..., 0] - s * local[..., 1],
            pose[..., 1] + s * local[..., 0] + c * local[..., 1],
            pose[..., 2] + local[..., 2],
        ],
        axis=-1,
    )


@cache
def _chebyshev_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev-Lobatto nodes on [0, 1] and the matrix taking values at the nodes to the
    integral from 0 to each node of their interpolating polynomial (exact for degree < n)."""
    x = -np.cos(np.pi * np.arange(n) / (n - 1))  # ascending, endpoints included
    vander_inv = np.linalg.inv(chebyshev.chebvander(x, n - 1))
    integral = np.stack(
        [chebyshev.chebval(x, chebyshev.chebint(np.eye(n)[k], lbnd=-1)) for k in range(n)], axis=1
    )
    return (x + 1.0) / 2.0, integral @ vander_inv / 2.0


def chain_maps(n_links: int, reference_index: int) -> tuple[np.ndarray, np.ndarray]:
    """Constant matrices of a serial chain of equal links joined end to end, seen from link
    `reference_index`: link angles beta = B alpha (n_links, n_links - 1), and link centres
    p = C (L/2) e(beta) (n_links, n_links) with e(beta) = (cos beta, sin beta)."""
    r = reference_index
    links, joints = np.arange(n_links)[:, None], np.arange(n_links - 1)[None, :]
    # Link i > r turns by joints r..i-1; link i < r by minus joints i..r-1.
    angle_map = ((joints >= r) & (joints < links)).astype(float) - ((joints >= links) & (joints < r))
    # Centre of link i: half of link r and of link i, the whole of every link strictly between them.
    m = np.arange(n_links)[None, :]
    between = ((m > np.minimum(links, r)) & (m < np.maximum(links, r))).astype(float)
    ends = ((m == links) | (m == r)).astype(float) * (links != r)
    centre_map = np.sign(links - r) * (2.0 * between + ends)
    return angle_map, centre_map


def _broadcast(array: np.ndarray, shape: tuple) -> np.ndarray:
    return array if array.shape == shape else np.broadcast_to(array, shape)


def _check_finite(name: str, value: np.ndarray) -> None:
    if not np.isfinite(value).all():
        raise ValueError(f"{name} must be finite, got {value!r}")


class KinematicRobot:
    """A snake robot whose group motion is fixed by its shape motion: xi = -A(alpha) alpha_dot.

    Subclasses set `n_joints`, `n_links`, `link_length`, `joint_limits` (and `singularity_margin`),
    lay out their links with `use_serial_chain`, and implement `_connection` (`connection` without
    the input checks).
    Singular configurations, if any, are the hyperplanes `singular_planes` (rows (a, b) of a . alpha = b).
    """

    n_joints: int
    n_links: int
    link_length: float
    joint_limits: np.ndarray
    singularity_margin: float = 0.0
    _link_angle_map: np.ndarray
    _centre_map: np.ndarray

    def use_serial_chain(self, reference_index: int = 0) -> None:
        """Lay the links out as a serial chain of `n_links` equal links joined end to end.

        Sets the link maps `link_poses` draws with (`chain_maps`) and `reference_index`; a subclass
        calls it once in its `__init__`, after setting `n_links`.

        Args:
            reference_index: The link whose frame is the robot's body frame (0: the first link).
        """
        self.reference_index = int(reference_index)
        self._link_angle_map, self._centre_map = chain_maps(self.n_links, self.reference_index)

    def connection(self, alpha: np.ndarray) -> np.ndarray:
        """Local connection A(alpha): (..., n_joints) -> (..., 3, n_joints), with xi = -A alpha_dot."""
        return self._connection(self._check_alpha(alpha))

    def _connection(self, alpha: np.ndarray) -> np.ndarray:
        """`connection` without the input checks (the step's hot path); subclasses implement it."""
        raise NotImplementedError

    def _planes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The singular planes (see `singular_planes`) and their normals' lengths, computed once."""
        if getattr(self, "_cached_planes", None) is None:
            normals, offsets = self.singular_planes()
            self._cached_planes = (normals, offsets, np.linalg.norm(normals, axis=1))
        return self._cached_planes

    def link_poses(self, pose, alpha) -> np.ndarray:
        """World poses (x, y, theta) of every link's centre, (..., n_links, 3), for drawing."""
        alpha = self._check_alpha(alpha)
        pose = np.asarray(pose, dtype=float)
        beta = alpha @ self._link_angle_map.T
        heading = np.stack([np.cos(beta), np.sin(beta)], axis=-1)
        centre = (self.link_length / 2.0) * np.einsum("im,...md->...id", self._centre_map, heading)
        local = np.concatenate([centre, beta[..., None]], axis=-1)
        return se2_compose(pose[..., None, :], local)

    def start_shape(self) -> np.ndarray:
        """The joint angles evaluation rollouts start from (the released code's): the centre of the
        joint box by default. Never singular, so it also stands in where a result is masked out."""
        return np.mean(self.joint_limits, axis=1)

    def singular_planes(self) -> tuple[np.ndarray, np.ndarray]:
        """Normals (k, n_joints) and offsets (k,) of the singular hyperplanes; none by default."""
        return np.zeros((0, self.n_joints)), np.zeros(0)

    # ----------------------------------------------------------------------------------- geometry

    def exterior_derivative(self, alpha: np.ndarray) -> np.ndarray:
        """Eq. 7: dA_i = dA_{i,2}/d alpha_1 - dA_{i,1}/d alpha_2, (..., 2) -> (..., 3).

        Derivatives by complex step, which is exact to rounding for an analytic connection.
        """
        if self.n_joints != 2:
            raise ValueError(
                f"exterior_derivative needs a two-joint robot, this one has n_joints={self.n_joints}"
            )
        alpha = self._check_alpha(alpha)
        d_alpha1 = self._connection(alpha + np.array([1j * _COMPLEX_STEP, 0.0])).imag / _COMPLEX_STEP
        d_alpha2 = self._connection(alpha + np.array([0.0, 1j * _COMPLEX_STEP])).imag / _COMPLEX_STEP
        return d_alpha1[..., :, 1] - d_alpha2[..., :, 0]

    def exterior_derivative_grid(self, n: int = 101) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """dA on an n x n grid over the joint box: (alpha1 (n,), alpha2 (n,), dA (n, n, 3) indexed [i2, i1]).

        Grid points closer to a singularity than 1e-9 are NaN (a plot leaves them blank)."""
        a1 = np.linspace(*self.joint_limits[0], n)
        a2 = np.linspace(*self.joint_limits[1], n)
        grid = np.stack(np.meshgrid(a1, a2), axis=-1)
        near = self.singularity_distance(grid) < 1e-9
        safe = np.where(near[..., None], self.start_shape(), grid)
        return a1, a2, np.where(near[..., None], np.nan, self.exterior_derivative(safe))

    def singularity_distance(self, alpha: np.ndarray) -> np.ndarray:
        """Euclidean distance in joint space to the nearest singular configuration (inf if none)."""
        normals, offsets, scale = self._planes()
        alpha = np.asarray(alpha, dtype=float)
        if len(offsets) == 0:
            return np.full(alpha.shape[:-1], np.inf)
        return np.min(np.abs(alpha @ normals.T - offsets) / scale, axis=-1)

    def path_singularity_distance(self, start: np.ndarray, end: np.ndarray) -> np.ndarray:
        """Smallest singularity distance along the straight joint path from `start` to `end`.

        Distance to a hyperplane is linear along a segment, so its minimum is at an end unless the
        segment crosses the plane, where it is zero: exact, no sampling."""
        normals, offsets, scale = self._planes()
        if len(offsets) == 0:
            return np.full(np.shape(start)[:-1], np.inf)
        f0 = (start @ normals.T - offsets) / scale
        f1 = (end @ normals.T - offsets) / scale
        per_plane = np.where(f0 * f1 <= 0.0, 0.0, np.minimum(np.abs(f0), np.abs(f1)))
        return np.min(per_plane, axis=-1)

    # ------------------------------------------------------------------------------ reconstruction

    def body_velocity(self, alpha: np.ndarray, alpha_dot: np.ndarray) -> np.ndarray:
        """Kinematic reconstruction equation (Eq. 4): xi = -A(alpha) alpha_dot, (..., 3)."""
        return -(self._connection(alpha) @ alpha_dot[..., None])[..., 0]

    def _segment_motion(
        self, alpha_start: np.ndarray, alpha_dot: np.ndarray, duration: np.ndarray
    ) -> np.ndarray:
        """Net motion (x, y, theta), in the frame at the segment's start, over a constant-velocity
        joint path alpha(t) = alpha_start + alpha_dot t, t in [0, duration].

        theta(t) is the integral of xi_theta(alpha(t)); x and y integrate the body velocity rotated by
        theta(t). Both integrals use Chebyshev quadrature of spectral accuracy on the smooth integrand,
        so no ODE solver and no step-size control is needed."""
        nodes, cumulative = _chebyshev_rule(QUADRATURE_NODES)
        times = duration[..., None] * nodes
        alpha = alpha_start[..., None, :] + alpha_dot[..., None, :] * times[..., None]
        xi = self.body_velocity(alpha, alpha_dot[..., None, :])
        theta = duration[..., None] * (xi[..., 2] @ cumulative.T)
        c, s = np.cos(theta), np.sin(theta)
        weights = duration[..., None] * cumulative[-1]
        motion = np.empty(duration.shape + (3,))
        motion[..., 0] = (weights * (c * xi[..., 0] - s * xi[..., 1])).sum(axis=-1)
        motion[..., 1] = (weights * (s * xi[..., 0] + c * xi[..., 1])).sum(axis=-1)
        motion[..., 2] = theta[..., -1]
        return motion

    def joint_path(self, alpha, alpha_dot, duration) -> JointPath:
        """The piecewise-straight joint path of one action: joint velocity `alpha_dot` for `duration`
        seconds, each joint stopping at its limit. Segments, (..., n_joints + 1, ...), some empty."""
        alpha = self._check_alpha(alpha)
        alpha_dot, duration = np.asarray(alpha_dot, dtype=float), np.asarray(duration, dtype=float)
        batch = np.broadcast_shapes(alpha.shape[:-1], alpha_dot.shape[:-1], duration.shape)
        return self._joint_path(
            np.broadcast_to(alpha, batch + (self.n_joints,)),
            np.broadcast_to(alpha_dot, batch + (self.n_joints,)),
            np.broadcast_to(duration, batch),
        )

    def _joint_path(self, alpha, alpha_dot, duration) -> JointPath:
        batch = duration.shape
        lower, upper = self.joint_limits[:, 0], self.joint_limits[:, 1]
        bound = np.where(alpha_dot > 0, upper, lower)
        hit_time = np.full(alpha.shape, np.inf)
        np.divide(bound - alpha, alpha_dot, out=hit_time, where=alpha_dot != 0)
        hit_time = np.maximum(hit_time, 0.0)
        at_limit = hit_time < duration[..., None]

        # Segment boundaries: 0, the sorted hitting times clipped to the step, and the duration.
        inner = np.sort(np.minimum(hit_time, duration[..., None]), axis=-1)
        bounds = np.concatenate([np.zeros(batch + (1,)), inner, duration[..., None]], axis=-1)
        seg_start, seg_end = bounds[..., :-1], bounds[..., 1:]
        # A joint moves during a segment while its hitting time lies beyond the segment's start.
        moving = hit_time[..., None, :] > seg_start[..., :, None]
        seg_velocity = np.where(moving, alpha_dot[..., None, :], 0.0)
        travelled = alpha_dot[..., None, :] * np.minimum(seg_start[..., :, None], hit_time[..., None, :])
        seg_alpha = np.minimum(np.maximum(alpha[..., None, :] + travelled, lower), upper)
        seg_length = seg_end - seg_start
        seg_alpha_end = np.minimum(np.maximum(seg_alpha + seg_velocity * seg_length[..., None], lower), upper)

        return JointPath(seg_alpha, seg_alpha_end, seg_velocity, seg_length, at_limit)

    def step(self, pose, alpha, alpha_dot, duration) -> StepResult:
        """Exact motion over one action: joint velocity `alpha_dot` held for `duration` seconds.

        A joint that reaches its limit stops there while the others go on, so the step splits into
        at most n_joints + 1 constant-velocity segments at the hitting times. A step whose joint
        path comes within `singularity_margin` of a singular configuration is rejected whole.
        Accepts a leading batch shape on every argument (duration may be a scalar).

        The robot is SE(2)-invariant: everything but the last composition depends on the joint
        state, the joint velocity and the duration alone (`relative_step`), which is what
        `StepMemo` remembers."""
        pose, alpha, alpha_dot, duration = self.prepare_step(pose, alpha, alpha_dot, duration)
        return self.compose_step(pose, self.relative_step(alpha, alpha_dot, duration))

    def prepare_step(self, pose, alpha, alpha_dot, duration):
        """`step`'s arguments checked (one error naming the argument), alpha clipped onto its
        limits, and all broadcast to one batch shape."""
        pose = np.asarray(pose, dtype=float)
        alpha = self._check_alpha(alpha)
        alpha_dot = np.asarray(alpha_dot, dtype=float)
        duration = np.asarray(duration, dtype=float)
        if pose.shape[-1:] != (3,):
            raise ValueError(f"pose must have shape (..., 3), got shape {pose.shape}")
        if alpha_dot.shape[-1:] != (self.n_joints,):
            raise ValueError(f"alpha_dot must have shape (..., {self.n_joints}), got shape {alpha_dot.shape}")
        for name, value in (("pose", pose), ("alpha_dot", alpha_dot), ("duration", duration)):
            _check_finite(name, value)
        if (duration <= 0).any():
            raise ValueError(f"duration must be positive, got {duration!r}")
        lower, upper = self.joint_limits[:, 0], self.joint_limits[:, 1]
        if (alpha < lower - 1e-9).any() or (alpha > upper + 1e-9).any():
            raise ValueError(
                f"alpha must lie inside joint_limits {self.joint_limits.tolist()}, got {alpha!r}"
            )
        batch = np.broadcast_shapes(pose.shape[:-1], alpha.shape[:-1], alpha_dot.shape[:-1], duration.shape)
        pose = _broadcast(pose, batch + (3,))
        alpha = _broadcast(np.minimum(np.maximum(alpha, lower), upper), batch + (self.n_joints,))
        alpha_dot = _broadcast(alpha_dot, batch + (self.n_joints,))
        duration = _broadcast(duration, batch)
        return pose, alpha, alpha_dot, duration

    def path_clearance(self, path: JointPath) -> np.ndarray:
        """(...,) how close an action's joint path (`joint_path`) comes to a singular configuration."""
        return np.min(self.path_singularity_distance(path.start, path.end), axis=-1)

    def path_rejected(self, path: JointPath) -> np.ndarray:
        """(...,) True where an action's joint path comes within `singularity_margin` of a singular
        configuration: the guard that rejects the whole step."""
        return self.path_clearance(path) < self.singularity_margin

    def relative_step(self, alpha, alpha_dot, duration) -> RelativeStep:
        """The pose-independent part of `step` for prepared (checked, broadcast) arguments: the net
        motion in the frame at the step's start, the joint state at its end, rejection and limits."""
        path = self._joint_path(alpha, alpha_dot, duration)
        seg_alpha, seg_alpha_end, seg_velocity, seg_length = (
            path.start,
            path.end,
            path.velocity,
            path.duration,
        )
        batch = duration.shape
        rejected = self.path_rejected(path)
        # Integrate only the segments that move: the others contribute nothing (and rejected ones
        # may touch a pole).
        active = ~rejected[..., None] & (seg_length > 0)
        local = np.zeros(batch + (self.n_joints + 1, 3))
        local[active] = self._segment_motion(seg_alpha[active], seg_velocity[active], seg_length[active])
        # Chain the segments: each one's motion is expressed in the frame where it starts.
        heading = np.cumsum(local[..., 2], axis=-1) - local[..., 2]
        c, s = np.cos(heading), np.sin(heading)
        net = np.empty(batch + (3,))
        net[..., 0] = (c * local[..., 0] - s * local[..., 1]).sum(axis=-1)
        net[..., 1] = (s * local[..., 0] + c * local[..., 1]).sum(axis=-1)
        net[..., 2] = local[..., 2].sum(axis=-1)
        return RelativeStep(
            motion=net,
            alpha=np.where(rejected[..., None], alpha, seg_alpha_end[..., -1, :]),
            rejected=rejected,
            at_limit=path.at_limit & ~rejected[..., None],
        )

    @staticmethod
    def compose_step(pose: np.ndarray, relative: RelativeStep) -> StepResult:
        """A step from `pose`: the relative motion composed onto it (a rejected step stays put)."""
        end_pose = se2_compose(pose, relative.motion)
        end_pose[..., 2] = wrap_angle(end_pose[..., 2])
        end_pose = np.where(relative.rejected[..., None], pose, end_pose)
        return StepResult(
            pose=end_pose,
            alpha=relative.alpha,
            dtheta=np.where(relative.rejected, 0.0, relative.motion[..., 2]),
            rejected=relative.rejected,
            at_limit=relative.at_limit,
        )

    def moving_actions(self, alpha, action_values, duration, tolerance: float = 1e-6) -> np.ndarray:
        """(..., A): True where action a, held for `duration`, changes the joint state from `alpha`
        (..., n_joints): some joint it drives is more than `tolerance` from the limit it drives
        toward, and the singularity guard does not reject the step. The others leave the robot where
        it is. The tolerance lets float32 observations stand in for the joint state: a joint within
        it of a limit counts as at the limit, as the step itself would leave it there."""
        lower, upper = self.joint_limits[:, 0], self.joint_limits[:, 1]
        alpha = np.minimum(np.maximum(np.asarray(alpha, dtype=float), lower), upper)
        alpha = np.where(
            upper - alpha <= tolerance, upper, np.where(alpha - lower <= tolerance, lower, alpha)
        )
        values = np.asarray(action_values, dtype=float)
        alpha = np.broadcast_to(alpha[..., None, :], alpha.shape[:-1] + values.shape)
        room = np.where(values > 0, upper - alpha, np.where(values < 0, alpha - lower, 0.0))
        moves = np.any(room > 0.0, axis=-1)
        if self.singularity_margin > 0 and len(self._planes()[1]):
            velocity = np.broadcast_to(values, alpha.shape)
            path = self._joint_path(alpha, velocity, np.broadcast_to(float(duration), alpha.shape[:-1]))
            moves &= ~self.path_rejected(path)
        return moves

    # ------------------------------------------------------------------------------------ checks

    def _check_alpha(self, alpha) -> np.ndarray:
        alpha = np.asarray(alpha)
        if not np.iscomplexobj(alpha):  # complex input comes from the complex-step derivative
            alpha = np.asarray(alpha, dtype=float)
        if alpha.shape[-1:] != (self.n_joints,):
            raise ValueError(f"alpha must have shape (..., {self.n_joints}), got shape {alpha.shape}")
        _check_finite("alpha", alpha)
        return alpha


def validate_joint_limits(joint_limits, n_joints: int) -> np.ndarray:
    """Joint limits as an (n_joints, 2) array inside [-pi, pi] with lower < upper, or a ValueError."""
    limits = np.array(joint_limits, dtype=float)
    if limits.ndim == 1 and limits.shape == (2,):
        limits = np.tile(limits, (n_joints, 1))
    if limits.shape != (n_joints, 2):
        raise ValueError(f"joint_limits must have shape ({n_joints}, 2), got {joint_limits!r}")
    if not np.all(np.isfinite(limits)) or np.any(np.abs(limits) > np.pi + 1e-12):
        raise ValueError(f"joint_limits must lie inside [-pi, pi], got {joint_limits!r}")
    if np.any(limits[:, 0] >= limits[:, 1]):
        raise ValueError(f"joint_limits need lower < upper for every joint, got {joint_limits!r}")
    return limits


def require_positive(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return value
