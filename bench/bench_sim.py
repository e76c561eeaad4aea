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


def clocks() -> np.ndarray:
    """(wall, CPU) seconds now: CPU time leaves out what other processes take from us."""
    return np.array([time.perf_counter(), time.process_time()])


def peer(model, traj: Trajectory, kp: float, kv: float) -> np.ndarray:
    """The plain loop: PD + semi-implicit Euler around aba, reference sampled up front; (wall, CPU) s."""
    data = model.createData()
    t, Q, QD, _ = traj.sample(RATE)
    q, v, dt = Q[0].copy(), QD[0].copy(), 1.0 / RATE
    start = clocks()
    for qr, vr in zip(Q, QD):
        tau = kp * (qr - q) + kv * (vr - v)
        v = v + dt * pin.aba(model, data, q, v, tau)
        q = q + dt * v
    return clocks() - start


def ours(model, tool, limits, traj: Trajectory, integrator: str) -> tuple[np.ndarray, float]:
    """nctraj's loop with computed torque: ((wall, CPU) s, max |e|)."""
    plant = Plant.build(model, tool, torque_limit=limits.torque)
    start = clocks()
    r = simulate(plant, ComputedTorque(model, 400.0, 40.0), traj, RATE, integrator=integrator)
    return clocks() - start, float(np.abs(r.error).max())


def main():
    machine = ik.load_machine("ur5")
    model, tool = machine.dynamics()
    traj = reference()
    integrators = ("euler", "midpoint", "rk4")
    peer_runs, runs = [], {i: [] for i in integrators}
    for _ in range(REPEATS):   # interleaved, so that load changes hit all rows alike
        peer_runs.append(peer(model, traj, 2000.0, 200.0))
        for integrator in integrators:
            runs[integrator].append(ours(model, tool, machine.limits, traj, integrator))
    peer_s = np.min(peer_runs, axis=0)
    print(f"UR5, {RATE:.0f} Hz servo, {DURATION:.0f} s simulated, best of {REPEATS}, "
          f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; x real time (per CPU second)")
    print(f"  peer  plain loop, PD + aba (Euler, 1 ABA/period):   "
          f"{DURATION / peer_s[0]:5.0f}x ({DURATION / peer_s[1]:.0f}x)")
    for integrator in integrators:
        best = np.min([w for w, _ in runs[integrator]], axis=0)
        print(f"  nctraj computed torque, {integrator:8s} plant:            "
              f"{DURATION / best[0]:5.0f}x ({DURATION / best[1]:.0f}x)  ratio to peer {peer_s[0] / best[0]:.2f} "
              f"({peer_s[1] / best[1]:.2f}), max |e| {runs[integrator][0][1]:.1e} rad")


if __name__ == "__main__":
    main()
