//! The realtime watchdog's trips and recoveries in the log, shared by every law: the first
//! trip and the first recovery are logged with their reason, later ones only at powers of
//! two with the count so far (a loaded machine whose inputs are late now and then writes a
//! few lines, not one per flap); the closing line and `controller/status`
//! (`watchdog_trips`, `watchdog_recoveries`) carry the totals.

use balance_core::watchdog::{Transition, Watchdog, WatchdogState};
use node_runtime::logging::Repeated;

#[derive(Debug, Default)]
pub struct TripLog {
    trips: Repeated,
    recoveries: Repeated,
}

impl TripLog {
    /// Logs `change`, the outcome of a check of `w`; `action` says what safe mode does
    /// (only built when the line is logged).
    pub fn note(&mut self, change: Transition, w: &Watchdog, action: impl FnOnce() -> String) {
        match change {
            Transition::None => {}
            Transition::Tripped => {
                if let Some(n) = self.trips.hit() {
                    let why = match w.state() {
                        WatchdogState::Tripped(r) => r.as_str(),
                        WatchdogState::Ok => "",
                    };
                    log::warn!(
                        "watchdog: {why}; safe mode: {}{}",
                        action(),
                        if n > 1 {
                            format!(" (trip {n}; later trips are logged at powers of two)")
                        } else {
                            String::new()
                        }
                    );
                }
            }
            Transition::Recovered { tripped_ns } => {
                if let Some(n) = self.recoveries.hit() {
                    log::info!(
                        "inputs back: every input fresh for {} s, leaving safe mode after {:.3} s, resuming the law (recovery {n} of {} trips)",
                        w.recover_ns as f64 * 1e-9,
                        tripped_ns as f64 * 1e-9,
                        w.trips
                    );
                }
            }
        }
    }
}
