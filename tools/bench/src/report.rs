//! The benchmark report: Markdown tables from the measurements, each target with what
//! was measured and whether it is met.

use serde_json::{json, Value};

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn hist_row(label: &str, h: &Value) -> String {
    format!(
        "| {label} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |\n",
        h["count"],
        f(&h["p50_us"]),
        f(&h["p90_us"]),
        f(&h["p99_us"]),
        f(&h["p999_us"]),
        f(&h["max_us"])
    )
}

fn proc_stats<'a>(run: &'a Value, node: &str) -> &'a Value {
    &run["processes"][node]["stats"]
}

fn misses(run: &Value) -> (u64, u64, u64) {
    let c = &proc_stats(run, "sim_robot")["counters"];
    (
        c["deadline_misses"].as_u64().unwrap_or(0),
        c["steps"].as_u64().unwrap_or(0),
        c["deadline_misses_short_window"].as_u64().unwrap_or(0),
    )
}

fn lockstep_rate(run: &Value) -> f64 {
    let c = &proc_stats(run, "sim_robot")["counters"];
    let us = f(&c["run_wall_us"]);
    f(&c["steps"]) / (us * 1e-6)
}

fn latency_limit(v: &Value) -> String {
    match v.as_u64() {
        Some(us) => format!("idle wake-up latency ≤ {us} µs requested on CPU 0"),
        None => "no idle wake-up latency limit".into(),
    }
}

/// The simulator's late-tick policy of a run, and what it did.
fn overrun(policy: &Value, rephased: &Value, lag_ms: f64) -> String {
    match policy.as_str() {
        Some("catch_up") => "late ticks caught up (the grid kept)".into(),
        Some(p) => format!(
            "late ticks {p}d: {rephased} grid restarts, sim time {lag_ms:.1} ms behind the wall clock"
        ),
        None => "overrun policy not reported".into(),
    }
}

fn steal(v: &Value) -> String {
    v.as_f64()
        .map_or("not reported".into(), |ms| format!("{ms:.0} ms"))
}

/// A [`loop_summary`]'s latency and misses as table cells: p50 | p99 | p99.9 | misses.
fn loop_cells(l: &Value) -> String {
    format!(
        "{} | {} | {} | {:.3} % ({} of {})",
        l["loop_p50_us"],
        l["loop_p99_us"],
        l["loop_p999_us"],
        f(&l["percent"]),
        l["misses"],
        l["steps"]
    )
}

/// The DDS Security section: the estimators' graph unsecured and secured, back to back,
/// and the ratios (docs/security.md).
fn security(runs: &Value) -> String {
    let Some([plain, secured]) = runs.as_array().map(Vec::as_slice) else {
        return String::new();
    };
    let mut s = String::from(
        "## DDS Security: the estimators' graph unsecured and secured (not pinned, normal scheduler; AES-GCM on every topic)\n\n\
         | run | loop p50 [µs] | p99 [µs] | p99.9 [µs] | deadline misses | graph CPU [% of one core] | steal [ms] |\n|---|---|---|---|---|---|---|\n",
    );
    let row = |run: &Value| {
        let l = loop_summary(run);
        format!(
            "| {} | {} | {:.1} | {:.0} |\n",
            run["name"].as_str().unwrap_or(""),
            loop_cells(&l),
            f(&l["graph_cpu"]),
            f(&l["steal_ms"])
        )
    };
    s.push_str(&row(plain));
    s.push_str(&row(secured));
    let (a, b) = (loop_summary(plain), loop_summary(secured));
    let ratio = |k: &str| f(&b[k]) / f(&a[k]);
    s.push_str(&format!(
        "\nSecured / unsecured, same run: loop p50 × {:.2}, p99 × {:.2}, graph CPU × {:.2}.\n\n",
        ratio("loop_p50_us"),
        ratio("loop_p99_us"),
        ratio("graph_cpu")
    ));
    s
}

