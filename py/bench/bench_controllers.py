"""Cost of the controller objects from Python, and of the MuJoCo closed loop.

    python py/bench/bench_controllers.py

1. The Python overhead of ``Osmc.step`` / ``Sdre.step``: one call per step
   (argument checks, the GIL released around the Rust step, a new torque
   array, or ``out=``) against the same steps made by ``step_many`` in one
   call (the Rust step alone, plus a share of one call). Both walk the
   default Z path at 1 kHz with the measured state 1 mm off the reference,
   so the warm-started CARE does the same work in both. Budget: <= 10 us a
   step over the Rust step.
2. A 6 s closed-loop run in MuJoCo at 1 kHz control (0.5 kg, rigid grasp),
   with the wall time split between the controller and MuJoCo (budget: 6 s
   simulated in <= 5 s wall).

Each figure of (1) is the fastest of 9 repeats.
"""

import time

import numpy as np

import cooparm


def trajectory(ctrl, n, rate=1000.0):
    t = np.arange(n) / rate
    refs = [ctrl.reference(ti) for ti in t]
    q = np.array([r["q"] for r in refs]) + 1e-3
    qd = np.array([r["qd"] for r in refs])
    return t, q, qd


def per_step(run, n, repeat=9):
    """The fastest of ``repeat`` timed loops, per step: on a shared machine
    the other processes only ever add time, so the minimum is the figure
    least disturbed by them."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run()
        times.append((time.perf_counter() - t0) / n)
    return min(times)


def overhead(cls, n=2000, config=None):
    ctrl = cls(config, payload=0.5)
    t, q, qd = trajectory(ctrl, n)
    out = np.zeros(6)

    def loop(use_out):
        ctrl.reset()
        for i in range(n):
            if use_out:
                ctrl.step(t[i], q[i], qd[i], out=out)
            else:
                ctrl.step(t[i], q[i], qd[i])

    def batch():
        ctrl.reset()
        ctrl.step_many(t, q, qd)

    rust = per_step(batch, n)
    py_new = per_step(lambda: loop(False), n)
    py_out = per_step(lambda: loop(True), n)
    return rust, py_new, py_out


def main():
    print("controller  Rust step (step_many)  Python step  overhead  with out=  overhead")
    print("            (per step)")
    # The frozen gain makes the Rust step short, so its run-to-run noise
    # hides less of the overhead.
    for cls, config, label in ((cooparm.Osmc, None, "Osmc"), (cooparm.Sdre, None, "Sdre"),
                               (cooparm.Osmc, {"controller": {"gain": "frozen"}}, "Osmc frozen")):
        rust, py_new, py_out = overhead(cls, config=config)
        print(f"{label:11s} {1e6 * rust:18.2f} us  {1e6 * py_new:8.2f} us  "
              f"{1e6 * (py_new - rust):6.2f} us  {1e6 * py_out:6.2f} us  "
              f"{1e6 * (py_out - rust):6.2f} us")
    import cooparm.mujoco as cm

    run = cm.simulate(None, controller="osmc", payload=0.5, attachment="rigid")
    c = run["cost"]
    print(f"MuJoCo closed loop, 6 s at 1 kHz, OSMC, 0.5 kg rigid: {c['wall_s']:.2f} s wall "
          f"(controller {c['controller_s']:.2f} s = {c['controller_us_per_step']:.1f} us a "
          f"control step; MuJoCo {c['mujoco_s']:.2f} s = {c['mujoco_us_per_step']:.1f} us a "
          f"MuJoCo step, {c['mujoco_steps']} steps; the rest is the loop's bookkeeping in "
          "Python)")


if __name__ == "__main__":
    main()
