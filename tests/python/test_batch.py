"""The batch calls against the command line and against the files themselves: collect writes the
file `macdec collect` writes, byte for byte, whatever the thread count; datasets and controllers
round-trip through files and numpy; learn, evaluate and estimate give what `macdec learn` and
`macdec evaluate` give; 1 and 2 threads give identical results; sweep writes the records of
`macdec sweep`."""
import json

import numpy as np
import pytest

from conftest import DECTIGER, SAR, read_jsonl, run_cli


@pytest.fixture(scope="module")
def train_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("data") / "train.jsonl"
    run_cli("collect", "--scenario", SAR, "-K", 40, "--seed", 4, "--rho", 0.85, "--out", out, "--threads", 1)
    return out


def test_collect_equals_cli_for_1_and_2_threads(macdec, sar, train_file, tmp_path):
    for threads in (1, 2):
        data = macdec.collect(sar, 40, seed=4, rho=0.85, threads=threads)
        out = tmp_path / f"py{threads}.jsonl"
        data.save(str(out))
        assert out.read_bytes() == train_file.read_bytes(), threads


def test_collect_policies(macdec, sar, tmp_path):
    for policy, rho in (("expert", 1.0), ("random", 0.0)):
        out = tmp_path / f"{policy}.jsonl"
        run_cli("collect", "--scenario", SAR, "--policy", policy, "-K", 5, "--seed", 2, "--out", out)
        data = macdec.collect(sar, 5, seed=2, policy=policy, threads=1)
        data.save(str(tmp_path / "py.jsonl"))
        assert (tmp_path / "py.jsonl").read_bytes() == out.read_bytes()
        assert data.header["rho"] == rho


def test_collect_problem_equals_cli(macdec, dectiger, tmp_path):
    out = tmp_path / "tiger.jsonl"
    run_cli("collect", "--problem", DECTIGER, "--horizon", 4, "-K", 30, "--seed", 5, "--out", out, "--discount", 0.9)
    for threads in (1, 2):
        macdec.collect(dectiger, 30, seed=5, horizon=4, discount=0.9, threads=threads).save(str(tmp_path / "py.jsonl"))
        assert (tmp_path / "py.jsonl").read_bytes() == out.read_bytes()


def test_dataset_columns_are_the_file(macdec, train_file):
    data = macdec.Dataset.load(str(train_file))
    lines = read_jsonl(train_file)
    header, episodes = lines[0], lines[1:]
    assert len(data) == len(episodes) == 40
    h = data.header
    assert (h["scenario_hash"], h["gamma"], h["seed"], h["rho"]) == (header["scenario"]["hash"], header["gamma"], 4, 0.85)
    assert [a["type"] for a in h["agents"]] == [a["type"] for a in header["agents"]]
    d = data.decisions()
    rows = [(k, *row) for k, e in enumerate(episodes) for row in e["decisions"]]
    assert len(d["episode"]) == len(rows)
    for name, dtype in (("episode", np.int64), ("agent", np.int32), ("observation", np.int32),
                        ("macro_action", np.int32), ("time", np.float64), ("probability", np.float64)):
        assert d[name].dtype == dtype
    assert d["episode"].tolist() == [r[0] for r in rows]
    assert d["time"].tolist() == [r[1] for r in rows]
    assert d["agent"].tolist() == [r[2] for r in rows]
    assert d["observation"].tolist() == [r[3] for r in rows]
    assert d["macro_action"].tolist() == [r[4] for r in rows]
    assert d["probability"].tolist() == [r[5] for r in rows]
    r = data.rewards()
    rewards = [(k, *row) for k, e in enumerate(episodes) for row in e["rewards"]]
    assert list(zip(r["episode"].tolist(), r["time"].tolist(), r["reward"].tolist())) == rewards
    # The initiation sets of the header, as a (observations, actions) mask.
    valid = h["agents"][1]["valid"]
    assert valid.shape == (header["agents"][1]["observations"], header["agents"][1]["actions"])


