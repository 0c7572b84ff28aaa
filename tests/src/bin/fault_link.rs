//! `fault_link`: the network between two hosts, with faults, for the two-host tests.
//!
//! Two network namespaces stand for the robot's computer and the controller's; this
//! process joins them by a TUN device in each (`ft0`), copying every IP packet from one
//! to the other, and applies on the way what `tc netem` would on a wire: loss,
//! duplication, a delay with jitter, reordering, and a partition turned on and off from
//! stdin. `netem` itself is not used because the kernels these tests run on are not
//! guaranteed to have it (the CI machines' kernel is built without `sch_netem`); TUN is
//! in every kernel, and a userspace link also reports exactly what it did to each packet.
//!
//! Faults apply to both directions alike, independently per packet, from a seeded
//! generator (`--seed`): the same arguments give the same decisions for the same packet
//! sequence. Semantics as netem's: `--reorder P` sends P % of the packets at once and
//! delays the rest (so it needs `--delay-ms`); jitter is uniform in ±`--jitter-ms`, and a
//! jittered packet may overtake an earlier one, as with netem without a rate.
//!
//! Protocol: prints `ready` when both devices exist (the caller then gives them
//! addresses), reads commands from stdin, one per line (`partition`, `heal`, `stats`,
//! `exit`), answers each with a line (`partition wall_ns=N`: the wall clock, Unix ns, at
//! which the link went down), and on `exit` or end of input prints the counts as one
//! JSON line and exits 0. Needs CAP_NET_ADMIN (root) and `/dev/net/tun`; exits 2 naming
//! what failed otherwise.

use anyhow::{bail, Context};
use clap::Parser;
use rand::{rngs::StdRng, RngExt, SeedableRng};
use std::collections::BinaryHeap;
use std::io::{BufRead, Write};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

#[derive(Parser, Debug)]
#[command(
    name = "fault_link",
    about = "Two network namespaces joined by a faulty link"
)]
struct Cli {
    /// The first namespace (`ip netns` name; the robot's host).
    #[arg(long)]
    a: String,
    /// The second namespace (the controller's host).
    #[arg(long)]
    b: String,
    /// The TUN device's name in each namespace.
    #[arg(long, default_value = "ft0")]
    dev: String,
    /// Packets lost [%].
    #[arg(long, default_value_t = 0.0)]
    loss: f64,
    /// Packets sent twice [%].
    #[arg(long, default_value_t = 0.0)]
    duplicate: f64,
    /// One-way delay [ms].
    #[arg(long, default_value_t = 0.0)]
    delay_ms: f64,
    /// Uniform jitter of the delay, ± [ms].
    #[arg(long, default_value_t = 0.0)]
    jitter_ms: f64,
    /// Packets sent at once instead of delayed [%] (netem's reorder).
    #[arg(long, default_value_t = 0.0)]
    reorder: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// One direction's counts.
#[derive(Default, Debug)]
struct Counts {
    packets: u64,
    bytes: u64,
    lost: u64,
    partitioned: u64,
    duplicated: u64,
    reordered: u64,
    delivered: u64,
    /// Writes the receiving device refused (its queue full).
    refused: u64,
}

impl Counts {
    fn json(&self) -> String {
        format!(
            "{{\"packets\":{},\"bytes\":{},\"lost\":{},\"partitioned\":{},\"duplicated\":{},\"reordered\":{},\"delivered\":{},\"refused\":{}}}",
            self.packets,
            self.bytes,
            self.lost,
            self.partitioned,
            self.duplicated,
            self.reordered,
            self.delivered,
            self.refused
        )
    }
}

/// A packet waiting for its delivery time (a min-heap on `due`, then arrival order).
struct Pending {
    due: Instant,
    seq: u64,
    to: usize,
    data: Vec<u8>,
}

impl PartialEq for Pending {
    fn eq(&self, o: &Self) -> bool {
        (self.due, self.seq) == (o.due, o.seq)
    }
}
impl Eq for Pending {}
impl PartialOrd for Pending {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Pending {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        (o.due, o.seq).cmp(&(self.due, self.seq))
    }
}

/// Enters namespace `name` (this thread) through its `/var/run/netns` file.
fn enter_netns(name: &str) -> anyhow::Result<()> {
    let path = format!("/var/run/netns/{name}");
    let f = std::fs::File::open(&path).with_context(|| format!("network namespace {path}"))?;
    // SAFETY: setns on an open namespace file descriptor; it changes only this thread's
    // network namespace.
    if unsafe { libc::setns(f.as_raw_fd(), libc::CLONE_NEWNET) } != 0 {
        bail!("setns({path}): {}", std::io::Error::last_os_error());
    }
    Ok(())
}

/// Creates TUN device `dev` (layer 3, no packet information header) in the current
/// namespace, non-blocking; it disappears with the descriptor.
fn open_tun(dev: &str) -> anyhow::Result<OwnedFd> {
    let path = c"/dev/net/tun";
    // SAFETY: open(2) on a constant NUL-terminated path.
    let fd = unsafe { libc::open(path.as_ptr(), libc::O_RDWR | libc::O_NONBLOCK) };
    if fd < 0 {
        bail!("/dev/net/tun: {}", std::io::Error::last_os_error());
    }
    // SAFETY: fd was just opened and is owned by nobody else.
    let fd = unsafe { OwnedFd::from_raw_fd(fd) };
    // SAFETY: ifreq is plain data; all-zero is a valid value.
    let mut req: libc::ifreq = unsafe { std::mem::zeroed() };
    if dev.len() >= req.ifr_name.len() || dev.bytes().any(|b| b == 0) {
        bail!("device name {dev:?}: at most 15 bytes, no NUL");
    }
    for (d, s) in req.ifr_name.iter_mut().zip(dev.bytes()) {
        *d = s as libc::c_char;
    }
    req.ifr_ifru.ifru_flags = (libc::IFF_TUN | libc::IFF_NO_PI) as libc::c_short;
    // SAFETY: TUNSETIFF reads and writes one ifreq, which lives across the call.
    if unsafe { libc::ioctl(fd.as_raw_fd(), libc::TUNSETIFF, &mut req) } < 0 {
        bail!("TUNSETIFF {dev}: {}", std::io::Error::last_os_error());
    }
    Ok(fd)
}

fn wall_ns() -> u128 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos())
}

