"""The robot models against the paper's own statements (§3) and REFERENCE.md's check values."""

import numpy as np
import pytest

from snake_dqn.robots import Swimmer, WheeledSnake, se2_compose
from snake_dqn.robots.geometry import area_integral, lie_bracket, loop_integral

WIDE = ((-np.pi / 2, np.pi / 2), (-np.pi / 2, np.pi / 2))


def constraint_connection(alpha, link_length):
    """Derive A for the wheeled robot from the three no-slip constraints (Eq. 1) by a linear solve.

    For each link, the lateral velocity of its centre in its own frame is zero. Link centres and
    angles relative to the frame at link 1's centre are built link by link, with a finite-difference
    Jacobian, so nothing is shared with the closed form under test."""

    def chain(a):
        beta = np.array([0.0, a[0], a[0] + a[1]])
        half = link_length / 2
        p1 = np.zeros(2)
        p2 = p1 + half * np.array([1.0, 0.0]) + half * np.array([np.cos(beta[1]), np.sin(beta[1])])
        p3 = (
            p2
            + half * np.array([np.cos(beta[1]), np.sin(beta[1])])
            + half * np.array([np.cos(beta[2]), np.sin(beta[2])])
        )
        return beta, np.array([p1, p2, p3])

    beta, p = chain(alpha)
    h = 1e-7
    dp = np.stack([(chain(alpha + h * e)[1] - chain(alpha - h * e)[1]) / (2 * h) for e in np.eye(2)], -1)
    omega_xi, omega_alpha = np.zeros((3, 3)), np.zeros((3, 2))
    for i in range(3):
        lateral = np.array([-np.sin(beta[i]), np.cos(beta[i])])
        # centre velocity = v + w J p_i + dp_i/dalpha alpha_dot
        omega_xi[i] = [lateral[0], lateral[1], lateral @ np.array([-p[i, 1], p[i, 0]])]
        omega_alpha[i] = lateral @ dp[i]
    return np.linalg.solve(omega_xi, omega_alpha)


def test_wheeled_connection_matches_no_slip_constraints(rng):
    robot = WheeledSnake()
    for alpha in rng.uniform([-np.pi / 2, 0.05], [-0.05, np.pi / 2], size=(20, 2)):
        np.testing.assert_allclose(robot.connection(alpha), constraint_connection(alpha, 2.0), atol=1e-7)


def test_wheeled_connection_values_and_batch_shape():
    robot = WheeledSnake(link_length=2.0)
    A = robot.connection(np.array([-np.pi / 4, np.pi / 4]))
    d = np.sin(-np.pi / 4) + np.sin(-np.pi / 2) - np.sin(np.pi / 4)
    np.testing.assert_allclose(A[0], [np.cos(np.pi / 4) / d, (1 + np.cos(np.pi / 4)) / d])
    np.testing.assert_allclose(A[2], [(np.sin(-np.pi / 4) - 1) / d, np.sin(-np.pi / 4) / d])
    assert robot.connection(np.full((4, 5, 2), [-0.5, 0.5])).shape == (4, 5, 3, 2)


def test_wheeled_paper_statements_on_the_exterior_derivative():
    robot = WheeledSnake(joint_limits=WIDE)
    alpha1, alpha2, dA = robot.exterior_derivative_grid(81)
    box = WheeledSnake()
    _, _, dA_box = box.exterior_derivative_grid(81)
    # The body-y row of A vanishes, so does its exterior derivative (Fig. 3 omits it).
    grid = np.stack(np.meshgrid(alpha1, alpha2), -1)
    ok = robot.singularity_distance(grid) > 1e-3
    assert np.all(robot.connection(grid[ok])[:, 1, :] == 0)
    assert np.all(dA[ok][:, 1] == 0)
    # The x component has one sign over the joint box: any loop moves the robot along body x.
    x = dA_box[..., 0][np.isfinite(dA_box[..., 0])]
    assert np.all(x < 0) or np.all(x > 0)
    # The theta component is antisymmetric about alpha1 = -alpha2: (a1, a2) -> (-a2, -a1).
    points = np.array([[-0.3, 1.1], [-1.2, 0.4], [0.7, -0.2], [-0.9, 0.9]])
    mirrored = -points[:, ::-1]
    np.testing.assert_allclose(
        robot.exterior_derivative(points)[:, 2], -robot.exterior_derivative(mirrored)[:, 2]
    )


