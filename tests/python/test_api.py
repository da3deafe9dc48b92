"""The environments' contract, modelled on what PettingZoo's parallel API test checks (without
depending on PettingZoo): agents and possible agents, stable spaces, observations inside their
spaces, masks that contain the expert's action, termination or truncation ending the episode for
every agent at once, reset with a seed reproducing the episode; plus the macro-action infos,
state() and render()."""
import random
import xml.etree.ElementTree as ET

import numpy as np
import pytest


def run_episode(env, seed, choose, check=None):
    """One episode; `choose(agent, obs, info, rng)` gives a deciding agent's action. Returns the
    trajectory of (time, deciding agents, observations, rewards) for comparisons."""
    rng = random.Random(seed)
    obs, infos = env.reset(seed=seed)
    trajectory = []
    live = set(env.agents)
    assert live == set(env.possible_agents)
    while env.agents:
        deciding = [a for a in env.agents if infos[a]["mac_done"]]
        assert deciding, "step returned with nobody deciding"
        actions = {a: choose(a, obs[a], infos[a], rng) for a in deciding}
        obs, rewards, terms, truncs, infos = env.step(actions)
        for d in (obs, rewards, terms, truncs, infos):
            assert isinstance(d, dict) and set(d) == live
        done = {a for a in live if terms[a] or truncs[a]}
        assert done in (set(), live), "agents of one team end together"
        live -= done
        assert set(env.agents) == live
        if check:
            check(obs, infos)
        trajectory.append((infos[env.possible_agents[0]]["time"], tuple(deciding), dict(obs), dict(rewards)))
    return trajectory


def check_infos(env, obs, infos):
    for a in env.possible_agents:
        info = infos[a]
        assert set(info) == {"mac_done", "action_mask", "expert_action", "time"}
        assert env.observation_space(a).contains(obs[a])
        mask = info["action_mask"]
        assert isinstance(mask, np.ndarray) and mask.dtype == np.bool_
        assert mask.shape == (env.action_space(a).n,)
        if info["mac_done"]:
            assert mask.any()
            assert mask[info["expert_action"]], "the expert's action is in the initiation set"


def random_valid(agent, obs, info, rng):
    return rng.choice(np.flatnonzero(info["action_mask"]).tolist())


def test_sar_agents_and_spaces(macdec, sar):
    env = macdec.SarEnv(sar)
    assert env.possible_agents == sar.agents
    assert env.agents == []  # before reset
    for a in env.possible_agents:
        assert env.observation_space(a) is env.observation_space(a)
        assert env.action_space(a) is env.action_space(a)
        assert env.observation_space(a).n == sar.observation_count(a) + 1  # + "start"
        assert env.action_space(a).n == sar.macro_action_count(a) == len(sar.macro_action_names(a))
    assert env.start_observation == sar.observation_count(0)
    assert env.gamma == sar.discount


@pytest.mark.parametrize("which", ["sar", "sar_obstacles"])
def test_sar_episode_contract(macdec, which, request):
    scenario = request.getfixturevalue(which)
    env = macdec.SarEnv(scenario)
    obs, infos = env.reset(seed=5)
    check_infos(env, obs, infos)
    # At t = 0 the robots decide one after another; the others still observe "start".
    assert sum(infos[a]["mac_done"] for a in env.agents) == 1
    assert [obs[a] for a in env.agents].count(env.start_observation) == len(env.agents) - 1
    first = run_episode(env, 5, random_valid, check=lambda o, i: check_infos(env, o, i))
    again = run_episode(env, 5, random_valid)
    assert first == again, "reset(seed) reproduces the episode"
    assert first != run_episode(env, 6, random_valid)
    with pytest.raises(ValueError, match="episode is over"):
        env.step({})
    times = [t for t, *_ in first]
    assert times == sorted(times) and times[-1] <= scenario.horizon


