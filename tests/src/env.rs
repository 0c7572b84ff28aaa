//! The machine and the environment the tests run in: the repository, the release
//! binaries, the ROS domain ids, the test venv, and the stress mode.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU16, Ordering};

/// The environment variable of the stress mode: `BALANCE_STRESS=N` runs N busy threads
/// beside every graph of the test process ([`stress_if_asked`]).
pub const STRESS_VAR: &str = "BALANCE_STRESS";

/// The environment variable of extra ROS arguments: `BALANCE_TEST_ROS_ARGS="--log-level
/// rustdds:=debug"` appends them (split at whitespace) to every node a [`crate::Graph`]
/// starts, to see what a failing test's nodes did.
pub const ROS_ARGS_VAR: &str = "BALANCE_TEST_ROS_ARGS";

/// The extra ROS arguments of [`ROS_ARGS_VAR`] (none when unset).
pub fn extra_ros_args() -> Vec<String> {
    std::env::var(ROS_ARGS_VAR)
        .map(|v| v.split_whitespace().map(str::to_string).collect())
        .unwrap_or_default()
}

/// The environment variable that keeps a failed test's files: with
/// `BALANCE_TEST_KEEP=DIR`, a [`crate::Graph`] dropped while its test panics copies its
/// directory's files (every node's whole log, the trajectory, the stats) into a new
/// directory under DIR and says where on stderr; without it they go with the test.
pub const KEEP_VAR: &str = "BALANCE_TEST_KEEP";

/// Copies the files of `dir` into a new directory under [`KEEP_VAR`]'s, when it is set.
pub fn keep_if_asked(dir: &std::path::Path) {
    let Some(base) = std::env::var_os(KEEP_VAR) else {
        return;
    };
    // A tempdir's name starts with a dot; the copy's does not, so that `ls DIR` shows it.
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .map_or("graph", |n| n.trim_start_matches('.'));
    let to = std::path::Path::new(&base).join(format!("{name}-{}", std::process::id()));
    let copied = std::fs::create_dir_all(&to).and_then(|()| {
        for e in std::fs::read_dir(dir)? {
            let e = e?;
            if e.file_type()?.is_file() {
                std::fs::copy(e.path(), to.join(e.file_name()))?;
            }
        }
        Ok(())
    });
    match copied {
        Ok(()) => eprintln!(
            "{KEEP_VAR}: the failed graph's files are in {}",
            to.display()
        ),
        Err(e) => eprintln!(
            "{KEEP_VAR}: cannot copy {} to {}: {e}",
            dir.display(),
            to.display()
        ),
    }
}

/// Other work beside the tests, as a user's machine has it (a `pip install`, a build):
/// with `BALANCE_STRESS=N` (N >= 1), the first call starts N threads that each keep a CPU
/// busy until the test process ends, sweeping a 16 MiB buffer so that they also take
/// the caches and the memory bus. Without it, nothing. Returns N.
pub fn stress_if_asked() -> usize {
    static HOGS: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *HOGS.get_or_init(|| {
        let n = std::env::var(STRESS_VAR)
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .unwrap_or(0);
        for _ in 0..n {
            std::thread::spawn(|| {
                let mut buf = vec![1u64; 2 << 20];
                let mut x = 0x9e37_79b9_7f4a_7c15u64;
                loop {
                    for v in buf.iter_mut() {
                        x = x.rotate_left(7) ^ *v;
                        *v = x.wrapping_mul(3);
                    }
                    std::hint::black_box(&buf);
                }
            });
        }
        if n > 0 {
            eprintln!("{STRESS_VAR}={n}: {n} busy threads beside the graphs");
        }
        n
    })
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A release binary of the workspace; the test command builds them first (README).
pub fn bin(name: &str) -> PathBuf {
    let p = root().join("target/release").join(name);
    assert!(
        p.exists(),
        "{} is missing: run `cargo build --release --bins` before the tests",
        p.display()
    );
    p
}

/// The domain ids the graphs take turns on.
const DOMAINS: std::ops::RangeInclusive<u16> = 101..=220;

/// A domain id for one graph (101..=220), the next of a counter that every test process on
/// this machine shares (a file in the temporary directory, locked while it is read and
/// written): a graph gets a domain that the 119 graphs started before it did not have. A
/// node killed without a goodbye stays matched for its participant's lease (50 s), so a
/// later graph on its domain — in the next test binary, say — would see its readers.
/// Without the file (unwritable temp dir) the id falls back to this process's own turns.
pub fn domain_id() -> u16 {
    let count = DOMAINS.end() - DOMAINS.start() + 1;
    let turn = shared_turn(count).unwrap_or_else(|_| {
        static NEXT: AtomicU16 = AtomicU16::new(0);
        (std::process::id() % 12) as u16 * 10 + NEXT.fetch_add(1, Ordering::Relaxed)
    });
    DOMAINS.start() + turn % count
}

/// Takes the next of `count` turns from the counter file shared by the test processes.
fn shared_turn(count: u16) -> std::io::Result<u16> {
    use std::io::{Read, Seek, Write};
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(std::env::temp_dir().join("balance_stack_test_domains"))?;
    f.lock()?;
    let mut text = String::new();
    f.read_to_string(&mut text)?;
    let turn = text.trim().parse::<u16>().unwrap_or(0) % count;
    f.set_len(0)?;
    f.rewind()?;
    write!(f, "{}", (turn + 1) % count)?;
    Ok(turn)
}
/// The Python of the test venv (`BALANCE_VENV`, default `.venv`), which
/// `launch_scripts/test.sh` fills with the independent readers (rosbags, mcap).
pub fn venv_python() -> PathBuf {
    let venv = std::env::var("BALANCE_VENV").unwrap_or_else(|_| ".venv".into());
    let p = root().join(venv).join("bin/python");
    assert!(
        p.exists(),
        "{} is missing: run launch_scripts/test.sh",
        p.display()
    );
    p
}
