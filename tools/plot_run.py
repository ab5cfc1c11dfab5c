#!/usr/bin/python3
"""Load a runout run.h5 and plot the normalized runout against t/tau_c.

Usage: tools/plot_run.py RUN_DIR_OR_H5 [--out FILE.png]

Needs only python3-h5py and python3-matplotlib (Debian). The schema is in docs/run-h5.md:
/series/<column> holds one value per series row, /frames/NNNNNN one saved snapshot.
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="run directory or its run.h5")
    ap.add_argument("--out", help="PNG to write (default: RUN_DIR/runout.png)")
    args = ap.parse_args()
    path = os.path.join(args.run, "run.h5") if os.path.isdir(args.run) else args.run
    if not os.path.exists(path):
        sys.exit(f"plot_run.py: no run file '{path}'")
    with h5py.File(path, "r") as f:
        t = f["series/t_over_tau_c"][:]
        runout = f["series/runout_normalized"][:]
        config = f["config"][()].decode()
        frames = sorted(f["frames"].keys())
        last = f["frames"][frames[-1]] if frames else None
        print(f"{path}: {len(t)} series rows, {len(frames)} frames, version {f['config'].attrs['version'].decode()}")
        if last is not None:
            print(f"last frame: t = {last.attrs['t_over_tau_c']:.2f} tau_c, {last['particles/x'].shape[0]} grains")
    submerged = "enabled = true" in config.split("[fluid]")[1].split("[")[0] if "[fluid]" in config else False
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t, runout, label="submerged" if submerged else "dry")
    ax.set_xlabel(r"$t / \tau_c$")
    ax.set_ylabel(r"$(L_f - L_i) / L_i$")
    ax.grid(alpha=0.3)
    ax.legend()
    out = args.out or os.path.join(os.path.dirname(path), "runout.png")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
