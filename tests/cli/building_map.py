#!/usr/bin/env python3
"""Writes a map_server map (OUT.pgm + OUT.yaml, 0.05 m cells) of a generated
building none of annloc's worlds resembles, for checks on buildings it was
not tuned on:
  office: 32 m x 17 m, a corridor with rooms of random widths, doors and
          furniture on both sides;
  hall:   26 m x 20 m, an open hall with pillars, partitions and an office;
  lab:    20 m x 14 m, rooms around an L of walls with a few benches;
  ring:   24 m x 18 m, a 2 m corridor looping around a central block of
          rooms, with rooms of random depths off its outer side;
  lshape: 22 m x 22 m (about 400 m^2 of floor), a wide L-shaped corridor with
          rooms of different sizes along both legs.
RES is the cell size in metres (0.05 or 0.1; default 0.05).
Usage: building_map.py office|hall|lab|ring|lshape OUT [SEED] [RES]"""
import random, sys
kind, out, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 1
res = float(sys.argv[4]) if len(sys.argv) > 4 else 0.05
if kind not in ('office', 'hall', 'lab', 'ring', 'lshape') or not 0.01 <= res <= 0.2:
    sys.exit(__doc__)
rng = random.Random(seed)
W, H = {'office': (32.0, 17.0), 'hall': (26.0, 20.0), 'lab': (20.0, 14.0),
        'ring': (24.0, 18.0), 'lshape': (22.0, 22.0)}[kind]
w, h = int(W / res) + 1, int(H / res) + 1
FREE, OCC = 254, 0
g = [[OCC] * w for _ in range(h)]
def rect(x0, y0, x1, y1, v):
    for y in range(max(0, int(y0 / res)), min(h, int(y1 / res))):
        row = g[y]
        for x in range(max(0, int(x0 / res)), min(w, int(x1 / res))):
            row[x] = v
t = 0.15  # wall thickness (m)
rect(t, t, W - t, H - t, FREE)
if kind == 'office':
    cy0, cy1 = 7.5, 9.5  # corridor
    rect(t, cy0 - t, W - t, cy0, OCC)
    rect(t, cy1, W - t, cy1 + t, OCC)
    for (ya, yb, door_y) in ((t, cy0 - t, cy0 - t), (cy1 + t, H - t, cy1)):
        x = t
        while x < W - 3:
            rw = rng.uniform(3.0, 6.5)
            xe = min(W - t, x + rw)
            if W - t - xe < 2.5: xe = W - t
            if xe < W - t: rect(xe, ya, xe + t, yb, OCC)
            d = rng.uniform(x + 0.4, max(x + 0.5, xe - 1.4))
            rect(d, door_y - t - 0.01, d + 1.0, door_y + t + 0.01, FREE)
            for _ in range(rng.randint(0, 3)):  # furniture
                fw, fh = rng.uniform(0.4, 1.6), rng.uniform(0.4, 1.2)
                fx = rng.uniform(x + 0.5, max(x + 0.6, xe - fw - 0.5))
                fy = rng.uniform(ya + 0.3, max(ya + 0.4, yb - fh - 0.3))
                if abs(fx - d) > 1.5: rect(fx, fy, fx + fw, fy + fh, OCC)
            x = xe + t
    rect(W * 0.62, cy0 + 0.4, W * 0.62 + 0.5, cy0 + 0.9, OCC)  # a cabinet in the corridor
elif kind == 'hall':
    for _ in range(14):
        px, py = rng.uniform(2, W - 2), rng.uniform(2, H - 2)
        s = rng.uniform(0.3, 0.7)
        rect(px, py, px + s, py + s, OCC)
    for _ in range(5):
        px, py = rng.uniform(2, W - 6), rng.uniform(2, H - 6)
        if rng.random() < 0.5: rect(px, py, px + rng.uniform(2, 5), py + 0.12, OCC)
        else: rect(px, py, px + 0.12, py + rng.uniform(2, 5), OCC)
    rect(W - 6, H - 5, W - t, H - 5 + t, OCC)  # an office in a corner
    rect(W - 6, H - 5, W - 6 + t, H - 1.5, OCC)
