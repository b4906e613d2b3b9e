#!/usr/bin/python3
"""Runs sfrcdem_bench on a small lattice of W2 (bonded_compression) or W3 (dense_frictional)
and checks its platen forces against the analytic answer of the set-up (and W2's memory a particle).

The platens close on a simple-cubic lattice at v each. A uniform axial motion loads no shear
spring, so every lattice column is a 1-D chain of masses m and springs k (the bond in W2, the
contact in W3); each platen sends in a wave of force Z·v per column, Z = sqrt(k·m), and the
symmetric set-up makes the mid-plane a fixed end: the platen force steps by 2·Z·v per column
each time the reflected wave returns, F = (2j + 1)·N_columns·Z·v for j·L/c < t < (j + 1)·L/c,
c = a·sqrt(k/m). The check is taken half-way between two returns, and the two platens must
also be equal and opposite (the symmetry). Usage: bench_platens.py BENCH WORKLOAD JSON [THREADS]"""
import json
import math
import subprocess
import sys

bench, workload, out = sys.argv[1:4]
threads = sys.argv[4] if len(sys.argv) > 4 else "1"
nx, ny, nz = 10, 10, 25                     # n = 2500, a whole lattice (symmetric ends)
a, k, v, dt, rho = 1e-3, 5e5, 0.05, 1e-7, 2500.0
radius = 0.5e-3
m = rho * 4.0 / 3.0 * math.pi * radius ** 3
length = nz * a
transit = length / (a * math.sqrt(k / m))   # L/c [s]
j = 2
t = (j + 0.5) * transit                     # half-way between the 2nd and 3rd returns
warmup = 10
steps = round(t / dt) - warmup
subprocess.run([bench, "--workload", workload, "--n", str(nx * ny * nz), "--steps", str(steps), "--warmup",
                str(warmup), "--threads", threads, "--json", out, "--quiet"], check=True)
r = json.load(open(out))
bottom, top = r["bottom_platen_force_n"], r["top_platen_force_n"]
expected = (2 * j + 1) * nx * ny * math.sqrt(k * m) * v
print(f"{workload}: t = {t:.4e} s ({steps} + {warmup} steps), platens {bottom:.6g} / {top:.6g} N, "
      f"chain answer {expected:.6g} N")
failures = []
if not (math.isfinite(bottom) and math.isfinite(top)):
    failures.append("a platen force is not finite")
elif abs(bottom + top) > 1e-9 * abs(top):
    failures.append(f"platens not equal and opposite: {bottom} vs {top}")
elif not (top > 0 and abs(top / expected - 1) <= 0.10):
    failures.append(f"top platen {top} N is not within 10 % of the chain answer {expected} N")
if workload == "bonded_compression" and r.get("cracks") != 0:
    failures.append(f"{r.get('cracks')} bonds broke in a compression below their strength")
# Memory is not timing: bytes() counts what the run holds, the same on every machine. W2's
# target (issue 11) is 1 KiB a particle, contacts included (2.76 bonds a particle here), on one
# thread: more threads add the per-contact loads of the ordered scatter (72 B a contact).
if workload == "bonded_compression" and threads == "1" and not r["bytes_per_particle"] <= 1024:
    failures.append(f"{r['bytes_per_particle']:.0f} B a particle, over W2's 1 KiB")
if failures:
    sys.exit("; ".join(failures))