def test_dataset_round_trips_through_numpy_and_files(macdec, train_file, tmp_path):
    data = macdec.Dataset.load(str(train_file))
    again = macdec.Dataset.from_arrays(data.header, data.decisions(), data.rewards())
    again.save(str(tmp_path / "again.jsonl"))
    assert (tmp_path / "again.jsonl").read_bytes() == train_file.read_bytes()
    # Through pandas-style plain lists too.
    cols = {k: v.tolist() for k, v in data.decisions().items()}
    rcols = {k: v.tolist() for k, v in data.rewards().items()}
    macdec.Dataset.from_arrays(data.header, cols, rcols).save(str(tmp_path / "lists.jsonl"))
    assert (tmp_path / "lists.jsonl").read_bytes() == train_file.read_bytes()
    part = data.slice(5, 9)
    assert len(part) == 4 and part.decisions()["episode"].max() == 3


def test_controller_tables_are_the_file_and_round_trip(macdec, train_file, tmp_path):
    out = tmp_path / "c.json"
    run_cli("learn", "--algo", "poem", "--train", train_file, "--Q", 2, "--seed", 3, "--out", out, "--threads", 1)
    c = macdec.Controller.load(str(out))
    doc = json.loads(out.read_text())
    assert len(c) == len(doc["agents"])
    for n, agent in enumerate(doc["agents"]):
        t = c.agent(n)
        for key in ("mu", "lambda0", "delta", "lambda"):
            assert t[key].tolist() == agent[key], (n, key)  # delta[q][o][q'], lambda[q'][o][m]
    assert c.scenario_hash == doc["scenario_hash"]
    rebuilt = macdec.Controller.from_arrays([c.agent(n) for n in range(len(c))], c.scenario_hash, c.agent_types)
    assert rebuilt == c
    rebuilt.save(str(tmp_path / "again.json"))
    assert macdec.Controller.load(str(tmp_path / "again.json")) == c
    assert (tmp_path / "again.json").read_text() == out.read_text()
    assert c.log is None


def learn_cli(train_file, tmp_path, *args):
    out = tmp_path / "cli.json"
    run_cli("learn", "--train", train_file, "--out", out, *args)
    return macdec_controller(out)


def macdec_controller(path):
    import macdec
    return macdec.Controller.load(str(path))


@pytest.mark.parametrize("algo,args,kwargs", [
    ("poem", ["--Q", 2, "--seed", 3], dict(Q=2, seed=3)),
    ("isem", ["--Q", 1, "--M", 3, "--seed", 5, "--tmax", 2], dict(Q=1, M=3, seed=5, fields={"isem": {"t_max": 2}})),
    ("frequency", [], {}),
])
def test_learn_equals_cli_for_1_and_2_threads(macdec, train_file, tmp_path, algo, args, kwargs):
    expected = learn_cli(train_file, tmp_path, "--algo", algo, "--threads", 1, *args)
    train = macdec.Dataset.load(str(train_file))
    for threads in (1, 2):
        c = macdec.learn(algo, train, threads=threads, **kwargs)
        assert c == expected, (algo, threads)
        assert isinstance(c.log, dict)


def test_learners_are_listed_with_their_fields(macdec):
    names = [l["name"] for l in macdec.learners()]
    assert {"poem", "isem", "frequency"} <= set(names)
    for l in macdec.learners():
        for f in l["fields"]:
            assert f["section"] in l["sections"] and f["key"] == f["section"] + "." + f["name"]


def test_evaluate_equals_cli_for_1_and_2_threads(macdec, sar, train_file, tmp_path):
    c_file = tmp_path / "f.json"
    run_cli("learn", "--algo", "frequency", "--train", train_file, "--out", c_file)
    cli = json.loads(run_cli("evaluate", "--controller", c_file, "--scenario", SAR, "--onpolicy-episodes", 40,
                             "--seed", 2, "--threads", 1, "--data", train_file))
    c = macdec.Controller.load(str(c_file))
    for threads in (1, 2):
        r = macdec.evaluate(c, scenario=sar, episodes=40, seed=2, threads=threads)
        for key in ("discounted_return", "victims_saved", "victims_lost"):
            assert r[key] == cli["on_policy"][key], (key, threads)
    e = macdec.estimate(c, macdec.Dataset.load(str(train_file)))
    off = cli["off_policy"]
    for key in ("value", "ess", "episodes", "contribution_ess", "initiation_sets", "sign"):
        assert e[key] == off[key], key
    assert e["estimators"] == off["estimators"]


