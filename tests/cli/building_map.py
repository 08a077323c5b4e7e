#!/usr/bin/env python3
"""Writes a map_server map (OUT.pgm + OUT.yaml, 0.05 m cells) of a generated
building none of annloc's worlds resembles, for checks on buildings it was
not tuned on:
  office: 32 m x 17 m, a corridor with rooms of random widths, doors and
          furniture on both sides;
  hall:   26 m x 20 m, an open hall with pillars, partitions and an office;
  lab:    20 m x 14 m, rooms around an L of walls with a few benches.
Usage: building_map.py office|hall|lab OUT [SEED]"""
import random, sys
kind, out, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 1
res = 0.05
rng = random.Random(seed)
if kind == 'office':
    W, H = 32.0, 17.0
elif kind == 'hall':
    W, H = 26.0, 20.0
else:
    W, H = 20.0, 14.0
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
