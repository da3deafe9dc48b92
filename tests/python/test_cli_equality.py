"""An episode driven from Python by expert_action equals the command line's run of the same seed
and policy, exactly: `macdec simulate --policy expert` (its trace's summary: return, victims
saved, decisions per robot) and `macdec collect --policy expert` (every decision and reward),
on sar and sar-obstacles; on Dec-Tiger, `macdec collect --problem` (the env's reference policy is
collect's uniform random policy, or a controller mixed with it)."""
import json

import pytest

from conftest import DECTIGER, SAR, SAR_OBSTACLES, read_jsonl, run_cli

SEEDS = range(1, 21)


def drive(env, seed, episode=None):
    """Runs one episode on expert_action; returns the env's summary and its decisions and rewards
    (rewards re-timed by the step times they were discounted to)."""
    options = None if episode is None else {"episode": episode}
    obs, infos = env.reset(seed=seed, options=options)
    decisions, step_rewards = [], []
    while env.agents:
        t = infos[env.agents[0]]["time"]
        actions = {}
        for n, a in enumerate(env.possible_agents):
            if infos[a]["mac_done"]:
                decisions.append((t, n, obs[a], infos[a]["expert_action"]))
            actions[a] = infos[a]["expert_action"]
        obs, rewards, terms, truncs, infos = env.step(actions)
        step_rewards.append((t, rewards[env.possible_agents[0]]))
    return env.summary(), decisions, step_rewards


def discounted(gamma, rewards):
    # The simulator's sum, in its order: sum of gamma^t r (C's pow, as Python's ** calls it).
    total = 0.0
    for t, r in rewards:
        total += gamma ** t * r
    return total


@pytest.mark.parametrize("path", [SAR, SAR_OBSTACLES], ids=["sar", "sar-obstacles"])
def test_sar_expert_episode_equals_simulate(macdec, tmp_path, path):
    scenario = macdec.Scenario.load(str(path))
    env = macdec.SarEnv(scenario)
    for seed in SEEDS:
        trace = tmp_path / f"trace{seed}.json"
        run_cli("simulate", "--scenario", path, "-n", 1, "--seed", seed, "--policy", "expert", "--trace", trace)
        expected = json.loads(trace.read_text())["summary"]
        summary, decisions, step_rewards = drive(env, seed)
        assert summary["discounted_return"] == expected["discounted_return"], seed
        assert summary["saved"] == expected["saved"], seed
        assert summary["lost"] == expected["lost"], seed
        assert summary["decisions"] == expected["decisions"], seed
        assert summary["length"] == expected["length"], seed
        assert sum(summary["decisions"]) == len(decisions)
        # The step rewards, each discounted to its step's time, sum to the return.
        assert sum(env.gamma ** t * r for t, r in step_rewards) == pytest.approx(expected["discounted_return"],
                                                                                 rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("path", [SAR, SAR_OBSTACLES], ids=["sar", "sar-obstacles"])
def test_sar_expert_decisions_equal_collect(macdec, tmp_path, path):
    """Every decision (time, robot, observation, macro-action) and the return of episodes 0..19."""
    out = tmp_path / "expert.jsonl"
    run_cli("collect", "--scenario", path, "--policy", "expert", "-K", 20, "--seed", 7, "--out", out, "--threads", 1)
    lines = read_jsonl(out)
    header, episodes = lines[0], lines[1:]
    env = macdec.SarEnv(macdec.Scenario.load(str(path)))
    for k, record in enumerate(episodes):
        summary, decisions, _ = drive(env, 7, episode=k)
        assert decisions == [(d[0], d[1], d[2], d[3]) for d in record["decisions"]], k
        assert summary["discounted_return"] == discounted(header["gamma"], record["rewards"]), k
        assert summary["saved"] == sum(1 for _, r in record["rewards"] if r > 0), k


def test_dectiger_reference_episode_equals_collect(macdec, tmp_path, dectiger):
    horizon = 6
    env = macdec.DecPomdpEnv(dectiger, horizon, discount=0.9)
    for seed in SEEDS:
        out = tmp_path / f"tiger{seed}.jsonl"
        run_cli("collect", "--problem", DECTIGER, "--horizon", horizon, "--discount", 0.9, "-K", 1, "--seed", seed,
                "--out", out)
        record = read_jsonl(out)[1]
        summary, decisions, step_rewards = drive(env, seed)
        assert decisions == [(d[0], d[1], d[2], d[3]) for d in record["decisions"]], seed
        # The file records step t's reward at time t + 1; the env gives it at step t.
        assert [(t + 1, r) for t, r in step_rewards] == [tuple(r) for r in record["rewards"]], seed
        assert summary["decisions"] == [horizon, horizon]
        weight, expected = 1.0, 0.0
        for _, r in record["rewards"]:  # run_episode's arithmetic
            expected += weight * r
            weight *= 0.9
        assert summary["discounted_return"] == expected, seed


def test_dectiger_controller_reference_equals_collect_mixed(macdec, tmp_path, dectiger):
    """With a controller as reference, expert_action is `collect --policy mixed`'s draw."""
    data = macdec.collect(dectiger, 50, seed=3, horizon=4, discount=0.9, threads=1)
    controller_file = tmp_path / "c.json"
    controller = macdec.Controller.from_arrays(
        [{"mu": [0.5, 0.5], "lambda0": [[0.2, 0.3, 0.5], [0.6, 0.2, 0.2]],
          "delta": [[[0.7, 0.3]] * 3, [[0.1, 0.9]] * 3], "lambda": [[[0.2, 0.4, 0.4]] * 3, [[0.5, 0.25, 0.25]] * 3]}] * 2)
    controller.save(str(controller_file))
    env = macdec.DecPomdpEnv(dectiger, 4, discount=0.9, reference=controller, epsilon=0.25)
    for seed in range(1, 6):
        out = tmp_path / f"mixed{seed}.jsonl"
        run_cli("collect", "--problem", DECTIGER, "--horizon", 4, "--discount", 0.9, "-K", 1, "--seed", seed,
                "--policy", "mixed", "--controller", controller_file, "--mix", 0.75, "--out", out)
        record = read_jsonl(out)[1]
        _, decisions, _ = drive(env, seed)
        assert decisions == [(d[0], d[1], d[2], d[3]) for d in record["decisions"]], seed
    assert len(data) == 50
