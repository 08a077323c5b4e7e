#!/usr/bin/env python3
"""Held-out building check: the user's commands, unchanged, on generated
buildings annloc was never tuned on (tests/cli/building_map.py).

For each building and laser preset: a drive through the map written as a
CARMEN log (`annloc drive`; TRUEPOS kept), a SLAM-corrected copy of it
(TRUEPOS folded into the scan and odometry poses, scored with --truth log),
then `annloc train LOG -o M`, `annloc replay LOG --model M --method
sequence|hybrid --scenario global|mcl`; and in simulation `annloc train MAP
--laser X -o M` + `annloc localize MAP --model M --method hybrid --scenario
global --seed S` for each seed. Writes OUT/heldout.md and OUT/heldout.csv,
one row per command: building, laser, command, median error (m),
time_to_localize_scans, success (global: localized within 30 scans on a log,
10 in simulation; sequence: median <= 0.5 m), wall time (s), train time (s).

Usage: heldout_buildings.py ANNLOC OUT [--quick] [--buildings a,b] [--lasers
a,b] [--seeds 1,2,3] [--duration S] [--jobs N] [--logs LOG,CORRECTED]"""
import argparse, csv, json, math, os, subprocess, sys, time
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, '..', 'tests', 'cli', 'building_map.py')
# building name -> (building_map.py kind, seed, resolution m)
BUILDINGS = {'office': ('office', 11, 0.05), 'hall': ('hall', 12, 0.1),
             'ring': ('ring', 13, 0.05), 'lshape': ('lshape', 14, 0.1),
             'lab': ('lab', 7, 0.05)}
# train/replay preset -> drive arguments producing that scanner
LASERS = {'sick-lms-1deg': ['--laser', 'sick', '--beams', '181'],
          'sick-lms-0.5deg': ['--laser', 'sick', '--beams', '361'],
          'hokuyo-utm30lx': ['--laser', 'hokuyo'],
          'scan360': ['--laser', '360']}


def run(cmd, log):
    t0 = time.time()
    with open(log, 'w') as f:
        rc = subprocess.call(['nice'] + cmd, stdout=f, stderr=subprocess.STDOUT)
    return rc, time.time() - t0


def correct(src, dst):
    """Writes DST: SRC with TRUEPOS folded into FLASER/ODOM poses, removed."""
    t = None
    with open(src) as f, open(dst, 'w') as g:
        for line in f:
            p = line.split()
            if not p: continue
            if p[0] == 'TRUEPOS':
                t = p[1:4]; continue
            if p[0] == 'FLASER' and t:
                k = 2 + int(p[1]); p[k:k + 6] = t + t
            elif p[0] == 'ODOM' and t:
                p[1:4] = t
            g.write(' '.join(p) + '\n')


def metrics(d):
    try:
        m = json.load(open(os.path.join(d, 'metrics.json')))
    except (OSError, ValueError):
        return None
    return m


def row(b, laser, cmd, rc, wall, train, m, limit):
    med = ttl = None
    if m is not None:
        med = (m.get('position_error_m') or {}).get('median')
        ttl = m.get('time_to_localize_scans')
    complete = rc == 0 and m is not None and med is not None and math.isfinite(med)
    if 'global' in cmd:
        ok = complete and ttl is not None and ttl <= limit
    elif 'sequence' in cmd:
        ok = complete and med <= 0.5
    else:
        ok = complete
    return {'building': b, 'laser': laser, 'command': cmd, 'exit': rc,
            'median_error_m': '' if med is None else '%.3f' % med,
            'time_to_localize_scans': '' if ttl is None else ttl,
            'success': 'yes' if ok else 'no', 'complete': complete,
            'wall_s': '%.1f' % wall, 'train_s': '%.1f' % train}


