# Scripted collision tests the pytest way: the clamped-hand scenario over
# contact thresholds and model errors, each asserting its ISO/TS 15066
# verdict. Run with the built module on the path:
#   PYTHONPATH=build/python python3 -m pytest examples/python
# (the README's test command runs it as python.pytest).
import pathlib

import pytest

import seabed

ROOT = pathlib.Path(__file__).resolve().parents[2]
HAND_CLAMP = ROOT / "assets/scenarios/hand_clamp.json"

MODEL_ERRORS = {
    "nominal": {},
    "gravity +20 %": {"gravity_scale": 1.2},
    "transmission +10 %": {"transmission_scale": 1.1},
    "offset 2 deg, stiffness +20 %": {"motor_offset_deg": 2, "stiffness_scale": 1.2},
}


def run(threshold_N, errors):
    # The scenario's own expectations are dropped: the verdict asserted here is
    # the standard's, over the phantom hand.
    session = seabed.Session(HAND_CLAMP, set={"control.contact_threshold_N": threshold_N,
                                              "model_errors": errors, "expect": {}})
    return session.run()


@pytest.mark.parametrize("errors", MODEL_ERRORS.values(), ids=MODEL_ERRORS.keys())
@pytest.mark.parametrize("threshold_N", [10, 15])
def test_contact_mode_keeps_the_clamped_hand_within_its_limits(threshold_N, errors):
    metrics = run(threshold_N, errors)
    hand = metrics["safety"][0]
    assert seabed.iso_verdict(metrics) == "pass", hand["verdict"]
    assert hand["quasi_static_force_N"] < hand["limit_N"]


def test_a_threshold_below_the_false_trigger_band_is_unsafe_with_a_gravity_error():
    # 5 N is under the estimate's bias with gravity +20 %: contact mode enters
    # in free air, and its release strikes the hand (docs/safety.md, the
    # threshold window). The verdict must say so.
    metrics = run(5, {"gravity_scale": 1.2})
    assert seabed.iso_verdict(metrics) == "fail"
    assert metrics["safety"][0]["peak_force_N"] > metrics["safety"][0]["limit_N"]
