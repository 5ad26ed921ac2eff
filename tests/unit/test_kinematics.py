"""Conventions §13 recipes 1-6 on inertest_dsl.kinematics (rotations, TRIAD, sequences, textbook
projections, Earth rate, positioner chains with the rate formula)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl import kinematics as K

RNG = np.random.default_rng(2024)
E, N, U = np.eye(3)
X, Y, Z = np.eye(3)


def _unit(v):
    return v / np.linalg.norm(v)


def _angle_of(R, n):
    """§5.3 inverse: the angle of R about the known unit axis n."""
    c = (np.trace(R) - 1) / 2
    s = float(n @ np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])) / 2
    return math.atan2(s, c)


def test_1_round_trip():
    for _ in range(200):
        n = _unit(RNG.normal(size=3))
        th = RNG.uniform(-math.pi, math.pi)
        R = K.rot(n, th)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(R @ n, n, atol=1e-14)
        assert _angle_of(R, n) == pytest.approx(th, abs=1e-12)
    # active, right-handed: x rotated +90 deg about z is y
    np.testing.assert_allclose(K.rot(Z, math.pi / 2) @ X, Y, atol=1e-15)
    Rb = K.rot_batch(Y, np.array([0.1, -2.0]))
    np.testing.assert_allclose(Rb[1], K.rot(Y, -2.0), atol=1e-15)


def test_2_shorthand():
    C = K.triad(X, Y, K.direction("up"), K.direction("north"))  # orient {x: up, y: north}
    np.testing.assert_allclose(C @ Z, -E, atol=1e-15)            # z points West
    assert K.specific_force_body(C, 9.81)[0] == pytest.approx(9.81)  # accelerometer on x: +g
    names = ["up", "down", "north", "south", "east", "west"]
    axes = [X, Y, Z, -X, -Y, -Z]
    for a in axes:
        for b in axes:
            if not K.orthogonal(a, b) or np.allclose(np.abs(a), np.abs(b)):
                continue
            for d1 in names:
                for d2 in names:
                    l1, l2 = K.direction(d1), K.direction(d2)
                    if not K.orthogonal(l1, l2):
                        continue
                    C = K.triad(a, b, l1, l2)
                    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-15)
                    assert np.linalg.det(C) == pytest.approx(1.0)
                    np.testing.assert_allclose(C @ a, l1, atol=1e-15)
    assert not K.orthogonal(X, _unit(X + 1e-6 * Y))
    assert not K.orthogonal(K.direction("up"), K.direction("polar_north", math.radians(45)))
    assert K.direction("bogus") is None and K.body_axis("w") is None
    np.testing.assert_allclose(K.body_axis("y", negative=True), -Y)


def test_3_sequence_rule():
    C0 = K.triad(X, Z, E, U)  # x east, z up
    a, b = K.rot(X, 0.3), K.rot(Z, 0.7)
    body = C0 @ a @ b        # body-fixed: right multiplication, in order
    level = b @ a @ C0       # level-fixed: left multiplication, in order
    assert not np.allclose(body, level)
    # body-fixed about body x then body z equals level-fixed about the *rotated* axes in reverse
    Rx_l = C0 @ a @ C0.T
    Rz_l = (C0 @ a) @ b @ (C0 @ a).T
    np.testing.assert_allclose(Rz_l @ Rx_l @ C0, body, atol=1e-14)
    # about body z the level direction of the body x axis turns by +0.7 in the level E-N plane
    np.testing.assert_allclose(body @ X, C0 @ a @ (math.cos(0.7) * X + math.sin(0.7) * Y), atol=1e-14)


@pytest.mark.parametrize("theta", [0.0, 90.0, 180.0, 270.0, 45.0, 30.0])
def test_4_textbook_projections(theta):
    g, th = 9.80665, math.radians(theta)
    C0 = np.eye(3)  # body axes E, N, U
    fx = K.specific_force_body(C0 @ K.rot(X, th), g)
    fy = K.specific_force_body(C0 @ K.rot(Y, th), g)
    np.testing.assert_allclose(fx, g * np.array([0, math.sin(th), math.cos(th)]), atol=1e-12)
    np.testing.assert_allclose(fy, g * np.array([-math.sin(th), 0, math.cos(th)]), atol=1e-12)
    Cy = K.triad(Y, Z, U, -N)  # y up (x east, z south)
    fz = K.specific_force_body(Cy @ K.rot(Z, th), g)
    np.testing.assert_allclose(fz, g * np.array([math.sin(th), math.cos(th), 0]), atol=1e-12)


@pytest.mark.parametrize("lat_deg", [-89.0, -45.0, -10.0, 0.0, 33.3, 50.45, 89.0])
def test_5_earth_rate(lat_deg):
    lat = math.radians(lat_deg)
    w = K.earth_rate_level(lat)
    assert float(K.direction("polar_north", lat) @ w) == pytest.approx(K.EARTH_RATE, rel=1e-14)
    assert float(K.direction("east") @ w) == 0.0
    assert float(K.direction("up") @ w) == pytest.approx(K.EARTH_RATE * math.sin(lat), abs=1e-20)
    assert float(K.direction("equatorial_up", lat) @ w) == pytest.approx(0.0, abs=1e-20)
    # body rate of a static body: C_l^b w
    C = K.triad(X, Y, K.direction("polar_north", lat), K.direction("east"))
    wb = K.body_rate(C, np.eye(3), [], [], [], lat)
    np.testing.assert_allclose(wb, [K.EARTH_RATE, 0, 0], atol=1e-19)


CHAINS = {
    "dividing_head": [N],
    "single_axis": [U],
    "two_axis": [E, U],
    "three_axis": [U, N, E],
}


def _inverse3(C):
    m = math.asin(-C[2, 0])
    return [math.atan2(C[1, 0], C[0, 0]), m, math.atan2(C[2, 1], C[2, 2])]


@pytest.mark.parametrize("name", sorted(CHAINS))
def test_6_tables(name):
    axes = CHAINS[name]
    Cbp = K.triad(Y, Z, E, U)
    for _ in range(20):
        ang = list(RNG.uniform(-1.2, 1.2, len(axes)))
        C = K.chain(axes, ang, Cbp)
        R = K.chain(axes, ang, np.eye(3))
        np.testing.assert_allclose(C, R @ Cbp, atol=1e-15)
        # inverse kinematics returns the angles (away from gimbal lock)
        if name == "three_axis":
            np.testing.assert_allclose(_inverse3(R), ang, atol=1e-12)
        elif name == "two_axis":
            # R_x(a1) R_z(a2): R21 = sin a1 cos a2, R11 = cos a1 cos a2, R01 = -sin a2
            np.testing.assert_allclose([math.atan2(R[2, 1], R[1, 1]), math.atan2(-R[0, 1], R[0, 0])],
                                       ang, atol=1e-12)
        else:
            assert _angle_of(R, axes[0]) == pytest.approx(ang[0], abs=1e-12)
        # the rate formula matches finite differences of C_b^l(phi(t)) (Earth rate off)
        rates = list(RNG.uniform(-2, 2, len(axes)))
        h = 1e-6
        Cp = K.chain(axes, [a + r * h for a, r in zip(ang, rates)], Cbp)
        Cm = K.chain(axes, [a - r * h for a, r in zip(ang, rates)], Cbp)
        Om = C.T @ (Cp - Cm) / (2 * h)  # skew(omega_lb^b)
        w_fd = np.array([Om[2, 1], Om[0, 2], Om[1, 0]])
        w = K.body_rate(C, Cbp, axes, ang, rates, 0.0) - C.T @ K.earth_rate_level(0.0)
        np.testing.assert_allclose(w, w_fd, atol=1e-8)
        f, wm = K.mean_kinematics(axes, np.array([ang]), np.array([rates]), Cbp, 9.8, 0.3)
        np.testing.assert_allclose(f, K.specific_force_body(C, 9.8), atol=1e-13)
        np.testing.assert_allclose(wm, K.body_rate(C, Cbp, axes, ang, rates, 0.3), atol=1e-15)


def test_single_axis_inverse():
    Cbp = K.triad(Z, Y, N, U)  # S_z on the dividing head: z along the spindle, y up at 0
    for up in (X, -X, Y, -Y):
        phi = K.solve_single_axis_up(N, Cbp, up)
        C = K.chain([N], [phi], Cbp)
        np.testing.assert_allclose(C @ up, U, atol=1e-12)
    assert K.solve_single_axis_up(N, Cbp, Z) is None  # along the horizontal spindle: unreachable
