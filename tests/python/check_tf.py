#!/usr/bin/env python3
"""Checks the robot-state topics of a recorded bag the way a viewer would use them, with
readers that share no code with ours (rosbags for the bag, ElementTree for the URDF,
numpy for the transforms), and prints one JSON object of what it found.

- /robot_description: the URDF text, equal to the file.
- /tf_static with /tf (frames without a prefix, the state estimator's): at every /tf
  message the tree is the URDF's (each joint's parent -> child once, the root link
  hanging from `world`), so every link is reachable from `world`; at a few stamps each
  link's world placement, composed here from the transforms, is compared with
  robot_probe's forward kinematics at the joint values of /joint_states of that stamp
  (and the base pose the tree carries).
- With --csv (a multibody run's trajectory.csv): the simulator's ground truth, frames
  under --prefix, compared the same way with robot_probe at the true joint values and
  base pose of the CSV row of that stamp; and its /markers against /sim/robot_state.

Usage: check_tf.py BAG URDF ROBOT_PROBE [--csv trajectory.csv] [--prefix ground_truth/]
"""
import argparse
import csv
import json
import pathlib
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
from rosbags.highlevel import AnyReader


def stamp_ns(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def quat_matrix(x, y, z, w):
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def homogeneous(t):
    m = np.eye(4)
    r = t.rotation
    m[:3, :3] = quat_matrix(r.x, r.y, r.z, r.w)
    m[:3, 3] = [t.translation.x, t.translation.y, t.translation.z]
    return m


def read(bag):
    out = {"description": [], "static": [], "tf": [], "joint_states": {}, "markers": [], "truth": {},
           "law_markers": [], "status": {}}
    with AnyReader([bag]) as reader:
        for conn, _t, raw in reader.messages():
            if conn.topic not in ("/robot_description", "/tf_static", "/tf", "/joint_states",
                                  "/markers", "/sim/robot_state", "/controller/markers",
                                  "/controller/status"):
                continue
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/robot_description":
                out["description"].append(msg.data)
            elif conn.topic == "/tf_static":
                out["static"].extend(msg.transforms)
            elif conn.topic == "/tf":
                out["tf"].append(msg.transforms)
            elif conn.topic == "/markers":
                out["markers"].append(msg.markers)
            elif conn.topic == "/sim/robot_state":
                out["truth"][stamp_ns(msg.header)] = msg
            elif conn.topic == "/controller/markers":
                out["law_markers"].append(msg.markers)
            elif conn.topic == "/controller/status":
                out["status"][stamp_ns(msg.header)] = msg
            else:
                out["joint_states"][stamp_ns(msg.header)] = dict(zip(msg.name, msg.position))
    return out


def urdf_tree(path):
    root = ET.parse(path).getroot()
    links = [l.get("name") for l in root.findall("link")]
    joints = {}
    for j in root.findall("joint"):
        joints[j.find("child").get("link")] = (j.find("parent").get("link"), j.get("type"))
    roots = [l for l in links if l not in joints]
    return links, joints, roots


def tree_of(transforms, prefix, skip):
    """child -> (parent, 4x4) of the frames under `prefix` (and `world`) but not under
    `skip`, and the stamps of those transforms."""
    edges, stamps = {}, set()
    for t in transforms:
        child, parent = t.child_frame_id, t.header.frame_id
        if not child.startswith(prefix) or not (parent == "world" or parent.startswith(prefix)):
            continue
        if skip and (child.startswith(skip) or parent.startswith(skip)):
            continue
        child = child[len(prefix):]
        parent = parent if parent == "world" else parent[len(prefix):]
        edges.setdefault(child, []).append((parent, homogeneous(t.transform)))
        stamps.add(stamp_ns(t.header))
    return edges, stamps


def placements(edges):
    """World placement of every frame reachable from `world`."""
    world, todo = {"world": np.eye(4)}, True
    while todo:
        todo = False
        for child, [(parent, m)] in ((c, e) for c, e in edges.items() if len(e) == 1):
            if child not in world and parent in world:
                world[child] = world[parent] @ m
                todo = True
    return world


def probe(robot_probe, urdf, links, q, base):
    args = [robot_probe, str(urdf), "--frames", ",".join(links)]
    for name, value in q.items():
        args += ["--q", f"{name}={float(value)!r}"]
    if base is not None:
        args += ["--base", *[repr(float(v)) for v in base]]
    out = subprocess.run(args, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["frames"]


def compare(world, frames):
    pos = rot = 0.0
    for name, f in frames.items():
        m = world[name]
        pos = max(pos, float(np.abs(m[:3, 3] - np.array(f["position"])).max()))
        rot = max(rot, float(np.abs(m[:3, :3] - np.array(f["rotation"])).max()))
    return pos, rot


def base_of(m):
    """x y z qx qy qz qw of a 4x4 rotation and translation."""
    r = m[:3, :3]
    w = np.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    if w > 1e-3:
        x, y, z = (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)
    else:  # a half-turn: from the largest diagonal entry
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        v = np.zeros(3)
        v[i] = np.sqrt(max(0.0, 1 + r[i, i] - r[j, j] - r[k, k])) / 2
        v[j] = (r[j, i] + r[i, j]) / (4 * v[i])
        v[k] = (r[k, i] + r[i, k]) / (4 * v[i])
        w = (r[k, j] - r[j, k]) / (4 * v[i])
        x, y, z = v
    return [*m[:3, 3], x, y, z, w]


def check_tree(messages, static, prefix, skip, links, joints, roots, samples, reference):
    """The trees of every message; world placements against robot_probe at `samples`
    stamps (first, middle, last) with `reference(stamp, world)` -> (q, base or None)."""
    report = {"messages": 0, "bad_trees": [], "unreachable": [], "compared": 0,
              "max_position_error": 0.0, "max_rotation_error": 0.0, "stamps": []}
    static_edges, _ = tree_of(static, prefix, skip)
    mine = []
    for transforms in messages:
        edges, stamps = tree_of(transforms, prefix, skip)
        if edges:
            mine.append((edges, stamps))
    report["messages"] = len(mine)
    for k, (edges, stamps) in enumerate(mine):
        all_edges = {c: list(e) for c, e in static_edges.items()}
        for c, e in edges.items():
            all_edges.setdefault(c, []).extend(e)
        want = {c: p for c, (p, _t) in joints.items()}
        want.update({r: "world" for r in roots})
        got = {c: [p for p, _m in e] for c, e in all_edges.items()}
        if len(stamps) != 1 or got != {c: [p] for c, p in want.items()}:
            report["bad_trees"].append({"message": k, "stamps": sorted(stamps),
                                        "extra": sorted(set(got) - set(want)),
                                        "missing": sorted(set(want) - set(got))})
            continue
        world = placements(all_edges)
        missing = [l for l in links if l not in world]
        if missing:
            report["unreachable"].append({"message": k, "links": missing})
            continue
        if k in samples(len(mine)):
            stamp = next(iter(stamps))
            q, base = reference(stamp, world)
            err = compare(world, probe(args.robot_probe, args.urdf, links, q, base))
            report["compared"] += 1
            report["stamps"].append(stamp)
            report["max_position_error"] = max(report["max_position_error"], err[0])
            report["max_rotation_error"] = max(report["max_rotation_error"], err[1])
    return report


def check_markers(arrays, truth):
    """The simulator's markers against its ground truth of the same stamp
    (/sim/robot_state): each array clears first (DELETEALL), the CoM sphere is at the
    CoM, the support polygon is closed, and the push is drawn exactly while the truth
    has one."""
    report = {"messages": len(arrays), "namespaces": set(), "max_com_error": 0.0,
              "open_polygons": 0, "push_drawn_without_push": 0, "push_missing": 0,
              "deleteall_first": 0, "stamps_without_truth": 0}
    for markers in arrays:
        if markers and markers[0].action == 3:
            report["deleteall_first"] += 1
        by_ns = {}
        for m in markers[1:]:
            report["namespaces"].add(m.ns)
            by_ns.setdefault(m.ns, []).append(m)
        stamp = stamp_ns(markers[-1].header)
        g = truth.get(stamp)
        if g is None:
            report["stamps_without_truth"] += 1
            continue
        com = by_ns["com"][0].pose.position
        err = max(abs(com.x - g.com.x), abs(com.y - g.com.y), abs(com.z - g.com.z))
        report["max_com_error"] = max(report["max_com_error"], err)
        for poly in by_ns.get("support_polygon", []):
            a, b = poly.points[0], poly.points[-1]
            if (a.x, a.y, a.z) != (b.x, b.y, b.z) or len(poly.points) < 4:
                report["open_polygons"] += 1
        pushing = (g.push_force.x, g.push_force.y, g.push_force.z) != (0.0, 0.0, 0.0)
        drawn = "push" in by_ns
        report["push_drawn_without_push"] += int(drawn and not pushing)
        report["push_missing"] += int(pushing and not drawn)
    report["namespaces"] = sorted(report["namespaces"])
    return report


def check_law_markers(arrays, status):
    """The full-body law's markers against its status of the same stamp: the desired CoP
    sphere at the status's desired CoP (integrator_state[3:5], x and y), in the frame
    of the kinematic state the law answered."""
    report = {"messages": len(arrays), "frames": set(), "max_cop_error": 0.0, "stamps_without_status": 0}
    for markers in arrays:
        by_ns = {m.ns: m for m in markers[1:]}
        report["frames"].update(m.header.frame_id for m in markers)
        s = status.get(stamp_ns(markers[0].header))
        if s is None or len(s.integrator_state) < 5:
            report["stamps_without_status"] += 1
            continue
        cop = by_ns["desired_cop"].pose.position
        err = max(abs(cop.x - s.integrator_state[3]), abs(cop.y - s.integrator_state[4]))
        report["max_cop_error"] = max(report["max_cop_error"], err)
    report["frames"] = sorted(report["frames"])
    return report


def main():
    bag = read(args.bag)
    links, joints, roots = urdf_tree(args.urdf)
    fixed_root = not any(
        t.child_frame_id in roots and t.header.frame_id == "world" for m in bag["tf"] for t in m
    )
    samples = lambda n: {0, n // 2, n - 1}
    report = {
        "links": len(links),
        "description_count": len(bag["description"]),
        "description_equal": bool(bag["description"]) and bag["description"][-1] == pathlib.Path(args.urdf).read_text(),
        "static_transforms": len(bag["static"]),
        "fixed_root": fixed_root,
    }

    def estimate_ref(stamp, world):
        q = bag["joint_states"][stamp]
        return q, None if fixed_root else base_of(world[roots[0]])

    report["estimate"] = check_tree(bag["tf"], bag["static"], "", args.prefix, links, joints, roots, samples, estimate_ref)
    if args.csv:
        with open(args.csv, newline="") as f:
            rows = {round(float(r["t"]) * 1e9): r for r in csv.DictReader(f)}

        def truth_ref(stamp, _world):
            r = rows[stamp]
            q = {k[2:]: float(v) for k, v in r.items() if k.startswith("q_")}
            return q, [float(r[c]) for c in ("base_x", "base_y", "base_z", "qx", "qy", "qz", "qw")]

        report["markers"] = check_markers(bag["markers"], bag["truth"])
        report["law_markers"] = check_law_markers(bag["law_markers"], bag["status"])
        report["truth"] = check_tree(bag["tf"], [], args.prefix, None, links, joints, roots, samples, truth_ref)
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("bag", type=pathlib.Path)
    parser.add_argument("urdf", type=pathlib.Path)
    parser.add_argument("robot_probe")
    parser.add_argument("--csv")
    parser.add_argument("--prefix", default="ground_truth/")
    args = parser.parse_args()
    main()
