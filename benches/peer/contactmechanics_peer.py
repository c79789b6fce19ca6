#!/usr/bin/env python3
"""vibrocontact's contact curve against ContactMechanics on the same surface and displacements.

For each grid (10 mm and 5 mm by default) this script
1. has vibrocontact write the paper-reference surface (.npy) and its force-displacement curve
   (CSV), and reads the curve's wall time from `curve --timing` (best of --repeat runs);
2. solves the same displacements with ContactMechanics' non-periodic FFT half-space
   (FreeFFTElasticHalfSpace, Love's uniform-pressure cells) and its Polonsky-Keer solver
   (constrained_conjugate_gradients), each step warm-started from the previous one;
3. prints both times, their ratio and the largest relative force difference.

Not part of CI. Run from the repository root (see README, "Tests, benchmarks and fuzzing"):

    python3 -m venv ~/venv-peer && ~/venv-peer/bin/pip install ContactMechanics
    cargo build --release
    ~/venv-peer/bin/python benches/peer/contactmechanics_peer.py
"""

import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
from ContactMechanics import FreeFFTElasticHalfSpace
from ContactMechanics.Optimization import constrained_conjugate_gradients

# The plate of the paper-reference scenario: 1.0 m along rows (y), 1.8 m along columns (x).
PLATE_M = (1.0, 1.8)
# Iterations allowed per ContactMechanics solve (it converges in 5-40 from a good start).
MAX_ITERATIONS = 2000


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True)


def vibrocontact_curve(binary, grid_mm, workdir, repeat):
    """Surface, curve and the best wall time of the `curve` command's contact stages."""
    surface = os.path.join(workdir, f"surface-{grid_mm}.npy")
    curve = os.path.join(workdir, f"curve-{grid_mm}.csv")
    run([binary, "surface", "--grid-mm", str(grid_mm), "--out", surface, "--force"])
    best = None
    for _ in range(repeat):
        out = run([binary, "curve", "--grid-mm", str(grid_mm), "--out", curve, "--force",
                   "--timing"])
        total = re.search(r"^\s*total\s.*?([0-9.]+) s\s*$", out.stderr, re.MULTILINE)
        if total is None:
            sys.exit(f"no 'total' line in the timing report:\n{out.stderr}")
        seconds = float(total.group(1))
        best = seconds if best is None else min(best, seconds)
    with open(curve) as f:
        rows = [(float(r["displacement_m"]), float(r["force_n"])) for r in csv.DictReader(f)]
    return np.load(surface), rows, best


def contactmechanics_curve(heights_m, contact_modulus_pa, displacements_m, gap_tolerance):
    """Forces at each displacement by ContactMechanics, warm-started.

    Returns the forces, the total time, and the part of it spent in warm starts that did not
    converge (their cold restarts are counted in the total either way)."""
    rows, cols = heights_m.shape
    substrate = FreeFFTElasticHalfSpace((rows, cols), contact_modulus_pa, PLATE_M)
    # Same gap as vibrocontact: g0 = max(h) - h; ContactMechanics puts first contact at offset 0
    # when the rigid body's highest point is at 0.
    topography = heights_m - heights_m.max()
    forces, disp, failed_s = [], None, 0.0
    started = time.perf_counter()
    for d in displacements_m:
        attempt = time.perf_counter()
        result = constrained_conjugate_gradients(
            substrate, topography, offset=d, initial_displacements=disp,
            pentol=gap_tolerance * d, maxiter=MAX_ITERATIONS)
        if not result.success and disp is not None:
            # Measured: from some warm starts the iteration cycles without converging; a cold
            # start converges (and its time is counted).
            failed_s += time.perf_counter() - attempt
            print(f"  d = {d:.4e} m: no convergence from the warm start, cold start",
                  file=sys.stderr, flush=True)
            result = constrained_conjugate_gradients(
                substrate, topography, offset=d, pentol=gap_tolerance * d,
                maxiter=MAX_ITERATIONS)
        if not result.success:
            sys.exit(f"ContactMechanics did not converge at d = {d} m: {result.message}")
        disp = result.x
        # result.jac holds the compressive pixel forces (N) on the padded grid.
        forces.append(result.jac[:rows, :cols].sum())
        print(f"  d = {d:.4e} m: {result.nit} iterations, {time.perf_counter() - started:.1f} s",
              file=sys.stderr, flush=True)
    return np.array(forces), time.perf_counter() - started, failed_s


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--binary", default="target/release/vibrocontact")
    parser.add_argument("--grids-mm", default="10,5")
    parser.add_argument("--repeat", type=int, default=5, help="vibrocontact runs per grid")
    parser.add_argument("--gap-tolerance", type=float, default=1e-6,
                        help="ContactMechanics' max penetration, relative to d")
    args = parser.parse_args()
    # Steel (G = 80 GPa, nu = 0.3) on the reference soil (G = 100 MPa, nu = 0.45), as in the
    # paper-reference scenario: 1/E* = (1 - nu1)/(2 G1) + (1 - nu2)/(2 G2) (docs/physics.md).
    contact_modulus_pa = 1.0 / ((1 - 0.3) / (2 * 80e9) + (1 - 0.45) / (2 * 100e6))
    with tempfile.TemporaryDirectory() as workdir:
        print("grid     points  vibrocontact  ContactMechanics  ratio  max |dF|/F"
              "  (without failed warm starts: time, ratio)")
        for grid in args.grids_mm.split(","):
            heights, curve, rust_s = vibrocontact_curve(args.binary, grid, workdir, args.repeat)
            points = [(d, f) for d, f in curve if d > 0.0]
            d = np.array([p[0] for p in points])
            f_rust = np.array([p[1] for p in points])
            f_peer, peer_s, failed_s = contactmechanics_curve(heights, contact_modulus_pa, d,
                                                    args.gap_tolerance)
            worst = np.max(np.abs(f_peer - f_rust) / f_rust)
            print(f"{grid:>4} mm  {len(points):>6}  {rust_s:>10.3f} s  {peer_s:>14.2f} s"
                  f"  {peer_s / rust_s:>5.0f}x  {worst:.1e}"
                  f"  ({peer_s - failed_s:.2f} s, {(peer_s - failed_s) / rust_s:.0f}x)")


if __name__ == "__main__":
    main()
