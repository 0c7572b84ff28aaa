#!/usr/bin/env python3
"""What a colcon workspace needs of this repository, checked as far as can be without
ROS 2: every package.xml parsed and validated by catkin_pkg (the parser colcon uses),
format 3, the right build type; the launch files well-formed (XML parsed, Python
compiled and its Node(...) calls read from the AST); prints one JSON object with the
nodes each launch file starts, for the Rust test to compare with launch_scripts/experiment.sh.
"""
import ast
import json
import pathlib
import py_compile
import sys
import tempfile
import xml.etree.ElementTree as ET

from catkin_pkg.package import parse_package

ROOT = pathlib.Path(__file__).resolve().parents[2]


def packages():
    out = {}
    for xml in sorted(ROOT.glob("**/package.xml")):
        if any(p in xml.parts for p in ("target", ".venv", "out")):
            continue
        p = parse_package(str(xml))
        p.validate()
        build = [e.content for e in p.exports if e.tagname == "build_type"]
        out[p.name] = {"dir": str(xml.parent.relative_to(ROOT)), "format": p.package_format,
                       "build_type": build[0] if build else None,
                       "has_cargo_toml": (xml.parent / "Cargo.toml").exists(),
                       "exec_depends": sorted(d.name for d in p.exec_depends)}
    return out


def launch_xml(path):
    nodes = []
    for n in ET.parse(path).getroot().iter("node"):
        params = [p.get("name") for p in n.iter("param") if p.get("name")]
        files = [p.get("from") for p in n.iter("param") if p.get("from")]
        nodes.append({"pkg": n.get("pkg"), "exec": n.get("exec"), "name": n.get("name"),
                      "params": sorted(params), "param_files": len(files), "args": n.get("args")})
    return nodes


def launch_py(path):
    with tempfile.TemporaryDirectory() as d:  # no __pycache__ in the source tree
        py_compile.compile(str(path), cfile=str(pathlib.Path(d) / "x.pyc"), doraise=True)
    nodes = []
    for call in ast.walk(ast.parse(path.read_text())):
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "Node":
            kw = {k.arg: k.value for k in call.keywords}
            params, files = [], 0

            def collect(v):
                nonlocal files
                if isinstance(v, ast.BinOp):
                    collect(v.left), collect(v.right)
                elif isinstance(v, ast.List):
                    for e in v.elts:
                        collect(e)
                elif isinstance(v, ast.Dict):
                    params.extend(k.value for k in v.keys)
                elif isinstance(v, ast.Name) and v.id == "common":
                    collect(COMMON)
                elif isinstance(v, ast.Name):
                    files += 1
            if "parameters" in kw:
                collect(kw["parameters"])
            nodes.append({"pkg": kw["package"].value, "exec": kw["executable"].value,
                          "name": kw["name"].value, "params": sorted(params), "param_files": files})
    return nodes


COMMON = None


def main():
    global COMMON
    lp = ROOT / "bringup" / "launch" / "planar.launch.py"
    tree = ast.parse(lp.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", None) == "common":
            COMMON = node.value
    cmake = (ROOT / "bringup" / "CMakeLists.txt").read_text()
    print(json.dumps({
        "packages": packages(),
        "launch_xml": launch_xml(ROOT / "bringup" / "launch" / "planar.launch.xml"),
        "launch_py": launch_py(lp),
        "installs": [d for d in ("config", "urdf", "launch") if d in cmake],
    }))


if __name__ == "__main__":
    sys.exit(main())
