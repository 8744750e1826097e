"""seabed: the series-elastic arm testbed, from Python.

    import seabed
    s = seabed.Session("assets/scenarios/pick.json", set={"duration_s": 4})
    s.step(1000)                      # one second at the 1 ms control period
    s.set({"control.contact_threshold_N": 12})
    metrics = s.run()                 # metrics.json's document, a dict
    series = s.timeseries()           # timeseries.csv's columns as numpy arrays

The same loader, session, metrics and sweep as the `seabed` command line
(docs/python.md). Errors in a scenario raise seabed.InputError, a ValueError
with .file, .field and .problem.
"""

from ._core import InputError, Session, sweep, validate

__all__ = ["InputError", "Session", "sweep", "validate", "iso_verdict"]


def iso_verdict(metrics):
    """The run's ISO/TS 15066 verdict from its metrics: "pass" when every
    phantom stayed within its limits, "fail" when one did not, "none" without
    phantoms (the `iso_verdict` column of a sweep)."""
    phantoms = metrics.get("safety", [])
    if not phantoms:
        return "none"
    return "pass" if all(p["pass"] for p in phantoms) else "fail"
