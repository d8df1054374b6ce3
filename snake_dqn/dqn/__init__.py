"""DQN as Algorithm 1 of the paper: replay memory, Q-network, epsilon schedule, and the learner on
either engine (fast: hand-written numpy passes; torch: autograd and torch.optim)."""

from .agent import DQNAgent
from .engines import make_agent
from .fast_engine import Adam, FastLearner, FastQ, RMSprop
from .learner import Learner, make_learner
from .network import QNetwork
from .replay import ReplayMemory, Transitions
from .schedule import epsilon_at

__all__ = [
    "Adam",
    "DQNAgent",
    "FastLearner",
    "FastQ",
    "Learner",
    "QNetwork",
    "RMSprop",
    "ReplayMemory",
    "Transitions",
    "epsilon_at",
    "make_agent",
    "make_learner",
]
