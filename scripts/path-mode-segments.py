#!/usr/bin/env python3
"""Path mode (props ik --path) along smooth joint-space segments: for N random straight segments
inside the joint limits (each joint moving up to 0.5 rad), STEPS poses each from props fk, solved
in path mode from the segment's first joints; prints the steps, the failures, the jumps (a step
over 10x the segment's) and the largest step ratio (joint step / the segment's joint step).
    scripts/path-mode-segments.py URDF [N=20] [STEPS=200] [PROPS=build/props]"""
import csv, json, math, os, random, subprocess, sys, tempfile

urdf = sys.argv[1]
nseg = int(sys.argv[2]) if len(sys.argv) > 2 else 20
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 200
props = sys.argv[4] if len(sys.argv) > 4 else 'build/props'
info = json.loads(subprocess.run([props, 'info', urdf, '--json'], capture_output=True, text=True,
                                 check=True).stdout)
lims = [(max(j['lower'], -math.pi), min(j['upper'], math.pi)) for j in info['joints']]
dof = len(lims)
header = ','.join('q%d' % (k + 1) for k in range(dof)) + '\n'
work = tempfile.mkdtemp(prefix='props_path_')
q_csv, seed_csv, x_csv, r_csv = (os.path.join(work, n) for n in ('q.csv', 's.csv', 'x.csv', 'r.csv'))
random.seed(1)
total = fails = jumps = 0
worst = 0.0
for s in range(nseg):
    a = [random.uniform(lo * 0.9, hi * 0.9) for lo, hi in lims]
    b = [min(max(x + random.uniform(-0.5, 0.5), lo * 0.95), hi * 0.95) for x, (lo, hi) in zip(a, lims)]
    qs = [[a[k] + (b[k] - a[k]) * i / (steps - 1) for k in range(dof)] for i in range(steps)]
    with open(q_csv, 'w') as f:
        f.write(header + ''.join(','.join('%.17g' % x for x in q) + '\n' for q in qs))
    with open(seed_csv, 'w') as f:
        f.write(header + ','.join('%.17g' % x for x in qs[0]) + '\n')
    subprocess.run([props, 'fk', '--urdf', urdf, '--joints', q_csv, '--out', x_csv], check=True,
                   capture_output=True)
    r = subprocess.run([props, 'ik', '--urdf', urdf, '--poses', x_csv, '--seed-joints', seed_csv,
                        '--path', '--out', r_csv], capture_output=True, text=True)
    if r.stderr.strip():
        print('segment %d: %s' % (s, r.stderr.strip().splitlines()[0]))
    step = max(abs(b[k] - a[k]) for k in range(dof)) / (steps - 1)
    prev = None
    for row in csv.DictReader(open(r_csv)):
        total += 1
        if row['ok'] != '1':
            fails += 1
            continue
        q = [float(row['q%d' % (k + 1)]) for k in range(dof)]
        if prev is not None:
            d = max(abs(q[k] - prev[k]) for k in range(dof))
            worst = max(worst, d / step)
            jumps += d > 10 * step
        prev = q
print('%s: %d steps, %d failures, %d jumps, largest step ratio %.2f' %
      (os.path.basename(urdf), total, fails, jumps, worst))