/// Our transport and loop against Cyclone DDS's round trip in the same sitting (issue
/// #22): the ratios, and with them the targets. Nothing (but a line saying so) without
/// ddsperf.
fn against_cyclone(all: &Value, target: &mut impl FnMut(&str, String, &str, bool)) -> String {
    let dp = &all["ddsperf"];
    let (Some(c50), Some(c99)) = (dp["p50_us"].as_f64(), dp["p99_us"].as_f64()) else {
        return format!(
            "\nCyclone `ddsperf`: {}\n\n",
            if dp["installed"] == true {
                format!("no round trip measured: {}", dp)
            } else {
                "not installed (Debian's cyclonedds-tools; launch_scripts/bench.sh installs it)"
                    .into()
            }
        );
    };
    let mut s = format!(
        "\n## Against Cyclone DDS (same sitting)\n\nCyclone `ddsperf ping 1000Hz size {}` / `pong`, {} s: round trip p50 {c50:.1} µs, p99 {c99:.1} µs (medians of its per-second reports; worst second's p99 {:.1} µs), {:.0} voluntary context switches a second in the pinging process.\n\n\
         | ours | p50 [µs] | p99 [µs] | p50 / Cyclone's p50 | p99 / Cyclone's p99 |\n|---|---|---|---|---|\n",
        dp["size"], dp["seconds"], f(&dp["p99_us_worst"]), f(&dp["voluntary_context_switches_per_s"])
    );
    let empty = Vec::new();
    // One row: ours (p50, p99) and its ratios to Cyclone's.
    let row = |s: &mut String, what: &str, a: f64, b: f64| {
        s.push_str(&format!(
            "| {what} | {a:.0} | {b:.0} | {:.1} | {:.1} |\n",
            a / c50,
            b / c99
        ));
    };
    let udp = &all["udp"]["round_trip_us"];
    if !udp.is_null() {
        row(
            &mut s,
            "raw UDP round trip, two processes (the floor: no middleware)",
            f(&udp["p50_us"]),
            f(&udp["p99_us"]),
        );
    }
    for p in all["pingpong"].as_array().unwrap_or(&empty) {
        let h = &p["round_trip_us"];
        let (a, b) = (f(&h["p50_us"]), f(&h["p99_us"]));
        let qos = p["qos"].as_str().unwrap_or("");
        row(
            &mut s,
            &format!("rustdds ping-pong round trip, {qos}"),
            a,
            b,
        );
        if qos == "reliable" {
            target(
                "rustdds round trip p50 / Cyclone's (#22)",
                format!("{:.1}", a / c50),
                "≤ 2",
                a / c50 <= 2.0,
            );
            target(
                "rustdds round trip p99 / Cyclone's (#22)",
                format!("{:.1}", b / c99),
                "≤ 3",
                b / c99 <= 3.0,
            );
        }
    }
    let runs = all["realtime"]
        .as_array()
        .unwrap_or(&empty)
        .iter()
        .chain(all["security"].as_array().unwrap_or(&empty).first());
    for run in runs {
        let name = run["name"].as_str().unwrap_or("");
        let setup = match name {
            "realtime_sensors_pinned" => "the shipped (RT) set-up",
            "realtime_estimators_pinned" => "the estimators pipeline, RT set-up",
            "realtime_sensors_unpinned" => "the default set-up (unpinned, no RT)",
            "realtime_estimators_unpinned_unsecured" => "the estimators pipeline, default set-up",
            _ => continue,
        };
        let l = loop_summary(run);
        let (a, b) = (f(&l["loop_p50_us"]), f(&l["loop_p99_us"]));
        row(&mut s, &format!("loop, {setup} (`{name}`)"), a, b);
        if name.starts_with("realtime_estimators") {
            target(
                &format!("{name} loop p50 / Cyclone's round trip p50 (#22)"),
                format!("{:.1}", a / c50),
                "≤ 3",
                a / c50 <= 3.0,
            );
        }
    }
    s.push('\n');
    s
}

/// A histogram's p50 and p99 as one table cell, " p50 / p99 |".
fn p50_p99(h: &Value) -> String {
    format!(" {:.0} / {:.0} |", f(&h["p50_us"]), f(&h["p99_us"]))
}

