#!/usr/bin/env python3
"""Generates the building world of scenes/building.yaml: a floor plan (map_server PGM + YAML,
300 x 200 cells of 0.1 m: a corridor between two rows of three rooms, doors, furniture and an
unexplored corner) and a recording of people walking in it (frame id x y, 25 frames per second,
one sample every 10 frames), in the format crowd-navigation datasets share.

  scripts/make_building.py [OUT_DIR]   (default: scenes)

Deterministic (fixed seed). People walk the corridor both ways at 1-1.5 m/s, passing each other
in two lanes, and cross it between the rooms' doors.
"""
import math
import os
import random
import sys

W, H, RES = 300, 200, 0.1  # cells, cells, m per cell
FREE, WALL, UNKNOWN = 254, 0, 205


def make_map():
    img = [[FREE] * W for _ in range(H)]  # img[row][col], row 0 = top (y = 20 m)

    def block(x0, y0, x1, y1, value=WALL):  # world metres, [x0, x1) x [y0, y1)
        for j in range(int(round(y0 / RES)), int(round(y1 / RES))):
            for i in range(int(round(x0 / RES)), int(round(x1 / RES))):
                if 0 <= i < W and 0 <= j < H:
                    img[H - 1 - j][i] = value

    t = 0.3  # wall thickness [m]
    block(0, 0, 30, t)
    block(0, 20 - t, 30, 20)
    block(0, 0, t, 20)
    block(30 - t, 0, 30, 20)
    # Corridor y in [8, 12] between two walls with a 2.4 m door per room.
    for y0 in (7.7, 12.0):
        x = 0.0
        for door in (5.0, 15.0, 25.0):
            block(x, y0, door - 1.2, y0 + t)
            x = door + 1.2
        block(x, y0, 30, y0 + t)
    # Room separators.
    for x0 in (10.0, 20.0):
        block(x0 - t / 2, 0, x0 + t / 2, 7.7)
        block(x0 - t / 2, 12.3, x0 + t / 2, 20)
    # Furniture: tables and shelves.
    block(3.0, 3.0, 6.0, 4.2)
    block(23.0, 1.5, 24.2, 5.5)
    block(11.5, 14.5, 12.7, 16.5)
    block(17.5, 13.5, 19.0, 14.7)
    block(4.0, 15.0, 7.0, 16.0)
    block(26.0, 14.0, 27.0, 18.0)
    # An unexplored corner of the top-right room.
    block(27.5, 18.0, 29.7, 19.7, UNKNOWN)
    return img


def write_map(out_dir):
    img = make_map()
    with open(os.path.join(out_dir, "maps", "building.pgm"), "wb") as f:
        f.write(b"P5\n# building floor plan, scripts/make_building.py\n%d %d\n255\n" % (W, H))
        f.write(bytes(v for row in img for v in row))
    with open(os.path.join(out_dir, "maps", "building.yaml"), "w") as f:
        f.write("# map_server map of the building world (scripts/make_building.py)\n"
                "image: building.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")


def write_tracks(out_dir, duration=180.0, seed=16):
    rng = random.Random(seed)
    fps, step = 25, 10  # frames per second, frames per sample
    walkers = []  # (start time, list of waypoints, speed)
    # Corridor walkers both ways, two lanes each way.
    for direction in (1, -1):
        t = rng.uniform(-20.0, 0.0)
        while t < duration:
            lane = 10.0 + (-0.9 if direction > 0 else 0.9) + rng.uniform(-0.3, 0.3)
            x0, x1 = (0.8, 29.2) if direction > 0 else (29.2, 0.8)
            walkers.append((t, [(x0, lane), (x1, lane + rng.uniform(-0.3, 0.3))],
                            rng.uniform(1.0, 1.5)))
            t += rng.uniform(6.0, 11.0)
    # Crossers: from a door of one row to the door across, through the corridor.
    t = rng.uniform(0.0, 6.0)
    while t < duration:
        door = rng.choice((5.0, 15.0, 25.0))
        up = rng.random() < 0.5
        ya, yb = (6.0, 14.0) if up else (14.0, 6.0)
        side = rng.uniform(-0.3, 0.3)
        walkers.append((t, [(door + side, ya), (door + side, 10.0 + rng.uniform(-0.8, 0.8)),
                            (door - side, yb)], rng.uniform(1.0, 1.4)))
        t += rng.uniform(8.0, 14.0)
    walkers.sort()
    rows = []
    for pid, (t0, pts, speed) in enumerate(walkers, start=1):
        legs = [math.dist(a, b) for a, b in zip(pts, pts[1:])]
        total = sum(legs)
        frame = int(math.ceil(max(t0, 0.0) * fps / step)) * step
        while True:
            s = (frame / fps - t0) * speed
            if s > total:
                break
            if s >= 0.0 and frame / fps <= duration:
                k, rest = 0, s
                while k < len(legs) - 1 and rest > legs[k]:
                    rest -= legs[k]
                    k += 1
                a, b = pts[k], pts[k + 1]
                u = min(1.0, rest / legs[k])
                rows.append((frame, pid, a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])))
            frame += step
    rows.sort()
    with open(os.path.join(out_dir, "tracks", "building_people.txt"), "w") as f:
        f.write("# frame id x y  (25 fps, a sample every 10 frames; scripts/make_building.py)\n")
        for frame, pid, x, y in rows:
            f.write("%d\t%d\t%.2f\t%.2f\n" % (frame, pid, x, y))
    return len(walkers), len(rows)


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes"
    os.makedirs(os.path.join(out, "maps"), exist_ok=True)
    os.makedirs(os.path.join(out, "tracks"), exist_ok=True)
    write_map(out)
    people, rows = write_tracks(out)
    print("wrote %s/maps/building.{pgm,yaml} and %s/tracks/building_people.txt "
          "(%d people, %d observations)" % (out, out, people, rows))
