"""Example networks of your own for the torch engine (agent.engine=torch agent.network=...).

Each is a callable (n_inputs, n_state, n_actions, ...) -> torch.nn.Module for one seed; the engine
builds one per seed and trains the K copies as one (snake_dqn/dqn/torch_engine.py):

    python -m snake_dqn.train agent.engine=torch \
        '+agent.network={_target_: snake_dqn.networks.layernorm_mlp}'
    python -m snake_dqn.train +variant=per_action_net      # conf/variant/per_action_net.yaml
"""

from .layernorm import layernorm_mlp
from .per_action import PerActionMLP, per_action_mlp

__all__ = ["PerActionMLP", "layernorm_mlp", "per_action_mlp"]
