#!/usr/bin/env python3
"""Writes simulated office-desk scenes in the KTH-3D-TOTAL XML format that
`anchoring import-kth` reads (docs/features/kth-desk-scenes.md): a few desks,
each used by one person and annotated over several sessions, the kind of
small real-format dataset a user brings.

    scripts/make_desk_scenes.py --seed 11 --out desks/
    anchoring import-kth desks/ --out desks.dataset

The layouts follow what office desks commonly look like, not any measured
data: a desk belongs to a user with a handedness and a way of working (a
monitor and keyboard, a laptop, or a laptop beside a monitor), perhaps a
second screen and a desk lamp in a back corner; each session moves the
objects a little, and mugs, pens and the mouse come and go. The table frame
has x along the desk's length, y from the user's edge (0) to the back, and
z = 0 on the table top; an object's pose is the corner of its box at local
(0, 0) with its length along yaw, as the KTH files have it. Box sizes carry
the spread of hand annotation. No recogniser's confidences are written: the
format has none.
"""
import argparse
import math
import os
import random

SESSIONS = ["morning", "afternoon"]


SIZE_NOISE = [1.0]  # scales every relative size spread (--size-noise)


def jitter(rng, value, rel):
    return max(0.005, rng.gauss(value, rel * SIZE_NOISE[0] * value))


def box(rng, name, cx, cy, size, yaw, z=0.0):
    """An object whose footprint centre is (cx, cy); size = (length, width, height)."""
    length, width, height = size
    c, s = math.cos(yaw), math.sin(yaw)
    # Corner at local (0, 0): centre - R(yaw) (length/2, width/2).
    x = cx - (c * length / 2 - s * width / 2)
    y = cy - (s * length / 2 + c * width / 2)
    return {"name": name, "x": x, "y": y, "z": z, "yaw": yaw, "size": (length, width, height)}


def desk_profile(rng, index):
    style = rng.choices(["monitor", "laptop", "laptop+monitor"], weights=[0.65, 0.15, 0.2])[0]
    return {
        "name": f"{500 + index}" + (f"-{rng.choice(['ana', 'bo', 'chen', 'dara', 'eli', 'finn'])}" if rng.random() < 0.5 else ""),
        "length": rng.uniform(1.2, 1.8),
        "width": rng.uniform(0.7, 0.9),
        "right_handed": rng.random() < 0.85,
        "style": style,
        "second_screen": rng.random() < 0.3,
        "lamp": rng.random() < 0.5,
        "lamp_left": rng.random() < 0.5,
        "mug_rate": rng.uniform(0.3, 0.9),
        "pen_rate": rng.uniform(0.2, 1.5),
        "seat": rng.uniform(0.4, 0.6),
        "monitor_size": (rng.uniform(0.45, 0.62), rng.uniform(0.16, 0.24), rng.uniform(0.35, 0.5)),
    }


def scene(rng, desk):
    L, W = desk["length"], desk["width"]
    x0 = desk["seat"] * L + rng.gauss(0, 0.05)
    hand = 1.0 if desk["right_handed"] else -1.0
    objects = []
    # The main display and the input device in front of the user.
    if desk["style"] in ("monitor", "laptop+monitor") and rng.random() < 0.97:
        size = tuple(jitter(rng, v, 0.08) for v in desk["monitor_size"])
        objects.append(box(rng, "Monitor", x0 + rng.gauss(0, 0.05), W - 0.2 + rng.gauss(0, 0.04), size,
                           rng.gauss(0, 0.1), z=rng.uniform(0.0, 0.06)))
    if desk["style"] == "monitor":
        if rng.random() < 0.95:
            kb = box(rng, "Keyboard", x0 + rng.gauss(0, 0.05), 0.2 + rng.gauss(0, 0.05),
                     (jitter(rng, 0.44, 0.06), jitter(rng, 0.15, 0.08), jitter(rng, 0.03, 0.2)), rng.gauss(0, 0.08))
            objects.append(kb)
        mouse_x = x0 + hand * (0.32 + rng.gauss(0, 0.05))
        mouse_y = 0.2 + rng.gauss(0, 0.06)
    else:
        # A laptop in front of the user, or beside the monitor.
        if desk["style"] == "laptop":
            lx, ly = x0 + rng.gauss(0, 0.05), 0.3 + rng.gauss(0, 0.05)
        else:
            lx, ly = x0 - hand * (0.5 + rng.gauss(0, 0.06)), 0.35 + rng.gauss(0, 0.06)
        if rng.random() < 0.95:
            objects.append(box(rng, "Laptop", lx, ly, (jitter(rng, 0.34, 0.06), jitter(rng, 0.24, 0.06),
                                                       jitter(rng, 0.22, 0.15)), rng.gauss(0, 0.15)))
        if desk["style"] == "laptop+monitor" and rng.random() < 0.7:
            objects.append(box(rng, "Keyboard", x0 + rng.gauss(0, 0.05), 0.2 + rng.gauss(0, 0.05),
                               (jitter(rng, 0.44, 0.06), jitter(rng, 0.15, 0.08), jitter(rng, 0.03, 0.2)),
                               rng.gauss(0, 0.08)))
        mouse_x = (x0 if desk["style"] == "laptop+monitor" else lx) + hand * (0.3 + rng.gauss(0, 0.06))
        mouse_y = 0.25 + rng.gauss(0, 0.07)
    if rng.random() < (0.9 if desk["style"] != "laptop" else 0.6):
        objects.append(box(rng, "Mouse", mouse_x, mouse_y,
                           (jitter(rng, 0.11, 0.08), jitter(rng, 0.06, 0.1), jitter(rng, 0.04, 0.15)),
                           rng.gauss(0, 0.3)))
    if desk["second_screen"] and rng.random() < 0.9:
        side = -hand if rng.random() < 0.7 else hand
        objects.append(box(rng, "Screen", x0 + side * (0.55 + rng.gauss(0, 0.05)), W - 0.25 + rng.gauss(0, 0.05),
                           (jitter(rng, 0.55, 0.1), jitter(rng, 0.2, 0.15), jitter(rng, 0.38, 0.1)),
                           -side * rng.uniform(0.1, 0.5), z=rng.uniform(0.0, 0.06)))
    if desk["lamp"] and rng.random() < 0.9:
        corner_x = 0.12 if desk["lamp_left"] else L - 0.12
        objects.append(box(rng, "Lamp", corner_x + rng.gauss(0, 0.04), W - 0.12 + rng.gauss(0, 0.04),
                           (jitter(rng, 0.22, 0.25), jitter(rng, 0.18, 0.25), jitter(rng, 0.45, 0.2)),
                           rng.uniform(-math.pi, math.pi)))
    # Mugs and pens come and go.
    mugs = sum(rng.random() < desk["mug_rate"] for _ in range(2 if rng.random() < 0.2 else 1))
    for _ in range(mugs):
        objects.append(box(rng, "Mug", x0 + hand * rng.uniform(0.3, 0.65), rng.uniform(0.1, 0.55),
                           (jitter(rng, 0.09, 0.1), jitter(rng, 0.09, 0.1), jitter(rng, 0.1, 0.1)),
                           rng.uniform(-math.pi, math.pi)))
    pens = 0
    while rng.random() < desk["pen_rate"] / (1 + desk["pen_rate"]) and pens < 4:
        pens += 1
        objects.append(box(rng, "Pen", x0 + rng.uniform(-0.5, 0.5), rng.uniform(0.05, 0.45),
                           (jitter(rng, 0.14, 0.08), jitter(rng, 0.012, 0.15), jitter(rng, 0.012, 0.15)),
                           rng.uniform(-math.pi, math.pi)))
    # Keep the poses near the table (boxes may overhang, as lamps and monitors do).
    for o in objects:
        o["x"] = min(max(o["x"], -0.1), L)
        o["y"] = min(max(o["y"], -0.1), W)
    return objects


