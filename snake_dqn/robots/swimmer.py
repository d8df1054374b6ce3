"""The n-link swimmer in a low-Reynolds-number fluid of paper §3.2 (Fig. 2, Eq. 5; Hatton & Choset 2013)."""

from __future__ import annotations

import numpy as np

from .base import KinematicRobot, chain_maps, require_positive, validate_joint_limits


class Swimmer(KinematicRobot):
    """`n_links` slender links of length `link_length` joined end to end, drag by resistive-force theory.

    Each link feels a drag force per unit length -k (v_parallel + drag_ratio v_perp); integrated over
    the link about its centre this is the wrench -k diag(L, r L, r L^3 / 12) xi_link in the link's own
    frame. Zero net force and moment on the body (Eq. 5) gives omega1(alpha) xi + omega2(alpha) alpha_dot
    = 0, hence A = omega1^-1 omega2, which does not depend on k.

    reference_link: "proximal" (link 1, the paper's frame of Fig. 1), "middle" (Hatton's sysplotter and
    the authors' released code; odd n_links only) or a link index. Joint j sits between links j and j+1
    and alpha_j is link j+1's angle relative to link j.
    """

    def __init__(
        self,
        n_links: int = 3,
        link_length: float = 4.0,
        drag_ratio: float = 2.0,
        drag_coefficient: float = 1.0,
        reference_link="proximal",
        joint_limits=(-np.pi / 2, np.pi / 2),
    ):
        if isinstance(n_links, bool) or int(n_links) != n_links or n_links < 2:
            raise ValueError(f"n_links must be an integer >= 2, got {n_links!r}")
        self.n_links = int(n_links)
        self.n_joints = self.n_links - 1
        self.link_length = require_positive("link_length", link_length)
        self.drag_ratio = require_positive("drag_ratio", drag_ratio)
        self.drag_coefficient = require_positive("drag_coefficient", drag_coefficient)
        self.reference_link = reference_link
        self.reference_index = self._reference_index(reference_link)
        self.joint_limits = validate_joint_limits(joint_limits, self.n_joints)
        self._link_angle_map, self._centre_map = chain_maps(self.n_links, self.reference_index)
        # The drag wrench per unit body velocity of one link, in its own frame: k diag(L, r L, r L^3/12).
        L = self.link_length
        self._drag = self.drag_coefficient * np.array([L, self.drag_ratio * L, self.drag_ratio * L**3 / 12.0])

    def __repr__(self) -> str:
        return (
            f"Swimmer(n_links={self.n_links}, link_length={self.link_length}, drag_ratio={self.drag_ratio}, "
            f"drag_coefficient={self.drag_coefficient}, reference_link={self.reference_link!r}, "
            f"joint_limits={self.joint_limits.tolist()})"
        )

    def _reference_index(self, reference_link) -> int:
        if reference_link == "proximal":
            return 0
        if reference_link == "middle":
            if self.n_links % 2 == 0:
                raise ValueError(f"reference_link='middle' needs an odd n_links, got n_links={self.n_links}")
            return self.n_links // 2
        if isinstance(reference_link, (int, np.integer)) and 0 <= reference_link < self.n_links:
            return int(reference_link)
        raise ValueError(
            f"reference_link must be 'proximal', 'middle' or a link index in [0, {self.n_links}), "
            f"got {reference_link!r}"
        )

    def _connection(self, alpha):
        """Eq. 5 solved for the connection: A = omega1^-1 omega2 with xi = -A alpha_dot.

        Link i (angle beta_i, centre p_i in the reference frame) moves in its own frame with
        M_i xi + J_i alpha_dot, where M_i = Ad of the inverse link pose,
        v_link = R_i^T (v + omega J p_i + dp_i/dalpha alpha_dot), omega_link = omega + B_i alpha_dot;
        its drag wrench -K (M_i xi + J_i alpha_dot) seen in the reference frame is M_i^T of that, and
        the wrenches sum to zero: omega1 = sum M_i^T K M_i, omega2 = sum M_i^T K J_i."""
        half = self.link_length / 2.0
        beta = alpha @ self._link_angle_map.T  # (..., n_links)
        c, s = np.cos(beta), np.sin(beta)
        px, py = half * (c @ self._centre_map.T), half * (s @ self._centre_map.T)
        # dp_i/dalpha_k = sum_m C_im (L/2) (-sin beta_m, cos beta_m) B_mk
        dpx = -half * (self._centre_map @ (s[..., :, None] * self._link_angle_map))
        dpy = half * (self._centre_map @ (c[..., :, None] * self._link_angle_map))
        M = np.zeros(beta.shape + (3, 3), dtype=beta.dtype)
        M[..., 0, 0], M[..., 0, 1], M[..., 0, 2] = c, s, s * px - c * py
        M[..., 1, 0], M[..., 1, 1], M[..., 1, 2] = -s, c, c * px + s * py
        M[..., 2, 2] = 1.0
        J = np.empty(beta.shape + (3, self.n_joints), dtype=beta.dtype)
        J[..., 0, :] = c[..., None] * dpx + s[..., None] * dpy
        J[..., 1, :] = c[..., None] * dpy - s[..., None] * dpx
        J[..., 2, :] = self._link_angle_map
        # The sums over links as one matmul each: sum_i X_i Y_i = [X_1 ... X_n] @ [Y_1; ...; Y_n].
        batch, n = beta.shape[:-1], self.n_links
        MtK = np.swapaxes(M, -1, -2) * self._drag  # M_i^T K, K diagonal
        stacked_MtK = np.swapaxes(MtK, -3, -2).reshape(batch + (3, 3 * n))
        omega1 = stacked_MtK @ M.reshape(batch + (3 * n, 3))
        omega2 = stacked_MtK @ J.reshape(batch + (3 * n, self.n_joints))
        return solve_symmetric_3x3(omega1, omega2)


def solve_symmetric_3x3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^-1 b for symmetric 3x3 matrices a (..., 3, 3) by the adjugate: a handful of elementwise
    operations instead of a batched LAPACK call, whose per-matrix overhead dominates at this size.
    omega1 is a sum of M^T K M with K positive, so it is positive definite and det > 0."""
    a00, a01, a02 = a[..., 0, 0], a[..., 0, 1], a[..., 0, 2]
    a11, a12, a22 = a[..., 1, 1], a[..., 1, 2], a[..., 2, 2]
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    adjugate = np.stack(
        [np.stack([c00, c01, c02], -1), np.stack([c01, c11, c12], -1), np.stack([c02, c12, c22], -1)], -2
    )
    return (adjugate @ b) / det[..., None, None]