struct Link {
    cli: Cli,
    rng: StdRng,
    partitioned: bool,
    queue: BinaryHeap<Pending>,
    seq: u64,
    counts: [Counts; 2],
}

impl Link {
    /// What happens to one packet arriving from side `from` at `now`.
    fn arrive(&mut self, from: usize, data: &[u8], now: Instant, fds: &[OwnedFd; 2]) {
        let to = 1 - from;
        let c = &mut self.counts[from];
        c.packets += 1;
        c.bytes += data.len() as u64;
        if self.partitioned {
            c.partitioned += 1;
            return;
        }
        if self.cli.loss > 0.0 && self.rng.random_bool(self.cli.loss / 100.0) {
            c.lost += 1;
            return;
        }
        let copies = if self.cli.duplicate > 0.0 && self.rng.random_bool(self.cli.duplicate / 100.0)
        {
            c.duplicated += 1;
            2
        } else {
            1
        };
        for _ in 0..copies {
            let mut delay = self.cli.delay_ms;
            if self.cli.jitter_ms > 0.0 {
                delay += self
                    .rng
                    .random_range(-self.cli.jitter_ms..=self.cli.jitter_ms);
            }
            if self.cli.reorder > 0.0 && self.rng.random_bool(self.cli.reorder / 100.0) {
                self.counts[from].reordered += 1;
                delay = 0.0;
            }
            if delay <= 0.0 {
                self.send(to, data, fds);
            } else {
                self.seq += 1;
                self.queue.push(Pending {
                    due: now + Duration::from_secs_f64(delay * 1e-3),
                    seq: self.seq,
                    to,
                    data: data.to_vec(),
                });
            }
        }
    }

    /// Writes one packet into side `to`'s device.
    fn send(&mut self, to: usize, data: &[u8], fds: &[OwnedFd; 2]) {
        let from = 1 - to;
        // SAFETY: write(2) of a live buffer to an open descriptor.
        let n = unsafe { libc::write(fds[to].as_raw_fd(), data.as_ptr().cast(), data.len()) };
        if n < 0 {
            self.counts[from].refused += 1;
        } else {
            self.counts[from].delivered += 1;
        }
    }

