#!/usr/bin/env python3
"""tools/check_layering.py passes on the tree and fails, naming the line, on a broken one."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
CHECK = os.path.join(SOURCE, "tools", "check_layering.py")


def run(root):
    return subprocess.run([sys.executable, CHECK, root], capture_output=True, text=True)


class CheckLayeringTest(unittest.TestCase):
    def test_the_tree_keeps_its_layering(self):
        r = run(SOURCE)
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_an_algorithm_file_including_the_transport_fails(self):
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copytree(os.path.join(SOURCE, "common"), os.path.join(tmp, "common"))
            path = os.path.join(tmp, "common", "agent", "mne.cc")
            with open(path, "a", encoding="utf-8") as f:
                f.write('#include "common/transport/transport.h"\n')
            r = run(tmp)
            self.assertEqual(r.returncode, 1)
            self.assertIn("common/agent/mne.cc:", r.stderr)
            self.assertIn("includes common/transport/transport.h", r.stderr)

    def test_common_including_the_learner_fails(self):
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copytree(os.path.join(SOURCE, "common"), os.path.join(tmp, "common"))
            path = os.path.join(tmp, "common", "wire", "wire.h")
            with open(path, "a", encoding="utf-8") as f:
                f.write('#include "learner/learner.h"\n')
            self.assertEqual(run(tmp).returncode, 1)

    def test_an_unknown_folder_fails(self):
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copytree(os.path.join(SOURCE, "common"), os.path.join(tmp, "common"))
            os.mkdir(os.path.join(tmp, "common", "misc"))
            r = run(tmp)
            self.assertEqual(r.returncode, 1)
            self.assertIn("common/misc/", r.stderr)


if __name__ == "__main__":
    unittest.main()
