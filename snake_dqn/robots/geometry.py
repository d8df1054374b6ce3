"""Geometric phase tools of paper §3.3: line and area integrals of the connection (Eq. 6)."""

from __future__ import annotations

import numpy as np

from .base import KinematicRobot

_GAUSS_NODES = 32


def _gauss_legendre_unit(n: int = _GAUSS_NODES) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return (x + 1.0) / 2.0, w / 2.0


def loop_integral(robot: KinematicRobot, vertices: np.ndarray) -> np.ndarray:
    """The line integral of A(alpha) d alpha around the closed polygon `vertices` (..., k, n_joints).

    By Stokes (Eq. 6) this equals the area integral of dA over the enclosed region, positive for a
    counter-clockwise loop; minus it is the body-velocity integral of the gait. Returns (..., 3)."""
    vertices = np.asarray(vertices, dtype=float)
    start, end = vertices, np.roll(vertices, -1, axis=-2)
    s, w = _gauss_legendre_unit()
    edge = end - start  # (..., k, n)
    points = start[..., :, None, :] + s[:, None] * edge[..., :, None, :]
    connection = robot.connection(points)  # (..., k, q, 3, n)
    integrand = np.einsum("...kqij,...kj->...kqi", connection, edge)
    return np.einsum("q,...kqi->...i", w, integrand)


def area_integral(robot: KinematicRobot, lower, upper, n: int = _GAUSS_NODES) -> np.ndarray:
    """The integral of the exterior derivative dA (Eq. 7) over the rectangle [lower, upper] in the
    joint plane of a two-joint robot, by tensor Gauss-Legendre quadrature. Returns (3,)."""
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    s, w = _gauss_legendre_unit(n)
    a1 = lower[0] + s * (upper[0] - lower[0])
    a2 = lower[1] + s * (upper[1] - lower[1])
    grid = np.stack(np.meshgrid(a1, a2, indexing="ij"), axis=-1)
    area = np.prod(upper - lower)
    return area * np.einsum("i,j,ijc->c", w, w, robot.exterior_derivative(grid))


def signed_area(vertices: np.ndarray) -> np.ndarray:
    """Shoelace area of a closed polygon in the joint plane: positive when counter-clockwise."""
    vertices = np.asarray(vertices, dtype=float)
    x, y = vertices[..., 0], vertices[..., 1]
    return 0.5 * np.sum(x * np.roll(y, -1, axis=-1) - np.roll(x, -1, axis=-1) * y, axis=-1)


def lie_bracket(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The se(2) bracket [a, b] of body velocities (x, y, theta): translation w_a J v_b - w_b J v_a."""
    a, b = np.asarray(a), np.asarray(b)
    return np.stack(
        [
            -a[..., 2] * b[..., 1] + b[..., 2] * a[..., 1],
            a[..., 2] * b[..., 0] - b[..., 2] * a[..., 0],
            np.zeros(np.broadcast_shapes(a.shape[:-1], b.shape[:-1])),
        ],
        axis=-1,
    )