def test_estimate_bootstrap_equals_cli(macdec, train_file, tmp_path):
    c_file = tmp_path / "p.json"
    run_cli("learn", "--algo", "poem", "--train", train_file, "--out", c_file, "--seed", 2)
    cli = json.loads(run_cli("evaluate", "--controller", c_file, "--data", train_file, "--estimators", "wis,eq1",
                             "--bootstrap", 20, "--bootstrap-seed", 4, "--raw"))
    e = macdec.estimate(macdec.Controller.load(str(c_file)), macdec.Dataset.load(str(train_file)),
                        estimators=["wis", "eq1"], bootstrap=20, bootstrap_seed=4, raw=True)
    assert e["estimators"] == cli["off_policy"]["estimators"]
    assert e["policy"] == cli["off_policy"]["policy"]


def test_evaluate_problem_equals_cli(macdec, dectiger, tmp_path):
    data = tmp_path / "t.jsonl"
    run_cli("collect", "--problem", DECTIGER, "--horizon", 3, "-K", 60, "--seed", 1, "--out", data, "--discount", 0.9)
    c_file = tmp_path / "c.json"
    run_cli("learn", "--algo", "poem", "--train", data, "--Q", 2, "--out", c_file)
    cli = json.loads(run_cli("evaluate", "--problem", DECTIGER, "--horizon", 3, "--discount", 0.9, "--controller",
                             c_file, "--onpolicy-episodes", 50, "--seed", 3))
    for threads in (1, 2):
        r = macdec.evaluate(macdec.Controller.load(str(c_file)), problem=dectiger, horizon=3, discount=0.9,
                            episodes=50, seed=3, threads=threads)
        assert r["exact"] == cli["exact"]
        for key in ("mean", "se", "sd", "episodes", "horizon", "truncated", "seed"):
            assert r["on_policy"][key] == cli["on_policy"][key], key


def strip_timings(records):
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if not k.endswith("_seconds")}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x
    return sorted((strip(r) for r in records), key=json.dumps)


def test_sweep_writes_the_records_of_the_cli(macdec, tmp_path):
    config = {
        "name": "pytiny", "scenario": str(SAR),
        "grid": {"rho": [0.85], "K": [10], "M": [2], "Q": [1]},
        "algorithms": ["poem", "frequency"], "repetitions": 1, "seed": 11,
        "poem": {"max_iterations": 20},
        "evaluation": {"eval_min": 10, "test_episodes": 20, "onpolicy_episodes": 20, "reference_episodes": 20},
        "figures": [{"name": "k", "x": "K"}],
    }
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(config))
    run_cli("sweep", path, "--output-dir", tmp_path / "cli", "--threads", 1, "--no-figures")
    r = macdec.sweep(str(path), str(tmp_path / "py"), threads=2, figures=False)
    assert r["complete"] and r["run"] == r["total"] == 2
    assert strip_timings(read_jsonl(tmp_path / "py" / "records.jsonl")) == \
        strip_timings(read_jsonl(tmp_path / "cli" / "records.jsonl"))


def test_learn_with_a_problem_equals_cli(macdec, dectiger, tmp_path):
    """A learner that simulates on a .dpomdp problem: the same controller as `macdec learn --problem`."""
    train_file = tmp_path / "tiger.jsonl"
    run_cli("collect", "--problem", DECTIGER, "--horizon", 3, "-K", 200, "--seed", 4, "--out", train_file)
    out = tmp_path / "rows.json"
    run_cli("learn", "--train", train_file, "--algo", "rowsearch", "--problem", DECTIGER, "--horizon", 3,
            "--set", "rowsearch.validation_episodes=300", "--out", out)
    expected = macdec.Controller.load(str(out))
    train = macdec.Dataset.load(str(train_file))
    for threads in (1, 2):
        c = macdec.learn("rowsearch", train, problem=dectiger, horizon=3, threads=threads, validation_episodes=300)
        assert c == expected, threads
    with pytest.raises(ValueError, match="simulates: pass scenario="):
        macdec.learn("rowsearch", train)
    with pytest.raises(ValueError, match="a problem needs horizon="):
        macdec.learn("rowsearch", train, problem=dectiger)
