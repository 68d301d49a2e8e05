"""The return of a uniformly random policy on each env: the zero of normalised scores (``random_scores`` of a study).

    python benchmarks/random_scores.py LunarLander-v3 Hopper-v5 --episodes 100

Episode ``i`` is reset with seed ``i`` and its actions are drawn from the action space seeded with ``i``, so the
numbers rebuild exactly. Prints the mean return per env as the YAML mapping a study file takes.
"""

from __future__ import annotations

import argparse
import sys

import gymnasium as gym
import numpy as np


def random_return(env_id: str, episodes: int) -> float:
    """Mean undiscounted return of uniformly random actions over ``episodes`` seeded episodes."""
    import sb3_pgx.envs  # noqa: F401  (registers the path-following envs)

    env = gym.make(env_id)
    returns = []
    try:
        for episode in range(episodes):
            env.reset(seed=episode)
            env.action_space.seed(episode)
            total, done = 0.0, False
            while not done:
                _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
                total += float(reward)
                done = terminated or truncated
            returns.append(total)
    finally:
        env.close()
    return float(np.mean(returns))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("envs", nargs="+", help="Gymnasium env ids")
    parser.add_argument("--episodes", type=int, default=100)
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be >= 1")
    print(f"random_scores:  # benchmarks/random_scores.py, uniform random actions, {args.episodes} episodes (seeds 0..)")
    for env_id in args.envs:
        print(f"  {env_id}: {random_return(env_id, args.episodes):.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
