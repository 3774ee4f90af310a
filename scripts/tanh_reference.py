#!/usr/bin/env python3
"""Reference values for src/lanes/tanh.rs's error test: 1000 x over [2^-30, 22) (log-uniform,
both signs, seed 1) with tanh x from 60-digit decimal arithmetic, written as bit patterns:
`x tanh_hi tanh_lo` (tanh_hi the rounded value, tanh_lo the rounded remainder)."""
import random
import struct
from decimal import Decimal, getcontext

getcontext().prec = 60
bits = lambda v: struct.unpack("<Q", struct.pack("<d", v))[0]
rng = random.Random(1)
out = ["# x tanh_hi tanh_lo (f64 bit patterns; scripts/tanh_reference.py)"]
for i in range(1000):
    x = 2.0 ** rng.uniform(-30.0, 4.459)  # 2^4.459 < 22
    x = -x if i % 2 else x
    e = (2 * Decimal(x)).exp()
    t = (e - 1) / (e + 1)
    hi = float(t)
    lo = float(t - Decimal(hi))
    out.append(f"{bits(x):016x} {bits(hi):016x} {bits(lo):016x}")
open("src/lanes/tanh_reference.txt", "w").write("\n".join(out) + "\n")
