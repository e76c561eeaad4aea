"""UR5 at 1 kHz: nctraj's servo loop with computed torque vs a plain per-step Python loop around
pinocchio's ``aba`` with PD (the peer), on the same reference and the same simulated time.

Prints simulated seconds per wall second (x real time) of both and their ratio.  The
issue's target is >= 100x real time for computed torque with pinocchio in the loop.
The peer integrates with semi-implicit Euler (one ABA per period); nctraj's rows
are its three plant integrators: ``euler`` (one ABA, like for like), ``midpoint``
(the default, two ABA, second order) and ``rk4`` (four ABA).  Absolute numbers
move with machine load (printed: the 1-minute load average over the cores); the
ratios are what to compare.  sim/simulate.py says what each integrator costs and
how accurate it is.
"""
from __future__ import annotations

import os
import time

import numpy as np
import pinocchio as pin

import ik
from planner.trajectory import Trajectory
from servo import ComputedTorque
from sim.plant import Plant
from sim.simulate import simulate

RATE = 1000.0
DURATION = 10.0
REPEATS = 3


def reference() -> Trajectory:
    """Out and back on all six joints, rest to rest, 5 s each way (quintic)."""
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    q1 = q0 + np.array([0.8, 0.5, -0.6, 0.5, 0.5, 0.5])

    def quintic(a, b, T):
        h = b - a
        c = np.zeros((1, 6, 6))
        c[0, 0], c[0, 3], c[0, 4], c[0, 5] = a, 10 * h / T ** 3, -15 * h / T ** 4, 6 * h / T ** 5
        return Trajectory(np.array([0.0, T]), c)

    return Trajectory.concatenate([quintic(q0, q1, DURATION / 2), quintic(q1, q0, DURATION / 2)])


def peer(model, traj: Trajectory, kp: float, kv: float) -> float:
    """The plain loop: PD + semi-implicit Euler around aba, reference sampled up front."""
    data = model.createData()
    t, Q, QD, _ = traj.sample(RATE)
    q, v, dt = Q[0].copy(), QD[0].copy(), 1.0 / RATE
    start = time.perf_counter()
    for qr, vr in zip(Q, QD):
        tau = kp * (qr - q) + kv * (vr - v)
        v = v + dt * pin.aba(model, data, q, v, tau)
        q = q + dt * v
    return time.perf_counter() - start


def ours(model, tool, limits, traj: Trajectory, integrator: str) -> tuple[float, float]:
    plant = Plant.build(model, tool, torque_limit=limits.torque)
    start = time.perf_counter()
    r = simulate(plant, ComputedTorque(model, 400.0, 40.0), traj, RATE, integrator=integrator)
    return time.perf_counter() - start, float(np.abs(r.error).max())


def main():
    machine = ik.load_machine("ur5")
    model, tool = machine.dynamics()
    traj = reference()
    peer_s = min(peer(model, traj, 2000.0, 200.0) for _ in range(REPEATS))
    print(f"UR5, {RATE:.0f} Hz servo, {DURATION:.0f} s simulated, best of {REPEATS}, "
          f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  peer  plain loop, PD + aba (Euler, 1 ABA/period):   {DURATION / peer_s:7.0f}x real time")
    for integrator in ("euler", "midpoint", "rk4"):
        runs = [ours(model, tool, machine.limits, traj, integrator) for _ in range(REPEATS)]
        wall = min(w for w, _ in runs)
        print(f"  nctraj computed torque, {integrator:8s} plant:            {DURATION / wall:7.0f}x real time"
              f"  (ratio to peer {peer_s / wall:.2f}, max |e| {runs[0][1]:.1e} rad)")


if __name__ == "__main__":
    main()
