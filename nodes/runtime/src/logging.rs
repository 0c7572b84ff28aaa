//! Logs to stderr in the ROS console format `[LEVEL] [time] [node]: message`, with the
//! level from `--log-level` (the DDS libraries only show errors unless at debug), and,
//! once a node has set a [`Sink`], to `/rosout` too (our own records, not the DDS
//! libraries': a record emitted while publishing to /rosout must not publish again).

use log::LevelFilter;
use std::cell::Cell;
use std::io::Write;
use std::sync::OnceLock;

/// Where records go besides stderr: `(level, message, file, line)`.
pub type Sink = Box<dyn Fn(log::Level, &str, &str, u32) + Send + Sync>;

static SINK: OnceLock<Sink> = OnceLock::new();

thread_local! {
    static IN_SINK: Cell<bool> = const { Cell::new(false) };
}

/// Sets the second destination of log records (once per process).
pub fn set_sink(sink: Sink) {
    let _ = SINK.set(sink);
}

struct Logger {
    inner: env_logger::Logger,
}

impl log::Log for Logger {
    fn enabled(&self, m: &log::Metadata) -> bool {
        self.inner.enabled(m)
    }
    fn log(&self, rec: &log::Record) {
        if !self.inner.matches(rec) {
            return;
        }
        self.inner.log(rec);
        let ours = !["rustdds", "ros2_client", "mio", "speedy"]
            .iter()
            .any(|p| rec.target().starts_with(p));
        if let (true, Some(sink)) = (ours, SINK.get()) {
            if !IN_SINK.with(|f| f.replace(true)) {
                let msg = rec.args().to_string();
                sink(
                    rec.level(),
                    &msg,
                    rec.file().unwrap_or(""),
                    rec.line().unwrap_or(0),
                );
                IN_SINK.with(|f| f.set(false));
            }
        }
    }
    fn flush(&self) {
        self.inner.flush();
    }
}

/// Maps an rcl level name to a `log` filter (`fatal` shows errors).
pub fn level_filter(level: &str) -> LevelFilter {
    match level {
        "debug" => LevelFilter::Debug,
        "info" => LevelFilter::Info,
        "warn" => LevelFilter::Warn,
        _ => LevelFilter::Error,
    }
}

/// The logger name whose `--log-level` sets the DDS libraries' level (rustdds and
/// ros2-client), as `--log-level rcl:=debug` does for rcl's.
pub const DDS_LOGGER: &str = "rustdds";

/// Installs the logger; a second call is harmless. The DDS libraries log at `dds_level`
/// when given (`--log-level rustdds:=debug`), else only errors, or warnings when the node
/// is at debug.
pub fn init(node_name: &str, level: &str, dds_level: Option<&str>) {
    let filter = level_filter(level);
    let lib = match dds_level {
        Some(l) => level_filter(l),
        None if filter >= LevelFilter::Debug => LevelFilter::Warn,
        None => LevelFilter::Error,
    };
    let name = node_name.to_string();
    let inner = env_logger::Builder::new()
        .filter_level(filter)
        .filter_module("rustdds", lib)
        .filter_module("ros2_client", lib)
        .filter_module("mio", LevelFilter::Error)
        .format(move |buf, rec| {
            let t = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_secs_f64())
                .unwrap_or(0.0);
            let lvl = match rec.level() {
                log::Level::Error => "ERROR",
                log::Level::Warn => "WARN",
                log::Level::Info => "INFO",
                log::Level::Debug => "DEBUG",
                log::Level::Trace => "DEBUG",
            };
            writeln!(buf, "[{lvl}] [{t:.6}] [{name}]: {}", rec.args())
        })
        .target(env_logger::Target::Stderr)
        .build();
    let max = inner.filter();
    if log::set_boxed_logger(Box::new(Logger { inner })).is_ok() {
        log::set_max_level(max);
    }
}

/// Counts a repeated fault and says when to log it: the 1st, 2nd, 4th, 8th, ...
/// occurrence, so a persistent fault at 1 kHz stays visible without flooding the log.
#[derive(Debug, Clone, Copy, Default)]
pub struct Repeated(u64);

impl Repeated {
    /// Records one occurrence; returns the count when this one should be logged.
    pub fn hit(&mut self) -> Option<u64> {
        self.0 += 1;
        self.0.is_power_of_two().then_some(self.0)
    }

    pub fn count(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::Repeated;

    #[test]
    fn logs_at_powers_of_two() {
        let mut r = Repeated::default();
        let logged: Vec<u64> = (0..20).filter_map(|_| r.hit()).collect();
        assert_eq!(logged, vec![1, 2, 4, 8, 16]);
        assert_eq!(r.count(), 20);
    }
}
