"""Stepping a session with live parameter changes and a push, the way the
browser viewer changes them on a running server, without a notebook:

    PYTHONPATH=build/python python3 examples/python/live_params.py
"""
import pathlib

import numpy as np

import seabed

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    s = seabed.Session(ROOT / "assets/scenarios/table_contact.json")
    print(f"{s.name}: {s.duration_s} s at {1e3 * s.control_period_s:g} ms per period")
    period_per_s = round(1.0 / s.control_period_s)
    while not s.over:
        s.step(period_per_s // 2)  # half a second at a time
        state = s.state()
        print(f"t = {state['t_s']:5.2f} s  |F_ext| = {np.linalg.norm(state['f_ext_hat_N']):6.2f} N  "
              f"supervisor {state['supervisor_mode']:8s} contact mode {state['contact_mode']}")
        if abs(state["t_s"] - 1.0) < 1e-9:
            print("  -> contact threshold 8 N, softer joint gains")
            s.set({"control.contact_threshold_N": 8, "control.gains.k_q_Nm_per_rad": 40})
        if abs(state["t_s"] - 2.0) < 1e-9:
            print("  -> a 10 N push down on the forearm for half a second")
            s.push("link3", [0.0, 0.0, -10.0])
        if abs(state["t_s"] - 2.5) < 1e-9:
            s.clear_push()
    m = s.metrics()
    print(f"verdict {m['verdict'].upper()}; contact mode entered at {m['contact']['mode_entered_s']:.3f} s; "
          f"ISO/TS 15066: {seabed.iso_verdict(m)}")


if __name__ == "__main__":
    main()
