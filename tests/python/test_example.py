"""The README's example runs and prints its table (small sizes)."""
import os
import subprocess
import sys

from conftest import SAR, SOURCE_DIR


def test_example_prints_its_table(tmp_path):
    script = SOURCE_DIR / "python" / "examples" / "learn_and_compare.py"
    r = subprocess.run([sys.executable, str(script), "--scenario", str(SAR), "--episodes", "30", "--onpolicy", "20",
                        "--threads", "2", "--plot", str(tmp_path / "plot.png")],
                       capture_output=True, text=True, env=dict(os.environ), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("collected 30 episodes")
    header = next(i for i, l in enumerate(lines) if l.startswith("policy"))
    names = [l.split("  ")[0].strip() for l in lines[header + 1:header + 4]]
    assert names == ["poem", "frequency", "expert (SarEnv loop)"]
    try:
        import matplotlib  # noqa: F401
        assert (tmp_path / "plot.png").exists()
    except ImportError:
        assert "no plot" in r.stdout
