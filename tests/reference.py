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
