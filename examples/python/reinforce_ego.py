#!/usr/bin/env python3
"""A CleanRL-style single-file policy-gradient agent in numpy alone: REINFORCE with a baseline,
a linear Gaussian policy a ~ N(w . obs + b, sigma^2) for the ego of gym_env, against mixed
(constant and random) traffic. No torch: the point is the API, not the learning curve.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/reinforce_ego.py [--episodes N]
Prints a line every --log-every episodes and a last line
"final: episodes=N mean_return=R success_rate=S collision_rate=C".
"""
import argparse
import time

import numpy as np

import rampmerge


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--sigma", type=float, default=1.0, help="exploration std (m/s^2)")
    ap.add_argument("--reward-scale", type=float, default=1e-3)
    ap.add_argument("--log-every", type=int, default=50)
    ap.add_argument("--config", default="configs/three_vehicle.toml")
    args = ap.parse_args()

    env = rampmerge.gym_env(config=args.config, seed=args.seed)
    rng = np.random.default_rng(args.seed)
    low, high = float(env.action_space.low[0]), float(env.action_space.high[0])
    dim = env.observation_space.shape[0]
    w, b = np.zeros(dim), 0.0
    baseline = 0.0
    returns, outcomes = [], []
    start = time.time()
    obs, _ = env.reset(seed=args.seed)
    for episode in range(args.episodes):
        grads_w, grads_b, rewards = [], [], []
        done = False
        while not done:
            mean = float(w @ obs + b)
            a = mean + args.sigma * rng.standard_normal()
            # d log N(a; mean, sigma) / d mean = (a - mean) / sigma^2
            g = (a - mean) / args.sigma ** 2
            grads_w.append(g * obs)
            grads_b.append(g)
            obs, r, terminated, truncated, info = env.step(np.array([np.clip(a, low, high)],
                                                                    np.float32))
            rewards.append(r * args.reward_scale)
            done = terminated or truncated
        # REINFORCE with a running-mean baseline (undiscounted: episodes are short)
        ret = float(np.sum(rewards))
        advantage = ret - baseline
        baseline += 0.05 * (ret - baseline)
        w += args.lr * advantage * np.sum(grads_w, axis=0)
        b += args.lr * advantage * float(np.sum(grads_b))
        returns.append(ret / args.reward_scale)
        outcomes.append(info["outcome"])
        obs, _ = env.reset()
        if (episode + 1) % args.log_every == 0:
            recent = outcomes[-args.log_every:]
            print(f"episode {episode + 1}: mean return {np.mean(returns[-args.log_every:]):.0f}, "
                  f"success {recent.count('success') / len(recent):.2f}, "
                  f"{(episode + 1) / (time.time() - start):.0f} episodes/s")
    env.close()
    n = len(outcomes)
    print(f"final: episodes={n} mean_return={np.mean(returns):.1f} "
          f"success_rate={outcomes.count('success') / n:.3f} "
          f"collision_rate={outcomes.count('collision') / n:.3f}")


if __name__ == "__main__":
    main()
