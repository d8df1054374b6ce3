"""Kinematic snake-robot models: the connection, its exterior derivative and the exact step."""

from .base import KinematicRobot, RelativeStep, StepResult, se2_compose, wrap_angle
from .memo import StepMemo
from .swimmer import Swimmer
from .wheeled import WheeledSnake

__all__ = [
    "KinematicRobot",
    "RelativeStep",
    "StepMemo",
    "StepResult",
    "Swimmer",
    "WheeledSnake",
    "se2_compose",
    "wrap_angle",
]
