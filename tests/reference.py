"""An independent reference for the step: scipy's DOP853 on the full reconstruction equation."""

import numpy as np
from scipy.integrate import solve_ivp


def reference_step(robot, pose, alpha, alpha_dot, duration, rtol=1e-12, atol=1e-12):
    """Integrate (x, y, theta, alpha) with solve_ivp; joint limits stop a joint through terminal events."""
    lower, upper = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    velocity = np.array(alpha_dot, dtype=float)
    state = np.concatenate([pose, alpha]).astype(float)
    t = 0.0
    # A joint already at its limit and pushing outward never moves.
    velocity[((state[3:] >= upper) & (velocity > 0)) | ((state[3:] <= lower) & (velocity < 0))] = 0.0
    while t < duration:

        def rhs(_, q, v=velocity):
            xi = robot.body_velocity(q[3:], v)
            c, s = np.cos(q[2]), np.sin(q[2])
            return np.concatenate([[c * xi[0] - s * xi[1], s * xi[0] + c * xi[1], xi[2]], v])

        events = []
        for j in np.flatnonzero(velocity):
            bound = upper[j] if velocity[j] > 0 else lower[j]

            def hit(_, q, j=j, bound=bound):
                return q[3 + j] - bound

            hit.terminal = True
            events.append(hit)
        sol = solve_ivp(rhs, (t, duration), state, method="DOP853", rtol=rtol, atol=atol, events=events)
        state, t = sol.y[:, -1], sol.t[-1]
        if sol.status == 1:  # a joint reached its limit: pin it and go on with the others
            for j, times in zip(np.flatnonzero(velocity), sol.t_events):
                if len(times):
                    state[3 + j] = upper[j] if velocity[j] > 0 else lower[j]
                    velocity[j] = 0.0
    return state[:3], state[3:]


def reference_steps(robot, pose, alpha, alpha_dot, duration, rtol=1e-13, atol=1e-13):
    """`reference_step` for a batch (n, ...) at once: the same full reconstruction equation through
    DOP853, one system for every sample. A joint moves at its constant rate until it reaches its
    limit; here those moments come in closed form (the limit's distance over the rate), not from
    events, and cut each sample's step into segments. Round r integrates every sample's r-th
    segment together, its time rescaled to [0, 1] (the rates times the segment's length), then pins
    the joints that reached their limits, as `reference_step` does. DOP853's error norm is the RMS
    over the whole system, so the tolerance is tighter than the single step's."""
    lower, upper = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    n, k = alpha.shape
    velocity = np.array(alpha_dot, dtype=float)
    state = np.concatenate([pose, alpha], axis=1).astype(float)
    velocity[((state[:, 3:] >= upper) & (velocity > 0)) | ((state[:, 3:] <= lower) & (velocity < 0))] = 0.0
    left = np.array(duration, dtype=float)
    for _ in range(k + 1):
        bound = np.where(velocity > 0, upper, lower)
        with np.errstate(divide="ignore", invalid="ignore"):
            to_limit = np.where(velocity != 0, (bound - state[:, 3:]) / velocity, np.inf)
        segment = np.minimum(to_limit.min(axis=1), left)
        if not (segment > 0).any():
            break

        def rhs(_, flat, v=velocity, length=segment):
            q = flat.reshape(n, 3 + k)
            xi = robot.body_velocity(q[:, 3:], v)
            c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
            world = np.stack([c * xi[:, 0] - s * xi[:, 1], s * xi[:, 0] + c * xi[:, 1], xi[:, 2]], axis=1)
            return (length[:, None] * np.concatenate([world, v], axis=1)).ravel()

        sol = solve_ivp(rhs, (0.0, 1.0), state.ravel(), method="DOP853", rtol=rtol, atol=atol)
        assert sol.success, sol.message
        state = sol.y[:, -1].reshape(n, 3 + k)
        hit = (to_limit <= segment[:, None]) & (velocity != 0)
        state[:, 3:] = np.where(hit, bound, state[:, 3:])
        velocity = np.where(hit, 0.0, velocity)
        left = left - segment
    assert (left <= 0).all(), "a step has more segments than joints + 1"
    return state[:, :3], state[:, 3:]
