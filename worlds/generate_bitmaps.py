#!/usr/bin/env python3
"""Regenerates the bitmaps of the built-in worlds (arena, rooms).

    python3 worlds/generate_bitmaps.py      # rewrites arena/arena.pgm, rooms/rooms.pgm

The outputs are committed; this script documents how they were made. Pixel
values follow ROS map_server: 0 = occupied, 254 = free, 205 = unknown. Image
row 0 is the top of the map (highest y). Only the standard library is used.
"""

import math
import os

FREE, OCC, UNKNOWN = 254, 0, 205
HERE = os.path.dirname(os.path.abspath(__file__))


class Bitmap:
    def __init__(self, width_m, height_m, res):
        self.res = res
        self.w = int(round(width_m / res))
        self.h = int(round(height_m / res))
        self.px = [[FREE] * self.w for _ in range(self.h)]

    def fill(self, pred, value=OCC):
        """Sets every pixel whose cell centre (x, y) in metres satisfies pred."""
        for row in range(self.h):
            y = (self.h - 1 - row + 0.5) * self.res
            for col in range(self.w):
                x = (col + 0.5) * self.res
                if pred(x, y):
                    self.px[row][col] = value

    def rect(self, x0, y0, x1, y1, value=OCC):
        self.fill(lambda x, y: x0 <= x <= x1 and y0 <= y <= y1, value)

    def disc(self, cx, cy, r, value=OCC):
        self.fill(lambda x, y: (x - cx) ** 2 + (y - cy) ** 2 <= r * r, value)

    def segment(self, ax, ay, bx, by, half_width, value=OCC):
        def near(x, y):
            dx, dy = bx - ax, by - ay
            t = max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)))
            return math.hypot(x - ax - t * dx, y - ay - t * dy) <= half_width
        self.fill(near, value)

    def write(self, path):
        with open(path, "wb") as f:
            f.write(b"P5\n# annloc worlds/generate_bitmaps.py\n%d %d\n255\n" % (self.w, self.h))
            for row in self.px:
                f.write(bytes(row))
        print("wrote", path, self.w, "x", self.h)


def arena():
    # 10 m x 10 m at 5 cm; walls 2 cells (0.1 m) thick on the border.
    b = Bitmap(10.0, 10.0, 0.05)
    t = 0.1
    b.fill(lambda x, y: x < t or y < t or x > 10 - t or y > 10 - t)
    b.write(os.path.join(HERE, "arena", "arena.pgm"))


def rooms():
    # 20 m x 12 m at 5 cm. A corridor (y in [5.1, 6.9]) runs east-west; three
    # rooms lie north of it and three south, each with a 1 m door onto it.
    # Walls are 0.2 m thick, centred on the lines below.
    b = Bitmap(20.0, 12.0, 0.05)
    hw = 0.1
    W, H = 20.0, 12.0
    # Outer walls.
    b.fill(lambda x, y: x < 0.5 + hw or y < 0.5 + hw or x > W - 0.5 - hw or y > H - 0.5 - hw)
    b.fill(lambda x, y: x < 0.4 or y < 0.4 or x > W - 0.4 or y > H - 0.4, UNKNOWN)
    # Corridor walls, with door gaps [x0, x1].
    def wall_h(y, x0, x1, gaps):
        for (a, c) in [(x0, x1)]:
            b.fill(lambda x, yy: a <= x <= c and abs(yy - y) <= hw
                   and not any(g0 <= x <= g1 for g0, g1 in gaps))
    def wall_v(x, y0, y1, gaps=()):
        b.fill(lambda xx, y: y0 <= y <= y1 and abs(xx - x) <= hw
               and not any(g0 <= y <= g1 for g0, g1 in gaps))
    wall_h(5.0, 0.5, 19.5, [(2.5, 3.5), (7.0, 8.0), (13.0, 14.0)])   # south rooms' doors
    wall_h(7.0, 0.5, 19.5, [(3.0, 4.0), (9.5, 10.5), (14.0, 15.0)])  # north rooms' doors
    # North: lab [0.5, 8], office [8, 12], kitchen [12, 19.5] (L-shaped).
    wall_v(8.0, 7.0, 11.5, gaps=[(9.0, 10.0)])  # lab <-> office door
    wall_v(12.0, 7.0, 11.5)
    b.rect(16.5, 7.0, 19.5, 9.0)                # solid block: kitchen is an L
    # South: hall [0.5, 6], storage [6, 9], lounge [9, 19.5] (corner cut).
    wall_v(6.0, 0.5, 5.0)
    wall_v(9.0, 0.5, 5.0)
    b.fill(lambda x, y: (x - 16.0) * 2.5 - (y - 0.5) * 3.5 >= 0  # diagonal cut, lounge
           and x < W - 0.4 and y > 0.4)
    # Furniture that is part of the map: pillars in the hall, a bench in the lab.
    b.disc(2.0, 2.0, 0.25)
    b.disc(4.5, 3.0, 0.25)
    b.rect(1.5, 9.5, 5.5, 10.1)
    b.write(os.path.join(HERE, "rooms", "rooms.pgm"))


if __name__ == "__main__":
    arena()
    rooms()
