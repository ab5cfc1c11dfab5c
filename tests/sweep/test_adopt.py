"""tools/adopt_case.py counts a run as a sweep case only when it is that case: the same config
but for a shorter run.t_end, at rest before it. Then the sweep skips the case.
usage: test_adopt.py SOURCE_DIR RUNOUT OUT_DIR"""
import json
import os
import re
import shutil
import subprocess
import sys

src, runout, out = sys.argv[1:4]
tool = os.path.join(src, "tools", "adopt_case.py")
sweep = os.path.join(src, "configs", "paper", "sweep.toml")
shutil.rmtree(out, ignore_errors=True)
results = os.path.join(out, "results")
os.makedirs(results)

# a case the sweep ran: the committed flat dry 10,000 mm^2 case on deposit 1
template = "area-0.01_slope_deg-0_enabled-false_seed-1"
shutil.copytree(os.path.join(src, "results", "study", template), os.path.join(results, template))
with open(os.path.join(results, template, "config.toml")) as f:
    config = f.read()


def row(name, seed=2, t_end=12.0, at_rest=True, edit=None):
    d = os.path.join(out, name)
    os.makedirs(d)
    text = re.sub(r"(?m)^seed = \d+", f"seed = {seed}", config)
    text = re.sub(r"(?m)^t_end = [0-9.]+", f"t_end = {t_end}", text)
    if edit:
        text = edit(text)
    with open(os.path.join(d, "config.toml"), "w") as f:
        f.write(text)
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"at_rest": at_rest, "at_rest_t_tc": 5.8 if at_rest else None, "wall_seconds": 41.0,
                   "final_runout_normalized": 0.24}, f)
    with open(os.path.join(d, "series.csv"), "w") as f:
        f.write("t_over_tau_c,runout_normalized\n0,0\n")
    return d


def adopt(d, case):
    p = subprocess.run([sys.executable, tool, sweep, d, case, "--results", results], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


case = "area-0.01_slope_deg-0_enabled-false_seed-2"
bad = [
    (row("rolling", edit=lambda t: re.sub(r"(?m)^rolling_friction = [0-9.]+", "rolling_friction = 0.1", t)),
     "config key 'grains.rolling_friction' = 0.1"),
    (row("moving", at_rest=False), "did not come to rest"),
    (row("longer", t_end=30.0), "run.t_end = 30.0"),
    (row("seed3", seed=3), "config key 'setup.seed' = 3"),
    (row("grains_cpu", edit=lambda t: t.replace("[grains]\n", '[grains]\nbackend = "cpu"\n')),
     "config key 'grains.backend' = 'cpu'"),
]
for d, says in bad:
    rc, msg = adopt(d, case)
    assert rc != 0 and says in msg, (d, rc, msg)
    assert not os.path.exists(os.path.join(results, case)), f"{d}: a refused run was adopted"

rc, msg = adopt(row("same"), case)
assert rc == 0, msg
rec = json.load(open(os.path.join(results, case, "sweep_case.json")))
assert rec["action"] == "adopted" and rec["index"] == 1 and rec["case"] == case, rec
assert "at rest at 5.80 tau_c" in rec["note"], rec
rc, msg = adopt(os.path.join(out, "same"), case)
assert rc != 0 and "already in" in msg, msg

# a run of a build that added keys (grains.backend, a [repose] section) is the case of a build
# without them when they hold what that build ran
newer = row("newer", seed=3, edit=lambda t: t.replace("[grains]\n", '[grains]\nbackend = "fluid"\n') +
            "\n[repose]\ngrains = 700\n")
rc, msg = adopt(newer, "area-0.01_slope_deg-0_enabled-false_seed-3")
assert rc == 0, msg

# the sweep counts it as finished
p = subprocess.run([runout, "sweep", sweep, "--check", "--results", results, "--out", os.path.join(out, "sweep")],
                   capture_output=True, text=True)
assert p.returncode == 0, p.stdout + p.stderr
line = [l for l in p.stdout.splitlines() if l.strip().startswith("1 " + case)]
assert line and "(finished" in line[0], p.stdout[:2000]
print("adopt_case: the same run adopted (also one from a build with more keys), five different ones refused; "
      "the sweep skips it")
