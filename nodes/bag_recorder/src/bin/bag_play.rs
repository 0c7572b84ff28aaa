//! `bag_play`: publishes a rosbag2 (MCAP: ours, or one `ros2 bag record -s mcap` wrote) as
//! `ros2 bag play` does: every recorded topic under its recorded type, with the QoS its
//! publishers offered, at the recorded timing (log times) times `--rate`.
//!
//! Controls: on a terminal, single keys as `ros2 bag play` takes them (space: pause and
//! resume, right arrow or `s`: while paused, publish the next message, `q`: quit);
//! otherwise (a pipe, as the tests drive it) one per line: `pause`, `resume`, `toggle` (or
//! a lone space), `step` (or `s`), `quit` (or `q`). Progress once a second on stderr.
//!
//! Exit status: 0 played to the end (or quit, or SIGINT); 2 bad options, or no bag / not
//! one readable message at the path; 1 a DDS failure. A bag whose recorder was killed is
//! played up to its last readable message, saying where it breaks off.
//!
//! The timing and the controls run on a single-threaded tokio runtime (timers and stdin
//! together, no thread per control); the 1 kHz loop of the nodes it feeds does not.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use anyhow::Context;
use balance_msgs::{Clock, Time};
use clap::Parser;
use dds_link::{usage, Publisher, RawPayload, RawWriter, RosNode};
use node_runtime::{CommonArgs, Shutdown};
use rosbag::play::{load, PlayClock, Playlist, Selection};
use rosbag::qos::QosOverride;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tokio::io::AsyncBufReadExt;
use tokio::sync::mpsc;

node_runtime::parameters! {
    /// The player has no ROS parameters of its own; its options are command-line flags.
    pub struct PlayerParams {}
}

/// rosbag2 (MCAP) player.
#[derive(Parser, Debug)]
#[command(name = "bag_play", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// The bag: a rosbag2 directory, or one of its `.mcap` files.
    bag: PathBuf,
    /// Playback speed: 2 plays twice as fast as recorded.
    #[arg(short, long, default_value_t = 1.0)]
    rate: f64,
    /// Start this many seconds into the bag.
    #[arg(long, default_value_t = 0.0, value_name = "SECONDS")]
    start_offset: f64,
    /// Only these topics (their recorded names).
    #[arg(long, num_args = 1.., value_name = "TOPIC")]
    topics: Vec<String>,
    /// Not these topics.
    #[arg(long, num_args = 1.., value_name = "TOPIC")]
    exclude: Vec<String>,
    /// Publish a recorded topic under another name: `FROM:=TO`.
    #[arg(short = 'm', long, num_args = 1.., value_name = "FROM:=TO")]
    remap: Vec<String>,
    /// Play again from the start when the end is reached, until stopped.
    #[arg(short, long = "loop")]
    loop_: bool,
    /// Publish `/clock` from the bag's time at this rate [Hz] (40 when given alone).
    #[arg(long, num_args = 0..=1, default_missing_value = "40", value_name = "HZ")]
    clock: Option<f64>,
    /// Wait this long [s] after the publishers are created before playing (for
    /// discovery: a subscriber that has not matched yet misses the first messages).
    #[arg(short, long, default_value_t = 0.0, value_name = "SECONDS")]
    delay: f64,
    /// The publishers' QoS per topic (YAML: topic → reliability, durability, history,
    /// depth), as `ros2 bag play --qos-profile-overrides-path`; by the published name.
    #[arg(long, value_name = "FILE")]
    qos_profile_overrides_path: Option<PathBuf>,
    /// Before playing, wait until every played topic's writer has matched this many
    /// subscriptions (as `ros2 topic pub --wait-matching-subscriptions`): a subscription
    /// matched after a volatile message was published never gets it.
    #[arg(short = 'w', long, default_value_t = 0, value_name = "N")]
    wait_matching_subscriptions: usize,
    /// Start paused (`resume` or `step` on stdin).
    #[arg(long)]
    start_paused: bool,
}

/// A control read from stdin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Control {
    Pause,
    Resume,
    Toggle,
    Step,
    Quit,
}

impl Control {
    fn parse(line: &str) -> Option<Self> {
        if line == " " {
            return Some(Self::Toggle);
        }
        match line.trim() {
            "pause" => Some(Self::Pause),
            "resume" => Some(Self::Resume),
            "toggle" => Some(Self::Toggle),
            "step" | "s" => Some(Self::Step),
            "quit" | "q" => Some(Self::Quit),
            _ => None,
        }
    }
}

fn seconds_ns(what: &str, s: f64) -> anyhow::Result<u64> {
    if !(s.is_finite() && s >= 0.0) {
        return Err(usage(format!(
            "{what} {s}: expected a number of seconds, 0 or more"
        )));
    }
    Ok((s * 1e9) as u64)
}

