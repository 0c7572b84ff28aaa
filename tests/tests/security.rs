//! DDS Security (SROS2; docs/security.md): every node in its own enclave of a keystore that
//! `launch_scripts/keystore.sh create` makes, with Enforce. The secured Table 1 run is the
//! unsecured one bit for bit and the recorder (in its own enclave) records it; a
//! participant without security sees no sample and its commands never reach the robot; a
//! secured participant may use only what its permissions grant; and a node refuses to
//! start on an expired certificate, one from another CA, or tampered permissions, naming
//! the file and the reason.
//!
//! Runs are compared bit for bit: the trajectory CSV prints every number with all its
//! digits, so equal text is equal bits. One graph at a time.

use balance_msgs::{Header, JointState, Time};
use integration_tests::{counter, interrupt, root, secure, sim_time_at_exit, wait_for_exit, Graph};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

static SERIAL: Mutex<()> = Mutex::new(());

const TABLE1: &str = "config/ito2017_table1.yaml";
const DURATION: &str = "sim_robot:duration:=2.0";
const STEPS: usize = 2000;

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// `launch_scripts/keystore.sh ARGS`, which must succeed.
fn keystore_sh(args: &[&str]) {
    let o = Command::new(root().join("launch_scripts/keystore.sh"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "keystore.sh {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A keystore with the graph's enclaves, in `dir`.
fn keystore(dir: &Path) -> PathBuf {
    let ks = dir.join("keystore");
    keystore_sh(&["create", ks.to_str().unwrap()]);
    ks
}

/// Runs sim_robot of `g` to the end (exit 0) and returns the trajectory's text. It starts
/// once `subscribers` readers (the estimators, and a recorder) have its sensor topics.
fn run_sim(g: &Graph, subscribers: u32) -> String {
    let min = format!("sim_robot:handshake_min_subscribers:={subscribers}");
    let (mut sim, csv) = g.spawn_sim_with(&[&min]);
    let code = wait_for_exit(&mut sim, Duration::from_secs(180))
        .unwrap_or_else(|e| panic!("sim_robot {e}: {}", g.logs()))
        .code();
    assert_eq!(code, Some(0), "sim_robot: {}", g.logs());
    std::fs::read_to_string(csv).unwrap()
}

/// The first line where two trajectories differ, for a failure message.
fn first_difference(a: &str, b: &str) -> String {
    a.lines()
        .zip(b.lines())
        .enumerate()
        .find(|(_, (x, y))| x != y)
        .map(|(i, (x, y))| format!("line {}: {x} vs {y}", i + 1))
        .unwrap_or_else(|| format!("{} vs {} lines", a.lines().count(), b.lines().count()))
}

#[test]
fn a_secured_table1_run_is_the_unsecured_run_bit_for_bit_and_is_recorded() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore(dir.path());
    let plain = run_sim(&Graph::start(TABLE1, &[DURATION]), 1);

    let mut g = Graph::start_secured(TABLE1, &[DURATION], &ks);
    let (mut rec, bag, rec_log) = g.record(&[]);
    let secured = run_sim(&g, 2);
    assert_eq!(interrupt(&mut rec), Some(0), "the recorder did not stop");
    for (name, code) in g.stop_all() {
        assert_eq!(code, Some(0), "{name} did not stop cleanly: {}", g.logs());
    }
    assert_eq!(secured.lines().count(), STEPS + 2, "{}", g.logs());
    assert!(
        secured == plain,
        "the secured run differs from the unsecured one at {}",
        first_difference(&secured, &plain)
    );
    let rec_log = std::fs::read_to_string(rec_log).unwrap();
    for (node, log) in [
        ("sim_robot", g.log("sim_robot")),
        ("cop_estimator", g.log("cop_estimator")),
        ("state_estimator", g.log("state_estimator")),
        ("balance_controller", g.log("balance_controller")),
        ("bag_recorder", rec_log),
    ] {
        assert!(
            log.contains(&format!("security: enclave /{node} (")),
            "{node} did not run in its enclave: {log}"
        );
    }
    // Every loop topic and the fragmented URDF (rustdds patches 0008 and 0009) are in the
    // bag, each loop topic at every step.
    let msgs = integration_tests::bag_messages(&bag);
    let count = |t: &str| msgs.iter().filter(|(topic, ..)| topic == t).count();
    for t in integration_tests::PLANAR_LOOP_TOPICS {
        assert!(count(t) > STEPS, "{t}: {} messages in the bag", count(t));
    }
    assert_eq!(count("/robot_description"), 1);
    let urdf = msgs
        .iter()
        .find(|(t, ..)| t == "/robot_description")
        .map(|(_, _, data)| data.len())
        .unwrap();
    assert!(
        urdf > 1500,
        "robot_description is {urdf} bytes: not fragmented"
    );
}

/// A participant on the graph's domain, without security or with `enclave_dir`'s: it
/// subscribes to `/joint_states` and publishes a large torque on `/joint_commands` every
/// millisecond until stopped, counting what it receives.
struct Stranger {
    stop: Arc<AtomicBool>,
    received: Arc<AtomicU64>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Stranger {
    fn start(domain: u16) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let received = Arc::new(AtomicU64::new(0));
        let (flag, count) = (stop.clone(), received.clone());
        let thread = std::thread::spawn(move || {
            let ctx = ros2_client::Context::with_options(
                ros2_client::ContextOptions::new().domain_id(domain),
            )
            .unwrap();
            let mut node = ctx
                .new_node(
                    ros2_client::NodeName::new("/", "stranger").unwrap(),
                    ros2_client::NodeOptions::new(),
                )
                .unwrap();
            let qos = dds_link::qos::default_qos().into_profile();
            let name = |n: &str| ros2_client::Name::new("/", n).unwrap();
            let ty = ros2_client::MessageTypeName::new("sensor_msgs", "JointState");
            let states = node
                .create_topic(&name("joint_states"), ty.clone(), &qos)
                .unwrap();
            let commands = node
                .create_topic(&name("joint_commands"), ty, &qos)
                .unwrap();
            let sub = node
                .create_subscription::<JointState>(&states, None)
                .unwrap();
            let publ = node
                .create_publisher::<JointState>(&commands, None)
                .unwrap();
            while !flag.load(Ordering::Relaxed) {
                while let Ok(Some(_)) = sub.take() {
                    count.fetch_add(1, Ordering::Relaxed);
                }
                let _ = publ.publish(JointState {
                    header: Header {
                        stamp: Time::default(),
                        frame_id: String::new(),
                    },
                    name: vec!["ankle_pitch".into()],
                    position: vec![],
                    velocity: vec![],
                    effort: vec![50.0],
                });
                std::thread::sleep(Duration::from_millis(1));
            }
        });
        Self {
            stop,
            received,
            thread: Some(thread),
        }
    }

    fn finish(mut self) -> u64 {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.join().unwrap();
        }
        self.received.load(Ordering::Relaxed)
    }
}

/// Runs the graph `g` with a stranger on its domain from before the simulator starts;
/// returns what the stranger received and how many of its commands the robot side saw.
fn run_with_stranger(g: &Graph) -> (u64, u64) {
    let stranger = Stranger::start(g.domain);
    // Discovery between the stranger and the graph (unsecured: the SPDP/SEDP exchange).
    std::thread::sleep(Duration::from_millis(1500));
    let (mut sim, _csv) = g.spawn_sim();
    let code = wait_for_exit(&mut sim, Duration::from_secs(180))
        .unwrap_or_else(|e| panic!("sim_robot {e}: {}", g.logs()))
        .code();
    let received = stranger.finish();
    assert_eq!(code, Some(0), "sim_robot: {}", g.logs());
    let sim = g.stats_path("sim_robot");
    (received, counter(&sim, "commands_from_other_writers"))
}

#[test]
fn a_participant_without_security_sees_no_sample_and_never_reaches_the_robot() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore(dir.path());
    // The control: on the unsecured graph the same stranger reads the robot's joint
    // states and its commands reach the robot side (which refuses them: not its
    // commander), so the check below can fail.
    let (seen, reached) = run_with_stranger(&Graph::start(TABLE1, &[DURATION]));
    assert!(
        seen > 100 && reached > 100,
        "the stranger got {seen} joint_states and {reached} of its commands reached the robot on the unsecured graph"
    );
    let g = Graph::start_secured(TABLE1, &[DURATION], &ks);
    let (seen, reached) = run_with_stranger(&g);
    assert_eq!(
        seen, 0,
        "the stranger read the secured graph's joint_states"
    );
    assert_eq!(
        reached,
        0,
        "the stranger's commands reached the secured robot: {}",
        g.log("sim_robot")
    );
}

