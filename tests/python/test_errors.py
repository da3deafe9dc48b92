"""Every error path: bad input files raise macdec.InputError (a ValueError) with the one-line
message the command line prints; bad actions raise ValueError naming the agent and the action;
bad arguments raise ValueError naming what is wrong."""
import json
import subprocess

import numpy as np
import pytest

from conftest import MACDEC_BIN, SAR, run_cli


def cli_error(*args):
    """The message of a failing command, without its 'macdec CMD: error: ' prefix."""
    r = subprocess.run([MACDEC_BIN, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    line = r.stderr.strip()
    prefix = f"macdec {args[0]}: error: "
    assert line.startswith(prefix), line
    return line[len(prefix):]


def test_input_error_is_a_value_error(macdec):
    assert issubclass(macdec.InputError, ValueError)


def test_scenario_errors_carry_the_cli_message(macdec, tmp_path):
    missing = tmp_path / "missing.json"
    with pytest.raises(macdec.InputError) as e:
        macdec.Scenario.load(str(missing))
    # (The command line first resolves scenario names, so its message for a missing file differs.)
    assert str(e.value).startswith(f"{missing}: cannot open file")
    bad = json.loads(SAR.read_text())
    bad["discount"] = "high"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    with pytest.raises(macdec.InputError) as e:
        macdec.Scenario.load(str(path))
    assert "discount" in str(e.value) and str(path) in str(e.value)
    assert str(e.value) == cli_error("simulate", "--scenario", path, "-n", 1)


def test_dataset_controller_problem_and_config_errors(macdec, sar, tmp_path):
    data = tmp_path / "d.jsonl"
    macdec.collect(sar, 2, seed=1, threads=1).save(str(data))
    lines = data.read_text().splitlines()
    broken = tmp_path / "broken.jsonl"
    broken.write_text(lines[0] + "\n" + lines[1].replace('"decisions"', '"decisionz"') + "\n" + lines[2] + "\n")
    with pytest.raises(macdec.InputError) as e:
        macdec.Dataset.load(str(broken))
    assert str(e.value) == cli_error("learn", "--train", broken, "--out", tmp_path / "x.json")
    with pytest.raises(macdec.InputError):
        macdec.Dataset.load(str(data), hash="0000000000000000")

    c = tmp_path / "c.json"
    c.write_text('{"format": "macdec-controller", "version": 1, "agents": "none"}')
    with pytest.raises(macdec.InputError) as e:
        macdec.Controller.load(str(c))
    assert str(e.value) == cli_error("evaluate", "--controller", c, "--data", data)

    p = tmp_path / "bad.dpomdp"
    p.write_text("agents: 2\ndiscount: 1\nvalues: reward\nstates: a b\nstart: uniform\nactions:\nx y\nz\n")
    with pytest.raises(macdec.InputError) as e:
        macdec.Problem.load(str(p))
    assert str(e.value) == cli_error("collect", "--problem", p, "--horizon", 1, "-K", 1, "--out", tmp_path / "o.jsonl")

    cfg = tmp_path / "cfg.json"
    cfg.write_text('{"name": "x", "scenario": "%s", "grid": {"rho": [2]}}' % SAR)
    with pytest.raises(macdec.InputError) as e:
        macdec.sweep(str(cfg), str(tmp_path / "out"))
    assert str(e.value) == cli_error("sweep", cfg, "--output-dir", tmp_path / "out")


@pytest.fixture
def deciding(macdec, sar):
    env = macdec.SarEnv(sar)
    obs, infos = env.reset(seed=3)
    agent = next(a for a in env.agents if infos[a]["mac_done"])
    return env, agent, infos[agent]["action_mask"]


def test_bad_actions_name_the_agent_and_the_action(macdec, deciding):
    env, agent, mask = deciding
    invalid = int(np.flatnonzero(~mask)[0])
    with pytest.raises(ValueError, match=rf"agent '{agent}': macro-action {invalid} is not in its initiation set"):
        env.step({agent: invalid})
    with pytest.raises(ValueError, match=rf"agent '{agent}': macro-action 99 is not in its initiation set"):
        env.step({agent: 99})
    with pytest.raises(ValueError, match=rf"agent '{agent}': macro-action -1 "):
        env.step({agent: -1})
    for wrong in (1.0, "1", True, None, [1], np.float64(1)):
        with pytest.raises(ValueError, match=rf"agent '{agent}': action .* is not an integer macro-action index"):
            env.step({agent: wrong})
    with pytest.raises(ValueError, match=r"unknown agent 'robot_9'"):
        env.step({agent: int(np.flatnonzero(mask)[0]), "robot_9": 0})
    with pytest.raises(ValueError, match=rf"agent '{agent}' decides now \(mac_done\) but has no action"):
        env.step({})
    with pytest.raises(ValueError, match=r"actions must be a dict keyed by agent, got list"):
        env.step([0])
    # Nothing changed: the same decision is still pending, and a good action goes through.
    others = {a: "ignored" for a in env.possible_agents if a != agent}
    env.step({agent: np.int64(np.flatnonzero(mask)[0]), **others})


def test_env_misuse(macdec, sar, dectiger):
    env = macdec.SarEnv(sar)
    with pytest.raises(ValueError, match="call reset"):
        env.step({})
    with pytest.raises(ValueError, match="call reset"):
        env.render()
    with pytest.raises(ValueError, match="unknown option 'options'"):
        env.reset(seed=1, options={"options": 1})
    with pytest.raises(ValueError, match=r"options\['episode'\] must be an integer >= 0"):
        env.reset(seed=1, options={"episode": -1})
    with pytest.raises(ValueError, match="unknown agent 'nobody'"):
        env.observation_space("nobody")
    with pytest.raises(ValueError, match="horizon must be at least 1"):
        macdec.DecPomdpEnv(dectiger, 0)
    with pytest.raises(ValueError, match=r"discount must be in \(0, 1\]"):
        macdec.DecPomdpEnv(dectiger, 3, discount=1.5)
    tiger = macdec.DecPomdpEnv(dectiger, 2)
    tiger.reset(seed=1)
    a0, a1 = tiger.possible_agents
    with pytest.raises(ValueError, match=rf"agent '{a1}': action 3 is outside \[0, 3\)"):
        tiger.step({a0: 0, a1: 3})
    with pytest.raises(ValueError, match=rf"agent '{a1}' decides now"):
        tiger.step({a0: 0})
    with pytest.raises(ValueError, match=rf"agent '{a0}': action 'x' is not an integer"):
        tiger.step({a0: "x", a1: 0})
    tiger.step({a0: 0, a1: 0})
    tiger.step({a0: 0, a1: 0})
    with pytest.raises(ValueError, match="episode is over"):
        tiger.step({a0: 0, a1: 0})


def test_batch_argument_errors(macdec, sar, dectiger, tmp_path):
    with pytest.raises(ValueError, match=r"rho must be in \[0, 1\]"):
        macdec.collect(sar, 2, rho=1.5)
    with pytest.raises(ValueError, match="policy must be behaviour, expert, random or controller"):
        macdec.collect(sar, 2, policy="greedy")
    with pytest.raises(ValueError, match="epsilon goes with a controller"):
        macdec.collect(sar, 2, epsilon=0.1)
    with pytest.raises(ValueError, match="needs controller="):
        macdec.collect(sar, 2, policy="controller")
    with pytest.raises(ValueError, match="episodes must be at least 1"):
        macdec.collect(sar, 0)
    with pytest.raises(ValueError, match="a problem needs horizon="):
        macdec.collect(dectiger, 2)
    with pytest.raises(ValueError, match="must be a macdec.Scenario or a macdec.Problem"):
        macdec.collect("sar", 2)
    uniform = {"mu": [1.0], "lambda0": [[1 / 3] * 3], "delta": [[[1.0]]] * 1, "lambda": [[[1 / 3] * 3] * 3]}
    uniform["delta"] = [[[1.0]] * 3]
    tiger_controller = macdec.Controller.from_arrays([uniform, uniform], dectiger.hash)
    with pytest.raises(ValueError, match="the controller has 2 agents, scenario sar has"):
        macdec.collect(sar, 2, policy="controller", controller=tiger_controller)
    with pytest.raises(ValueError, match="the controller has 2 agents"):
        macdec.evaluate(tiger_controller, scenario=sar)
    with pytest.raises(ValueError, match="exactly one of scenario= and problem="):
        macdec.evaluate(tiger_controller)
    with pytest.raises(ValueError, match="a problem needs horizon="):
        macdec.evaluate(tiger_controller, problem=dectiger)
    data = macdec.collect(sar, 3, seed=1, threads=1)
    with pytest.raises(ValueError, match="unknown estimator|valid names|known"):
        macdec.estimate(tiger_controller, data, estimators=["best"])
    with pytest.raises(ValueError, match="learned on scenario"):
        macdec.estimate(tiger_controller, data)



def test_learn_errors(macdec, sar):
    data = macdec.collect(sar, 3, seed=1, threads=1)
    with pytest.raises(ValueError, match="unknown learner 'sgd'"):
        macdec.learn("sgd", data)
    with pytest.raises(macdec.InputError, match="poem"):
        macdec.learn("poem", data, fields={"poem": {"no_such_field": 1}})
    with pytest.raises(macdec.InputError, match="no_such_field"):
        macdec.learn("poem", data, no_such_field=1)
    with pytest.raises(ValueError, match="Q must be in"):
        macdec.learn("poem", data, Q=0)


def test_from_arrays_errors(macdec, sar):
    data = macdec.collect(sar, 2, seed=1, threads=1)
    h, d, r = data.header, data.decisions(), data.rewards()
    with pytest.raises(ValueError, match="decisions: missing column 'probability'"):
        macdec.Dataset.from_arrays(h, {k: v for k, v in d.items() if k != "probability"}, r)
    short = dict(d, agent=d["agent"][:-1])
    with pytest.raises(ValueError, match=r"decisions\['agent'\]: .* rows"):
        macdec.Dataset.from_arrays(h, short, r)
    far = dict(d, episode=d["episode"] + 5)
    with pytest.raises(ValueError, match=r"decisions\['episode'\]\[0\]: 5 is outside \[0, 2\)"):
        macdec.Dataset.from_arrays(h, far, r)
    bad = dict(d, probability=d["probability"] * 0 + 2.0)
    with pytest.raises(ValueError, match="episode 0: .*probabilit"):
        macdec.Dataset.from_arrays(h, bad, r)
    with pytest.raises(ValueError, match="header: unknown key 'colour'"):
        macdec.Dataset.from_arrays(dict(h, colour=1), d, r)
    with pytest.raises(ValueError, match="gamma"):
        macdec.Dataset.from_arrays(dict(h, gamma=2.0), d, r)
    with pytest.raises(ValueError, match=r"shapes must be mu \(Q,\)"):
        macdec.Controller.from_arrays([{"mu": [1.0], "lambda0": [[1.0]], "delta": [[[1.0]]], "lambda": [[[0.5, 0.5]]]}])
    with pytest.raises(ValueError, match="sum|row"):
        macdec.Controller.from_arrays([{"mu": [0.5], "lambda0": [[1.0]], "delta": [[[1.0]]], "lambda": [[[1.0]]]}])
