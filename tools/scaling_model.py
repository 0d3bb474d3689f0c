#!/usr/bin/env python3
"""A model of a decomposed run's parallel efficiency (docs/parallel.md), for sizing a cluster
job before submitting it: halo fraction and expected efficiency for N particles on P ranks.

Per step, a rank computes its held particles (own + halo: ghosts take part in the pair loop
and the integrator like the rank's own) at the measured cost per particle-step of one core,
then makes the step's two collectives: one gather of every rank's status (latency log2 P)
and one exchange of halo records with its neighbours (latency per neighbour plus bytes over
the bandwidth). Efficiency = (N c / P) / (held c + communication).

  --cost     seconds per particle-step of one core (default: the 3D obstacle case's measured
             0.57e-6, 263,659 particles x 595 steps in 44.5 s on 2 cores; docs/speed.md)
  --halo     halo depth in particle spacings (default 7.8: the 3D obstacle case's 2.25
             support radii of 2 x 1.732 dp, two chained passes and the slack)
  --latency  network latency (s, default 2e-6) and --bandwidth (B/s, default 1e10)
  --record   bytes of one particle record (default 96: 3D, leapfrog rates)
Slabs are what splashdown cuts now; cubes (recursive bisection) what it would cut next.
"""
import argparse
import math


def model(n, p, a):
    side = n ** (1.0 / 3.0)  # particles along a side of a cubic scene
    rows = []
    for shape in ("slabs", "cubes"):
        if shape == "slabs":
            own_len = side / p
            if own_len <= 0:
                continue
            held = n / p * (own_len + 2 * a.halo) / own_len
            neighbours = 2
        else:
            k = round(p ** (1.0 / 3.0))
            cells = (side / p ** (1.0 / 3.0))
            held = (cells + 2 * a.halo) ** 3
            neighbours = 26
        own = n / p
        halo = held - own
        compute = held * a.cost
        comm = (
            a.latency * math.ceil(math.log2(max(p, 2)))
            + a.latency * neighbours
            + halo * a.record / a.bandwidth
        )
        ideal = own * a.cost
        rows.append((shape, halo / own, ideal / (compute + comm), compute + comm, halo * a.record))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cost", type=float, default=0.57e-6)
    ap.add_argument("--halo", type=float, default=7.8)
    ap.add_argument("--latency", type=float, default=2e-6)
    ap.add_argument("--bandwidth", type=float, default=1e10)
    ap.add_argument("--record", type=float, default=96)
    a = ap.parse_args()
    print(f"cost {a.cost:.3g} s/particle-step/core, halo {a.halo} dp, latency {a.latency:g} s, "
          f"bandwidth {a.bandwidth:g} B/s, record {a.record:g} B")
    print("| particles | ranks | slabs: halo / own | slabs: efficiency | cubes: halo / own | cubes: efficiency | cubes: s a step |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n in (1e7, 1e8):
        for p in (8, 32, 128, 512, 1024):
            (_, hs, es, _, _), (_, hc, ec, tc, _) = model(n, p, a)
            print(f"| {n:.0e} | {p} | {hs:.2f} | {es:.2f} | {hc:.2f} | {ec:.2f} | {tc:.3f} |")


if __name__ == "__main__":
    main()