/// Where a round trip's time goes (issue #22, item 1): our ping-pong's stages (pingpong.rs)
/// and every busy thread's CPU time and wake-ups per round trip, ours beside Cyclone's.
fn round_trip_breakdown(all: &Value) -> String {
    let empty = Vec::new();
    let pp = all["pingpong"].as_array().unwrap_or(&empty);
    if pp.iter().all(|p| p["stages"].is_null()) {
        return String::new();
    }
    let mut s = String::from(
        "## Where a round trip's time goes\n\nEach sample's source timestamp (taken in `write`), its receive timestamp (the receiving participant's event-loop thread parsing it) and the moment the node took it, per hop, in µs (p50 / p99):\n\n| stage |",
    );
    for p in pp {
        s.push_str(&format!(" {} |", p["qos"].as_str().unwrap_or("")));
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(pp.len()));
    s.push('\n');
    let names: Vec<&str> = pp
        .first()
        .and_then(|p| p["stages"].as_array())
        .map(|a| a.iter().filter_map(|st| st["stage"].as_str()).collect())
        .unwrap_or_default();
    for (i, name) in names.iter().enumerate() {
        s.push_str(&format!("| {name} |"));
        for p in pp {
            s.push_str(&p50_p99(&p["stages"][i]["us"]));
        }
        s.push('\n');
    }
    s.push_str("| the round trip |");
    for p in pp {
        s.push_str(&p50_p99(&p["round_trip_us"]));
    }
    s.push_str("\n\nEvery thread that ran, per round trip (the kernel's `schedstat` and context switches; every pinging thread sleeps until its ping is due):\n\n| process | thread | CPU [µs] | waiting for a CPU [µs] | wake-ups | preemptions |\n|---|---|---|---|---|---|\n");
    let mut rows = |who: &str, v: &Value| {
        for t in v.as_array().unwrap_or(&empty) {
            if f(&t["cpu_us"]) < 0.5 && f(&t["wakeups"]) < 0.05 {
                continue;
            }
            s.push_str(&format!(
                "| {who} | {} | {:.1} | {:.1} | {:.2} | {:.2} |\n",
                t["thread"].as_str().unwrap_or(""),
                f(&t["cpu_us"]),
                f(&t["runqueue_wait_us"]),
                f(&t["wakeups"]),
                f(&t["preemptions"])
            ));
        }
    };
    for p in pp {
        let q = p["qos"].as_str().unwrap_or("");
        rows(
            &format!("ours ({q}), ping"),
            &p["threads_per_round_trip"]["ping"],
        );
        rows(
            &format!("ours ({q}), echo"),
            &p["threads_per_round_trip"]["echo"],
        );
    }
    let udp = &all["udp"]["threads_per_round_trip"];
    rows("raw UDP, ping", &udp["ping"]);
    rows("raw UDP, echo", &udp["echo"]);
    let dp = &all["ddsperf"]["threads_per_round_trip"];
    rows("Cyclone ddsperf, ping", &dp["ping"]);
    rows("Cyclone ddsperf, pong", &dp["pong"]);
    s.push('\n');
    s
}

