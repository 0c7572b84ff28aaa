//! Logs to stderr in the ROS console format `[LEVEL] [time] [node]: message`, with the
//! level from `--log-level` (the DDS libraries only show errors unless at debug).

use log::LevelFilter;
use std::io::Write;

/// Maps an rcl level name to a `log` filter (`fatal` shows errors).
pub fn level_filter(level: &str) -> LevelFilter {
    match level {
        "debug" => LevelFilter::Debug,
        "info" => LevelFilter::Info,
        "warn" => LevelFilter::Warn,
        _ => LevelFilter::Error,
    }
}

/// Installs the logger; a second call is harmless.
pub fn init(node_name: &str, level: &str) {
    let filter = level_filter(level);
    let lib = if filter >= LevelFilter::Debug {
        LevelFilter::Warn
    } else {
        LevelFilter::Error
    };
    let name = node_name.to_string();
    let _ = env_logger::Builder::new()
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
        .try_init();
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