def case(a, b, laser):
    kind, seed, res = BUILDINGS[b]
    d = os.path.join(a.out, b, laser); os.makedirs(d, exist_ok=True)
    mp = os.path.join(a.out, b, 'map')
    quick = ['--quick'] if a.quick else []
    rows = []
    log = os.path.join(d, 'drive.log'); clog = os.path.join(d, 'corrected.log')
    rc, _ = run([a.annloc, 'drive', mp + '.yaml', '--path', 'loop', '--duration',
                 str(a.duration), '--seed', '3', '-o', log] + LASERS[laser],
                os.path.join(d, 'drive.out'))
    if rc != 0:
        return [row(b, laser, 'annloc drive', rc, 0, 0, None, 0)]
    correct(log, clog)
    for src, tag, truth in ((log, 'LOG', 'truepos'), (clog, 'CORRECTED', 'log')):
        if tag not in a.logs: continue
        M = os.path.join(d, 'model_' + tag)
        rc, tt = run([a.annloc, 'train', src, '-o', M] + quick, M + '.out')
        if rc != 0:
            rows.append(row(b, laser, 'annloc train %s' % tag, rc, tt, tt, None, 0)); continue
        for meth in (['--method', 'sequence'], ['--method', 'hybrid', '--scenario', 'global'],
                     ['--method', 'mcl']):
            o = os.path.join(d, tag + '_' + '_'.join(x.strip('-') for x in meth))
            rc, wt = run([a.annloc, 'replay', src, '--model', M, '--truth', truth, '-o', o] + meth,
                         o + '.out')
            rows.append(row(b, laser, 'replay %s %s' % (tag, ' '.join(meth)), rc, wt, tt,
                            metrics(o), 30))
    M = os.path.join(d, 'model_MAP')
    rc, tt = run([a.annloc, 'train', mp + '.yaml', '--laser', laser, '-o', M] + quick, M + '.out')
    if rc != 0:
        rows.append(row(b, laser, 'annloc train MAP', rc, tt, tt, None, 0)); return rows
    for s in a.seeds:
        o = os.path.join(d, 'sim_seed%d' % s)
        rc, wt = run([a.annloc, 'localize', mp + '.yaml', '--model', M, '--laser', laser,
                      '--method', 'hybrid', '--scenario', 'global', '--seed', str(s), '-o', o],
                     o + '.out')
        rows.append(row(b, laser, 'localize MAP hybrid global seed %d' % s, rc, wt, tt,
                        metrics(o), 10))
    return rows


def main():
    p = argparse.ArgumentParser(usage=__doc__)
    p.add_argument('annloc'); p.add_argument('out')
    p.add_argument('--quick', action='store_true')
    p.add_argument('--buildings', default='office,hall,ring,lshape')
    p.add_argument('--lasers', default=','.join(LASERS))
    p.add_argument('--seeds', default='1,2,3')
    p.add_argument('--duration', type=float, default=60)
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--logs', default='LOG,CORRECTED', help='LOG (with TRUEPOS), CORRECTED or both')
    a = p.parse_args()
    a.seeds = [int(s) for s in a.seeds.split(',')]
    bs, ls = a.buildings.split(','), a.lasers.split(',')
    for b in bs:
        if b not in BUILDINGS: sys.exit('unknown building ' + b)
        kind, seed, res = BUILDINGS[b]
        os.makedirs(os.path.join(a.out, b), exist_ok=True)
        subprocess.check_call([sys.executable, GEN, kind, os.path.join(a.out, b, 'map'),
                               str(seed), str(res)])
    for l in ls:
        if l not in LASERS: sys.exit('unknown laser ' + l)
    with ThreadPoolExecutor(a.jobs) as ex:
        futs = [ex.submit(case, a, b, l) for b in bs for l in ls]
        rows = [r for f in futs for r in f.result()]
    keys = ['building', 'laser', 'command', 'exit', 'median_error_m', 'time_to_localize_scans',
            'success', 'wall_s', 'train_s']
    with open(os.path.join(a.out, 'heldout.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, keys, extrasaction='ignore'); w.writeheader(); w.writerows(rows)
    with open(os.path.join(a.out, 'heldout.md'), 'w') as f:
        f.write('training: %s\n\n| %s |\n|%s\n' % ('--quick' if a.quick else 'full',
                ' | '.join(keys), '---|' * len(keys)))
        for r in rows:
            f.write('| %s |\n' % ' | '.join(str(r[k]) for k in keys))
    bad = [r for r in rows if not r['complete']]
    print('%d commands, %d incomplete, %d unsuccessful' %
          (len(rows), len(bad), sum(r['success'] != 'yes' for r in rows)))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