fn selection(cli: &Cli) -> anyhow::Result<Selection> {
    let remap = cli
        .remap
        .iter()
        .map(|r| {
            r.split_once(":=")
                .filter(|(a, b)| !a.is_empty() && !b.is_empty())
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .ok_or_else(|| usage(format!("--remap `{r}`: expected FROM:=TO")))
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(Selection {
        topics: cli.topics.clone(),
        exclude: cli.exclude.clone(),
        remap,
        start_offset_ns: seconds_ns("--start-offset", cli.start_offset)?,
    })
}

/// One writer per topic of the playlist (`None`: a topic without a type, not played).
fn writers(
    node: &mut RosNode,
    list: &Playlist,
    overrides: &BTreeMap<String, QosOverride>,
) -> anyhow::Result<Vec<Option<RawWriter>>> {
    list.topics
        .iter()
        .map(|t| {
            if t.type_name.is_empty() {
                return Ok(None);
            }
            let mut qos = dds_link::qos::playback(t.qos.reliable, t.qos.transient_local);
            let from_file = overrides.get(&t.name).map(|o| {
                qos = qos
                    .clone()
                    .overridden(o.reliable(), o.transient_local(), o.history());
            });
            let described = qos.describe();
            let w = RawWriter::new(node, &t.name, &t.type_name, qos)?;
            log::info!(
                "{} ({}, {}{}): {} messages{}",
                t.name,
                t.type_name,
                described,
                if from_file.is_some() {
                    ", from the overrides file"
                } else {
                    ""
                },
                t.count,
                if t.name != t.recorded_name {
                    format!(" (recorded as {})", t.recorded_name)
                } else {
                    String::new()
                }
            );
            Ok(Some(w))
        })
        .collect()
}

/// What was played.
#[derive(Debug, Default)]
struct Played {
    messages: u64,
    refused: u64,
    loops: u64,
}

struct Player<'a> {
    list: &'a Playlist,
    writers: Vec<Option<RawWriter>>,
    clock_pub: Option<(Publisher<Clock>, Duration)>,
    start_ns: u64,
    played: Played,
    warned_refusal: bool,
}

impl Player<'_> {
    fn publish(&mut self, i: usize) -> anyhow::Result<()> {
        let Some(m) = self.list.messages.get(i) else {
            return Ok(());
        };
        let Some(Some(w)) = self.writers.get(m.topic) else {
            return Ok(());
        };
        match RawPayload::from_recorded(&m.data) {
            Ok(p) => {
                w.write(p)?;
                self.played.messages += 1;
            }
            Err(e) => {
                self.played.refused += 1;
                if !self.warned_refusal {
                    self.warned_refusal = true;
                    let name = self.list.topics.get(m.topic).map_or("?", |t| &t.name);
                    log::warn!("{name}: a message not played ({e}); others like it are counted");
                }
            }
        }
        Ok(())
    }

    fn publish_clock(&self, bag_ns: u64) -> anyhow::Result<()> {
        if let Some((p, _)) = &self.clock_pub {
            dds_link::publish(
                p,
                Clock {
                    clock: Time::from_nanos(bag_ns),
                },
                "/clock",
            )?;
        }
        Ok(())
    }

    fn progress(&self, clock: &PlayClock, now: Instant, next: usize) {
        let bag = clock.bag_at(now);
        let from = self.start_ns;
        let span = self.list.bag_end_ns.saturating_sub(from).max(1);
        let at = bag.saturating_sub(from).min(span);
        eprintln!(
            "bag_play: [{}] {:.3} of {:.3} s ({:.0} %), message {} of {}",
            if clock.is_paused() {
                "PAUSED"
            } else {
                "RUNNING"
            },
            at as f64 * 1e-9,
            span as f64 * 1e-9,
            100.0 * at as f64 / span as f64,
            next,
            self.list.messages.len()
        );
    }

    /// Plays the list until its end (every loop, with `--loop`), a `quit` or shutdown.
    async fn run(
        &mut self,
        mut clock: PlayClock,
        mut controls: mpsc::Receiver<Control>,
        looping: bool,
        shutdown: &Shutdown,
    ) -> anyhow::Result<()> {
        let mut next = 0usize;
        let mut next_progress = Instant::now() + Duration::from_secs(1);
        let mut next_clock = Instant::now();
        let mut controls_open = true;
        loop {
            if shutdown.requested() {
                log::info!("stopped by a signal");
                return Ok(());
            }
            let now = Instant::now();
            // Everything due is published.
            while let Some(m) = self.list.messages.get(next) {
                match clock.due(m.log_time) {
                    Some(t) if t <= now => {
                        self.publish(next)?;
                        next += 1;
                    }
                    _ => break,
                }
            }
            if next >= self.list.messages.len() {
                if !looping {
                    self.progress(&clock, now, next);
                    return Ok(());
                }
                self.played.loops += 1;
                next = 0;
                clock.restart(now, self.start_ns);
                continue;
            }
            if let Some((_, period)) = &self.clock_pub {
                if now >= next_clock {
                    self.publish_clock(clock.bag_at(now))?;
                    next_clock = now + *period;
                }
            }
            // Once a second while running; paused, a control says where it stands.
            if now >= next_progress {
                if !clock.is_paused() {
                    self.progress(&clock, now, next);
                }
                next_progress = now + Duration::from_secs(1);
            }
            // Sleep to whatever comes first: the next message, /clock, progress, or at
            // most 50 ms (a signal is noticed then); or a control.
            let mut wake = next_progress.min(now + Duration::from_millis(50));
            if let Some(t) = self
                .list
                .messages
                .get(next)
                .and_then(|m| clock.due(m.log_time))
            {
                wake = wake.min(t);
            }
            if self.clock_pub.is_some() {
                wake = wake.min(next_clock);
            }
            let sleep = tokio::time::sleep_until(tokio::time::Instant::from_std(wake));
            tokio::select! {
                () = sleep => {}
                c = controls.recv(), if controls_open => match c {
                    None => controls_open = false,
                    Some(c) => {
                        let now = Instant::now();
                        match c {
                            Control::Pause => clock.pause(now),
                            Control::Resume => clock.resume(now),
                            Control::Toggle if clock.is_paused() => clock.resume(now),
                            Control::Toggle => clock.pause(now),
                            Control::Step => {
                                if clock.is_paused() {
                                    if let Some(m) = self.list.messages.get(next) {
                                        clock.step_to(m.log_time);
                                        self.publish(next)?;
                                        next += 1;
                                    }
                                }
                            }
                            Control::Quit => {
                                log::info!("quit");
                                return Ok(());
                            }
                        }
                        log::info!("{c:?}: {}", if clock.is_paused() { "paused" } else { "running" });
                        self.progress(&clock, now, next);
                    }
                },
            }
        }
    }
}

