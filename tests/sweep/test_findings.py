"""plot_sweep's findings are checked on the means over deposits (setup.seed): a sweep whose
single deposits disagree, but whose means grow with volume, holds; one whose means do not,
does not. usage: test_findings.py SOURCE_DIR"""
import os
import sys

sys.path.insert(0, os.path.join(sys.argv[1], "tools"))
import plot_sweep  # noqa: E402


def case(volume, seed, runout, fluid=False):
    return {"status": "done", "slope": 0.0, "volume": volume, "fluid": fluid, "setting": "",
            "other": f"setup.seed={seed}", "series": None,
            "metrics": {"final_runout_normalized": runout, "t_end_tau_c": 10.0}}


def finding(cases, starts):
    for what, verdict in plot_sweep.findings(cases, []):
        if what.startswith(starts):
            return verdict
    raise AssertionError(f"no finding '{starts}'")


# seed 1 alone falls from 0.004 to 0.006 m^2; the means 1.05, 1.10, 1.20 grow
grows = [case(0.002, 1, 1.00), case(0.002, 2, 1.10), case(0.004, 1, 1.20), case(0.004, 2, 1.00),
         case(0.006, 1, 1.15), case(0.006, 2, 1.25)]
v = finding(grows, "The final runout grows with volume")
assert v.startswith("holds (in all 1 slope series)"), v
assert "means over 2 deposits" in v and "largest spread between deposits 0.200" in v, v

# the means 1.00, 1.20, 1.15 fall from 0.004 to 0.006 m^2
falls = [case(0.002, 1, 1.00), case(0.002, 2, 1.00), case(0.004, 1, 1.30), case(0.004, 2, 1.10),
         case(0.006, 1, 1.25), case(0.006, 2, 1.05)]
v = finding(falls, "The final runout grows with volume")
assert v.startswith("does not hold"), v

# one deposit a case: said so
single = [case(0.002, 1, 1.0), case(0.004, 1, 1.1)]
v = finding(single, "The final runout grows with volume")
assert "one deposit a case" in v, v
print("findings: means over deposits, spread reported")

# the threshold's bootstrap over deposits: the sweep's rule on resampled deposits
def twin(volume, seed, dry, wet, slope=0.0):
    return [dict(case(volume, seed, dry), slope=slope, seed=seed),
            dict(case(volume, seed, wet, fluid=True), slope=slope, seed=seed)]


assert plot_sweep.threshold_rule([(1, 0.5, 0.1), (2, 0.5, 0.1)]) == 1
# where difference - spread crosses 0: -0.6 at 1, +0.4 at 2
assert abs(plot_sweep.threshold_rule([(1, -0.5, 0.1), (2, 0.5, 0.1)]) - 1.6) < 1e-12
assert plot_sweep.threshold_rule([(1, 0.5, 0.1), (2, 0.05, 0.1)]) == float("inf")

# submerged further by far more than the spread at both volumes, on three deposits: the
# threshold is the smallest volume in every draw
far = sum((twin(v, k, 1.0 + 0.01 * k, 1.5 + 0.01 * k) for v in (0.01, 0.02) for k in (1, 2, 3)), [])
b = plot_sweep.bootstrap_thresholds(far, draws=500)[0.0]
assert b["reached"] == 1.0 and b["lo"] == b["hi"] == 0.01 and b["deposits"] == 3, b
# dry further everywhere: never reached, the interval above the largest volume
behind = sum((twin(v, k, 1.5, 1.0 + 0.01 * k) for v in (0.01, 0.02) for k in (1, 2)), [])
b = plot_sweep.bootstrap_thresholds(behind, draws=500)[0.0]
assert b["reached"] == 0.0 and b["lo"] is None and b["hi"] is None, b
assert "above 20,000 mm" in plot_sweep.interval_text(b), plot_sweep.interval_text(b)
# one deposit at a volume: no interval, said so
b = plot_sweep.bootstrap_thresholds(twin(0.01, 1, 1.0, 1.2) + twin(0.02, 1, 1.0, 1.2) + twin(0.02, 2, 1.0, 1.3),
                                    draws=100)[0.0]
assert "note" in b and "10,000 mm" in b["note"], b
# a close call: the interval spans the volumes, reached in some draws only
close = twin(0.01, 1, 1.0, 0.9) + twin(0.01, 2, 1.0, 1.3) + twin(0.01, 3, 1.0, 1.1)
b = plot_sweep.bootstrap_thresholds(close, draws=2000)[0.0]
assert 0.0 < b["reached"] < 1.0, b
# a deposit with its dry twin only: left out of the draws, and the interval says so
lone = far + [dict(case(0.02, 4, 1.2), slope=0.0, seed=4)]
b = plot_sweep.bootstrap_thresholds(lone, draws=200)[0.0]
assert b["deposits"] == 3 and b["unpaired"] == {0.02: (3, 4)}, b
assert "at 20,000 mm² only the 3 of 4 deposits with both twins" in plot_sweep.interval_text(b), plot_sweep.interval_text(b)
assert "only the" not in plot_sweep.interval_text(plot_sweep.bootstrap_thresholds(far, draws=100)[0.0])
print("threshold bootstrap: holds on far, behind, single, close and unpaired deposits")
