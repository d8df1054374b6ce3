"""MuJoCo as the physical stand-in for the kinematic robots (the `physics` extra: pip install -e
'.[physics]'): MJCF models from the robots' parameters, resistive-force drag applied per link, joint
servos, passive wheel pairs on a floor, and the envs (`snake_dqn/MujocoSwimmer-v0`,
`snake_dqn/MujocoWheeledSnake-v0`, MujocoVectorEnv)."""

from .model import PhysicsParams, WheeledPhysicsParams, physics_params_class, swimmer_xml, wheeled_xml

__all__ = ["PhysicsParams", "WheeledPhysicsParams", "physics_params_class", "swimmer_xml", "wheeled_xml"]
