"""The yardstick and the geometry of gaits: the optimal policy of each task (oracle), gait cycles and
their geometric prediction (gaits), rollout animations."""
