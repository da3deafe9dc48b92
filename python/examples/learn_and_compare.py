#!/usr/bin/env python3
"""Collect behaviour data in the SAR scenario, learn PoEM and the frequency baseline from it,
evaluate both on-policy (and the expert for reference), print a table and, when matplotlib is
installed, save a bar plot.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/learn_and_compare.py \
        --scenario configs/scenarios/sar.json --episodes 200 --onpolicy 500
"""
import argparse
import os
import sys

import macdec


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="configs/scenarios/sar.json")
    p.add_argument("--episodes", type=int, default=200, help="training episodes K")
    p.add_argument("--rho", type=float, default=0.85, help="expert share of the behaviour policy")
    p.add_argument("--Q", type=int, default=2, help="controller nodes per agent for PoEM")
    p.add_argument("--onpolicy", type=int, default=500, help="on-policy episodes per controller")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=0, help="0: every hardware thread")
    p.add_argument("--plot", default="learn_and_compare.png", help="where to save the plot (with matplotlib)")
    args = p.parse_args(argv)

    scenario = macdec.Scenario.load(args.scenario)
    train = macdec.collect(scenario, args.episodes, seed=args.seed, rho=args.rho, threads=args.threads)
    d = train.decisions()
    print(f"collected {len(train)} episodes, {len(d['episode'])} decisions, "
          f"{len(train.rewards()['reward'])} rewards (rho {args.rho}, seed {args.seed})")

    controllers = {
        "poem": macdec.learn("poem", train, Q=args.Q, seed=args.seed, threads=args.threads),
        "frequency": macdec.learn("frequency", train, threads=args.threads),
    }
    rows = []
    for name, c in controllers.items():
        on = macdec.evaluate(c, scenario=scenario, episodes=args.onpolicy, seed=args.seed + 1000, threads=args.threads)
        off = macdec.estimate(c, train, estimators=["eq1", "wis"])
        rows.append((name, on["discounted_return"]["mean"], on["discounted_return"]["se"],
                     on["victims_saved"]["mean"], off["value"], off["ess"]))

    # The expert, on the same episodes, from Python's step loop.
    env = macdec.SarEnv(scenario)
    returns, saved = [], []
    for k in range(args.onpolicy):
        obs, infos = env.reset(seed=args.seed + 1000, options={"episode": k})
        while env.agents:
            obs, rewards, terms, truncs, infos = env.step({a: infos[a]["expert_action"] for a in env.agents})
        returns.append(env.summary()["discounted_return"])
        saved.append(env.summary()["saved"])
    mean = sum(returns) / len(returns)
    se = (sum((x - mean) ** 2 for x in returns) / (len(returns) - 1) / len(returns)) ** 0.5 if len(returns) > 1 else 0.0
    rows.append(("expert (SarEnv loop)", mean, se, sum(saved) / len(saved), float("nan"), float("nan")))

    print(f"\n{'policy':<22}{'on-policy return':>18}{'+- s.e.':>10}{'saved':>8}{'eq1 on train':>16}{'ESS':>8}")
    for name, m, s, v, e, ess in rows:
        print(f"{name:<22}{m:>18.4f}{s:>10.4f}{v:>8.2f}{e:>16.4g}{ess:>8.1f}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("\n(matplotlib is not installed: no plot)")
        return 0
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.bar([r[0] for r in rows], [r[1] for r in rows], yerr=[r[2] for r in rows], capsize=4)
    ax.set_ylabel("on-policy discounted return")
    ax.set_title(f"{scenario.name}: K = {args.episodes}, rho = {args.rho}")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f"\nwrote {os.path.abspath(args.plot)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
