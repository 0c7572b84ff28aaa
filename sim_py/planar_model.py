"""The planar model of Ito et al. 2017 (Fig. 2) with the foot flat, written from the
paper's equations independently of the Rust crate: eq. 3 for the body, eqs. 4-5 for the
heel and toe forces (with f_y in both: docs/verification.md, "eq. 5"), eq. 21 for the slope, RK4 at dt.

A force that would go negative means the foot tips: this model stops there (`tipped`),
where the Rust simulator goes on to the tipping dynamics.
"""
import math
from dataclasses import dataclass


@dataclass
class Params:
    body_mass: float = 4.0        # M [kg]
    com_distance: float = 0.15    # L [m]
    body_inertia: float = 0.09    # I about the ankle [kg m^2] (M L^2)
    foot_half_length: float = 0.06  # l [m]
    foot_mass: float = 0.12       # m [kg]
    gravity: float = 9.81


def slope_force(alpha, p):
    """Eq. 21: the slope alpha as an external force on the body (f_x, f_y)."""
    w = p.body_mass * p.gravity
    return w * math.sin(alpha), w * (1.0 - math.cos(alpha))


def acceleration(theta, tau, f, p):
    """Eq. 3 solved for theta'' with the foot flat."""
    fx, fy = f
    L = p.com_distance
    return (p.body_mass * p.gravity * L * math.sin(theta) + fx * L * math.cos(theta)
            - fy * L * math.sin(theta) + tau) / p.body_inertia


def forces(theta, theta_dot, tau, f, p):
    """Eqs. 4-5: (F_H, F_T) under the torque tau."""
    M, L = p.body_mass, p.com_distance
    acc = acceleration(theta, tau, f, p)
    fy = -M * L * acc * math.sin(theta) - M * L * theta_dot ** 2 * math.cos(theta) + M * p.gravity - f[1]
    half = 0.5 * (p.foot_mass * p.gravity + fy)
    diff = 0.5 * tau / p.foot_half_length
    return half + diff, half - diff


def step(theta, theta_dot, tau, f, p, dt):
    """One RK4 step of (theta, theta') with the torque held."""
    def d(th, om):
        return om, acceleration(th, tau, f, p)
    k1 = d(theta, theta_dot)
    k2 = d(theta + dt / 2 * k1[0], theta_dot + dt / 2 * k1[1])
    k3 = d(theta + dt / 2 * k2[0], theta_dot + dt / 2 * k2[1])
    k4 = d(theta + dt * k3[0], theta_dot + dt * k3[1])
    return (theta + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
            theta_dot + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]))


# The stand-in controllers' law (cyclone_controller.py, rclpy_controller.py): not Ito's but
# a plain one, gravity compensation plus PD on the ankle, so that a simulator runs on
# torques that none of our Rust code computed.
STANDIN_KP, STANDIN_KD = 6.0, 1.25


def standin_law(theta, theta_dot, p):
    """tau = -M g L sin(theta) - KP theta - KD theta'."""
    return -p.body_mass * p.gravity * p.com_distance * math.sin(theta) - STANDIN_KP * theta - STANDIN_KD * theta_dot


def standin_predict(steps, slope, dt, p):
    """The stand-in law on this model from rest: (theta, theta', tau) after `steps` steps."""
    f = slope_force(slope, p)
    theta, theta_dot, tau = 0.0, 0.0, 0.0
    for _ in range(steps):
        tau = standin_law(theta, theta_dot, p)
        theta, theta_dot = step(theta, theta_dot, tau, f, p, dt)
    return theta, theta_dot, tau
