#!/usr/bin/env python3
"""The table of src/lanes/tanh.rs: 2^(j/64) for j = 0..63 as a double-double (hi, lo), hi the
correctly rounded double and lo the correctly rounded remainder, from 60-digit decimal
arithmetic. Prints the Rust rows (the bit patterns, exact)."""
import struct
from decimal import Decimal, getcontext

getcontext().prec = 60
ln2 = Decimal(2).ln()
for j in range(64):
    v = (ln2 * j / 64).exp()
    hi = float(v)  # correctly rounded (Decimal -> float rounds to nearest)
    lo = float(v - Decimal(hi))
    bits = lambda x: struct.unpack("<Q", struct.pack("<d", x))[0]
    print(f"    (0x{bits(hi):016x}, 0x{bits(lo):016x}), // 2^({j}/64)")
