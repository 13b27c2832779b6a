"""demos/python/episode_plot.py runs an episode and writes a PNG."""

import os
import subprocess
import sys

from conftest import SOURCE_DIR, scene_path


def test_episode_plot_writes_a_png(tmp_path):
    out = tmp_path / "episode.png"
    p = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "demos", "python",
                                                     "episode_plot.py"),
                        scene_path("multi_obstacle.yaml"), "--run", "1", "--output", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "multi_obstacle POSH run 1" in p.stdout
    bad = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "demos", "python",
                                                       "episode_plot.py"), "--planner", "Nope",
                          "--output", str(out)], capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown planner 'Nope'" in bad.stderr
