#!/usr/bin/env python3
"""Opens a GIF with Pillow (a reader that shares no code with ours) and prints one JSON
object: its size, frame count and delays, and per frame how many pixels are near each
colour the animation draws with (the links blue, the push magenta, the support green).

Usage: gif_frames.py FILE.gif
"""
import json
import sys

from PIL import Image, ImageSequence

COLOURS = {"blue": (0, 0, 255), "magenta": (255, 0, 255), "green": (0, 255, 0)}


def near(px, c):
    return all(abs(a - b) < 40 for a, b in zip(px, c))


def main():
    im = Image.open(sys.argv[1])
    out = {"size": list(im.size), "frames": 0, "durations": [], "pixels": {k: [] for k in COLOURS}}
    for frame in ImageSequence.Iterator(im):
        out["frames"] += 1
        out["durations"].append(frame.info.get("duration"))
        rgb = frame.convert("RGB")
        data = list(rgb.getdata())
        for name, c in COLOURS.items():
            out["pixels"][name].append(sum(1 for px in data if near(px, c)))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