def test_wheeled_singularities():
    robot = WheeledSnake(joint_limits=WIDE)
    assert robot.singularity_distance(np.array([0.3, 0.3])) == 0
    np.testing.assert_allclose(robot.singularity_distance(np.array([-0.5, 0.5])), 1 / np.sqrt(2))
    near = np.array([0.2, 0.2 + 1e-9])
    assert np.all(np.abs(robot.connection(near)[[0, 2]]) > 1e6)


def test_swimmer_sysplotter_check_value():
    # REFERENCE.md §2: middle-link frame, body length 1, r = 2, in the xi = +A' alpha_dot sign.
    robot = Swimmer(link_length=1 / 3, reference_link="middle")
    expected = np.array([[0, 0], [-1 / 18, -1 / 18], [7 / 27, -7 / 27]])
    np.testing.assert_allclose(-robot.connection(np.zeros(2)), expected, atol=1e-14)


def test_swimmer_released_code_scale():
    # Links 4 long (body 12): translation rows scale with length, the rotation row does not.
    small = -Swimmer(link_length=1 / 3, reference_link="middle").connection(np.zeros(2))
    big = -Swimmer(link_length=4.0, reference_link="middle").connection(np.zeros(2))
    np.testing.assert_allclose(big[:2], 12 * small[:2], atol=1e-13)
    np.testing.assert_allclose(big[2], small[2], atol=1e-14)


def test_swimmer_independent_of_drag_coefficient_and_not_singular(rng):
    alpha = rng.uniform(-np.pi, np.pi, size=(200, 2))
    a = Swimmer(drag_coefficient=1.0).connection(alpha)
    b = Swimmer(drag_coefficient=37.5).connection(alpha)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14)
    robot = Swimmer()
    assert np.all(np.isfinite(robot.connection(alpha)))
    assert np.all(np.isinf(robot.singularity_distance(alpha)))
    _, _, dA = robot.exterior_derivative_grid(41)
    assert np.all(np.isfinite(dA))
    assert np.max(np.abs(dA[..., 1])) > 1e-2  # the y plot is not null (§3.3)


def test_swimmer_connection_matches_finite_difference_drag_balance(rng):
    """Zero net drag wrench: with xi = -A alpha_dot, the summed link wrenches vanish."""
    robot = Swimmer(n_links=4, link_length=1.5, drag_ratio=3.0)
    alpha = rng.uniform(-1, 1, size=3)
    alpha_dot = rng.normal(size=3)
    xi = robot.body_velocity(alpha, alpha_dot)

    def link_poses(a):
        poses = [np.zeros(3)]
        for j in range(3):
            end = se2_compose(poses[-1], np.array([0.75, 0, 0]))
            joint = se2_compose(end, np.array([0, 0, a[j]]))
            poses.append(se2_compose(joint, np.array([0.75, 0, 0])))
        return np.array(poses)

    h = 1e-6
    poses = link_poses(alpha)
    rates = (link_poses(alpha + h * alpha_dot) - link_poses(alpha - h * alpha_dot)) / (2 * h)
    total = np.zeros(3)
    for pose, rate in zip(poses, rates):
        c, s = np.cos(pose[2]), np.sin(pose[2])
        v = np.array([xi[0] - xi[2] * pose[1] + rate[0], xi[1] + xi[2] * pose[0] + rate[1]])
        v_link = np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1]])
        w_link = xi[2] + rate[2]
        force_link = -np.array([1.5 * v_link[0], 3.0 * 1.5 * v_link[1]])
        torque = -3.0 * 1.5**3 / 12 * w_link
        force = np.array([c * force_link[0] - s * force_link[1], s * force_link[0] + c * force_link[1]])
        total += [force[0], force[1], torque + pose[0] * force[1] - pose[1] * force[0]]
    np.testing.assert_allclose(total, 0, atol=1e-7)


