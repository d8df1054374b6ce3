"""snake_dqn."""
