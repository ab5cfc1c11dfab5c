#!/usr/bin/python3
"""Count a run made outside a sweep as one of its cases, when it is the same run.

Usage: tools/adopt_case.py SWEEP.toml RUN_DIR CASE [--results DIR]

A sensitivity row (results/sensitivity/ROW) that ran a study case's exact config with a
shorter run.t_end, and came to rest before it, is that case: a run that comes to rest stops
there whatever its t_end. This copies the row's summary.json, series.csv and config.toml into
the sweep's results folder as CASE (e.g. area-0.01_slope_deg-7.5_enabled-true_seed-1), with a
sweep_case.json that says where it came from ("action": "adopted"), so the sweep skips it.

It refuses, naming the key, when the row's config differs from the case's in anything but
run.t_end (and the sections only `runout validate` reads), when the row did not come to rest, or when the case is already in the results.
The case's config is the sweep's other finished cases' config.toml with the case's varied
values put in (so at least one case of the sweep must be in its results). Needs only python3.
"""
import itertools
import json
import math
import os
import shutil
import sys
import tomllib


# sections read only by `runout validate`, never by a collapse: a build that added one
# (or a key in one) runs the same collapse
VALIDATION_ONLY = {"cavity", "poiseuille", "taylor_green", "cylinder", "permeability", "repose"}
# keys a later build added, with the value that runs what the builds before it ran: a config
# without one reads as having that value
ADDED_KEYS = {"grains.backend": "fluid"}


def fail(msg):
    sys.exit("adopt_case.py: " + msg)


def load_toml(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"cannot read '{path}': {e}")


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = prefix + k
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def label(v):
    # the case name's spelling of a value: 0.0 -> 0, 7.5 -> 7.5, True -> true
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and v == int(v):
        return str(int(v))
    return str(v)


def same(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300)
    return a == b


def cases_of(sweep):
    """(name, index, {key: value}) of every case, in the sweep's order (further seeds last in
    each column's seed list, as the sweep lists them)."""
    vary = sweep.get("vary", {})
    keys = list(vary)
    lists = []
    for k in keys:
        vals = list(vary[k])
        if k == "setup.seed":
            vals += [s for s in sweep.get("further_seeds", []) if s not in vals]
        lists.append(vals)
    for i, combo in enumerate(itertools.product(*lists)):
        name = "_".join(f"{k.split('.')[-1]}-{label(v)}" for k, v in zip(keys, combo))
        yield name, i, dict(zip(keys, combo))


def main():
    args = sys.argv[1:]
    results = None
    if "--results" in args:
        k = args.index("--results")
        if k + 1 >= len(args):
            fail("--results needs a folder")
        results = args[k + 1]
        del args[k:k + 2]
    if len(args) != 3:
        sys.exit(__doc__.strip().splitlines()[2])
    sweep_path, run_dir, case = args
    sweep = load_toml(sweep_path)
    if results is None:
        if "results" not in sweep:
            fail(f"'{sweep_path}' has no `results` folder; give --results DIR")
        results = os.path.join(os.path.dirname(sweep_path), sweep["results"])
    results = os.path.normpath(results)

    match = [c for c in cases_of(sweep) if c[0] == case]
    if not match:
        names = [c[0] for c in cases_of(sweep)]
        fail(f"'{case}' is not a case of '{sweep_path}' (its cases are e.g. {names[0]} ... {names[-1]})")
    name, index, values = match[0]
    dest = os.path.join(results, name)
    if os.path.exists(os.path.join(dest, "summary.json")):
        fail(f"case '{name}' is already in '{results}'")

    for f in ("summary.json", "series.csv", "config.toml"):
        if not os.path.exists(os.path.join(run_dir, f)):
            fail(f"'{run_dir}' is not a finished run (no {f})")
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    row = flatten(load_toml(os.path.join(run_dir, "config.toml")))
    for k, v in ADDED_KEYS.items():
        row.setdefault(k, v)

    # the case's config: a finished case's, with this case's varied values
    template = None
    for other, _, _ in cases_of(sweep):
        p = os.path.join(results, other, "config.toml")
        if os.path.exists(p) and os.path.exists(os.path.join(results, other, "sweep_case.json")):
            with open(os.path.join(results, other, "sweep_case.json")) as f:
                if json.load(f).get("action") != "adopted":
                    template = p
                    break
    if template is None:
        fail(f"no case of '{sweep_path}' run by the sweep is in '{results}' to take its config from")
    want = flatten(load_toml(template))
    for k, v in ADDED_KEYS.items():
        want.setdefault(k, v)
    want.update(values)

    for key in sorted(set(want) | set(row)):
        if key == "run.t_end" or key.split(".")[0] in VALIDATION_ONLY:
            continue
        if key not in row or key not in want:
            fail(f"config key '{key}' is in {'the case' if key in want else 'the run'} only")
        if not same(row[key], want[key]):
            fail(f"config key '{key}' = {row[key]!r} in '{run_dir}', {want[key]!r} in case '{name}'")
    t_end, t_case = row["run.t_end"], want["run.t_end"]
    if t_end > t_case:
        fail(f"run.t_end = {t_end} in '{run_dir}' is past the case's {t_case}")
    if summary.get("at_rest") is not True:
        fail(f"'{run_dir}' did not come to rest by its run.t_end = {t_end} tau_c, so it is not the case's "
             f"run to {t_case} tau_c")
    rest = summary.get("at_rest_t_tc")
    if not isinstance(rest, (int, float)) or rest > t_end:
        fail(f"'{run_dir}' has no at_rest_t_tc within its t_end (at_rest_t_tc = {rest!r})")

    tmp = dest + ".part"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    for f in ("summary.json", "series.csv", "config.toml"):
        shutil.copyfile(os.path.join(run_dir, f), os.path.join(tmp, f))
    overrides = [f"{k}={label(v)}" for k, v in sweep.get("set", {}).items()] + \
                [f"{k}={label(v)}" for k, v in values.items()]
    record = {"index": index, "case": name, "action": "adopted", "from": os.path.normpath(run_dir),
              "note": f"the same config with run.t_end = {t_end}: at rest at {rest:.2f} tau_c",
              "rank": 0, "exit_code": 0, "wall_seconds": summary.get("wall_seconds"),
              "overrides": overrides}
    with open(os.path.join(tmp, "sweep_case.json"), "w") as f:
        json.dump(record, f, indent=2)
        f.write("\n")
    shutil.rmtree(dest, ignore_errors=True)
    os.rename(tmp, dest)
    print(f"{dest}: adopted from {run_dir} (at rest at {rest:.2f} tau_c)")


if __name__ == "__main__":
    main()
