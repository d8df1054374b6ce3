"""Kinematic snake-robot models: the connection, its exterior derivative and the exact step."""

from .base import KinematicRobot, StepResult, se2_compose, wrap_angle
from .swimmer import Swimmer
from .wheeled import WheeledSnake

__all__ = ["KinematicRobot", "StepResult", "Swimmer", "WheeledSnake", "se2_compose", "wrap_angle"]
