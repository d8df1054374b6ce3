"""Where each episode starts when agent.start=weakest: where the policy fails.

A seed that learns a gait optimal from the start shape but poor from other joint states sits in a
local optimum that uniform random starts rarely correct. The evaluation from every lattice start is
exact and cheap (8-9 greedy rollouts per seed, no learning), so before each episode after the first
every seed's current greedy policy is scored from each lattice start against the optimum from that
start (the yardstick's `every_start`, as the final evaluation scores it), and with probability
agent.weakest_start_share the seed's episode starts at its worst one; otherwise it starts as
agent.start=random does. Prioritized Level Replay (Jiang et al. 2021) and Reverse Curriculum
Generation (Florensa et al. 2017) choose starts by the learner's progress in the same spirit.

The draw of each seed's branch uses a generator of (seed, episode) alone, so seed k of a K-seed
run is its one-seed run, and a resumed run starts its episodes where an uninterrupted one does.
"""

from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger("snake_dqn.harness")

#: the third word of the generator's seed: (seed, episode, WEAKEST_STREAM)
WEAKEST_STREAM = 2017


class WeakestStarts:
    """`starts(episode)`: the reset options of an episode (None in the first, or when no seed
    takes its weakest start this episode)."""

    def __init__(self, harness, seeds: list[int], share: float):
        self.harness, self.seeds, self.share = harness, [int(s) for s in seeds], float(share)
        #: per episode, what was chosen: {"episode", "weakest": (K,) bool, "fractions": (K, S)}
        self.last: dict | None = None

    def __call__(self, episode: int) -> dict | None:
        if episode == 0:  # an untrained policy has no weakness worth following
            return None
        takes = np.array(
            [np.random.default_rng([s, episode, WEAKEST_STREAM]).random() < self.share for s in self.seeds]
        )
        if not takes.any():
            self.last = {"episode": episode, "weakest": takes, "fractions": None}
            return None
        every = self.harness.every_start(off_lattice=False)
        alpha = np.full((len(self.seeds), every["starts"].shape[1]), np.nan)  # NaN: a random start
        chosen = []
        for k in np.flatnonzero(takes):
            index = weakest_start(every["fractions"][k])
            if index is not None:
                alpha[k] = every["starts"][index]
                chosen.append(f"seed {self.seeds[k]}: start {index} ({every['fractions'][k][index]:.2f})")
        self.last = {"episode": episode, "weakest": takes, "fractions": every["fractions"]}
        log.info("episode %d starts at the weakest start: %s", episode, "; ".join(chosen) or "none")
        return {"alpha": alpha}


def weakest_start(fractions: np.ndarray, decimals: int = 9) -> int | None:
    """The index of the start with the smallest fraction of the optimum, the fractions rounded to
    `decimals` so that rounding noise (-1e-15 against 0) does not decide; ties: the first. A start
    from which the optimum makes no progress has no fraction (NaN) and is never chosen; None when
    no start has one."""
    fractions = np.round(np.asarray(fractions, dtype=float), decimals)
    if np.isnan(fractions).all():
        return None
    return int(np.argmin(np.where(np.isnan(fractions), np.inf, fractions)))


#: the third word of the per-episode latency's generator seed: (seed, episode, LATENCY_STREAM)
LATENCY_STREAM = 2003


def episode_latency(seed: int, episode: int, choices: list[int]) -> int:
    """task.latency_choices: the latency of one seed's episode, drawn uniformly from `choices` by a
    generator of (seed, episode) alone, so seed k of a batch is its one-seed run and a resumed run
    draws what an uninterrupted one does."""
    rng = np.random.default_rng([int(seed), int(episode), LATENCY_STREAM])
    return int(choices[int(rng.integers(len(choices)))])


class EpisodeLatencies:
    """`latencies(episode)`: the reset options of an episode, `starts`' (agent.start's: options, or
    a function of the episode giving them) with each seed's latency of that episode (the delayed
    env's reset option "latency"; snake_dqn.envs.delay)."""

    def __init__(self, choices: list[int], seeds: list[int], starts=None):
        self.choices, self.seeds, self.starts = [int(k) for k in choices], [int(s) for s in seeds], starts

    def __call__(self, episode: int) -> dict:
        options = self.starts(episode) if callable(self.starts) else self.starts
        latencies = np.array([episode_latency(s, episode, self.choices) for s in self.seeds])
        return {**(options or {}), "latency": latencies}
