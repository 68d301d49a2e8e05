"""NPG (truncated natural policy gradient) on Hopper-v5 with the bundled settings of hyperparams/npg.yml.

    python examples/npg_hopper.py --timesteps 1000000 --out runs/npg_hopper

It saves the model and its VecNormalize statistics into ``--out`` (``model.zip``, ``vecnormalize.pkl``).

The same run from the command line, with rl-zoo3 under the hood:

    python -m sb3_pgx train --algo npg --env Hopper-v5 -P
"""

import argparse
from pathlib import Path

import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecNormalize

from sb3_pgx import NPG


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--timesteps", type=int, default=1_000_000, help="environment steps to train for")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument("--out", type=Path, default=Path("runs/npg_hopper"), help="folder for the model and statistics")
    args = parser.parse_args()
    th.set_num_threads(1)  # small networks: about as fast on one CPU thread, much faster on a busy machine

    env = VecNormalize(make_vec_env("Hopper-v5", n_envs=2, seed=args.seed))
    model = NPG(
        "MlpPolicy",
        env,
        n_steps=1024,
        batch_size=128,
        cg_max_steps=25,
        n_critic_updates=20,
        target_kl=0.02,
        verbose=1,
        seed=args.seed,
    )
    model.learn(args.timesteps, progress_bar=True)
    args.out.mkdir(parents=True, exist_ok=True)
    model.save(args.out / "model.zip")
    env.save(str(args.out / "vecnormalize.pkl"))
    print(f"saved {args.out / 'model.zip'} and {args.out / 'vecnormalize.pkl'}")

    env.training, env.norm_reward = False, False
    mean, std = evaluate_policy(model, env, n_eval_episodes=10)
    print(f"NPG on Hopper-v5: mean return {mean:.1f} +/- {std:.1f} over 10 episodes")


if __name__ == "__main__":
    main()
