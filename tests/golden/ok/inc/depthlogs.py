#!/usr/bin/python3
# depthlogs.py - writes the small depth-indexed logs of the depth-domain
# golden tests (depth_clean.csv, depth_band.csv), by its own arithmetic:
# one rock A (a1 0.02, a2 0.9, a3 0.6, a6 14, a7 0.66; c0 325 psi, c1
# 1.8443 psi/rpm), W and N varying, ln-ROP noise of sigma 0.05, Prot noise
# of 8 psi; depth_band.csv has ROP 0.6 times A's from 1150 to 1230 ft and
# logs weight on bit (37.5 lbf a psi) and torque (6.25 ft*lbf a psi).
# Deterministic (its own generator), so the committed files can be
# written again: /usr/bin/python3 depthlogs.py DIR
import math
import random
import sys

def write(path, band, forces, seed):
    rnd = random.Random(seed)
    with open(path, "w") as f:
        f.write("Depth,%s,RPM,ROP,%s\n" % (("WOB", "Torque") if forces else ("Feed", "Prot")))
        for k in range(400):
            d = 1000.0 + k
            w = 1800 + 500 * math.sin(d / 37.0) + 150 * rnd.gauss(0, 1)
            n = 90 + 25 * math.sin(d / 53.0 + 1) + 8 * rnd.gauss(0, 1)
            fac = 0.6 if band and 1150 <= d < 1230 else 1.0
            rop = fac * 0.02 * w ** 0.9 * n ** 0.6 * math.exp(0.05 * rnd.gauss(0, 1))
            prot = 14 * w ** 0.66 + 325 + 1.8443 * n + 8 * rnd.gauss(0, 1)
            if forces:
                w, prot = w * 37.5, prot * 6.25
            f.write("%.1f,%.6g,%.5g,%.6g,%.6g\n" % (d, w, n, rop, prot))

out = sys.argv[1] if len(sys.argv) > 1 else "."
write(out + "/depth_clean.csv", False, False, 1)
write(out + "/depth_band.csv", True, True, 2)
