"""The wheeled three-link nonholonomic snake of paper §3.1 (Fig. 1, Eq. 4)."""

from __future__ import annotations

import numpy as np

from .base import KinematicRobot, chain_maps, require_positive, validate_joint_limits


class WheeledSnake(KinematicRobot):
    """Three links of length `link_length`, a wheel without lateral slip at each link's centre.

    The reference frame is the centre of link 1 (the proximal link); links 2 and 3 continue along
    its +x axis. The connection is singular where D(alpha) = 0, i.e. on alpha1 = alpha2 and on
    alpha_i = +-pi; the default joint box of the authors' code (one joint negative, one positive,
    §4.1) touches a singular point only at its corner (0, 0).

    singularity_margin: a step whose joint path comes closer than this (Euclidean, radians) to a
    singular configuration is rejected. The default 0.1 rad keeps |D| >= 0.27 along every accepted
    path, so A stays within about 20x its value at the released code's start (-pi/4, pi/4): big
    enough not to hide the gaits the paper reports, small enough that no learner can farm the pole.
    """

    n_joints = 2
    n_links = 3
    reference_index = 0  #: the link whose centre is the reference frame

    def __init__(
        self,
        link_length: float = 2.0,
        joint_limits=((-np.pi / 2, 0.0), (0.0, np.pi / 2)),
        singularity_margin: float = 0.1,
    ):
        self.link_length = require_positive("link_length", link_length)
        self.joint_limits = validate_joint_limits(joint_limits, self.n_joints)
        margin = float(singularity_margin)
        if not np.isfinite(margin) or margin < 0:
            raise ValueError(f"singularity_margin must be >= 0 and finite, got {singularity_margin!r}")
        self.singularity_margin = margin
        self._link_angle_map, self._centre_map = chain_maps(self.n_links, 0)

    def __repr__(self) -> str:
        return (
            f"WheeledSnake(link_length={self.link_length}, joint_limits={self.joint_limits.tolist()}, "
            f"singularity_margin={self.singularity_margin})"
        )

    def _connection(self, alpha):
        """Eq. 4: A(alpha) = (1/D) [[R/2 (cos a1 + cos(a1 - a2)), R/2 (1 + cos a1)], [0, 0],
        [sin a1 + sin(a1 - a2), sin a1]], D = sin a1 + sin(a1 - a2) - sin a2."""
        a1, a2 = alpha[..., 0], alpha[..., 1]
        half = self.link_length / 2.0
        sin1, cos1 = np.sin(a1), np.cos(a1)
        sin12 = np.sin(a1 - a2)
        inverse_d = 1.0 / (sin1 + sin12 - np.sin(a2))
        A = np.zeros(alpha.shape[:-1] + (3, 2), dtype=alpha.dtype)
        A[..., 0, 0] = half * (cos1 + np.cos(a1 - a2)) * inverse_d
        A[..., 0, 1] = half * (1.0 + cos1) * inverse_d
        A[..., 2, 0] = (sin1 + sin12) * inverse_d
        A[..., 2, 1] = sin1 * inverse_d
        return A

    def start_shape(self):
        """(-pi/4, pi/4), the released code's start: the centre of the default box."""
        return np.array([-np.pi / 4, np.pi / 4])

    def singular_planes(self):
        """alpha1 = alpha2, and alpha_i = +-pi (D = 4 sin((a1 - a2)/2) cos(a1/2) cos(a2/2))."""
        normals = np.array([[1.0, -1.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
        offsets = np.array([0.0, np.pi, -np.pi, np.pi, -np.pi])
        return normals, offsets
