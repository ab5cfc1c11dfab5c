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