/// Forwards stdin's controls; a line that is none is said once.
async fn read_controls(tx: mpsc::Sender<Control>) {
    let mut lines = tokio::io::BufReader::new(tokio::io::stdin()).lines();
    while let Ok(Some(line)) = lines.next_line().await {
        match Control::parse(&line) {
            Some(c) => {
                if tx.send(c).await.is_err() {
                    return;
                }
            }
            None if line.trim().is_empty() => {}
            None => log::warn!("stdin `{line}`: expected pause, resume, toggle, step or quit"),
        }
    }
}

/// Forwards a terminal's keys (stdin in raw mode): space pauses and resumes, the right
/// arrow or `s` steps, `q` quits. A thread of its own: a blocking read of one byte.
fn read_keys(tx: mpsc::Sender<Control>) {
    use node_runtime::terminal::{Key, KeyReader};
    use std::io::Read;
    let spawned = std::thread::Builder::new()
        .name("keys".into())
        .spawn(move || {
            let mut keys = KeyReader::default();
            let mut byte = [0u8; 1];
            let mut stdin = std::io::stdin().lock();
            while let Ok(1) = stdin.read(&mut byte) {
                let control = match keys.feed(byte[0]) {
                    Some(Key::Space) => Control::Toggle,
                    Some(Key::Right | Key::Char(b's')) => Control::Step,
                    Some(Key::Char(b'q')) => Control::Quit,
                    _ => continue,
                };
                if tx.blocking_send(control).is_err() {
                    return;
                }
            }
        });
    if let Err(e) = spawned {
        log::warn!("no key controls: {e}");
    }
}

