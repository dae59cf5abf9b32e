#!/usr/bin/python3
"""Pixel statistics for the replay tests (numpy, and PIL to decode PNGs).

  image_stats.py moved A.png B.png XA,YA XB,YB
      A and B are screenshots at two instants; (XA, YA) and (XB, YB) the robot's centre in
      each (page pixels). Passes when the mean absolute difference of the two images in a
      box around each centre is large (the robot left one place and arrived at the other)
      and the images are identical in a box of the page's title (a static part), so the
      change is where the robot moved, not everywhere.
  image_stats.py frames A.rgb B.rgb W H
      A and B are raw rgb24 video frames of W x H; passes when they differ in the (x, y)
      view (the left part of the frame, below the header) by more than a threshold.
  image_stats.py colour IMAGE RRGGBB MIN MAX [X0,Y0,X1,Y1]
      IMAGE a PNG, or a raw rgb24 frame given as FILE.rgb:WxH; counts the pixels within 12
      levels per channel of the colour (in the box, default the whole image); passes when the
      count is in [MIN, MAX] (e.g. the believed ghost's purple drawn, or absent).
Prints the statistics; exits 1 when a check fails.
"""
import sys

import numpy as np
from PIL import Image


def read_png(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int32)


def box(img, x, y, half):
    h, w, _ = img.shape
    x, y = int(round(x)), int(round(y))
    return img[max(0, y - half):min(h, y + half), max(0, x - half):min(w, x + half)].astype(np.int32)


def main():
    mode = sys.argv[1]
    ok = True
    if mode == "moved":
        a, b = read_png(sys.argv[2]), read_png(sys.argv[3])
        pa = [float(v) for v in sys.argv[4].split(",")]
        pb = [float(v) for v in sys.argv[5].split(",")]
        if a.shape != b.shape:
            raise SystemExit(f"screenshots differ in size: {a.shape} {b.shape}")
        dist = np.hypot(pa[0] - pb[0], pa[1] - pb[1])
        at_a = np.abs(box(a, *pa, 10) - box(b, *pa, 10)).mean()
        at_b = np.abs(box(a, *pb, 10) - box(b, *pb, 10)).mean()
        title = np.abs(a[0:30, 0:300].astype(np.int32) - b[0:30, 0:300]).mean()
        whole = np.abs(a - b).mean()
        changed = (np.abs(a - b).max(axis=2) > 0).mean()
        print(f"robot moved {dist:.1f} px; mean |diff| at the start box {at_a:.1f}, at the end box "
              f"{at_b:.1f}, in the title {title:.2f}, whole page {whole:.2f} "
              f"({100 * changed:.2f} % of pixels changed)")
        ok = dist > 20 and at_a > 15 and at_b > 15 and title == 0 and changed < 0.5
    elif mode == "frames":
        w, h = int(sys.argv[4]), int(sys.argv[5])
        fa = np.fromfile(sys.argv[2], dtype=np.uint8).reshape(h, w, 3).astype(np.int32)
        fb = np.fromfile(sys.argv[3], dtype=np.uint8).reshape(h, w, 3).astype(np.int32)
        view = np.abs(fa[h // 10:int(h * 0.7), :int(w * 0.62)] - fb[h // 10:int(h * 0.7), :int(w * 0.62)])
        frac = (view.max(axis=2) > 40).mean()
        print(f"frames differ in {100 * frac:.2f} % of the (x, y) view's pixels (by more than 40 levels)")
        ok = frac > 0.001
    elif mode == "colour":
        path = sys.argv[2]
        if ".rgb:" in path:
            path, size = path.split(":")
            w, h = (int(v) for v in size.split("x"))
            img = np.fromfile(path, dtype=np.uint8).reshape(h, w, 3).astype(np.int32)
        else:
            img = read_png(path)
        want = np.array([int(sys.argv[3][i:i + 2], 16) for i in (0, 2, 4)])
        lo, hi = int(sys.argv[4]), int(sys.argv[5])
        if len(sys.argv) > 6:
            x0, y0, x1, y1 = (int(v) for v in sys.argv[6].split(","))
            img = img[y0:y1, x0:x1]
        n = int((np.abs(img - want).max(axis=2) <= 12).sum())
        print(f"{n} pixels of colour #{sys.argv[3]} (want {lo} to {hi})")
        ok = lo <= n <= hi
    else:
        raise SystemExit(f"unknown mode {mode}")
    if not ok:
        print("FAIL")
        sys.exit(1)


if __name__ == "__main__":
    main()
