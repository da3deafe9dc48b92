#!/usr/bin/env python3
"""scripts/check-include-cycles.py against trees whose answer is known: exit 1 and the closing
include lines on a cycle inside a folder (and on one across folders), 0 on a tree without one,
and 0 on this repository. Usage: test_check_include_cycles.py REPOSITORY_ROOT"""
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "scripts", "check-include-cycles.py")


def run(root):
    p = subprocess.run([sys.executable, SCRIPT, root], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def tree(files):
    d = tempfile.TemporaryDirectory()
    for path, text in files.items():
        full = os.path.join(d.name, path)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w", encoding="utf-8") as f:
            f.write(text)
    return d


class CheckIncludeCycles(unittest.TestCase):
    def test_a_cycle_inside_a_folder_fails(self):
        # a.hpp <- b.cpp, and a.cpp climbs back to b.hpp: the shape of issue 22's models cycle.
        with tree({"models/a.hpp": "#pragma once\n", "models/a.cpp": '#include "models/b.hpp"\n',
                   "models/b.hpp": '#pragma once\n#include "models/a.hpp"\n', "models/b.cpp": ""}) as d:
            rc, out = run(d)
        self.assertEqual(rc, 1, out)
        self.assertIn("include cycle inside models: models/a <-> models/b", out)
        self.assertIn("models/a.cpp:1 includes models/b.hpp", out)
        self.assertIn("models/b.hpp:2 includes models/a.hpp", out)

    def test_a_cycle_across_folders_fails(self):
        with tree({"engine/x.hpp": '#include "models/y.hpp"\n', "models/y.hpp": '#include "engine/x.hpp"\n'}) as d:
            rc, out = run(d)
        self.assertEqual(rc, 1, out)
        self.assertIn("include cycle across engine, models", out)

    def test_a_private_folder_belongs_to_its_unit(self):
        # models/sim.cpp and models/sim/part.cpp are one unit: their includes of each other are
        # no cycle; a chain without a way back is none either.
        with tree({"models/sim.hpp": "#pragma once\n", "models/sim.cpp": '#include "models/sim/part.hpp"\n',
                   "models/sim/part.hpp": '#include "models/sim.hpp"\n#include "models/base.hpp"\n',
                   "models/base.hpp": "#pragma once\n"}) as d:
            rc, out = run(d)
        self.assertEqual(rc, 0, out)
        self.assertIn("no include cycle among 2 units", out)

    def test_this_repository_has_none(self):
        rc, out = run(ROOT)
        self.assertEqual(rc, 0, out)


if __name__ == "__main__":
    unittest.main()