    fn stats(&self) -> String {
        format!(
            "{{\"a_to_b\":{},\"b_to_a\":{}}}",
            self.counts[0].json(),
            self.counts[1].json()
        )
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    for (name, v) in [
        ("loss", cli.loss),
        ("duplicate", cli.duplicate),
        ("reorder", cli.reorder),
    ] {
        if !(0.0..=100.0).contains(&v) {
            bail!("--{name} {v}: a percentage, 0 to 100");
        }
    }
    if !(cli.delay_ms >= 0.0
        && cli.jitter_ms >= 0.0
        && cli.delay_ms.is_finite()
        && cli.jitter_ms.is_finite())
    {
        bail!("--delay-ms and --jitter-ms: finite, not negative");
    }
    enter_netns(&cli.a)?;
    let fa = open_tun(&cli.dev).with_context(|| format!("namespace {}", cli.a))?;
    enter_netns(&cli.b)?;
    let fb = open_tun(&cli.dev).with_context(|| format!("namespace {}", cli.b))?;
    let fds = [fa, fb];
    // Timer slack of 1 µs: the delay queue's wake-ups are not rounded to 50 µs.
    // SAFETY: prctl with integer arguments.
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1u64) };
    let mut out = std::io::stdout().lock();
    writeln!(out, "ready")?;
    out.flush()?;
    // Commands come from a thread reading stdin (a pipe is not worth polling by hand).
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    std::thread::spawn(move || {
        for line in std::io::stdin().lock().lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                return;
            }
        }
        let _ = tx.send("exit".into());
    });
    let mut link = Link {
        rng: StdRng::seed_from_u64(cli.seed),
        cli,
        partitioned: false,
        queue: BinaryHeap::new(),
        seq: 0,
        counts: Default::default(),
    };
    let mut buf = vec![0u8; 65_536];
    loop {
        while let Ok(cmd) = rx.try_recv() {
            match cmd.trim() {
                "partition" => {
                    link.partitioned = true;
                    writeln!(out, "partition wall_ns={}", wall_ns())?;
                }
                "heal" => {
                    link.partitioned = false;
                    writeln!(out, "heal wall_ns={}", wall_ns())?;
                }
                "stats" => writeln!(out, "{}", link.stats())?,
                "exit" => {
                    writeln!(out, "{}", link.stats())?;
                    out.flush()?;
                    return Ok(());
                }
                other => writeln!(out, "error unknown command {other:?}")?,
            }
            out.flush()?;
        }
        // Deliver what is due; then wait for a packet, the next due time, or 10 ms (the
        // command thread's latency).
        let now = Instant::now();
        while link.queue.peek().is_some_and(|p| p.due <= now) {
            if let Some(p) = link.queue.pop() {
                link.send(p.to, &p.data, &fds);
            }
        }
        let wait = link
            .queue
            .peek()
            .map_or(Duration::from_millis(10), |p| {
                p.due.saturating_duration_since(now)
            })
            .min(Duration::from_millis(10));
        let mut pfd = [
            libc::pollfd {
                fd: fds[0].as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            },
            libc::pollfd {
                fd: fds[1].as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            },
        ];
        let ts = libc::timespec {
            tv_sec: wait.as_secs() as libc::time_t,
            tv_nsec: wait.subsec_nanos() as libc::c_long,
        };
        // SAFETY: ppoll on two pollfds that live across the call, no signal mask.
        let r = unsafe { libc::ppoll(pfd.as_mut_ptr(), 2, &ts, std::ptr::null()) };
        if r < 0 {
            let e = std::io::Error::last_os_error();
            if e.kind() == std::io::ErrorKind::Interrupted {
                continue;
            }
            bail!("ppoll: {e}");
        }
        for (side, p) in pfd.iter_mut().enumerate() {
            if p.revents & libc::POLLIN == 0 {
                continue;
            }
            loop {
                // SAFETY: read(2) into a live buffer of its length.
                let n = unsafe {
                    libc::read(fds[side].as_raw_fd(), buf.as_mut_ptr().cast(), buf.len())
                };
                if n <= 0 {
                    break; // EAGAIN: drained
                }
                let len = (n as usize).min(buf.len());
                let now = Instant::now();
                if let Some(packet) = buf.get(..len) {
                    link.arrive(side, packet, now, &fds);
                }
            }
        }
    }
}

fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fault_link: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