def numbered(objects):
    seen = {}
    for o in objects:
        seen[o["name"]] = seen.get(o["name"], 0) + 1
        o["label"] = o["name"] if seen[o["name"]] == 1 else f"{o['name']}{seen[o['name']]}"
    return objects


def write_scene(path, desk, objects):
    lines = ['<?xml version="1.0" encoding="utf-8"?>', "<scenario>", "   <type>desk</type>",
             f"   <annotatedFrom>{os.path.basename(path)[:-4]}.pcd</annotatedFrom>", "   <dimensions>",
             f"      <length>{desk['length']:.4f}</length>", f"      <width>{desk['width']:.4f}</width>",
             "   </dimensions>", "   <allObjects>", f"      <numberOfObjects>{len(objects)}</numberOfObjects>"]
    for o in objects:
        length, width, height = o["size"]
        lines += ["      <object>", f"         <name>{o['label']}</name>", "         <pose>",
                  f"            <x>{o['x']:.4f}</x>", f"            <y>{o['y']:.4f}</y>",
                  f"            <z>{o['z']:.4f}</z>", "            <roll>0</roll>", "            <pitch>0</pitch>",
                  f"            <yaw>{o['yaw']:.4f}</yaw>", "         </pose>", "         <dimensions>",
                  f"            <length>{length:.4f}</length>", f"            <width>{width:.4f}</width>",
                  f"            <height>{height:.4f}</height>", "         </dimensions>", "         <indices/>",
                  "      </object>"]
    lines += ["   </allObjects>", "</scenario>", ""]
    with open(path, "w", encoding="utf-8") as out:
        out.write("\n".join(lines))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--out", required=True, help="directory for the scene files (created)")
    parser.add_argument("--desks", type=int, default=6)
    parser.add_argument("--scenes", type=int, default=7, help="sessions per desk")
    parser.add_argument("--size-noise", type=float, default=1.0,
                        help="scale of the box sizes' spread (annotation noise and model variety; 2 doubles it)")
    args = parser.parse_args()
    if args.desks < 1 or args.scenes < 1:
        parser.error("--desks and --scenes must be at least 1")
    if not (0 <= args.size_noise <= 10):
        parser.error("--size-noise must lie in [0, 10]")
    SIZE_NOISE[0] = args.size_noise
    rng = random.Random(args.seed)
    os.makedirs(args.out, exist_ok=True)
    names = set()
    for d in range(args.desks):
        desk = desk_profile(rng, d)
        while desk["name"] in names:
            desk["name"] += "x"
        names.add(desk["name"])
        for s in range(args.scenes):
            day = 1 + s // 2
            path = os.path.join(args.out, f"{desk['name']}-{day:02d}-03-14-{SESSIONS[s % 2]}.xml")
            objects = numbered(scene(rng, desk))
            if objects:
                write_scene(path, desk, objects)


if __name__ == "__main__":
    main()
