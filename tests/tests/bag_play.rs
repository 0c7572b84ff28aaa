//! `bag_play` against real bags and a real recorder: a recorded lockstep run played into
//! a fresh domain and recorded again holds the same messages, byte for byte, at the
//! recorded timing times the rate; topics selected, renamed, from an offset, with /clock
//! from the bag's time; paused and stepped from stdin; a killed recorder's bag played as
//! far as it was flushed; a missing bag or a bad option refused with exit 2.

use integration_tests::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Duration;

/// One recorded Table 1 lockstep run of 2 s (2 001 steps), shared by the tests.
fn source() -> &'static Path {
    static SOURCE: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, bag) = SOURCE.get_or_init(|| {
        record_lockstep("config/ito2017_table1.yaml", &["sim_robot:duration:=2.0"])
    });
    bag
}

fn of_topic<'a>(
    msgs: &'a [(String, u64, Vec<u8>)],
    topic: &'a str,
) -> impl Iterator<Item = &'a (String, u64, Vec<u8>)> + 'a {
    msgs.iter().filter(move |m| m.0 == topic)
}

/// Sends one control line to the player.
fn control(player: &mut Spawned, line: &str) {
    let stdin = player.stdin.as_mut().unwrap();
    writeln!(stdin, "{line}").unwrap();
    stdin.flush().unwrap();
}

/// Starts a player (paused) and a recorder on a fresh domain, waits until the recorder
/// has found the player's publisher of each of `topics`, and returns both.
fn player_and_recorder(
    dir: &Path,
    play: &[&str],
    record: &[&str],
    topics: &[&str],
) -> (Spawned, Spawned, PathBuf, PathBuf) {
    let domain = domain_id();
    let play_log = dir.join("bag_play.log");
    // Paused until told; and not before the player's writers have matched the
    // recorder's readers (unless `play` sets its own `-w`).
    let mut args = vec![source().to_str().unwrap(), "--start-paused"];
    if !play.contains(&"-w") {
        args.extend(["-w", "1"]);
    }
    args.extend(play);
    let player = spawn_player(domain, &args, &play_log);
    let bag = dir.join("replayed");
    let rec_log = dir.join("bag_recorder.log");
    let mut rargs = vec!["-o", bag.to_str().unwrap()];
    rargs.extend(record);
    let rec = spawn_recorder(domain, &rargs, &rec_log);
    assert!(
        wait_for_publishers(&rec_log, topics, Duration::from_secs(30)),
        "the recorder did not find the player's publishers:\n{}\n{}",
        std::fs::read_to_string(&rec_log).unwrap_or_default(),
        std::fs::read_to_string(&play_log).unwrap_or_default()
    );
    (player, rec, bag, play_log)
}

fn finish(mut player: Spawned, mut rec: Spawned, play_log: &Path) -> String {
    let status = wait_for_exit(&mut player, Duration::from_secs(120)).unwrap();
    let log = std::fs::read_to_string(play_log).unwrap_or_default();
    assert_eq!(status.code(), Some(0), "{log}");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(interrupt(&mut rec), Some(0));
    log
}

#[test]
fn a_played_bag_recorded_again_holds_the_same_messages_at_the_recorded_timing() {
    let src = bag_messages(source());
    let tmp = tempfile::tempdir().unwrap();
    let rate = 2.0;
    let (mut player, rec, bag, play_log) = player_and_recorder(
        tmp.path(),
        &["--rate", "2", "--exclude", "/rosout", "/parameter_events"],
        &[],
        &PLANAR_LOOP_TOPICS,
    );
    control(&mut player, "resume");
    let log = finish(player, rec, &play_log);
    assert!(log.contains("played"), "{log}");
    let out = bag_messages(&bag);
    let source_stamps = read_bag(source());
    for t in PLANAR_LOOP_TOPICS {
        let a: Vec<&[u8]> = of_topic(&src, t).map(|m| m.2.as_slice()).collect();
        let b: Vec<&[u8]> = of_topic(&out, t).map(|m| m.2.as_slice()).collect();
        // Every step's stamp in the source (a step may be there twice: the answers to a
        // re-sent step 0, the CoP estimator's stale notice after the last step, and one
        // after each silence longer than its stale_timeout on a loaded machine).
        let st = &source_stamps["rosbags"]["topics"][t];
        assert_eq!(
            st["distinct_stamps"].as_u64(),
            Some(2001),
            "{t} in the source: {} messages, {st}",
            a.len()
        );
        assert_eq!(b.len(), a.len(), "{t}: messages played and recorded again");
        assert!(a == b, "{t}: the bytes differ");
    }
    // The timing: each topic's span of log times, the source's over the rate.
    let span = |msgs: &[(String, u64, Vec<u8>)], t: &str| {
        let times: Vec<u64> = of_topic(msgs, t).map(|m| m.1).collect();
        (times[times.len() - 1] - times[0]) as f64 * 1e-9
    };
    let (s, r) = (span(&src, "/joint_states"), span(&out, "/joint_states"));
    println!("joint_states span: recorded {s:.3} s, played at {rate}x {r:.3} s");
    assert!(
        (r - s / rate).abs() <= 0.1 * s / rate + 0.05,
        "played over {r:.3} s, recorded over {s:.3} s at rate {rate}"
    );
    // And an independent reader opens what was recorded from the player.
    let v = read_bag(&bag);
    assert_eq!(
        v["rosbags"]["topics"]["/cop"]["count"].as_u64(),
        Some(of_topic(&src, "/cop").count() as u64),
        "{}",
        v["rosbags"]["topics"]
    );
}

