#!/usr/bin/env python3
"""Write the colormap tables of assets/colormaps/ (256 rows "r,g,b", 0-255, low to high).

viridis: the degree-6 polynomial fit of matplotlib's viridis by Matt Zucker
  (shadertoy.com/view/WlfXRN), max error about 0.01 in each channel.
rdbu: ColorBrewer RdBu with 11 classes, reversed (blue low, white centre, red high),
  interpolated linearly in sRGB; diverging, for signed quantities centred on zero.
Run from the repository root: tools/make_colormaps.py
"""
import os

VIRIDIS = [
    (0.2777273272234177, 0.005407344544966578, 0.3340998053353061),
    (0.1050930431085774, 1.404613529898575, 1.384590162594685),
    (-0.3308618287255563, 0.214847559468213, 0.09509516302823659),
    (-4.634230498983486, -5.799100973351585, -19.33244095627987),
    (6.228269936347081, 14.17993336680509, 56.69055260068105),
    (4.776384997670288, -13.74514537774601, -65.35303263337234),
    (-5.435455855934631, 4.645852612178535, 26.3124352495832),
]
RDBU = ["053061", "2166ac", "4393c3", "92c5de", "d1e5f0", "f7f7f7",
        "fddbc7", "f4a582", "d6604d", "b2182b", "67001f"]


def clamp8(v):
    return max(0, min(255, int(round(255.0 * v))))


def viridis(t):
    out = []
    for ch in range(3):
        acc = 0.0
        for c in reversed(VIRIDIS):
            acc = acc * t + c[ch]
        out.append(clamp8(acc))
    return out


def rdbu(t):
    pts = [[int(h[i:i + 2], 16) / 255.0 for i in (0, 2, 4)] for h in RDBU]
    x = t * (len(pts) - 1)
    k = min(int(x), len(pts) - 2)
    f = x - k
    return [clamp8(pts[k][c] * (1 - f) + pts[k + 1][c] * f) for c in range(3)]


def main():
    os.makedirs("assets/colormaps", exist_ok=True)
    for name, fn in (("viridis", viridis), ("rdbu", rdbu)):
        with open(f"assets/colormaps/{name}.csv", "w") as f:
            f.write(f"# {name}: 256 rows r,g,b (0-255), low to high; written by tools/make_colormaps.py\n")
            for i in range(256):
                f.write(",".join(str(v) for v in fn(i / 255.0)) + "\n")


if __name__ == "__main__":
    main()
