"""`cmake --install` puts the package under the prefix's site-packages, and it imports and runs
from there alone (its extension finds the installed libraries)."""
import os
import subprocess
import sys

import pytest


def test_installed_package_imports_and_runs(tmp_path):
    build, cmake = os.environ.get("MACDEC_BUILD_DIR"), os.environ.get("MACDEC_CMAKE", "cmake")
    if not build:
        pytest.skip("MACDEC_BUILD_DIR is set by CTest")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages"
    assert (site / "macdec" / "__init__.py").exists()
    code = ("import macdec, pathlib, sys\n"
            "env = macdec.SarEnv(macdec.Scenario.load(sys.argv[1]))\n"
            "obs, infos = env.reset(seed=3)\n"
            "while env.agents:\n"
            "    obs, r, te, tr, infos = env.step({a: infos[a]['expert_action'] for a in env.agents})\n"
            "print(pathlib.Path(macdec.__file__).resolve(), env.summary()['saved'])\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    out = subprocess.run([sys.executable, "-c", code, str(prefix / "share" / "macdec" / "scenarios" / "sar.json")],
                         capture_output=True, text=True, env=env, cwd=tmp_path, check=True).stdout.split()
    assert out[0].startswith(str(site.resolve()))
    assert int(out[1]) >= 0