/// A secured context in the enclave directory `dir` on `domain`.
fn secured_context(domain: u16, dir: &Path) -> ros2_client::Context {
    ros2_client::Context::with_options(
        ros2_client::ContextOptions::new()
            .domain_id(domain)
            .enable_security(dir, String::new()),
    )
    .unwrap()
}

#[test]
fn a_secured_participant_gets_only_what_its_permissions_grant() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore(dir.path());
    let ks_arg = ks.to_str().unwrap();
    // An operator's tool allowed to subscribe to /cop and nothing else of the graph.
    keystore_sh(&[
        "enclave",
        ks_arg,
        "/cop_viewer",
        "--node",
        "/cop_viewer",
        "--sub",
        "/cop",
    ]);
    let g = Graph::start_secured(TABLE1, &[DURATION], &ks);
    let ctx = secured_context(g.domain, &ks.join("enclaves/cop_viewer"));
    let mut node = ctx
        .new_node(
            ros2_client::NodeName::new("/", "cop_viewer").unwrap(),
            ros2_client::NodeOptions::new().enable_rosout(true),
        )
        .unwrap();
    let qos = dds_link::qos::default_qos().into_profile();
    let name = |n: &str| ros2_client::Name::new("/", n).unwrap();
    let joint_state = ros2_client::MessageTypeName::new("sensor_msgs", "JointState");
    // rustdds refuses at the topic already (its access control checks topic creation
    // too); either refusal means no reader or writer exists.
    let refused = |what: &str, e: String| {
        assert!(
            e.contains("not allowed by security"),
            "{what} was refused for another reason: {e}"
        );
    };
    let reader = node
        .create_topic(&name("joint_states"), joint_state.clone(), &qos)
        .and_then(|t| node.create_subscription::<JointState>(&t, None).map(|_| ()));
    match reader {
        Ok(()) => panic!("a reader of /joint_states was allowed to /cop_viewer"),
        Err(e) => refused("reading /joint_states", format!("{e:?}")),
    }
    let writer = node
        .create_topic(&name("joint_commands"), joint_state, &qos)
        .and_then(|t| node.create_publisher::<JointState>(&t, None).map(|_| ()));
    match writer {
        Ok(()) => panic!("a writer of /joint_commands was allowed to /cop_viewer"),
        Err(e) => refused("writing /joint_commands", format!("{e:?}")),
    }
    // What it may do, it can: it authenticates and receives the graph's CoP.
    let cop = node
        .create_topic(
            &name("cop"),
            ros2_client::MessageTypeName::new("balance_msgs", "CenterOfPressure"),
            &qos,
        )
        .unwrap();
    let sub = node
        .create_subscription::<balance_msgs::CenterOfPressure>(&cop, None)
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let (mut sim, _csv) = g.spawn_sim();
    let mut got = 0;
    let start = Instant::now();
    while sim.try_wait().unwrap().is_none() && start.elapsed() < Duration::from_secs(180) {
        while let Ok(Some(_)) = sub.take() {
            got += 1;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let code = wait_for_exit(&mut sim, Duration::from_secs(10))
        .unwrap()
        .code();
    assert_eq!(code, Some(0), "sim_robot: {}", g.logs());
    assert!(got > STEPS / 2, "/cop_viewer received {got} CoP samples");
}

/// cop_estimator on `domain` with Table 1's parameters and `extra` ones, in enclave
/// `enclave` of `ks` under `strategy`, its log in `log`.
fn secured_cop_estimator(
    ks: &Path,
    enclave: &str,
    strategy: &str,
    domain: u16,
    extra: &[&str],
    log: &Path,
) -> std::process::Child {
    let mut c = Command::new(integration_tests::bin("cop_estimator"));
    c.args(["--ros-args", "--enclave", enclave, "--params-file"])
        .arg(root().join(TABLE1))
        .args(extra)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stderr(std::fs::File::create(log).unwrap());
    secure(&mut c, ks, strategy).spawn().unwrap()
}

/// cop_estimator started in enclave `enclave` of `ks` under `strategy`: its exit code
/// (None: still running after 3 s, then killed) and its log.
fn start_in(ks: &Path, enclave: &str, strategy: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("cop_estimator.log");
    let domain = integration_tests::domain_id();
    let mut c = secured_cop_estimator(ks, enclave, strategy, domain, &[], &log);
    let code = match wait_for_exit(&mut c, Duration::from_secs(3)) {
        Ok(status) => status.code(),
        Err(_) => None,
    };
    (code, std::fs::read_to_string(log).unwrap())
}

#[test]
fn a_node_refuses_to_start_on_a_bad_enclave_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore(dir.path());
    let other = tempfile::tempdir().unwrap();
    let other_ks = keystore(other.path());
    let ks_arg = ks.to_str().unwrap();
    let enclaves = ks.join("enclaves");
    let copy = |from: &str, to: &str| {
        let (a, b) = (enclaves.join(from), enclaves.join(to));
        std::fs::create_dir(&b).unwrap();
        for f in std::fs::read_dir(&a).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, b.join(f.file_name().unwrap())).unwrap();
        }
        b
    };
    keystore_sh(&[
        "enclave",
        ks_arg,
        "/expired",
        "--node",
        "/cop_estimator",
        "--not-before",
        "20200101000000Z",
        "--not-after",
        "20210101000000Z",
    ]);
    let foreign = copy("cop_estimator", "foreign");
    for f in ["cert.pem", "key.pem"] {
        std::fs::copy(
            other_ks.join("enclaves/cop_estimator").join(f),
            foreign.join(f),
        )
        .unwrap();
    }
    let tampered = copy("cop_estimator", "tampered");
    let p7s = tampered.join("permissions.p7s");
    let text = std::fs::read_to_string(&p7s).unwrap();
    assert!(text.contains("<topic>rt/cop</topic>"));
    std::fs::write(
        &p7s,
        text.replace("<topic>rt/cop</topic>", "<topic>rt/joint_commands</topic>"),
    )
    .unwrap();
    let missing = copy("cop_estimator", "missing");
    std::fs::remove_file(missing.join("governance.p7s")).unwrap();

    for (enclave, file, reason) in [
        (
            "/expired",
            "expired/cert.pem",
            "the certificate expired on Jan  1 00:00:00 2021 GMT",
        ),
        (
            "/foreign",
            "foreign/cert.pem",
            "is not signed by the identity CA",
        ),
        (
            "/tampered",
            "tampered/permissions.p7s",
            "its signature does not verify with permissions_ca.cert.pem",
        ),
        ("/missing", "missing/governance.p7s", "is missing"),
        ("/nowhere", "enclaves/nowhere", "no directory"),
    ] {
        let (code, log) = start_in(&ks, enclave, "Enforce");
        assert_eq!(code, Some(2), "{enclave} under Enforce: {log}");
        assert!(
            log.contains(file) && log.contains(reason),
            "{enclave}: the log does not name {file} and '{reason}': {log}"
        );
        // Permissive, as rcl: a warning, and the node runs unsecured.
        let (code, log) = start_in(&ks, enclave, "Permissive");
        assert_eq!(code, None, "{enclave} under Permissive exited: {log}");
        assert!(
            log.contains(reason) && log.contains("running unsecured"),
            "{enclave} under Permissive: {log}"
        );
    }
    // The enclave the keystore made starts.
    let (code, log) = start_in(&ks, "/cop_estimator", "Enforce");
    assert_eq!(code, None, "{log}");
    assert!(log.contains("security: enclave /cop_estimator ("), "{log}");
}