elif kind == 'ring':
    # Central block [6, W-6] x [6, H-6] split into rooms; corridor 2 m wide
    # around it; outer rooms between the corridor's outer wall and the shell.
    ox0, oy0, ox1, oy1 = 4.0, 4.0, W - 4.0, H - 4.0  # corridor outer wall
    ix0, iy0, ix1, iy1 = 6.0, 6.0, W - 6.0, H - 6.0  # central block
    rect(ix0, iy0, ix1, iy1, OCC)
    rect(ix0 + t, iy0 + t, ix1 - t, iy1 - t, FREE)
    x = ix0 + t
    while x < ix1 - 2.5:  # central rooms with doors onto the south corridor
        xe = min(ix1 - t, x + rng.uniform(2.5, 4.5))
        if ix1 - t - xe < 2.0: xe = ix1 - t
        if xe < ix1 - t: rect(xe, iy0, xe + t, iy1, OCC)
        d = rng.uniform(x + 0.3, max(x + 0.4, xe - 1.2))
        rect(d, iy0 - 0.01, d + 0.9, iy0 + t + 0.01, FREE)
        x = xe + t
    for (a0, a1, b0, b1) in ((t, W - t, oy0 - t, oy0), (t, W - t, oy1, oy1 + t)):
        rect(a0, b0, a1, b1, OCC)  # outer corridor walls, south and north
    rect(ox0 - t, oy0, ox0, oy1, OCC); rect(ox1, oy0, ox1 + t, oy1, OCC)
    for side in range(4):  # outer rooms: doors through the corridor's outer wall
        for _ in range(rng.randint(1, 3)):
            if side < 2:
                d = rng.uniform(ox0 + 1, ox1 - 2)
                wy = oy0 - t if side == 0 else oy1
                rect(d, wy - 0.01, d + 0.9, wy + t + 0.01, FREE)
                rect(d + rng.uniform(1.5, 4), t if side == 0 else oy1, d + rng.uniform(1.5, 4) + t,
                     oy0 - t if side == 0 else H - t, OCC)
            else:
                d = rng.uniform(oy0 + 1, oy1 - 2)
                wx = ox0 - t if side == 2 else ox1
                rect(wx - 0.01, d, wx + t + 0.01, d + 0.9, FREE)
    for _ in range(4):  # furniture in the outer rooms
        fx, fy = rng.choice(((rng.uniform(1, W - 2), rng.uniform(1, 2.5)),
                             (rng.uniform(1, W - 2), rng.uniform(H - 3.2, H - 1.8))))
        rect(fx, fy, fx + rng.uniform(0.4, 1.2), fy + rng.uniform(0.4, 0.8), OCC)
elif kind == 'lshape':
    # An L of wide corridor: a leg y < 5 m across the width, a leg x < 5 m
    # up the height; rooms off both legs; the square's top right corner
    # beyond the rooms stays solid (outside the building).
    rect(12.0, 12.0, W - t, H - t, OCC)
    rect(t, 5.0, W - t, 5.0 + t, OCC)  # north wall of the horizontal leg
    rect(5.0, 5.0, 5.0 + t, H - t, OCC)  # east wall of the vertical leg
    x = 5.0 + t  # rooms north of the horizontal leg, x in [5, 12] up to y 12
    while x < W - 2:
        top = 12.0 if x < 12.0 else H - t
        xe = min(W - t, x + rng.uniform(2.0, 5.5))
        if W - t - xe < 2.0: xe = W - t
        if x < 12.0 < xe: xe = 12.0
        if xe < W - t: rect(xe, 5.0, xe + t, top if xe <= 12.0 else 12.0, OCC)
        d = rng.uniform(x + 0.3, max(x + 0.4, xe - 1.2))
        rect(d, 5.0 - 0.01, d + 0.9, 5.0 + t + 0.01, FREE)
        for _ in range(rng.randint(0, 2)):
            fx, fy = rng.uniform(x + 0.4, max(x + 0.5, xe - 1.0)), rng.uniform(6.0, 9.0)
            rect(fx, fy, fx + rng.uniform(0.4, 0.9), fy + rng.uniform(0.4, 0.9), OCC)
        x = xe + t
    rect(12.0, 5.0, W - t, 12.0, FREE)  # east rooms may reach the solid block
    x = 12.0
    while x < W - 2:
        xe = min(W - t, x + rng.uniform(2.5, 5.0))
        if W - t - xe < 2.0: xe = W - t
        if xe < W - t: rect(xe, 5.0, xe + t, 12.0, OCC)
        d = rng.uniform(x + 0.3, max(x + 0.4, xe - 1.2))
        rect(d, 5.0 - 0.01, d + 0.9, 5.0 + t + 0.01, FREE)
        x = xe + t
    rect(12.0 - t, 5.0, 12.0, 12.0, OCC)
    rect(5.0, 12.0, W - t, 12.0 + t, OCC)
    y = 12.0 + t  # rooms east of the vertical leg, y in [12, H]
    while y < H - 2:
        ye = min(H - t, y + rng.uniform(2.0, 4.5))
        if H - t - ye < 2.0: ye = H - t
        if ye < H - t: rect(5.0, ye, 12.0, ye + t, OCC)
        d = rng.uniform(y + 0.3, max(y + 0.4, ye - 1.2))
        rect(5.0 - 0.01, d, 5.0 + t + 0.01, d + 0.9, FREE)
        y = ye + t
    rect(t, 3.0 - t, 3.0 - t, 3.0, OCC)  # a short stub wall at the corner
else:  # 'lab': L-shaped rooms
    rect(8, t, 8 + t, 9, OCC); rect(8, 10, 8 + t, H - t, OCC)
    rect(8, 6, 14, 6 + t, OCC); rect(15, 6, W - t, 6 + t, OCC)
    rect(3, 9, 5, 10.5, OCC); rect(11, 9.5, 12.5, 12.5, OCC); rect(16, 2, 17.2, 3.5, OCC)
with open(out + '.pgm', 'wb') as f:
    f.write(b'P5\n%d %d\n255\n' % (w, h))
    for y in range(h - 1, -1, -1):
        f.write(bytes(g[y]))
name = out.split('/')[-1]
open(out + '.yaml', 'w').write(
    'image: %s.pgm\nresolution: %g\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n'
    'occupied_thresh: 0.65\nfree_thresh: 0.196\n' % (name, res))
