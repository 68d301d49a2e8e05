"""Train PPG on LunarLander-v3 with its constructor defaults, save it, and evaluate it.

python examples/ppg_lunarlander.py --timesteps 1000000
"""

import argparse

import gymnasium as gym
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from sb3_pgx import PPG


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--timesteps", type=int, default=1_000_000, help="environment steps to train for")
    parser.add_argument("--n-envs", type=int, default=8, help="parallel environments")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument("--out", default="ppg_lunarlander", help="where to save the model (.zip is added)")
    args = parser.parse_args()
    th.set_num_threads(1)  # small networks: about as fast on one CPU thread, much faster on a busy machine

    env = make_vec_env("LunarLander-v3", n_envs=args.n_envs, seed=args.seed)
    model = PPG("MlpPolicy", env, verbose=1, seed=args.seed)
    model.learn(args.timesteps, progress_bar=True)
    model.save(args.out)

    mean, std = evaluate_policy(model, Monitor(gym.make("LunarLander-v3")), n_eval_episodes=20, deterministic=True)
    print(f"{args.out}.zip: mean return {mean:.1f} +/- {std:.1f} over 20 episodes")


if __name__ == "__main__":
    main()
