"""The cost of stepping seabed from Python, against the C++ loop, and the
scaling of Python threads running sessions (docs/python.md, Performance).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--scenario FILE] [--repeat 3]

Figures, not pass/fail: per control period, the session run to its end in
C++ (Session.run(): the loop with the GIL released), stepped 1000 periods
per call, and one period per call; then two sessions one after the other
against two Python threads at once.
"""
import argparse
import pathlib
import threading
import time

import seabed

ROOT = pathlib.Path(__file__).resolve().parents[1]  # the project root


def per_period_us(scenario, chunk, overrides):
    s = seabed.Session(scenario, set=overrides)
    start = time.perf_counter()
    if chunk is None:
        s.run()
    else:
        while s.step(chunk) == chunk:
            pass
    return 1e6 * (time.perf_counter() - start) / s.periods


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default=str(ROOT / "assets/scenarios/pick.json"))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    overrides = {"duration_s": 4}
    best = {}
    for label, chunk in [("C++ loop (run)", None), ("step(1000) per call", 1000), ("step(1) per call", 1)]:
        best[label] = min(per_period_us(args.scenario, chunk, overrides) for _ in range(args.repeat))
    base = best["C++ loop (run)"]
    for label, us in best.items():
        print(f"{label:22s} {us:8.2f} us per period  (+{us - base:6.2f} us, {us / base:5.3f}x)")

    def one():
        seabed.Session(args.scenario, set=overrides).run()

    ratios = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        one()
        one()
        sequential = time.perf_counter() - start
        threads = [threading.Thread(target=one) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        parallel = time.perf_counter() - start
        ratios.append(sequential / parallel)
    print(f"two threads: {max(ratios):.2f}x the throughput of one (best of {args.repeat}: "
          f"{', '.join(f'{r:.2f}' for r in ratios)})")


if __name__ == "__main__":
    main()