/// The noisy-peer section (issue #20, item 5): the shipped configuration alone and beside
/// each noisy peer, then secured alone and beside the flood, one run each in this
/// sitting, with each run's misses against the reference of the same security; each
/// peer's run is a target.
fn noisy(runs: &Value, target: &mut impl FnMut(&str, String, &str, bool)) -> String {
    let Some(runs) = runs.as_array().filter(|r| !r.is_empty()) else {
        return String::new();
    };
    let mut s = String::from(
        "## Beside a noisy peer (shipped configuration; the peer its own process, unpinned, normal scheduler)\n\n\
         | peer | peer's count | loop p50 [µs] | p99 [µs] | p99.9 [µs] | deadline misses | × the graph alone | graph CPU [% of one core] | steal [ms] |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let secured = |run: &Value| run["secured"].as_bool().unwrap_or(false);
    for run in runs {
        let l = loop_summary(run);
        let graph = if secured(run) { ", secured graph" } else { "" };
        // The reference: the run without a peer of the same security (the first run
        // when there is none).
        let alone = runs
            .iter()
            .find(|r| r["noise"].is_null() && secured(r) == secured(run))
            .map_or_else(|| loop_summary(&runs[0]), loop_summary);
        if let Some(noise) = run["noise"].as_str() {
            let pct = f(&l["percent"]);
            target(
                &format!("deadline misses beside the {noise} peer{graph}"),
                format!("{pct:.3} %"),
                "≤ 0.1 %",
                pct <= 0.1,
            );
        }
        let peer = match run["noise"].as_str() {
            None => "none (the graph alone)",
            Some("churn") => "churn: a participant joining every 100 ms",
            Some("flood") => "flood: 100 kHz of joint_commands from a stranger",
            Some("stalled") => "stalled: a best-effort reader of every loop topic that never reads",
            Some(other) => other,
        };
        s.push_str(&format!(
            "| {peer}{} | {} | {} | {:.1} | {:.1} | {:.0} |\n",
            if secured(run) {
                " (secured graph; the peer has no credentials)"
            } else {
                ""
            },
            l["noise_count"]
                .as_u64()
                .map_or("–".to_string(), |n| n.to_string()),
            loop_cells(&l),
            f(&l["percent"]) / f(&alone["percent"]).max(1e-3),
            f(&l["graph_cpu"]),
            f(&l["steal_ms"])
        ));
    }
    s.push_str("\nThe peer's count: participants that joined (churn), samples sent (flood), readers made (stalled). × the graph alone: against the run without a peer of the same security; its floor is 0.001 % for a reference run without misses. The secured graph runs every node in its enclave of the bench's keystore (docs/security.md): a stranger without credentials is never matched, so its samples never reach a node.\n\n");
    s
}

/// The humanoid's section (issue #22): Hyon's full-body law with the estimators as nodes
/// and composed into the controller, in lockstep and realtime, with its targets.
fn humanoid(
    runs: &Value,
    alone: &Value,
    target: &mut impl FnMut(&str, String, &str, bool),
) -> String {
    let Some(runs) = runs.as_array().filter(|r| !r.is_empty()) else {
        return String::new();
    };
    let mut s = String::from(
        "## The humanoid: Hyon's full-body law (config/hyon2007_push.yaml: 22 joints, 8 contact points, the 60 N chest push at 1 s)\n\n\
         `estimators`: the CoP and state estimators as their own nodes (the loop: the sensors, the CoP to the state estimator, the kinematic state, the command: four DDS hops); `sensors`: both composed into the controller from their sections of the same file (two hops; the estimator nodes still run, off the loop's path). Lockstep: the estimators on CPU 1 with `sensors`; realtime: the shipped set-up (everything on CPU 0, SCHED_FIFO, CPU 0 polling).\n\n\
         | run | loop p50 [µs] | p99 [µs] | p99.9 [µs] | deadline misses | steps/s | state estimate p50 / p99 [µs] | graph CPU [% of one core] | steal [ms] |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for run in runs {
        let l = loop_summary(run);
        let name = run["name"].as_str().unwrap_or("");
        let lockstep = run["mode"] == "lockstep";
        // The estimate's time where it runs on the loop's path: the controller's composed
        // estimator, or the state estimator node's compute (its publish included).
        let est = match run["inputs"].as_str() {
            Some("sensors") => &proc_stats(run, "balance_controller")["histograms"]["estimate"],
            _ => &proc_stats(run, "state_estimator")["histograms"]["compute"],
        };
        s.push_str(&format!(
            "| {name} | {} | {} |{} {:.1} | {:.0} |\n",
            loop_cells(&l),
            l["lockstep_steps_per_s"]
                .as_f64()
                .map_or("–".to_string(), |r| format!("{r:.0}")),
            p50_p99(est),
            f(&l["graph_cpu"]),
            f(&l["steal_ms"])
        ));
        let (p50, p99) = (f(&l["loop_p50_us"]), f(&l["loop_p99_us"]));
        if lockstep {
            target(
                &format!("{name}: loop p50 / p99"),
                format!("{p50:.0} / {p99:.0} µs"),
                "≤ 300 / ≤ 800 µs",
                p50 <= 300.0 && p99 <= 800.0,
            );
        } else {
            let pct = f(&l["percent"]);
            target(
                &format!("{name}: deadline misses at 1 kHz"),
                format!("{pct:.3} %"),
                "≤ 0.1 %",
                pct <= 0.1,
            );
        }
        let e99 = f(&est["p99_us"]);
        target(
            &format!("{name}: state estimate p99"),
            format!("{e99:.0} µs"),
            "≤ 50 µs",
            e99 <= 50.0,
        );
    }
    let e = &alone["estimate"];
    if e.is_object() {
        s.push_str(&format!(
            "\nThe estimate alone, in one process with nothing beside it (`bench estimate`, {} calls, the same estimator from the same file): p50 {:.0} µs, p99 {:.0} µs, p99.9 {:.0} µs.\n",
            e["count"],
            f(&e["p50_us"]),
            f(&e["p99_us"]),
            f(&e["p999_us"])
        ));
    }
    s.push_str("\nThe state estimate in the `estimators` runs is the node's whole answer (take, estimate, publish the 7.4 kB kinematic state and /tf); in the `sensors` runs it is the composed estimate alone (the CoP from load_cells, the floating-base kinematics), handed to the law in memory.\n\n");
    s
}

/// The simulator's tick alone, without DDS or a loop: the floor for the deadline misses.
fn timer_floor(v: &Value) -> String {
    let Some(runs) = v.as_array() else {
        return String::new();
    };
    let mut s = String::from(
        "## Timer floor: the simulator's tick alone (no DDS, no loop; CPU 0, the simulator's priority)\n\n\
         | run | ticks | lateness p50 | p99 | p99.9 | max [µs] | > 1 ms late | misses implied for a loop of 0 / 100 / 200 / 500 µs | steal |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        let h = &r["lateness"];
        let m: Vec<String> = r["implied_misses"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|x| format!("{:.3} %", f(&x["percent"])))
                    .collect()
            })
            .unwrap_or_default();
        s.push_str(&format!(
            "| SCHED_FIFO {}, {}, {} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.3} % | {} | {} |\n",
            if r["sched_fifo"] == true { "on" } else { "off" },
            latency_limit(&r["cpu_latency_us"]),
            overrun(&r["overrun"], &r["rephased_ticks"], f(&r["lag_ms"])),
            r["ticks"],
            f(&h["p50_us"]),
            f(&h["p99_us"]),
            f(&h["p999_us"]),
            f(&h["max_us"]),
            f(&r["late_over_1ms_percent"]),
            m.join(" / "),
            steal(&r["steal_ms"]),
        ));
    }
    s.push_str("\nA step is missed when the tick that publishes a step's sensors is so much later than the next tick that the command cannot arrive in between (`node_runtime::tick::implied_misses`): the misses implied here are what any loop on this tick would see at best. A rephased tick starts a new grid, so the next tick is a whole step after it (`node_runtime::tick::Overrun`).\n\n");
    s
}

