"""Load a saved sb3-pgx (or SB3) model zip and evaluate it.

    python examples/load_and_evaluate.py ppg_lunarlander.zip --env LunarLander-v3 --episodes 20
    python examples/load_and_evaluate.py logs/ppg/LunarLander-v3_1/LunarLander-v3.zip --env LunarLander-v3

If a ``vecnormalize.pkl`` was saved with the model (rl-zoo3 puts it in ``<run>/<env>/``), pass it with
``--vecnormalize`` so that observations are normalised as during training.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from sb3_pgx import PPG


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("model")
    parser.add_argument("--env", default="LunarLander-v3")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--vecnormalize", default=None)
    args = parser.parse_args()

    env = DummyVecEnv([lambda: Monitor(gym.make(args.env))])
    if args.vecnormalize:
        env = VecNormalize.load(args.vecnormalize, env)
        env.training, env.norm_reward = False, False
    model = PPG.load(args.model, env=env)
    mean, std = evaluate_policy(model, env, n_eval_episodes=args.episodes, deterministic=True)
    print(f"{args.model}: mean return {mean:.1f} +/- {std:.1f} over {args.episodes} episodes")


if __name__ == "__main__":
    main()
