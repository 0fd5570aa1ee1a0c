#!/usr/bin/env python3
# Bytes the page's helper workers send for a zip's OBJ snapshots (BENCHMARKS.md): whole,
# against as their changes from the same helper's last (worker/helper_protocol.rs; two
# helpers, so snapshot k against k - 2), counted from the v and f lines: the same text is
# the same float; snapshots in name order (synth pads its numbers). Usage:
# scripts/helper-bytes.py SESSION.zip
import sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
names = sorted(n for n in z.namelist() if n.endswith('.obj'))
def parse(n):
    v, f, corners = [], [], 0
    for l in z.read(n).split(b'\n'):
        if l.startswith(b'v '): v.append(l)
        elif l.startswith(b'f '): f.append(l); corners += len(l.split()) - 1
    return v, f, corners
last = {}
whole = sent = faces_changed = 0
for k, n in enumerate(names):
    v, f, corners = parse(n)
    full = 12 * len(v) + 4 * (corners + len(f))
    whole += full
    b = last.get(k % 2)
    if b is None:
        sent += full
    else:
        bv, bf = b
        runs, changed, i = 0, 0, 0
        while i < len(v):
            if i < len(bv) and v[i] == bv[i]: i += 1; continue
            runs += 1
            while i < len(v) and not (i < len(bv) and v[i] == bv[i]): changed += 1; i += 1
        same = f == bf
        faces_changed += not same
        sent += 8 * runs + 12 * changed + (0 if same else 4 * (corners + len(f)))
    last[k % 2] = (v, f)
print(f"{len(names)} snapshots: whole {whole/2**20:.1f} MiB, as changes {sent/2**20:.1f} MiB ({100*sent/whole:.1f} %), faces changed in {faces_changed}")
