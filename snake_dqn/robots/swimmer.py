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
        """Eq. 5 solved for the connection: A = omega1^-1 omega2 with xi = -A alpha_dot."""
        L, r = self.link_length, self.drag_ratio
        beta = alpha @ self._link_angle_map.T  # (..., n_links)
        cos_b, sin_b = np.cos(beta), np.sin(beta)
        heading = np.stack([cos_b, sin_b], axis=-1)  # (..., n_links, 2)
        centre = (L / 2.0) * np.einsum("im,...md->...id", self._centre_map, heading)
        # d centre_i / d alpha_k = sum_m C_im (L/2) J e(beta_m) B_mk, with J e = (-sin, cos).
        turned = np.stack([-sin_b, cos_b], axis=-1)
        d_centre = (L / 2.0) * np.einsum(
            "im,...md,mk->...idk", self._centre_map, turned, self._link_angle_map
        )

        # Link-frame velocity = M_i xi + J_i alpha_dot, M_i = Ad of the link pose inverse:
        # v_link = R_i^T (v + omega J p_i + d p_i/d alpha alpha_dot), omega_link = omega + B_i alpha_dot.
        rot_t = np.stack([np.stack([cos_b, sin_b], -1), np.stack([-sin_b, cos_b], -1)], -2)  # R_i^T
        point_velocity = np.stack([-centre[..., 1], centre[..., 0]], axis=-1)  # J p_i
        frame_part = np.concatenate([np.broadcast_to(np.eye(2), rot_t.shape), point_velocity[..., None]], -1)
        M = np.zeros(beta.shape + (3, 3), dtype=beta.dtype)
        M[..., :2, :] = rot_t @ frame_part
        M[..., 2, 2] = 1.0
        J = np.zeros(beta.shape + (3, self.n_joints), dtype=beta.dtype)
        J[..., :2, :] = rot_t @ d_centre
        J[..., 2, :] = self._link_angle_map
        drag = self.drag_coefficient * np.array([L, r * L, r * L**3 / 12.0])
        MtK = np.swapaxes(M, -1, -2) * drag  # M_i^T K (K diagonal)
        omega1 = np.sum(MtK @ M, axis=-3)
        omega2 = np.sum(MtK @ J, axis=-3)
        return np.linalg.solve(omega1, omega2)