#[test]
fn the_keystore_validates_against_the_omg_schemas_and_only_the_controller_may_command() {
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore(dir.path());
    let v = integration_tests::python_json("check_keystore.py", &[ks.as_os_str()]);
    // The governance and one permissions document per node, each the text it signs.
    assert_eq!(v["documents"], 6, "{v}");
    let grants = v["grants"].as_object().unwrap();
    let nodes = [
        "sim_robot",
        "cop_estimator",
        "state_estimator",
        "balance_controller",
        "bag_recorder",
    ];
    assert_eq!(grants.len(), nodes.len(), "{v}");
    let topics = |g: &serde_json::Value, kind: &str| -> Vec<String> {
        g[kind]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_str().unwrap().to_string())
            .collect()
    };
    for node in nodes {
        let g = &grants[node];
        assert_eq!(g["subject"], format!("CN=/{node}"), "{g}");
        assert_eq!(g["default"], "DENY", "{g}");
        let (publ, sub) = (topics(g, "publish"), topics(g, "subscribe"));
        assert!(
            publ.iter()
                .chain(&sub)
                .all(|t| !t.contains(['*', '?', '['])),
            "{node}: a topic expression with a wildcard: {g}"
        );
        // Its own parameter services only.
        for t in publ.iter().filter(|t| t.starts_with("rr/")) {
            assert!(t.starts_with(&format!("rr/{node}/")), "{node}: {t}");
        }
        assert_eq!(
            publ.contains(&"rt/joint_commands".to_string()),
            node == "balance_controller",
            "{node}: {g}"
        );
    }
    assert!(topics(&grants["sim_robot"], "subscribe").contains(&"rt/joint_commands".into()));
    // With `inputs: sensors` the controller composes the estimators and reads the
    // sensors itself: one keystore serves both input modes.
    let controller = topics(&grants["balance_controller"], "subscribe");
    for t in [
        "rt/joint_states",
        "rt/load_cells",
        "rt/imu",
        "rt/kinematic_state",
    ] {
        assert!(controller.contains(&t.into()), "{t}: {controller:?}");
    }
    assert!(topics(&grants["bag_recorder"], "publish")
        .iter()
        .all(|t| t == "ros_discovery_info"
            || t == "rt/rosout"
            || t == "rt/parameter_events"
            || t.starts_with("rr/bag_recorder/")));
}