def test_swimmer_frames_describe_the_same_motion():
    proximal = Swimmer(reference_link="proximal")
    middle = Swimmer(reference_link="middle")
    alpha, alpha_dot = np.array([0.4, -0.7]), np.array([np.pi / 8, np.pi / 8])

    # Pose of link 1 seen from the middle link: back half a link, turn by -alpha1, back half a link.
    def link1_in_middle(a):
        back = np.array([-2.0, 0.0, 0.0])
        return se2_compose(se2_compose(back, np.array([0.0, 0.0, -a[0]])), back)

    start_middle = np.array([1.0, -2.0, 0.3])
    start_proximal = se2_compose(start_middle, link1_in_middle(alpha))
    a = middle.step(start_middle, alpha, alpha_dot, 4.0)
    b = proximal.step(start_proximal, alpha, alpha_dot, 4.0)
    np.testing.assert_allclose(a.alpha, b.alpha)
    expected = se2_compose(a.pose, link1_in_middle(a.alpha))
    np.testing.assert_allclose(b.pose[:2], expected[:2], atol=1e-10)
    np.testing.assert_allclose(np.cos(b.pose[2] - expected[2]), 1.0)


def test_eq6_loop_integral_equals_area_integral():
    for robot, lower, upper in [
        (WheeledSnake(), [-1.2, 0.3], [-0.4, 1.1]),
        (Swimmer(), [-0.9, -0.2], [0.6, 1.3]),
    ]:
        square = np.array([lower, [upper[0], lower[1]], upper, [lower[0], upper[1]]])
        np.testing.assert_allclose(
            loop_integral(robot, square), area_integral(robot, lower, upper), atol=1e-10
        )


@pytest.mark.parametrize("robot,centre", [(WheeledSnake(), [-0.8, 0.7]), (Swimmer(), [0.3, -0.4])])
def test_small_loop_displacement_follows_stokes(robot, centre):
    """Eq. 6 to leading order: the net motion of a small counter-clockwise square of side eps is
    -eps^2 (dA - [A1, A2]) + O(eps^3). The bracket has no theta part, and no x part for the wheeled
    robot (its body-y row is zero), so there x and theta follow -(integral of dA) alone."""
    centre = np.array(centre)
    A = robot.connection(centre)
    errors = []
    for eps in [0.04, 0.02, 0.01]:
        corner = centre - eps / 2
        pose, alpha = np.zeros(3), corner
        for direction in [[1, 0], [0, 1], [-1, 0], [0, -1]]:  # counter-clockwise
            result = robot.step(pose, alpha, np.array(direction) * eps, 1.0)
            pose, alpha = result.pose, result.alpha
        stokes = -area_integral(robot, corner, corner + eps)
        predicted = stokes + eps**2 * lie_bracket(A[:, 0], A[:, 1])
        if isinstance(robot, WheeledSnake):
            np.testing.assert_allclose(predicted[[0, 2]], stokes[[0, 2]])
        # Rotation is exactly the body-velocity integral (theta_dot = xi_theta): Eq. 6 holds exactly.
        np.testing.assert_allclose(pose[2], stokes[2], atol=1e-12)
        errors.append(abs(pose[0] - predicted[0]) / eps**2)
        assert abs(stokes[0]) > 1e-3 * eps**2  # a real signal, not 0 = 0
    # The x error relative to the eps^2 signal falls as the loop shrinks: the eps^2 terms agree.
    assert errors[2] < 0.6 * errors[1] < 0.36 * errors[0]
    assert errors[2] < 0.05 * abs(robot.exterior_derivative(centre)[0])


@pytest.mark.parametrize(
    "make,match",
    [
        (lambda: WheeledSnake(link_length=0), "link_length"),
        (lambda: WheeledSnake(joint_limits=((-4, 0), (0, 1))), "joint_limits"),
        (lambda: WheeledSnake(joint_limits=((0, -1), (0, 1))), "joint_limits"),
        (lambda: WheeledSnake(singularity_margin=-0.1), "singularity_margin"),
        (lambda: Swimmer(n_links=1), "n_links"),
        (lambda: Swimmer(link_length=-1), "link_length"),
        (lambda: Swimmer(drag_ratio=0), "drag_ratio"),
        (lambda: Swimmer(drag_coefficient=float("nan")), "drag_coefficient"),
        (lambda: Swimmer(n_links=4, reference_link="middle"), "reference_link"),
        (lambda: Swimmer(reference_link="tail"), "reference_link"),
    ],
)
def test_bad_constructor_arguments_name_the_parameter(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_exterior_derivative_needs_two_joints():
    with pytest.raises(ValueError, match="n_joints"):
        Swimmer(n_links=4).exterior_derivative(np.zeros(3))
