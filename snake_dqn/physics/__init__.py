"""MuJoCo as the physical stand-in for the kinematic robots (the `physics` extra: pip install -e
'.[physics]'): MJCF models from the robots' parameters, resistive-force drag applied per link, joint
servos, and the swimmer's envs (`snake_dqn/MujocoSwimmer-v0`, MujocoSwimmerVectorEnv)."""

from .model import PhysicsParams, swimmer_xml

__all__ = ["PhysicsParams", "swimmer_xml"]