/// The secured Fast DDS peer (tests/fastdds_peer, built by launch_scripts/fastdds_peer.sh,
/// which the test command runs) with `args`, in enclave `/fastdds_peer` of `ks`.
fn fastdds_peer(ks: &Path, mode: &str, domain: u16, args: &[&str]) -> std::process::Child {
    let exe = root().join("target/fastdds_peer/fastdds_peer");
    assert!(
        exe.exists(),
        "{} is missing: run launch_scripts/fastdds_peer.sh",
        exe.display()
    );
    Command::new(exe)
        .arg(mode)
        .arg(domain.to_string())
        .arg(ks.join("enclaves/fastdds_peer"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Reads a listening peer's stderr until its line "matched"; the rest of it is drained
/// beside (so the pipe never fills). `Err` with what it wrote if it ended without.
fn await_matched(peer: &mut std::process::Child) -> Result<(), String> {
    use std::io::BufRead;
    let Some(stderr) = peer.stderr.take() else {
        return Err("(its stderr was taken)".into());
    };
    let mut lines = std::io::BufReader::new(stderr).lines();
    let mut seen = String::new();
    for line in lines.by_ref() {
        let line = line.map_err(|e| format!("{seen}(reading: {e})"))?;
        if line == "matched" {
            std::thread::spawn(move || lines.for_each(drop));
            return Ok(());
        }
        seen.push_str(&line);
        seen.push('\n');
    }
    Err(seen)
}

/// The one JSON line a peer printed, once it has ended.
fn peer_json(child: std::process::Child) -> serde_json::Value {
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "fastdds_peer: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "fastdds_peer printed {:?} ({e}); stderr {}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// A keystore with the graph's enclaves and `/fastdds_peer`, allowed to read `/cop` and
/// to publish `/clock`.
fn keystore_with_fastdds(dir: &Path) -> PathBuf {
    let ks = keystore(dir);
    let ks_arg = ks.to_str().unwrap();
    keystore_sh(&[
        "enclave",
        ks_arg,
        "/fastdds_peer",
        "--sub",
        "/cop",
        "--pub",
        "/clock",
    ]);
    ks
}

#[test]
fn a_secured_fast_dds_participant_reads_our_secured_cop() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore_with_fastdds(dir.path());
    let g = Graph::start_secured(TABLE1, &[DURATION], &ks);
    // The peer ends once it has the last step's sample (2.000 s of sim time), or at 60 s.
    let mut peer = fastdds_peer(&ks, "listen", g.domain, &["60", "2.0"]);
    // The run starts once the peer's handshakes (PKI-DH with each node, then the key
    // exchange) have let its reader match the CoP writer: under load they took longer
    // than any fixed sleep chosen here (one CI run).
    if let Err(stderr) = await_matched(&mut peer) {
        panic!(
            "fastdds_peer never matched the CoP writer: {stderr}\n{}",
            g.logs()
        );
    }
    let csv = run_sim(&g, 1);
    assert_eq!(csv.lines().count(), STEPS + 2);
    let v = peer_json(peer);
    // The CoP writer is volatile: samples written before it matched the peer are not
    // for it, so the count is not asserted to be every step.
    let count = v["count"].as_u64().unwrap();
    assert!(
        count as usize > STEPS / 2,
        "Fast DDS received {count} of the {STEPS} CoP samples: {v}\n{}",
        g.logs()
    );
    // The last one is the last step's (2.000 s of sim time).
    assert_eq!(
        (v["last_sec"].as_u64(), v["last_nanosec"].as_u64()),
        (Some(2), Some(0)),
        "{v}"
    );
}

/// A Fast DDS peer of another CA on the domain, whose handshakes every node refuses,
/// reads nothing, and the secured graph starts and runs all the same. It stalled at step 0
/// in about 1 run in 5 (4 of 19) before rustdds patch 0013: the peer's unanswered
/// handshake requests, resent in a row with the others, replaced another pair's request
/// in the one-message history of the stateless reader, and that pair never authenticated
/// (docs/security.md). After it, 0 of 30.
#[test]
fn a_fast_dds_peer_of_another_ca_reads_nothing_and_does_not_stall_the_graph() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore_with_fastdds(dir.path());
    let other = tempfile::tempdir().unwrap();
    let foreign = keystore_with_fastdds(other.path());
    let g = Graph::start_secured(TABLE1, &[DURATION], &ks);
    let stranger = fastdds_peer(&foreign, "listen", g.domain, &["20"]);
    std::thread::sleep(Duration::from_secs(3));
    let csv = run_sim(&g, 1);
    assert_eq!(csv.lines().count(), STEPS + 2);
    let refused = peer_json(stranger);
    assert_eq!(
        refused["count"], 0,
        "a peer of another CA read the CoP: {refused}"
    );
}

#[test]
fn a_secured_fast_dds_clock_drives_a_secured_node() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore_with_fastdds(dir.path());
    let domain = integration_tests::domain_id();
    let log = dir.path().join("cop_estimator.log");
    let sim_time = ["-p", "use_sim_time:=true"];
    let mut node = secured_cop_estimator(&ks, "/cop_estimator", "Enforce", domain, &sim_time, &log);
    let v = peer_json(fastdds_peer(&ks, "clock", domain, &["5", "100.0"]));
    std::thread::sleep(Duration::from_millis(200));
    let code = interrupt(&mut node);
    let text = std::fs::read_to_string(&log).unwrap();
    assert_eq!(code, Some(0), "{text}");
    let (line, sim_s, msgs) =
        sim_time_at_exit(&text).unwrap_or_else(|| panic!("no sim time line:\n{text}"));
    let last = v["last_s"].as_f64().unwrap();
    // The node's clock is the newest Clock it took; the peer publishes 100 a second for
    // 5 s, of which the first seconds go to the handshake.
    assert!(
        sim_s > 100.5 && sim_s <= last + 1e-9,
        "{line} (the peer ended at {last})"
    );
    assert!(msgs >= 50.0, "{line}");
}