#[test]
fn selected_renamed_from_an_offset_with_the_bags_clock() {
    let src = bag_messages(source());
    let tmp = tempfile::tempdir().unwrap();
    let (mut player, rec, bag, play_log) = player_and_recorder(
        tmp.path(),
        &[
            "--topics",
            "/cop",
            "--remap",
            "/cop:=/cop_replayed",
            "--start-offset",
            "0.5",
            "--clock",
            "1000",
        ],
        &[
            "--use-sim-time",
            "--topics",
            "/clock",
            "/cop_replayed:balance_msgs/msg/CenterOfPressure",
        ],
        &["/clock", "/cop_replayed"],
    );
    control(&mut player, "resume");
    finish(player, rec, &play_log);
    let out = bag_messages(&bag);
    let first = src.iter().map(|m| m.1).min().unwrap();
    let from = first + 500_000_000;
    let want: Vec<&(String, u64, Vec<u8>)> =
        of_topic(&src, "/cop").filter(|m| m.1 >= from).collect();
    let got: Vec<&(String, u64, Vec<u8>)> = of_topic(&out, "/cop_replayed").collect();
    assert!(
        of_topic(&out, "/cop").next().is_none(),
        "played under its old name"
    );
    assert!(!want.is_empty());
    assert_eq!(got.len(), want.len(), "/cop from 0.5 s in");
    assert!(
        want.iter().zip(&got).all(|(a, b)| a.2 == b.2),
        "bytes differ"
    );
    // Logged by the recorder at the newest /clock, which the player publishes from the
    // bag's time: each message at (about) the time it was recorded at.
    let lag: Vec<i64> = want
        .iter()
        .zip(&got)
        .map(|(a, b)| b.1 as i64 - a.1 as i64)
        .collect();
    let (lo, hi) = (*lag.iter().min().unwrap(), *lag.iter().max().unwrap());
    println!("log time replayed - recorded: {lo} .. {hi} ns");
    // Within 0.1 s: the player's clock from the bag's time, at the offset. A clock that
    // ignored the offset would be 0.5 s off, one from the player's wall time years; the
    // scheduling of player and recorder on a loaded machine measured -9.7 .. +20.8 ms
    // in CI, and within 2 ms on an idle one.
    assert!(
        lo >= -100_000_000 && hi <= 100_000_000,
        "replayed log times {lo} .. {hi} ns from the recorded ones"
    );
    // The clock was the bag's own (2026 wall times of the recording), not the player's.
    assert!(of_topic(&out, "/clock").all(|m| m.1 >= from - 1_000_000));
}

#[test]
fn paused_the_player_publishes_one_message_a_step() {
    let src = bag_messages(source());
    let tmp = tempfile::tempdir().unwrap();
    let (mut player, rec, bag, play_log) = player_and_recorder(
        tmp.path(),
        &["--topics", "/cop"],
        &["--topics", "/cop"],
        &["/cop"],
    );
    for _ in 0..3 {
        control(&mut player, "step");
    }
    std::thread::sleep(Duration::from_millis(1500));
    control(&mut player, "quit");
    finish(player, rec, &play_log);
    let out = bag_messages(&bag);
    let want: Vec<&[u8]> = of_topic(&src, "/cop")
        .take(3)
        .map(|m| m.2.as_slice())
        .collect();
    let got: Vec<&[u8]> = of_topic(&out, "/cop").map(|m| m.2.as_slice()).collect();
    assert_eq!(got, want, "three steps, three messages: the first three");
}

