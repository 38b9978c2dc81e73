#!/usr/bin/env python3
"""Random agents on the three-vehicle scene: every controllable vehicle (the ego and reactive
traffic) samples its acceleration from its action space, through PettingZoo's Parallel API.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/random_agents.py [--episodes N]
Prints one line per episode and a last line "outcomes: success=.. collision=.. ...".
"""
import argparse
from collections import Counter

import rampmerge


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--config", default="configs/three_vehicle.toml")
    args = ap.parse_args()

    env = rampmerge.parallel_env(config=args.config, seed=args.seed, traffic_policy="reactive")
    for agent in env.possible_agents:
        env.action_space(agent).seed(args.seed)
    outcomes = Counter()
    for episode in range(args.episodes):
        obs, infos = env.reset()
        returns = Counter()
        steps = 0
        while env.agents:
            actions = {a: env.action_space(a).sample() for a in env.agents}
            obs, rewards, terms, truncs, infos = env.step(actions)
            returns.update(rewards)
            steps += 1
        outcome = infos["ego"]["outcome"]
        outcomes[outcome] += 1
        print(f"episode {episode}: {outcome} after {steps} steps, ego return {returns['ego']:.1f}")
    env.close()
    print("outcomes: " + " ".join(f"{k}={outcomes[k]}" for k in
                                  ("success", "collision", "traffic_collision", "stall")))


if __name__ == "__main__":
    main()
