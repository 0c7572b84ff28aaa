"""sim_py/rclpy_sim.py, the planar simulator as a real rclpy node on Fast DDS, closes the
lockstep Table 1 loop with our estimators and controller, and its trajectory is the one
sim_robot computes, bit for bit, over every step."""
import csv
import json
import subprocess
import sys

from conftest import BIN, ROOT, TABLE1, new_domain

DURATION = "15.0"


def rows(path, columns):
    with open(path) as f:
        return [tuple(float(r[c]) for c in columns) for r in csv.DictReader(f)]


def test_rclpy_simulator_closes_the_loop_bit_identical_to_sim_robot(graph, tmp_path):
    # The reference: our own simulator with the same nodes, on its own domain.
    ref_csv = tmp_path / "sim_robot.csv"
    for n in ["cop_estimator", "state_estimator", "balance_controller"]:
        graph.spawn(n)
    sim = subprocess.run(
        [str(BIN / "sim_robot"), "--ros-args", "--params-file", str(TABLE1),
         "-p", f"sim_robot:duration:={DURATION}", "-p", f"sim_robot:output_csv:={ref_csv}"],
        cwd=ROOT, env=graph.env(), capture_output=True, text=True, timeout=240)
    assert sim.returncode == 0, sim.stderr[-3000:] + graph.logs()
    graph.stop_all()

    # The same nodes beside the rclpy simulator, on a fresh domain.
    graph.domain = new_domain()
    graph.procs.clear()
    for n in ["cop_estimator", "state_estimator", "balance_controller"]:
        graph.spawn(n)
    out_csv = tmp_path / "rclpy_sim.csv"
    py = subprocess.run(
        [sys.executable, str(ROOT / "sim_py" / "rclpy_sim.py"), "--duration", DURATION,
         "--slope", "0.1", "--csv", str(out_csv)],
        cwd=ROOT, env=graph.env(), capture_output=True, text=True, timeout=240)
    assert py.returncode == 0, py.stderr[-3000:] + graph.logs()
    summary = json.loads(py.stdout.strip().splitlines()[-1])
    assert summary["tipped_at"] is None
    assert summary["steps"] == 15000

    ours = rows(out_csv, ["t", "theta", "theta_dot", "tau"])
    ref = rows(ref_csv, ["t", "theta", "theta_dot", "tau"])
    assert len(ours) == len(ref) == 15001
    # The times agree to their 9 printed digits; the state and the torque bit for bit: the
    # same equations, the same RK4, the same torques from our controller.
    assert all(abs(a[0] - b[0]) < 1e-9 for a, b in zip(ours, ref))
    first_diff = next((k for k, (a, b) in enumerate(zip(ours, ref)) if a[1:] != b[1:]), None)
    assert first_diff is None, f"step {first_diff}: rclpy {ours[first_diff]} vs sim_robot {ref[first_diff]}"
    assert abs(ours[-1][1] + 0.1) < 1e-4, f"theta(15 s) = {ours[-1][1]}, expected -alpha = -0.1"


def test_an_rclpy_controller_drives_sim_robot(graph, tmp_path):
    """The other direction: sim_robot alone, an rclpy node (its own law, not ours) answering
    each step; the simulator's state equals the Python model's under the same law."""
    peer = subprocess.Popen([sys.executable, str(ROOT / "sim_py" / "rclpy_controller.py"), "2000", "0.1"],
                            cwd=ROOT, env=graph.env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out_csv = tmp_path / "sim_robot.csv"
    sim = subprocess.run(
        [str(BIN / "sim_robot"), "--ros-args", "--params-file", str(TABLE1),
         "-p", "sim_robot:duration:=2.0", "-p", f"sim_robot:output_csv:={out_csv}",
         # The one controller the robot obeys, named from rclpy's own ros_discovery_info.
         "-p", "sim_robot:commander:=rclpy_controller"],
        cwd=ROOT, env=graph.env(), capture_output=True, text=True, timeout=120)
    out, err = peer.communicate(timeout=60)
    assert sim.returncode == 0, sim.stderr[-3000:] + err[-2000:]
    assert peer.returncode == 0, err[-3000:]
    v = json.loads(out.strip().splitlines()[-1])
    last = rows(out_csv, ["t", "theta"])[-1]
    assert v["last_step"] == 2000 and v["steps_seen"] == 2001, v
    assert abs(last[0] - 2.0) < 1e-12
    assert abs(last[1] - v["predicted_theta"]) < 1e-9, (last, v)
    assert v["last_theta"] == last[1]
    assert v["predicted_theta"] > 0.05, v  # not the ankle law's answer


def test_rclpy_simulator_in_realtime_beside_our_realtime_nodes(graph):
    """rclpy_sim.py on the wall clock at 1 kHz beside our nodes in realtime: it balances,
    and reports the rate rclpy reaches and the steps whose command was late."""
    for n in ["cop_estimator", "state_estimator", "balance_controller"]:
        graph.spawn(n, "-p", "balance_controller:mode:=realtime")
    py = subprocess.run(
        [sys.executable, str(ROOT / "sim_py" / "rclpy_sim.py"), "--duration", "5.0", "--slope", "0.1", "--realtime"],
        cwd=ROOT, env=graph.env(), capture_output=True, text=True, timeout=120)
    assert py.returncode == 0, py.stderr[-3000:] + graph.logs()
    v = json.loads(py.stdout.strip().splitlines()[-1])
    rt = v["realtime"]
    print(f"rclpy_sim realtime: {rt['steps_per_s']:.0f} steps/s, {rt['misses']} of {v['steps']} steps "
          f"without their command, {rt['rephased']} late ticks rephased")
    assert v["tipped_at"] is None and v["steps"] == 5000, v
    # Table 1 settles to -alpha within 3 s; late commands only delay the loop.
    assert abs(v["final_theta"] + 0.1) < 0.01, v