#[test]
fn a_killed_recorders_bag_plays_as_far_as_it_was_flushed_and_no_bag_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    // The source's file, cut in the middle, without metadata.yaml: a kill mid-write.
    let killed = tmp.path().join("killed");
    std::fs::create_dir(&killed).unwrap();
    let file = std::fs::read_dir(source())
        .unwrap()
        .map(|f| f.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .unwrap();
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(killed.join("killed_0.mcap"), &bytes[..bytes.len() / 2]).unwrap();
    let domain = domain_id();
    let run = |args: &[&str], name: &str| {
        let log = tmp.path().join(name);
        let mut p = spawn_player(domain, args, &log);
        drop(p.stdin.take());
        let status = wait_for_exit(&mut p, Duration::from_secs(60)).unwrap();
        (status.code(), std::fs::read_to_string(&log).unwrap())
    };
    let (code, log) = run(&[killed.to_str().unwrap(), "--rate", "20"], "killed.log");
    assert_eq!(code, Some(0), "{log}");
    assert!(log.contains("no metadata.yaml"), "{log}");
    assert!(log.contains("readable messages"), "{log}");
    let played: u64 = log
        .lines()
        .find_map(|l| l.split("played ").nth(1))
        .and_then(|r| r.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| panic!("no closing line:\n{log}"));
    assert!(played > 1000, "played {played} of the half bag:\n{log}");

    let missing = tmp.path().join("no_such_bag");
    let (code, log) = run(&[missing.to_str().unwrap()], "missing.log");
    assert_eq!(code, Some(2), "{log}");
    assert!(log.contains("no_such_bag"), "{log}");

    let (code, log) = run(&[source().to_str().unwrap(), "--rate", "0"], "rate.log");
    assert_eq!(code, Some(2), "{log}");
    assert!(log.contains("rate 0"), "{log}");
}

#[test]
fn looping_the_player_starts_over_until_told_to_quit() {
    let src = bag_messages(source());
    let tmp = tempfile::tempdir().unwrap();
    let (mut player, rec, bag, play_log) = player_and_recorder(
        tmp.path(),
        &["--topics", "/cop", "--loop", "--rate", "4"],
        &["--topics", "/cop"],
        &["/cop"],
    );
    control(&mut player, "resume");
    // The bag's /cop at 4x: about 1.6 s recorded, 0.4 s a loop, some five loops in 2 s;
    // a source recorded on a loaded machine spans longer (6.6 s once in CI: one loop in
    // 2 s), so the wait is at least two and a half of its own loops. (At 10x a recorder
    // descheduled for 80 ms under load fell more than the player's 1 000 samples of
    // reliable history behind, and lost the oldest.)
    let times: Vec<u64> = of_topic(&src, "/cop").map(|m| m.1).collect();
    let one_loop = Duration::from_nanos((times[times.len() - 1] - times[0]) / 4);
    std::thread::sleep(Duration::from_secs(2).max(one_loop.mul_f64(2.5)));
    control(&mut player, "quit");
    let log = finish(player, rec, &play_log);
    let loops: u64 = log
        .lines()
        .find_map(|l| l.split(" loops").next()?.rsplit(", ").next()?.parse().ok())
        .unwrap_or_else(|| panic!("no loop count:\n{log}"));
    let once: Vec<&[u8]> = of_topic(&src, "/cop").map(|m| m.2.as_slice()).collect();
    let out = bag_messages(&bag);
    let got: Vec<&[u8]> = of_topic(&out, "/cop").map(|m| m.2.as_slice()).collect();
    assert!(loops >= 2, "{loops} loops:\n{log}");
    // Each loop publishes the bag's /cop again from its start, in order: `loops` whole
    // ones, then what the quit cut short (nothing when it came between two loops: the
    // bag starts with the latched topics, recorded before the run's first step).
    assert!(
        got.len() >= once.len() * loops as usize && got.len() < once.len() * (loops as usize + 1),
        "{} messages, {loops} loops",
        got.len()
    );
    for (k, chunk) in got.chunks(once.len()).enumerate().take(loops as usize) {
        assert!(chunk == &once[..], "loop {k} differs");
    }
}

