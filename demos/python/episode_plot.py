#!/usr/bin/python3
"""Runs one online episode with the posh module and draws it with matplotlib into a PNG:
the obstacles at a few instants (darker = later) with their trails, the robot's executed
trajectory coloured by time (red where it collided), start and goal.

    PYTHONPATH=build/python /usr/bin/python3 demos/python/episode_plot.py \\
        [SCENE.yaml | --family crossing --seed 3] [--planner POSH] [--run 0] [--budget 0.5] \\
        [--output episode.png]
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

import posh  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SCENE = os.path.join(HERE, "..", "..", "scenes", "narrow_passage.yaml")


def outline(obstacle, translation, rotation):
    """The obstacle's 2D outline at a pose, as a patch factory (None for a circle)."""
    kind = obstacle["shape"]
    if kind == "circle":
        return None
    if kind == "box":
        hx, hy = obstacle["size"][0] / 2, obstacle["size"][1] / 2
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    elif kind == "polygon":
        local = np.array(obstacle["vertices"])
    else:
        raise SystemExit("episode_plot.py draws 2D scenes; %s is a 3D shape" % kind)
    return local @ rotation[:2, :2].T + translation[:2]


def draw(scene, episode, run, output):
    fig, ax = plt.subplots(figsize=(7, 7))
    lower, upper = scene.workspace
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    ax.set_aspect("equal")
    t_end = episode.trajectory[-1, 0] if len(episode.trajectory) else scene.horizon
    times = np.linspace(0.0, t_end, 5)
    # Trails of the moving obstacles.
    trail_times = np.linspace(0.0, t_end, 80)
    poses = [scene.obstacle_poses(t, run) for t in trail_times]
    for i, obstacle in enumerate(scene.obstacles):
        if obstacle["moving"]:
            xy = np.array([p[i][0][:2] for p in poses])
            ax.plot(xy[:, 0], xy[:, 1], color="0.6", lw=0.8, ls=":")
    # The obstacles at a few instants, darker later; static ones once.
    for k, t in enumerate(times):
        shade = 0.25 + 0.6 * k / max(1, len(times) - 1)
        for obstacle, (translation, rotation, present) in zip(scene.obstacles,
                                                              scene.obstacle_poses(t, run)):
            if not present or (not obstacle["moving"] and k > 0):
                continue
            alpha = 0.8 if not obstacle["moving"] else shade * 0.6
            corners = outline(obstacle, translation, rotation)
            patch = (Circle(translation[:2], obstacle["radius"]) if corners is None
                     else Polygon(corners, closed=True))
            patch.set_facecolor("0.3" if not obstacle["moving"] else "tab:blue")
            patch.set_alpha(alpha)
            patch.set_edgecolor("none")
            ax.add_patch(patch)
    # The executed trajectory, coloured by time; collided samples in red.
    traj = episode.trajectory
    segments = np.stack([traj[:-1, 1:3], traj[1:, 1:3]], axis=1)
    lines = LineCollection(segments, cmap="viridis", linewidths=2.5)
    lines.set_array(traj[:-1, 0])
    ax.add_collection(lines)
    fig.colorbar(lines, ax=ax, label="time (s)", shrink=0.8)
    hit = traj[traj[:, 4] > 0]
    if len(hit):
        ax.plot(hit[:, 1], hit[:, 2], "o", color="tab:red", ms=3, label="in collision")
    ax.add_patch(Circle(scene.start[:2], scene.robot_radius, fc="none", ec="tab:green", lw=2,
                        label="start (robot size)"))
    ax.plot(*scene.goal[:2], marker="*", color="tab:orange", ms=16, label="goal")
    m = episode.metrics
    ax.set_title("%s, %s run %d: %s\ndistance %.1f m, %d homotopy switches, step %.1f ms median"
                 % (scene.name, m["planner"], m["run"],
                    "success" if episode.success else
                    ("collision (%.1f %%)" % m["collision_intensity"]) if episode.collided
                    else "goal missed", m["distance"], m["homotopy_switches"],
                    m["time_step_ms"]), fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene", nargs="?", default=None, help="scene file (default: "
                        "scenes/narrow_passage.yaml)")
    parser.add_argument("--family", choices=posh.families(), help="a generated scene instead")
    parser.add_argument("--seed", type=int, default=0, help="seed of --family")
    parser.add_argument("--planner", default="POSH")
    parser.add_argument("--run", type=int, default=0, help="Monte-Carlo run (world) index")
    parser.add_argument("--budget", type=float, default=0.5, help="planning time per step [s]")
    parser.add_argument("--output", default="episode.png")
    args = parser.parse_args(argv)
    try:
        scene = (posh.generate(args.family, args.seed) if args.family
                 else posh.load_scene(args.scene or DEFAULT_SCENE))
        if scene.dimension != 2:
            raise SystemExit("episode_plot.py draws 2D scenes")
        episode = posh.run(scene, planner=args.planner, seed=args.run, budget=args.budget)
    except posh.PoshError as e:
        print("episode_plot.py: error %s" % e, file=sys.stderr)
        return 2
    draw(scene, episode, args.run, args.output)
    print("%s: %s" % (args.output, episode))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
