"""The run layer: the config schema and its validation, Algorithm 1's training run with its harness
(TensorBoard, evaluations, checkpoints), resume, the backend registry and a saved run read back."""
