"""NPG (truncated natural policy gradient) on Hopper-v5 with the bundled settings of hyperparams/npg.yml.

    python examples/npg_hopper.py --timesteps 1000000

The same run from the command line, with rl-zoo3 under the hood:

    python -m sb3_pgx train --algo npg --env Hopper-v5 -P
"""

import argparse

from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecNormalize

from sb3_pgx import NPG


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--timesteps", type=int, default=1_000_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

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
    model.save("npg_hopper")
    env.save("npg_hopper_vecnormalize.pkl")

    env.training, env.norm_reward = False, False
    mean, std = evaluate_policy(model, env, n_eval_episodes=10)
    print(f"NPG on Hopper-v5: mean return {mean:.1f} +/- {std:.1f} over 10 episodes")


if __name__ == "__main__":
    main()