def test_sar_reset_without_seed_takes_the_next_episode(macdec, sar):
    env = macdec.SarEnv(sar)
    env.reset(seed=9)
    a = env.summary()
    env.reset()
    b = env.summary()
    env.reset(seed=9, options={"episode": 1})
    c = env.summary()
    assert (a["seed"], a["episode"]) == (9, 0)
    assert (b["seed"], b["episode"]) == (c["seed"], c["episode"]) == (9, 1)


def test_sar_rewards_discounted_to_the_previous_step(macdec, sar):
    env = macdec.SarEnv(sar)
    for seed in range(1, 6):
        obs, infos = env.reset(seed=seed)
        t_prev, total = 0.0, 0.0
        while env.agents:
            actions = {a: infos[a]["expert_action"] for a in env.agents}
            obs, rewards, _, _, infos = env.step(actions)
            values = set(rewards.values())
            assert len(values) == 1, "a team reward"
            total += env.gamma ** t_prev * values.pop()
            t_prev = env.time
        s = env.summary()
        assert s["over"]
        assert total == pytest.approx(s["discounted_return"], rel=1e-12, abs=1e-12)


def test_sar_state_and_render(macdec, sar):
    env = macdec.SarEnv(sar)
    obs, infos = env.reset(seed=2)
    for _ in range(12):
        obs, _, _, _, infos = env.step({a: infos[a]["expert_action"] for a in env.agents})
    state = env.state()
    n = len(env.possible_agents)
    assert state["time"] == env.time
    assert state["robot_pose"].shape == (n, 3)
    assert state["robot_carrying"].shape == (n,) and state["robot_macro_action"].shape == (n,)
    victims = state["victim_status"].shape[0]
    assert victims > 0 and state["victim_position"].shape == (victims, 2)
    assert set(state["victim_status"].tolist()) <= {0, 1, 2, 3}
    assert np.all((state["victim_health"] >= 0) & (state["victim_health"] <= 1))
    # Every robot runs a macro-action after it decided once.
    assert np.all(state["robot_macro_action"] >= 0)
    svg = env.render()
    root = ET.fromstring(svg.split("?>", 1)[1])
    assert root.tag.endswith("svg")
    assert float(root.get("data-time")) == pytest.approx(env.time, abs=5e-5)
    robots = [g for g in root.iter() if g.get("class") == "robot"]
    assert len(robots) == n
    circles = [c for c in root.iter() if c.get("class") == "victim"]
    assert len(circles) == victims


def test_scenario_descriptions(macdec, sar):
    assert sar.observation_count("ugv_1") == 18 * len(sar.sites) ** 2
    text = sar.describe_observation(0, 0)
    assert "not holding" in text and sar.sites[0] in text
    names = sar.macro_action_names("uav_3")
    mask = sar.valid_macro_actions("uav_3", 0)
    assert mask.dtype == np.bool_ and mask.shape == (len(names),) and mask.any()


def test_dpomdp_contract(macdec, dectiger):
    env = macdec.DecPomdpEnv(dectiger, 5, discount=0.95)
    assert env.possible_agents == dectiger.agents and len(env.possible_agents) == 2
    for a in env.possible_agents:
        assert env.observation_space(a) is env.observation_space(a)
        assert env.observation_space(a).n == dectiger.observation_count(a) == 3  # hear left, right, start
        assert env.action_space(a).n == dectiger.action_count(a) == 3
    obs, infos = env.reset(seed=1)
    assert all(obs[a] == 2 for a in env.agents) and dectiger.describe_observation(0, 2) == "start"
    traj = run_episode(env, 4, random_valid, check=lambda o, i: check_infos(env, o, i))
    assert len(traj) == 5 and [t for t, *_ in traj] == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert all(len(d) == 2 for _, d, _, _ in traj), "every agent decides at every step"
    assert traj == run_episode(env, 4, random_valid)
    assert env.state()["time"] == 5
    assert env.summary()["over"]


def test_discrete(macdec):
    d = macdec.Discrete(3)
    assert d.n == 3 and d.contains(0) and d.contains(np.int64(2)) and not d.contains(3) and not d.contains(-1)
    assert not d.contains(1.0) and not d.contains(True)
    assert d == macdec.Discrete(3) and repr(d) == "Discrete(3)"
