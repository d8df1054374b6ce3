# @package _global_
# The reliable config on the torch engine (agent.engine=torch: autograd and torch.optim, the
# reference learner), the paper's 50/10 state-action network: the study's check that the fast
# engine's hand-written passes learn what the reference learns (make engines).
defaults:
  - reliable
  - _self_

tag: reliable_torch
agent:
  engine: torch
