#!/usr/bin/python3
"""Figures and a short report of a runout sweep: tools/plot_sweep.py SWEEP_OUT [--out DIR]

Reads SWEEP_OUT/sweep.json (written by `runout sweep`) and each case's series.csv (or the
/series group of its run.h5, with h5py, when there is no series.csv) and summary.json, and writes PNG figures equivalent to Figures 3-9 of Wang, Hosseini & Kumar
plus report.md (tables, figures, which of the paper's findings hold in this sweep) into
SWEEP_OUT (or --out). A figure whose metric no case has is skipped with a note.

Needs matplotlib (Debian: python3-matplotlib; scripts/deps installs it, and python3-h5py). The shebang names
Debian's interpreter, which is the one those packages install into.

Volumes: the paper's "cm^3" are read as 2D areas in mm^2 (DESIGN.md), so a column of
0.01 m^2 is the paper's "10,000".
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SLOPE_MARKERS = ["x", "s", "o", "^", "v", "D", "P", "*"]


# ---------------------------------------------------------------------------- reading
def read_series(path):
    """series.csv as a dict of column -> list of floats (None when unreadable)."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError:
        return None
    if len(rows) < 2:
        return None
    cols = {name: [] for name in rows[0]}
    for row in rows[1:]:
        for name, v in zip(rows[0], row):
            try:
                cols[name].append(float(v))
            except ValueError:
                cols[name].append(math.nan)
    return cols


def read_h5_series(path):
    """/series/* of a run.h5 (DESIGN.md section 5) as a dict of column -> list, if readable."""
    if not os.path.exists(path):
        return None
    try:
        import h5py  # Debian: python3-h5py
        with h5py.File(path, "r") as f:
            if "series" not in f:
                return None
            return {k: [float(x) for x in f["series"][k][()]] for k in f["series"]}
    except Exception as e:  # an unreadable or foreign file: fall back to nothing
        print(f"plot_sweep: {path}: {e}", file=sys.stderr)
        return None


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def froude_column(series):
    """The densimetric Froude column of a series (not the paper's printed form), if any."""
    if not series:
        return None
    names = [n for n in series if n.lower().startswith("froude")]
    names = [n for n in names if "printed" not in n and "paper" not in n] or names
    return names[0] if names else None


def load(sweep_dir):
    top = read_json(os.path.join(sweep_dir, "sweep.json"))
    if top is None:
        sys.exit(f"plot_sweep: no readable sweep.json in {sweep_dir} (run `runout sweep` or `--collect` first)")
    cases = []
    for c in top.get("cases", []):
        d = os.path.join(sweep_dir, c["dir"])
        summary = read_json(os.path.join(d, "summary.json")) or {}
        series = read_series(os.path.join(d, "series.csv")) or read_h5_series(os.path.join(d, "run.h5"))
        metrics = dict(c.get("metrics", {}))
        for k, v in summary.items():
            if metrics.get(k) is None:
                metrics[k] = v
        others = {k: v for k, v in c.get("values", {}).items()
                  if k not in ("bed.slope_deg", "fluid.enabled") and not k.startswith("column.")}
        # the same case with another deposit: averaged over in the findings
        setting = {k: v for k, v in others.items() if k != "setup.seed"}
        cases.append({
            "index": c["index"], "name": c["case"], "dir": d, "status": c.get("status"),
            "slope": float(c.get("slope_deg", summary.get("slope_deg", 0.0))),
            "fluid": bool(c.get("fluid", summary.get("fluid", False))),
            "volume": float(c.get("volume_m2", 0.0)),
            "other": ", ".join(f"{k}={v}" for k, v in sorted(others.items())),
            "setting": ", ".join(f"{k}={v}" for k, v in sorted(setting.items())),
            "metrics": metrics, "series": series, "wall": c.get("wall_seconds"),
            "seed": c.get("values", {}).get("setup.seed"),
        })
    return top, cases


# ---------------------------------------------------------------------------- helpers
def vol_label(v):
    """A volume in m^2 as the paper names it (mm^2, read as its cm^3)."""
    return f"{v * 1e6:,.0f} mm²"


def vol_k(v):
    return v * 1e6 / 1e3  # in 10^3 mm^2


