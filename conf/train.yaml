# A training run: python -m snake_dqn.train robot=swimmer task=forward seed=0
defaults:
  - train_schema
  - robot: swimmer
  - task: forward
  - agent: dqn
  - _self_

hydra:
  help:
    template: ${snake_dqn_help:}
  run:
    dir: outputs/${robot.name}-${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [resume, progress, experiment]