/// A realtime run's loop figures in one line of JSON (`bench graph`).
pub fn loop_summary(run: &Value) -> Value {
    let (mi, steps, short) = misses(run);
    let sim = proc_stats(run, "sim_robot");
    let lat = &sim["histograms"]["loop_latency"];
    json!({
        "misses": mi, "steps": steps, "short_window": short,
        "percent": 100.0 * mi as f64 / steps.max(1) as f64,
        "rephased_ticks": sim["counters"]["rephased_ticks"],
        "sim_lag_ms": f(&sim["counters"]["sim_lag_us"]) * 1e-3,
        "loop_p50_us": lat["p50_us"], "loop_p99_us": lat["p99_us"], "loop_p999_us": lat["p999_us"],
        "graph_cpu": run["graph_cpu_percent_of_one_core"], "steal_ms": run["steal_ms"],
        "lockstep_steps_per_s": (run["mode"] == "lockstep").then(|| lockstep_rate(run)),
        "noise": run["noise"], "noise_count": run["noise_count"],
    })
}

/// The Markdown report and the target summary (JSON).
pub fn markdown(all: &Value) -> (String, Value) {
    let m = &all["machine"];
    let mut s = format!(
        "# Real-time loop benchmark\n\nMachine: `{}`, {} ({} cores), kernel {}, {} kB RAM; {}; {}.\n\n",
        m["hostname"].as_str().unwrap_or(""), m["cpu"].as_str().unwrap_or(""), m["cores"],
        m["kernel"].as_str().unwrap_or(""), m["memory_kb"], m["rustc"].as_str().unwrap_or(""),
        m["date"].as_str().unwrap_or("")
    );
    let mut targets = Vec::new();
    let mut target = |name: &str, measured: String, goal: &str, ok: bool| {
        targets.push(json!({"target": name, "measured": measured, "goal": goal, "met": ok}));
    };
    let empty = Vec::new();
    let runs = all["realtime"].as_array().unwrap_or(&empty);
    for run in runs {
        let inputs = run["inputs"].as_str().unwrap_or("");
        let name = run["name"].as_str().unwrap_or("");
        let (mi, steps, short) = misses(run);
        let fifo = run["rt_priority"].as_u64().unwrap_or(0) > 0;
        s.push_str(&format!(
            "## Realtime graph `{name}`: controller inputs {inputs}, {}, SCHED_FIFO {}, {}, simulator's {}, best-effort samples sent {} ({} s at 1 kHz)\n\n",
            if run["pinned"] == true { "pinned" } else { "not pinned" },
            if fifo { format!("{} requested", run["rt_priority"]) } else { "off".into() },
            latency_limit(&run["cpu_latency_us"]),
            overrun(
                &run["overrun"],
                &proc_stats(run, "sim_robot")["counters"]["rephased_ticks"],
                f(&proc_stats(run, "sim_robot")["counters"]["sim_lag_us"]) * 1e-3
            ),
            if run["event_loop_send"] == true {
                "through rustdds's event loop (RUSTDDS_DIRECT_SEND=0)"
            } else {
                "from the writing thread (vendor patch 0011)"
            },
            run["duration_s"]
        ));
        s.push_str(
            "| latency [µs] | n | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|\n",
        );
        let sim = &proc_stats(run, "sim_robot")["histograms"];
        let ctl = &proc_stats(run, "balance_controller")["histograms"];
        s.push_str(&hist_row(
            "**loop**: sensors published → command in the simulator",
            &sim["loop_latency"],
        ));
        if inputs == "sensors" {
            s.push_str(&hist_row(
                "hop joint_states → controller",
                &ctl["kin_latency"],
            ));
            s.push_str(&hist_row(
                "hop load_cells → controller",
                &ctl["cop_latency"],
            ));
        } else {
            s.push_str(&hist_row(
                "hop joint_states → state_estimator",
                &proc_stats(run, "state_estimator")["histograms"]["joint_states_latency"],
            ));
            s.push_str(&hist_row(
                "hop load_cells → cop_estimator",
                &proc_stats(run, "cop_estimator")["histograms"]["load_cells_latency"],
            ));
            s.push_str(&hist_row(
                "hop kinematic_state → controller",
                &ctl["kin_latency"],
            ));
            s.push_str(&hist_row("hop cop → controller", &ctl["cop_latency"]));
        }
        s.push_str(&hist_row(
            "hop joint_commands → simulator",
            &sim["command_hop"],
        ));
        s.push_str(&hist_row(
            "controller input sent → command sent",
            &ctl["input_to_command"],
        ));
        s.push_str(&hist_row("controller compute", &ctl["compute"]));
        s.push_str(&hist_row(
            "simulator tick lateness (timer + scheduling)",
            &sim["tick_lateness"],
        ));
        let pct = 100.0 * mi as f64 / (steps.max(1)) as f64;
        s.push_str(&format!("\nDeadline misses (a step taken before the previous step's command arrived): {mi} of {steps} ({pct:.3} %); {short} of them in a window the simulator's own late tick had cut below 90 % of a step, {} with the window whole. Steal time of the VM over the run: {}.\n\n", mi - short.min(mi), steal(&run["steal_ms"])));
        s.push_str("| process | CPU [% of one core] | RSS start → end [kB] | peak RSS [kB] |\n|---|---|---|---|\n");
        for node in crate::graph::PROCESSES {
            let p = &run["processes"][node];
            s.push_str(&format!(
                "| {node} | {:.1} | {} → {} | {} |\n",
                f(&p["cpu_percent_of_one_core"]),
                p["rss_kb_start"],
                p["rss_kb_end"],
                p["peak_rss_kb"]
            ));
        }
        let cpu = f(&run["graph_cpu_percent_of_one_core"]);
        s.push_str(&format!("| **graph** | **{cpu:.1}** | | |\n\n"));
        let p99 = f(&sim["loop_latency"]["p99_us"]);
        target(
            &format!("{name} loop latency p99"),
            format!("{p99:.0} µs"),
            "≤ 1000 µs",
            p99 <= 1000.0,
        );
        target(
            &format!("{name} deadline misses"),
            format!("{pct:.3} %"),
            "≤ 0.1 %",
            pct <= 0.1,
        );
        target(
            &format!("{name} graph CPU"),
            format!("{cpu:.1} % of one core"),
            "≤ 60 %",
            cpu <= 60.0,
        );
    }
    s.push_str(&security(&all["security"]));
    s.push_str(&noisy(&all["noisy"], &mut target));
    s.push_str(&timer_floor(&all["timer_floor"]));
    s.push_str(&humanoid(
        &all["humanoid"],
        &all["humanoid_estimate"],
        &mut target,
    ));
    s.push_str("## Lockstep throughput\n\n| run | simulated steps | wall [s] | steps/s |\n|---|---|---|---|\n");
    for run in all["lockstep"].as_array().unwrap_or(&empty) {
        let c = &proc_stats(run, "sim_robot")["counters"];
        let rate = lockstep_rate(run);
        let name = run["name"].as_str().unwrap_or("");
        s.push_str(&format!(
            "| {name} | {} | {:.2} | {:.0} |\n",
            c["steps"],
            f(&c["run_wall_us"]) * 1e-6,
            rate
        ));
        target(
            &format!("{name} throughput"),
            format!("{rate:.0} steps/s"),
            "≥ 3000 steps/s",
            rate >= 3000.0,
        );
    }
    let ip = &all["in_process"];
    let sim = &all["simulator"];
    s.push_str(&format!(
        "\n## Floors without DDS\n\n- the whole loop in one process (same library code): {:.0} steps/s (best of 5, final θ {:.6})\n- the planar simulator alone: {:.0} steps/s ({} of {} steps with the foot flat)\n\n",
        f(&ip["steps_per_s"]), f(&ip["final_theta"]), f(&sim["steps_per_s"]), sim["flat_steps"], sim["steps"]
    ));
    target(
        "planar simulator alone",
        format!("{:.2e} steps/s", f(&sim["steps_per_s"])),
        "≥ 1e6 steps/s",
        f(&sim["steps_per_s"]) >= 1e6,
    );
    s.push_str("## Transport baseline: DDS ping-pong between two processes (1 kHz, JointState)\n\n| QoS | lost | n | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|---|\n");
    for p in all["pingpong"].as_array().unwrap_or(&empty) {
        let h = &p["round_trip_us"];
        s.push_str(&format!(
            "| {} | {} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |\n",
            p["qos"].as_str().unwrap_or(""),
            p["lost"],
            h["count"],
            f(&h["p50_us"]),
            f(&h["p90_us"]),
            f(&h["p99_us"]),
            f(&h["p999_us"]),
            f(&h["max_us"])
        ));
    }
    s.push_str(&against_cyclone(all, &mut target));
    s.push_str(&round_trip_breakdown(all));
    if let Some(mem) = all["memory"].as_object() {
        s.push_str(&format!("## Memory over a {:.1}-minute realtime run\n\n| process | RSS after warm-up [kB] | RSS at end [kB] | growth [kB] |\n|---|---|---|---|\n", f(&mem["duration_s"]) / 60.0));
        let mut worst: f64 = 0.0;
        for node in crate::graph::PROCESSES {
            let p = &mem["processes"][node];
            let g = f(&p["rss_kb_end"]) - f(&p["rss_kb_after_warmup"]);
            worst = worst.max(g);
            s.push_str(&format!(
                "| {node} | {} | {} | {g:+.0} |\n",
                p["rss_kb_after_warmup"], p["rss_kb_end"]
            ));
        }
        target(
            "RSS growth after warm-up (worst process)",
            format!("{worst:+.0} kB"),
            "≤ 512 kB (allocator/page noise)",
            worst <= 512.0,
        );
        s.push('\n');
    }
    s.push_str("## Targets\n\n| target | measured | goal | met |\n|---|---|---|---|\n");
    for t in &targets {
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            t["target"].as_str().unwrap_or(""),
            t["measured"].as_str().unwrap_or(""),
            t["goal"].as_str().unwrap_or(""),
            if t["met"] == true { "yes" } else { "**no**" }
        ));
    }
    (s, Value::Array(targets))
}