def num(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def metric(c, key):
    v = c["metrics"].get(key)
    return float(v) if num(v) else None


def done(cases):
    return [c for c in cases if c["status"] == "done"]


def sorted_unique(xs):
    return sorted(set(xs))


def colours(n):
    cmap = plt.get_cmap("viridis")
    return [cmap(0.1 + 0.8 * i / max(1, n - 1)) for i in range(n)]


def fmt(x, digits=3):
    return "" if x is None else f"{x:.{digits}g}"


def over_deposits(cs, key):
    """(mean, min, max, n) of a metric over cases that differ only in their deposit, or None."""
    v = [metric(c, key) for c in cs]
    v = [x for x in v if x is not None]
    return (mean(v), min(v), max(v), len(v)) if v else None


def by_column(cs, key, fluid, along):
    """For cases of one state: {group: [(x, mean, min, max, n)]} over the deposits of each
    (slope, volume), grouped by the other of the two (along = "slope" or "volume") and by
    the sweep's other settings: {(group, setting): points}."""
    other = "volume" if along == "slope" else "slope"
    cells = {}
    for c in cs:
        if c["fluid"] == fluid:
            cells.setdefault((c[other], c["setting"], c[along]), []).append(c)
    out = {}
    for (g, setting, x), group in sorted(cells.items()):
        m = over_deposits(group, key)
        if m:
            out.setdefault((g, setting), []).append((x,) + m)
    return out


def errorbar(ax, pts, xf=lambda x: x, **kw):
    """Means with min-max bars over deposits."""
    xs = [xf(p[0]) for p in pts]
    ys = [p[1] for p in pts]
    lo = [p[1] - p[2] for p in pts]
    hi = [p[3] - p[1] for p in pts]
    ax.errorbar(xs, ys, yerr=[lo, hi], capsize=3, **kw)


# ---------------------------------------------------------------------------- figures
def save(fig, out, name):
    """Lay out, write out/name as PNG, close; the path written."""
    fig.tight_layout()
    path = os.path.join(out, name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def deposit_band(g):
    """The runout series of cases that differ only in their deposit, on the first one's
    times: (t, min, mean, max), each series held at its last value after it ends (at rest)."""
    t = max((c["series"]["t_over_tau_c"] for c in g), key=len)
    cols = []
    for c in g:
        ts, rs = c["series"]["t_over_tau_c"], c["series"]["runout_normalized"]
        k, col = 0, []
        for ti in t:
            while k + 1 < len(ts) and ts[k + 1] <= ti + 1e-9:
                k += 1
            col.append(rs[k])
        cols.append(col)
    rows = list(zip(*cols))
    return t, [min(r) for r in rows], [mean(r) for r in rows], [max(r) for r in rows]


def fig3_runout_time(cases, out):
    """Runout against t/tau_c per slope, dry and submerged, one colour per volume."""
    cs = [c for c in done(cases) if c["series"] and "runout_normalized" in c["series"]]
    if not cs:
        return None, "no case has a series.csv with runout_normalized"
    slopes = sorted_unique(c["slope"] for c in cs)
    vols = sorted_unique(c["volume"] for c in cs)
    col = dict(zip(vols, colours(len(vols))))
    ncol = min(2, len(slopes))
    nrow = math.ceil(len(slopes) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.4 * ncol, 4.2 * nrow), squeeze=False, sharey=True)
    for ax, s in zip(axes.flat, slopes):
        groups = {}
        for c in (c for c in cs if c["slope"] == s):
            groups.setdefault((c["volume"], c["fluid"], c["setting"]), []).append(c)
        for (v, fluid, setting), g in sorted(groups.items()):
            label = f"{vol_label(v)} {'submerged' if fluid else 'dry'}" + (f" ({setting})" if setting else "")
            t, lo, mid, hi = deposit_band(g)
            ls = "--" if fluid else "-"
            if len(g) > 1:
                ax.fill_between(t, lo, hi, color=col[v], alpha=0.18, lw=0)
                label += f", mean of {len(g)} deposits"
            ax.plot(t, mid, ls=ls, color=col[v], lw=1.4, label=label)
        ax.set_title(f"$\\theta$ = {s:g}$^\\circ$")
        ax.set_xlabel("$t/\\tau_c$")
        ax.set_ylabel("$(L_f - L_i)/L_i$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    for ax in list(axes.flat)[len(slopes):]:
        ax.set_visible(False)
    fig.suptitle("Runout evolution (solid: dry, dashed: submerged; bands: the range over deposits)")
    return save(fig, out, "fig3_runout_time.png"), None


def fig4_final_runout(cases, out):
    """Final normalized runout against slope, one line per volume, dry and submerged."""
    cs = [c for c in done(cases) if metric(c, "final_runout_normalized") is not None]
    if not cs:
        return None, "no finished case has final_runout_normalized"
    vols = sorted_unique(c["volume"] for c in cs)
    col = dict(zip(vols, colours(len(vols))))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for fluid in (False, True):
        for (v, setting), pts in by_column(cs, "final_runout_normalized", fluid, "slope").items():
            errorbar(ax, pts, ls="--" if fluid else "-", marker="s" if fluid else "o", color=col[v],
                     label=f"{vol_label(v)} {'submerged' if fluid else 'dry'}" + (f" ({setting})" if setting else ""))
    ax.set_xlabel("slope angle $\\theta$ (deg)")
    ax.set_ylabel("final $(L_f - L_i)/L_i$")
    ax.set_title("Final runout against slope (solid: dry, dashed: submerged;\nmean over deposits, bars: their range)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return save(fig, out, "fig4_final_runout.png"), None


def differences(cases):
    """(slope, volume, setting) -> (mean submerged minus mean dry, the larger of the two
    ranges over deposits, deposits) of the finished cases."""
    g = seed_groups(cases)
    out = {}
    for (s, v, fluid, setting), wet in g.items():
        dry = g.get((s, v, False, setting))
        if not fluid or not dry:
            continue
        w = [metric(c, "final_runout_normalized") for c in wet]
        d = [metric(c, "final_runout_normalized") for c in dry]
        out[(s, v, setting)] = (mean(w) - mean(d), max(max(w) - min(w), max(d) - min(d)), min(len(w), len(d)))
    return out


def fig5_difference(cases, thresholds, out, intervals=None):
    """Submerged minus dry final runout (means over deposits) as bubbles over (slope, volume),
    with the threshold curve and its bootstrap interval."""
    diffs = differences(cases)
    if not diffs:
        return None, "no slope/volume has both a finished dry and submerged case"
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    dmax = max(abs(d[0]) for d in diffs.values()) or 1.0
    for (s, v, _), (d, spread, n) in diffs.items():
        ax.scatter([s], [vol_k(v)], s=40 + 1200 * abs(d) / dmax, color="tab:red" if d > 0 else "tab:blue",
                   alpha=0.55, edgecolors="k", linewidths=0.5)
        txt = f"{d:+.3f}" + (f"\nspread {spread:.3f}, {n} dep." if n > 1 else "\n1 deposit")
        ax.annotate(txt, (s, vol_k(v)), fontsize=6.5, ha="center", va="center")
    todo = sorted({(c["slope"], c["volume"]) for c in cases} - {(s, v) for s, v, _ in diffs})
    if todo:
        ax.scatter([t[0] for t in todo], [vol_k(t[1]) for t in todo], marker="x", color="grey", s=25,
                   label="not yet both twins")
    tp = sorted((t["slope_deg"], t["threshold_volume_m2"]) for t in thresholds
                if num(t.get("threshold_volume_m2")))
    if tp:
        ax.plot([p[0] for p in tp], [vol_k(p[1]) for p in tp], "-", color="red", lw=2,
                label="threshold volume (submerged runs further above)")
    for s, b in sorted((intervals or {}).items()):
        if b and b.get("lo") is not None:
            hi = b["hi"] if b["hi"] is not None else b["largest"]
            ax.plot([s, s], [vol_k(b["lo"]), vol_k(hi)], color="red", lw=5, alpha=0.25,
                    solid_capstyle="butt")
    if intervals:
        ax.plot([], [], color="red", lw=5, alpha=0.25, label="its 90 % bootstrap interval over deposits")
    ax.scatter([], [], color="tab:red", alpha=0.55, label="submerged further")
    ax.scatter([], [], color="tab:blue", alpha=0.55, label="dry further")
    ax.legend(fontsize=7)
    ax.set_xlabel("slope angle $\\theta$ (deg)")
    ax.set_ylabel("volume ($10^3$ mm$^2$, the paper's cm$^3$)")
    ax.set_title("Final runout, submerged minus dry, means over deposits\n(bubble size: |difference|)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.margins(0.2)
    return save(fig, out, "fig5_difference.png"), None


def fig_metric_vs_volume(cases, key, ylabel, title, fname, out, fluids=(True,)):
    """A scalar metric against volume, one line per slope (and state)."""
    cs = [c for c in done(cases) if c["fluid"] in fluids and metric(c, key) is not None]
    if not cs:
        return None, f"no finished case has {key} in summary.json"
    slopes = sorted_unique(c["slope"] for c in cs)
    col = dict(zip(slopes, colours(len(slopes))))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for fluid in fluids:
        for (s, setting), pts in by_column(cs, key, fluid, "volume").items():
            i = slopes.index(s)
            lab = f"$\\theta$ = {s:g}$^\\circ$" + ("" if len(fluids) == 1 else (" submerged" if fluid else " dry"))
            lab += f" ({setting})" if setting else ""
            errorbar(ax, pts, xf=vol_k, ls="--" if (fluid and len(fluids) > 1) else "-",
                     marker=SLOPE_MARKERS[i % len(SLOPE_MARKERS)], color=col[s], label=lab)
    ax.set_xlabel("volume ($10^3$ mm$^2$, the paper's cm$^3$)")
    ax.set_ylabel(ylabel)
    ax.set_title(title + "\n(mean over deposits, bars: their range)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save(fig, out, fname), None


def fig8_froude(cases, out):
    """Densimetric Froude number of the front against t/tau_c, submerged, per slope."""
    cs = [c for c in done(cases) if c["fluid"] and froude_column(c["series"])]
    if not cs:
        return None, "no submerged case has a Froude column in series.csv"
    slopes = sorted_unique(c["slope"] for c in cs)
    vols = sorted_unique(c["volume"] for c in cs)
    col = dict(zip(vols, colours(len(vols))))
    ncol = min(2, len(slopes))
    nrow = math.ceil(len(slopes) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.4 * ncol, 4.2 * nrow), squeeze=False, sharey=True)
    for ax, s in zip(axes.flat, slopes):
        for c in sorted((c for c in cs if c["slope"] == s), key=lambda c: c["volume"]):
            name = froude_column(c["series"])
            ax.plot(c["series"].get("t_over_tau_c"), c["series"][name], color=col[c["volume"]], lw=1.3,
                    label=vol_label(c["volume"]))
        ax.axhline(0.4, color="k", ls=":", lw=1, label="0.4 (hydroplaning, Harbitz 2003)")
        ax.set_title(f"$\\theta$ = {s:g}$^\\circ$")
        ax.set_xlabel("$t/\\tau_c$")
        ax.set_ylabel("densimetric Froude number $F_{rd}$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(slopes):]:
        ax.set_visible(False)
    fig.suptitle("Froude number of the front (submerged)")
    return save(fig, out, "fig8_froude.png"), None


def fig9_hydro_force(cases, out):
    """Peak normalized hydrodynamic force against normalized free surface (submerged)."""
    cs = [c for c in done(cases) if c["fluid"] and metric(c, "hydro_force_peak_normalized") is not None
          and metric(c, "free_surface_normalized") is not None]
    if not cs:
        return None, "no submerged case has hydro_force_peak_normalized and free_surface_normalized"
    slopes = sorted_unique(c["slope"] for c in cs)
    vols = sorted_unique(c["volume"] for c in cs)
    col = dict(zip(vols, colours(len(vols))))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for i, s in enumerate(slopes):
        for c in (c for c in cs if c["slope"] == s):
            ax.scatter(metric(c, "free_surface_normalized"), metric(c, "hydro_force_peak_normalized"),
                       marker=SLOPE_MARKERS[i % len(SLOPE_MARKERS)], color=col[c["volume"]], s=50)
    for i, s in enumerate(slopes):
        ax.scatter([], [], marker=SLOPE_MARKERS[i % len(SLOPE_MARKERS)], color="grey", label=f"$\\theta$ = {s:g}$^\\circ$")
    for v in vols:
        ax.scatter([], [], marker="o", color=col[v], label=vol_label(v))
    ax.set_xlabel("free surface / volume, SA/V (1/m)")
    ax.set_ylabel("peak $F_{hydro}/F_G$ of the front")
    ax.set_title("Peak hydrodynamic force against free surface")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return save(fig, out, "fig9_hydro_force.png"), None


# ---------------------------------------------------------------------------- findings
def verdict(ok, total, what):
    """A finding holds only where it holds in every series of the sweep; else say where."""
    if total == 0:
        return "cannot be checked here"
    if ok == total:
        return f"holds (in all {total} {what})"
    if ok == 0:
        return f"does not hold (in none of {total} {what})"
    return f"does not hold: only in {ok} of {total} {what}"


def monotone(pts):
    ys = [y for _, y in sorted(pts)]
    return all(b >= a for a, b in zip(ys, ys[1:]))


def runout_at(c, t):
    s = c["series"]
    if not s or "t_over_tau_c" not in s:
        return None
    best = None
    for ti, ri in zip(s["t_over_tau_c"], s["runout_normalized"]):
        if ti <= t + 1e-9:
            best = ri
    return best


def seed_groups(cases):
    """(slope, volume, fluid, setting) -> the finished cases that differ only in setup.seed."""
    g = {}
    for c in done(cases):
        if metric(c, "final_runout_normalized") is not None:
            g.setdefault((c["slope"], c["volume"], c["fluid"], c["setting"]), []).append(c)
    return g


def mean(xs):
    return sum(xs) / len(xs)


def findings(cases, thresholds):
    """The paper's qualitative findings, each checked on the means over the deposits
    (setup.seed) of every case: one deposit alone differs from another by ~0.1 L_i."""
    groups = seed_groups(cases)
    final = {k: mean([metric(c, "final_runout_normalized") for c in cs]) for k, cs in groups.items()}
    spread = max((max(metric(c, "final_runout_normalized") for c in cs) - min(metric(c, "final_runout_normalized") for c in cs)
                  for cs in groups.values() if len(cs) > 1), default=None)
    deposits = sorted_unique(len(cs) for cs in groups.values())
    note = (f" (means over {'/'.join(str(n) for n in deposits)} deposits a case; largest spread between deposits "
            f"{spread:.3f})" if spread is not None else " (one deposit a case: the spread between deposits was not measured)")
    out = []
    def grows(along, held):
        """Series of the means along key index `along` with the indices `held` fixed: how
        many grow monotonically, of how many."""
        ok = tot = 0
        for h in sorted_unique(tuple(k[i] for i in held) for k in final):
            pts = [(k[along], r) for k, r in final.items() if tuple(k[i] for i in held) == h]
            if len(pts) >= 2:
                tot += 1
                ok += monotone(pts)
        return ok, tot
    # runout grows with volume (per slope, state and setting), and with slope (per volume)
    out.append(("The final runout grows with volume (each slope, dry and submerged)",
                verdict(*grows(1, (0, 2, 3)), "slope series") + note))
    out.append(("The final runout grows with slope angle (each volume, dry and submerged)",
                verdict(*grows(0, (1, 2, 3)), "volume series") + note))
    # submerged slower at first: less runout early on than dry, on the means over deposits
    ok = tot = 0
    detail = []
    for (s, v, f, st), wet in sorted(groups.items()):
        dry = groups.get((s, v, False, st))
        if not f or not dry:
            continue
        te = min(c["metrics"].get("t_end_tau_c") or 0 for c in wet + dry)
        t = min(2.0, 0.5 * te) if te else 1.0
        rd = [r for r in (runout_at(c, t) for c in dry) if r is not None]
        rw = [r for r in (runout_at(c, t) for c in wet) if r is not None]
        if not rd or not rw:
            continue
        tot += 1
        ok += mean(rw) < mean(rd)
        detail.append(f"{s:g} deg, {vol_label(v)}: dry {mean(rd):.3f}, submerged {mean(rw):.3f} at {t:.2g} tau_c")
    out.append(("Submerged columns run out more slowly at first (less runout than dry early on)",
                verdict(ok, tot, "pairs") + ("; " + "; ".join(detail) if detail and len(detail) <= 8 else "")))
    # threshold volume falls as slope grows: a threshold at every slope (submerged further
    # there and at every larger volume, by more than the deposits' spread) and falling
    tp = sorted((t["slope_deg"], t["threshold_volume_m2"]) for t in thresholds if num(t.get("threshold_volume_m2")))
    n = len(thresholds)
    unmeasured = any("not measured" in t.get("note", "") for t in thresholds)
    where = ", ".join(f"{s:g} deg: {vol_label(v)}" for s, v in tp)
    caveat = "; one deposit per case, so the spread between deposits was not measured" if unmeasured else ""
    all_vols = len(sorted_unique(c["volume"] for c in cases))
    complete = [t for t in thresholds if len(t.get("points", [])) == all_vols]
    if thresholds and len(complete) < n:
        txt = (f"undecided: {len(complete)} of {n} slopes have both twins at all {all_vols} volumes" +
               (f"; so far a threshold at {where}" if tp else "; no threshold reached so far") + caveat)
    elif thresholds and len(tp) < n:
        txt = f"does not hold: a threshold volume exists at {len(tp)} of {n} slopes" + (f" ({where})" if tp else "") + caveat
    elif len(tp) >= 2:
        falls = all(b[1] <= a[1] for a, b in zip(tp, tp[1:]))
        txt = ("holds" if falls else "does not hold (it does not fall)") + f" at all {n} slopes: " + where + caveat
    elif thresholds:
        txt = "cannot be checked here (one slope)"
    else:
        txt = "cannot be checked here (the sweep does not vary fluid.enabled and the column size)"
    out.append(("A threshold volume above which submerged runs further, falling as the slope grows", txt))
    return out


# ---------------------------------------------------------------------------- threshold
def threshold_rule(points):
    """The sweep's threshold volume (src/sweep/plan.cpp threshold_volume): the first volume
    from which on submerged minus dry exceeds the spread between deposits, interpolated
    linearly below it; +inf when not reached at the largest volume. points: (volume,
    difference, spread)."""
    p = sorted(points)
    k = len(p)
    while k > 0 and p[k - 1][1] > p[k - 1][2]:
        k -= 1
    if k == len(p):
        return math.inf
    if k == 0:
        return p[0][0]
    (v0, d0, s0), (v1, d1, s1) = p[k - 1], p[k]
    m0, m1 = d0 - s0, d1 - s1
    return v0 + (0.0 - m0) * (v1 - v0) / (m1 - m0)


def bootstrap_thresholds(cases, draws=4000, seed=1):
    """The threshold volume per slope with a 90 % percentile interval from resampling the
    deposits: each draw picks, at every volume, as many deposits as it has (with
    replacement, a deposit's dry and submerged twins together) and applies the sweep's rule
    to the draw's means and spreads. A draw that does not reach a threshold at the largest
    volume counts as above it. {slope: {...}} for the slopes whose every volume has both twins
    of at least two deposits; the others {slope: {"note": why}}."""
    import random
    rng = random.Random(seed)
    twins = {}  # slope -> volume -> seed -> {"dry": r, "wet": r}
    for c in done(cases):
        r = metric(c, "final_runout_normalized")
        if r is None or c["setting"] or c.get("seed") is None:
            continue
        twins.setdefault(c["slope"], {}).setdefault(c["volume"], {}).setdefault(c["seed"], {})[
            "wet" if c["fluid"] else "dry"] = r
    out = {}
    for slope, vols in sorted(twins.items()):
        paired = {v: [d for d in seeds.values() if "dry" in d and "wet" in d] for v, seeds in vols.items()}
        paired = {v: p for v, p in paired.items() if p}
        # volumes where a deposit has one twin only: the draws leave it out, the rule does not
        unpaired = {v: (len(paired[v]), len(vols[v])) for v in sorted(paired) if len(paired[v]) < len(vols[v])}
        if not paired:
            continue
        few = [v for v, p in paired.items() if len(p) < 2]
        if few:
            out[slope] = {"note": "one deposit with both twins at " + ", ".join(vol_label(v) for v in sorted(few)) +
                          ": no interval"}
            continue
        values = []
        for _ in range(draws):
            pts = []
            for v, p in paired.items():
                pick = [p[rng.randrange(len(p))] for _ in p]
                w, d = [x["wet"] for x in pick], [x["dry"] for x in pick]
                pts.append((v, mean(w) - mean(d), max(max(w) - min(w), max(d) - min(d))))
            values.append(threshold_rule(pts))
        values.sort()
        q = lambda f: values[min(len(values) - 1, int(f * len(values)))]
        fin = lambda x: None if math.isinf(x) else x
        out[slope] = {"lo": fin(q(0.05)), "mid": fin(q(0.5)), "hi": fin(q(0.95)),
                      "reached": sum(1 for x in values if not math.isinf(x)) / len(values),
                      "largest": max(paired), "deposits": min(len(p) for p in paired.values()),
                      "volumes": len(paired), "draws": draws, "unpaired": unpaired}
    return out


def interval_text(b):
    if "note" in b:
        return b["note"]
    above = f"above {vol_label(b['largest'])}"
    lo = vol_label(b["lo"]) if b["lo"] is not None else above
    hi = vol_label(b["hi"]) if b["hi"] is not None else above
    return (f"90 % interval {lo} to {hi}" if lo != hi else f"90 % interval: {lo}") + \
        f"; reached in {100 * b['reached']:.0f} % of {b['draws']} draws ({b['volumes']} volume" \
        f"{'s' if b['volumes'] > 1 else ''}, " \
        f"at least {b['deposits']} deposits each)" + \
        "".join(f"; at {vol_label(v)} only the {n} of {m} deposits with both twins"
                for v, (n, m) in b.get("unpaired", {}).items())


# ---------------------------------------------------------------------------- report
def end_spread(c):
    """max - min of the runout over the last tau_c: how settled the final value is."""
    s = c["series"]
    if not s or "t_over_tau_c" not in s or "runout_normalized" not in s or not s["t_over_tau_c"]:
        return None
    t_end = s["t_over_tau_c"][-1]
    r = [ri for ti, ri in zip(s["t_over_tau_c"], s["runout_normalized"]) if ti >= t_end - 1.0 and math.isfinite(ri)]
    return max(r) - min(r) if r else None


def report(top, cases, figs, skipped, out, intervals):
    lines = [f"# Sweep `{top.get('name')}`", ""]
    lines.append(f"Base config `{os.path.basename(top.get('base', ''))}`; {top.get('total')} cases, "
                 f"{top.get('done')} done, {top.get('failed')} failed. Varied: " +
                 ", ".join(f"`{k}` = [{', '.join(map(str, v))}]" for k, v in top.get("vary", {}).items()) + ".")
    if top.get("set"):
        lines.append("Fixed: " + ", ".join(f"`{s}`" for s in top["set"]) + ".")
    lines += ["", "Volumes are 2D areas in mm^2, the paper's \"cm^3\" (DESIGN.md).", ""]
    lines += ["## Cases", "",
              "Spread: max - min of (L_f - L_i)/L_i over the last tau_c; large values mean the final value "
              "is one sample of a front that is still moving or of a measure that jumps.", "",
              "| case | slope (deg) | volume | state | status | final (L_f-L_i)/L_i | spread | t_end (tau_c) | wall (s) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for c in sorted(cases, key=lambda c: c["index"]):
        w = c["wall"]
        lines.append(f"| {c['name']} | {c['slope']:g} | {vol_label(c['volume'])} | "
                     f"{'submerged' if c['fluid'] else 'dry'} | {c['status']} | "
                     f"{fmt(metric(c, 'final_runout_normalized'), 4)} | {fmt(end_spread(c), 2)} | "
                     f"{fmt(metric(c, 't_end_tau_c'), 3)} | "
                     f"{'' if not num(w) else f'{w:.0f}'} |")
    # final runout: volumes x slopes
    cs = done(cases)
    slopes = sorted_unique(c["slope"] for c in cs)
    vols = sorted_unique(c["volume"] for c in cs)
    if cs:
        lines += ["", "## Final runout (L_f - L_i)/L_i, dry / submerged", "",
                  "Means over deposits, with their range and number in brackets.", "",
                  "| volume | " + " | ".join(f"{s:g} deg" for s in slopes) + " |",
                  "|---|" + "---|" * len(slopes)]
        def cell(group):
            m = over_deposits(group, "final_runout_normalized")
            if not m:
                return "-"
            return f"{m[0]:.3f}" + (f" ({m[1]:.3f}-{m[2]:.3f}, {m[3]})" if m[3] > 1 else "")
        for v in vols:
            cells = []
            for s in slopes:
                at = [c for c in cs if c["volume"] == v and c["slope"] == s and not c["setting"]]
                cells.append(cell([c for c in at if not c["fluid"]]) + " / " + cell([c for c in at if c["fluid"]]))
            lines.append(f"| {vol_label(v)} | " + " | ".join(cells) + " |")
    th = top.get("thresholds", [])
    if th:
        lines += ["", "## Threshold volume (smallest volume where submerged runs further than dry)", "",
                  "The sweep's rule on the means; the interval from resampling the deposits (bootstrap).", "",
                  "| slope (deg) | threshold volume | note | bootstrap over deposits |", "|---|---|---|---|"]
        for t in sorted(th, key=lambda t: t["slope_deg"]):
            v = t.get("threshold_volume_m2")
            b = intervals.get(float(t["slope_deg"]))
            lines.append(f"| {t['slope_deg']:g} | {vol_label(v) if num(v) else '-'} | {t.get('note', '')} | "
                         f"{interval_text(b) if b else '-'} |")
    lines += ["", "## The paper's findings in this sweep", ""]
    for claim, v in findings(cases, th):
        lines.append(f"- {claim}: **{v}**.")
    lines += ["", "## Figures", ""]
    for title, path in figs:
        lines.append(f"- {title}: ![{title}]({os.path.basename(path)})")
    for title, why in skipped:
        lines.append(f"- {title}: skipped ({why}).")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweep_out", help="a sweep's output folder (holds sweep.json)")
    ap.add_argument("--out", help="where figures and report.md go (default: the sweep folder)")
    a = ap.parse_args()
    out = a.out or a.sweep_out
    os.makedirs(out, exist_ok=True)
    top, cases = load(a.sweep_out)
    th = top.get("thresholds", [])
    intervals = bootstrap_thresholds(cases)
    jobs = [
        ("Figure 3, runout against t/tau_c", lambda: fig3_runout_time(cases, out)),
        ("Figure 4, final runout against slope", lambda: fig4_final_runout(cases, out)),
        ("Figure 5, submerged minus dry and the threshold volume", lambda: fig5_difference(cases, th, out, intervals)),
        ("Figure 6, excess pore pressure on the failure plane at 1 tau_c", lambda: fig_metric_vs_volume(
            cases, "excess_pore_pressure_shear_plane_1tc", "excess pore pressure $u/(\\gamma_w H_i)$",
            "Pore pressure along the failure plane at $t = \\tau_c$ (submerged)", "fig6_pore_pressure.png", out)),
        ("Figure 7, effective stress under the front at 4 tau_c", lambda: fig_metric_vs_volume(
            cases, "front_effective_stress_4tc", "vertical effective (contact) stress at the front (Pa)",
            "Front effective stress at $t = 4\\tau_c$", "fig7_front_stress.png", out, fluids=(False, True))),
        ("Figure 8, Froude number against t/tau_c", lambda: fig8_froude(cases, out)),
        ("Figure 9, peak hydrodynamic force against free surface", lambda: fig9_hydro_force(cases, out)),
    ]
    figs, skipped = [], []
    for title, f in jobs:
        path, why = f()
        if path:
            figs.append((title, path))
            print(f"plot_sweep: wrote {path}")
        else:
            skipped.append((title, why))
            print(f"plot_sweep: {title}: skipped ({why})")
    report(top, cases, figs, skipped, out, intervals)
    print(f"plot_sweep: wrote {os.path.join(out, 'report.md')}")


if __name__ == "__main__":
    main()
