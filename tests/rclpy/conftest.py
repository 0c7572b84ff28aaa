"""Real ROS 2 beside our nodes: pytest with rclpy on rmw_fastrtps_cpp (Jazzy, from pip:
launch_scripts/ros_setup.sh), run by launch_scripts/test.sh after the cargo tests as
`. target/ros_ws/env.sh; python -m pytest tests/rclpy`.

Our nodes are the release binaries (target/release), each test on its own ROS domain.
"""
import fcntl
import os
import pathlib
import signal
import subprocess
import tempfile
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release"
TABLE1 = ROOT / "config" / "ito2017_table1.yaml"
# Domains of their own (the cargo tests take 101..220), 221..232 in turns that every pytest
# process on this machine shares through a locked counter file, as the cargo tests do: a
# run right after another does not start on the domain the last one just left.
DOMAINS = range(221, 233)


def new_domain():
    path = pathlib.Path(tempfile.gettempdir()) / "balance_stack_rclpy_domains"
    with open(path, "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        f.seek(0)
        text = f.read().strip()
        turn = int(text) % len(DOMAINS) if text.isdigit() else 0
        f.seek(0)
        f.truncate()
        f.write(str((turn + 1) % len(DOMAINS)))
    return DOMAINS[turn]


class Graph:
    """Our nodes as processes on one domain, their logs in `dir`; stopped with SIGINT."""

    def __init__(self, domain, directory):
        self.domain, self.dir, self.procs = domain, pathlib.Path(directory), {}

    def env(self):
        e = dict(os.environ, ROS_DOMAIN_ID=str(self.domain))
        return e

    def spawn(self, name, *ros_args, config=TABLE1):
        """Starts node binary `name`; a second one of the same binary is `name#2`, ..."""
        exe = BIN / name
        assert exe.exists(), f"{exe} is missing: cargo build --release --bins first"
        key, n = name, 1
        while key in self.procs:
            n += 1
            key = f"{name}#{n}"
        log = open(self.dir / f"{key}.log", "w")
        args = [str(exe), "--ros-args", "--params-file", str(config), *ros_args]
        p = subprocess.Popen(args, cwd=ROOT, env=self.env(), stdout=subprocess.DEVNULL, stderr=log)
        self.procs[key] = p
        return p

    def log(self, name):
        path = self.dir / f"{name}.log"
        return path.read_text() if path.exists() else ""

    def logs(self):
        return "\n".join(f"--- {n}\n" + "\n".join(self.log(n).splitlines()[-15:]) for n in self.procs)

    def stop(self, name, timeout=10.0):
        p = self.procs[name]
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        return p.returncode

    def stop_all(self):
        for n in list(self.procs):
            self.stop(n)


@pytest.fixture
def graph(tmp_path):
    g = Graph(new_domain(), tmp_path)
    yield g
    g.stop_all()


@pytest.fixture
def ros_node(graph):
    """An rclpy node on the graph's domain (its own context)."""
    import rclpy
    from rclpy.context import Context
    ctx = Context()
    rclpy.init(context=ctx, domain_id=graph.domain)
    node = rclpy.create_node("pytest_peer", context=ctx)
    yield node
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def spin_until(node, predicate, timeout):
    """Spins `node` until `predicate()` holds or `timeout` s pass; returns whether it held."""
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=node.context)
    ex.add_node(node)
    end = time.monotonic() + timeout
    try:
        while time.monotonic() < end:
            if predicate():
                return True
            ex.spin_once(timeout_sec=0.02)
        return predicate()
    finally:
        ex.remove_node(node)


def call(node, client, request, timeout):
    """Calls `client` with `request`; returns (response or None, seconds taken)."""
    t0 = time.monotonic()
    future = client.call_async(request)
    spin_until(node, future.done, timeout)
    return (future.result() if future.done() else None), time.monotonic() - t0


def fast_dds_count(node, kind, topic):
    """How many endpoints of `kind` ("publisher" or "subscriber") on `topic` Fast DDS's own
    graph lists now."""
    return {"publisher": node.count_publishers, "subscriber": node.count_subscribers}[kind](topic)


def assert_fast_dds_discovered(node, publishers=(), subscribers=(), counted=None):
    """Fails, naming them, when Fast DDS's own graph (what rclpy's rmw knows from its
    discovery) lacks one of our endpoints: `publishers`/`subscribers` are (topic, expected
    count) pairs, counted now or, for a ("publisher" or "subscriber", topic) key in
    `counted`, the most that was seen while the graph ran.

    Checked before what the test measures, so that a discovery failure is reported as one:
    until rustdds patch 0006 (every sample carries a source timestamp) Fast DDS acknowledged
    some of our SEDP announcements and never listed their endpoints, in 1 run in 4 to 10
    (docs/interop.md, "Fast DDS missed some of our endpoints")."""
    counted = counted or {}
    missing = []
    for kind, pairs in [("publisher", publishers), ("subscriber", subscribers)]:
        for t, n in pairs:
            have = counted.get((kind, t), fast_dds_count(node, kind, t))
            if have < n:
                missing.append(f"{kind} of {t} ({have} of {n})")
    assert not missing, "Fast DDS did not discover our " + ", ".join(missing) + " (docs/interop.md)"
