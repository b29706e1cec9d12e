"""WmrPyPlant: a differential-drive robot exported with PythonFMU (`pythonfmu build`), a plant
from another exporter for `wmr-tuner simulate|optimize --plant`: heavier than the paper's
robot (60 kg, 6.5 kg·m²), its own variable names (mapped by `plant.toml`'s [plant_fmu]),
explicit Euler sub-steps. Its library embeds Python, so the host must provide libpython.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class WmrPyPlant(Fmi2Slave):
    author = "wmr-tracking examples"
    description = "Differential-drive robot, 60 kg, 6.5 kg m2, heading from the y axis"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.torque_l = 0.0
        self.torque_r = 0.0
        self.pos_x = -0.5
        self.pos_y = -0.5
        self.yaw = -0.7
        self.speed = 0.0
        self.turn_rate = 0.0
        self.mass = 60.0
        self.inertia = 6.5
        self.half_axle = 0.25
        self.wheel_radius = 0.1
        self.x_start = -0.5
        self.y_start = -0.5
        self.yaw_start = -0.7
        self.substeps = 1
        for name in ("torque_l", "torque_r"):
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in ("pos_x", "pos_y", "yaw", "speed", "turn_rate"):
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        for name in (
            "mass",
            "inertia",
            "half_axle",
            "wheel_radius",
            "x_start",
            "y_start",
            "yaw_start",
        ):
            self.register_variable(
                Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
            )
        self.register_variable(
            Integer(
                "substeps", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed
            )
        )

    def exit_initialization_mode(self):
        self.pos_x, self.pos_y, self.yaw = self.x_start, self.y_start, self.yaw_start
        self.speed = self.turn_rate = 0.0

    def do_step(self, current_time, step_size):
        dt = step_size / self.substeps
        for _ in range(self.substeps):
            v, w, th = self.speed, self.turn_rate, self.yaw
            self.pos_x += dt * (-v * math.sin(th))
            self.pos_y += dt * (v * math.cos(th))
            self.yaw += dt * w
            tl, tr = self.torque_l, self.torque_r
            self.speed += dt * (tl + tr) / (self.mass * self.wheel_radius)
            self.turn_rate += dt * (tl - tr) * self.half_axle / (self.inertia * self.wheel_radius)
        return True