#[test]
fn a_qos_overrides_file_sets_the_players_publishers() {
    // /cop was recorded from a reliable publisher. A recorder made to subscribe reliable
    // (its own overrides file; by default it adapts to what is offered) gets every /cop
    // the player publishes as recorded, and none when the player's overrides file makes
    // /cop best effort: a reliable reader does not match a best-effort writer.
    let mut counts = Vec::new();
    for player_override in [false, true] {
        let tmp = tempfile::tempdir().unwrap();
        let rec_qos = tmp.path().join("rec_qos.yaml");
        std::fs::write(&rec_qos, "/cop:\n  reliability: reliable\n").unwrap();
        let play_qos = tmp.path().join("play_qos.yaml");
        std::fs::write(&play_qos, "/cop:\n  reliability: best_effort\n").unwrap();
        let mut play = vec!["--topics", "/cop", "--rate", "2"];
        if player_override {
            // A best-effort writer never matches a reliable reader: nothing to wait for.
            play.extend(["--qos-profile-overrides-path", play_qos.to_str().unwrap()]);
            play.extend(["-w", "0"]);
        }
        let (mut player, rec, bag, play_log) = player_and_recorder(
            tmp.path(),
            &play,
            &[
                "--topics",
                "/cop",
                "--qos-profile-overrides-path",
                rec_qos.to_str().unwrap(),
            ],
            &["/cop"],
        );
        control(&mut player, "resume");
        let log = finish(player, rec, &play_log);
        assert_eq!(
            log.contains("best effort, volatile, keep last 1000, from the overrides file"),
            player_override,
            "{log}"
        );
        counts.push(of_topic(&bag_messages(&bag), "/cop").count());
    }
    let all = of_topic(&bag_messages(source()), "/cop").count();
    assert_eq!(
        counts,
        [all, 0],
        "recorded /cop without and with the player's override"
    );
}

#[test]
fn on_a_terminal_single_keys_step_and_quit_the_player() {
    // A pseudo-terminal as the player's stdin: `s` and the right arrow step (as `ros2 bag
    // play`'s right arrow), `q` quits; no Enter.
    let (mut master, slave) = {
        let (mut m, mut sl) = (0, 0);
        // SAFETY: openpty writes the two descriptors it opens into m and sl.
        let rc = unsafe {
            libc::openpty(
                &mut m,
                &mut sl,
                std::ptr::null_mut(),
                std::ptr::null(),
                std::ptr::null(),
            )
        };
        assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
        use std::os::fd::FromRawFd;
        // SAFETY: both descriptors were just opened and are owned here alone.
        unsafe {
            (
                std::fs::File::from_raw_fd(m),
                std::fs::File::from_raw_fd(sl),
            )
        }
    };
    let src = bag_messages(source());
    let tmp = tempfile::tempdir().unwrap();
    let domain = domain_id();
    let play_log = tmp.path().join("bag_play.log");
    let mut player = Spawned::new(
        std::process::Command::new(bin("bag_play"))
            .arg(source())
            .args(["--topics", "/cop", "--start-paused", "-w", "1"])
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stdin(std::process::Stdio::from(slave))
            .stdout(std::process::Stdio::null())
            .stderr(std::fs::File::create(&play_log).unwrap())
            .spawn()
            .unwrap(),
    );
    let bag = tmp.path().join("replayed");
    let rec_log = tmp.path().join("bag_recorder.log");
    let mut rec = spawn_recorder(
        domain,
        &["-o", bag.to_str().unwrap(), "--topics", "/cop"],
        &rec_log,
    );
    assert!(
        wait_for_lines(
            &rec_log,
            "publisher found on /cop",
            1,
            Duration::from_secs(30)
        ),
        "{}",
        std::fs::read_to_string(&rec_log).unwrap_or_default()
    );
    // Until the player says it reads keys (it has found the recorder's reader then).
    assert!(
        wait_for_lines(&play_log, "keys: space", 1, Duration::from_secs(30)),
        "{}",
        std::fs::read_to_string(&play_log).unwrap_or_default()
    );
    master.write_all(b"ss\x1b[C").unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    master.write_all(b"q").unwrap();
    let status = wait_for_exit(&mut player, Duration::from_secs(30)).unwrap();
    let log = std::fs::read_to_string(&play_log).unwrap();
    assert_eq!(status.code(), Some(0), "{log}");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(interrupt(&mut rec), Some(0));
    let want: Vec<&[u8]> = of_topic(&src, "/cop")
        .take(3)
        .map(|m| m.2.as_slice())
        .collect();
    let out = bag_messages(&bag);
    let got: Vec<&[u8]> = of_topic(&out, "/cop").map(|m| m.2.as_slice()).collect();
    assert_eq!(
        got, want,
        "three keys, three messages: the first three\n{log}"
    );
}
