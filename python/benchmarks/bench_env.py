#!/usr/bin/env python3
"""Episodes per second of a Python loop driving macdec.SarEnv with expert_action, against
`macdec simulate --policy expert` (one thread) on the same episodes, in the same run:
alternating rounds, the median of each. The command line's rate is the one it prints (its
episode loop alone: no start-up or scenario load).

    PYTHONPATH=build/python /usr/bin/python3 python/benchmarks/bench_env.py \
        --macdec build/experiments/macdec --scenario configs/scenarios/sar.json
"""
import argparse
import re
import statistics
import subprocess
import sys
import time

import macdec


def python_rate(env, seed, episodes):
    t0 = time.perf_counter()
    decisions = 0
    for k in range(episodes):
        obs, infos = env.reset(seed=seed, options={"episode": k})
        while env.agents:
            obs, rewards, terms, truncs, infos = env.step({a: infos[a]["expert_action"] for a in env.agents})
            decisions += 1
    return episodes / (time.perf_counter() - t0), decisions / episodes


def cli_rate(binary, scenario, seed, episodes):
    out = subprocess.run([binary, "simulate", "--scenario", scenario, "--policy", "expert", "-n", str(episodes),
                          "--seed", str(seed), "--threads", "1"], capture_output=True, text=True, check=True).stdout
    return float(re.search(r"([0-9.]+) episodes/s", out).group(1))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--macdec", default="build/experiments/macdec")
    p.add_argument("--scenario", default="configs/scenarios/sar.json")
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    env = macdec.SarEnv(macdec.Scenario.load(args.scenario))
    py, cli = [], []
    for _ in range(args.rounds):
        rate, steps = python_rate(env, args.seed, args.episodes)
        py.append(rate)
        cli.append(cli_rate(args.macdec, args.scenario, args.seed, args.episodes))
    mp, mc = statistics.median(py), statistics.median(cli)
    print(f"scenario {args.scenario}: {args.episodes} episodes x {args.rounds} rounds, {steps:.1f} steps per episode")
    print(f"  python loop (SarEnv, expert_action)  {mp:9.1f} episodes/s  (rounds: {', '.join(f'{x:.0f}' for x in py)})")
    print(f"  macdec simulate --policy expert      {mc:9.1f} episodes/s  (rounds: {', '.join(f'{x:.0f}' for x in cli)})")
    print(f"  ratio {mp / mc:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
