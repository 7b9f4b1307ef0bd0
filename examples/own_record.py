"""A record as a rig's DAQ gives it, for the README's tour: 2 s at 51.2 kHz of a drive at 3000 rpm
(its lines at 50, 99.505, 100 and 200 Hz), noise, and a 3 kHz resonance rung 37 times a second by
something else, as a CSV with a time column. Standard library only.

    python3 examples/own_record.py out/readme/own.csv
"""
import math
import random
import sys

random.seed(1)
fs, lines = 51200, [(50.0, 0.2), (99.505, 0.6), (100.0, 1.0), (200.0, 0.5)]
with open(sys.argv[1], "w") as f:
    f.write("time,acc\n")
    for i in range(2 * fs):
        t, tau = i / fs, (i / fs) % (1 / 37)
        x = sum(a * math.sin(2 * math.pi * hz * t) for hz, a in lines) + random.gauss(0, 0.3)
        x += 3 * math.exp(-600 * tau) * math.sin(2 * math.pi * 3000 * tau)
        f.write(f"{t:.6f},{x:.6f}\n")