/// Waits until each played topic's writer has matched `n` subscriptions, saying which it
/// waits for every 5 s; a signal ends the wait. The writers' own matches, not discovery's
/// list of subscriptions: the writer matches a subscription some time after discovery
/// lists it, and what it plays before then that subscription never gets.
fn wait_for_subscribers(
    list: &Playlist,
    writers: &[Option<RawWriter>],
    n: usize,
    shutdown: &Shutdown,
) -> anyhow::Result<()> {
    let started = Instant::now();
    let mut next_say = started + Duration::from_secs(5);
    loop {
        let mut waiting = Vec::new();
        for (t, w) in list.topics.iter().zip(writers) {
            let Some(w) = w else { continue };
            let have = w.matched_subscriptions();
            if have < n {
                waiting.push(format!("{} ({have} of {n})", t.name));
            }
        }
        if waiting.is_empty() {
            log::info!(
                "every topic has {n} subscriber(s), after {:.3} s",
                started.elapsed().as_secs_f64()
            );
            return Ok(());
        }
        if shutdown.requested() {
            anyhow::bail!(
                "stopped while waiting for subscribers on {}",
                waiting.join(", ")
            );
        }
        if Instant::now() >= next_say {
            log::info!("waiting for subscribers on {}", waiting.join(", "));
            next_say += Duration::from_secs(5);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn play(cli: Cli, mut node: RosNode, shutdown: Shutdown) -> anyhow::Result<u8> {
    let sel = selection(&cli)?;
    let clock_period = match cli.clock {
        None => None,
        Some(hz) if hz.is_finite() && hz > 0.0 => Some(Duration::from_secs_f64(1.0 / hz)),
        Some(hz) => {
            return Err(usage(format!(
                "--clock {hz}: expected a rate in Hz above 0"
            )))
        }
    };
    let delay = Duration::from_nanos(seconds_ns("--delay", cli.delay)?);
    let list = load(&cli.bag, &sel).map_err(|e| usage(e.to_string()))?;
    for w in &list.warnings {
        log::warn!("{w}");
    }
    if list.messages.is_empty() {
        log::warn!("nothing to play: the selection or the start offset leaves no message");
    }
    let start_ns = list.start_ns(&sel);
    let clock = PlayClock::new(cli.rate, Instant::now(), start_ns, cli.start_paused)
        .map_err(|e| usage(format!("--{e}")))?;
    let overrides = match &cli.qos_profile_overrides_path {
        Some(p) => rosbag::qos::read_overrides(p).map_err(|e| usage(e.to_string()))?,
        None => BTreeMap::new(),
    };
    for (topic, o) in &overrides {
        if !list.topics.iter().any(|t| &t.name == topic) {
            log::warn!("QoS override of {topic}: not a topic played");
        }
        let ignored = o.ignored();
        if !ignored.is_empty() {
            log::warn!(
                "QoS override of {topic}: {} not applied (only reliability, durability and history are)",
                ignored.join(", ")
            );
        }
    }
    let writers = writers(&mut node, &list, &overrides)?;
    let clock_pub = match clock_period {
        Some(p) => Some((
            node.publisher::<Clock>("/clock", dds_link::qos::clock())
                .context("/clock")?,
            p,
        )),
        None => None,
    };
    let mut player = Player {
        list: &list,
        writers,
        clock_pub,
        start_ns,
        played: Played::default(),
        warned_refusal: false,
    };
    if cli.wait_matching_subscriptions > 0 {
        wait_for_subscribers(
            &list,
            &player.writers,
            cli.wait_matching_subscriptions,
            &shutdown,
        )?;
    }
    // On a terminal, single keys as `ros2 bag play` takes them (the settings are put
    // back when this returns); elsewhere, control lines.
    let keys = node_runtime::terminal::RawKeys::enable();
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_time()
        .enable_io()
        .build()
        .context("the tokio runtime")?;
    rt.block_on(async {
        tokio::time::sleep(delay).await;
        let (tx, rx) = mpsc::channel(16);
        if keys.is_some() {
            eprintln!(
                "bag_play: keys: space pause/resume, right arrow or s: next message, q: quit"
            );
            read_keys(tx);
        } else {
            tokio::spawn(read_controls(tx));
        }
        // The clock starts when playing does, not when the bag was read.
        let mut clock = clock;
        clock.restart(Instant::now(), start_ns);
        player.run(clock, rx, cli.loop_, &shutdown).await
    })?;
    // Reliable subscribers get the last messages before the writers go away (at most
    // 2 s each; a subscriber that left is not waited for longer).
    for w in player.writers.iter().flatten() {
        if !w.wait_for_acknowledgments(Duration::from_secs(2))? {
            log::warn!("not every subscriber acknowledged the last messages within 2 s");
            break;
        }
    }
    let p = &player.played;
    log::info!(
        "played {} messages of {} on {} topics{}{}",
        p.messages,
        list.messages.len(),
        list.topics.len(),
        if p.loops > 0 {
            format!(", {} loops", p.loops)
        } else {
            String::new()
        },
        if p.refused > 0 {
            format!(", {} not playable", p.refused)
        } else {
            String::new()
        },
    );
    // The stdin reader may still be blocked in a read; the runtime is not waited for.
    rt.shutdown_background();
    Ok(0)
}

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, PlayerParams>(
        "bag_play",
        |c| &c.common,
        |cli, _cfg, node, sd| play(cli, node, sd),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_read_from_lines() {
        assert_eq!(Control::parse("pause"), Some(Control::Pause));
        assert_eq!(Control::parse(" "), Some(Control::Toggle));
        assert_eq!(Control::parse("s\r"), Some(Control::Step));
        assert_eq!(Control::parse("q"), Some(Control::Quit));
        assert_eq!(Control::parse("jump"), None);
    }
}
