//! Input deadlines for the controller: when an input is older than its deadline the
//! watchdog trips with a reason naming the input, and the controller holds posture with
//! damping ([`SafeHold`]) until every input is fresh again.

/// The watchdog's verdict.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WatchdogState {
    Ok,
    Tripped(String),
}

/// Tracks when each named input was last received (in nanoseconds of any monotonic clock).
#[derive(Debug, Clone)]
pub struct Watchdog {
    pub deadline_ns: u64,
    inputs: Vec<(String, Option<u64>)>,
    state: WatchdogState,
    /// The input the trip names (index into `inputs`).
    late: Option<usize>,
    /// How many times it tripped.
    pub trips: u64,
}

impl Watchdog {
    pub fn new(deadline_ns: u64, inputs: &[&str]) -> Self {
        Self {
            deadline_ns,
            inputs: inputs.iter().map(|n| (n.to_string(), None)).collect(),
            state: WatchdogState::Ok,
            late: None,
            trips: 0,
        }
    }

    /// Input `i` arrived at `now`.
    pub fn feed(&mut self, i: usize, now: u64) {
        if let Some(slot) = self.inputs.get_mut(i) {
            slot.1 = Some(now);
        }
    }

    /// Whether every input has arrived at least once.
    pub fn all_seen(&self) -> bool {
        self.inputs.iter().all(|(_, t)| t.is_some())
    }

    /// The state at `now`. Before an input first arrives it does not count as late (the
    /// controller does not run without it anyway).
    pub fn check(&mut self, now: u64) -> &WatchdogState {
        let late = self
            .inputs
            .iter()
            .enumerate()
            .find_map(|(i, (name, t))| match t {
                Some(t) if now.saturating_sub(*t) > self.deadline_ns => Some((
                    i,
                    format!(
                        "{name} older than {:.3} s (last {:.3} s ago)",
                        self.deadline_ns as f64 * 1e-9,
                        (now - t) as f64 * 1e-9
                    ),
                )),
                _ => None,
            });
        self.late = late.as_ref().map(|(i, _)| *i);
        let late = late.map(|(_, reason)| reason);
        match (late, &self.state) {
            (Some(reason), WatchdogState::Ok) => {
                self.trips += 1;
                self.state = WatchdogState::Tripped(reason);
            }
            (Some(reason), WatchdogState::Tripped(_)) => {
                self.state = WatchdogState::Tripped(reason)
            }
            (None, _) => self.state = WatchdogState::Ok,
        }
        &self.state
    }

    pub fn state(&self) -> &WatchdogState {
        &self.state
    }

    /// The name of the input the last `check` found late (the first late one in the order
    /// given to [`Watchdog::new`]), if any: which input a trip is about, without parsing
    /// its reason.
    pub fn late_input(&self) -> Option<&str> {
        self.late.map(|i| self.inputs[i].0.as_str())
    }
}

/// The safe behaviour: hold the posture at entry with a PD about it, on top of the last
/// good torque (so entering it causes no jump): `tau = tau_hold + K_p (th_hold - th) - K_d thd`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeHold {
    pub theta_hold: f64,
    pub tau_hold: f64,
    pub kp: f64,
    pub kd: f64,
}

impl SafeHold {
    pub fn torque(&self, theta: f64, theta_dot: f64) -> f64 {
        self.tau_hold + self.kp * (self.theta_hold - theta) - self.kd * theta_dot
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trips_names_the_input_and_recovers() {
        let mut w = Watchdog::new(5_000_000, &["/cop", "/kinematic_state"]);
        assert_eq!(w.check(100), &WatchdogState::Ok);
        w.feed(0, 0);
        w.feed(1, 0);
        assert_eq!(w.check(4_000_000), &WatchdogState::Ok);
        w.feed(1, 4_000_000);
        match w.check(6_000_000).clone() {
            WatchdogState::Tripped(r) => assert!(r.starts_with("/cop older than 0.005 s"), "{r}"),
            s => panic!("{s:?}"),
        }
        assert_eq!(w.trips, 1);
        assert_eq!(w.late_input(), Some("/cop"));
        // The cop comes back, kinematic_state is late now: still tripped, naming it.
        w.feed(0, 10_000_000);
        assert!(matches!(w.check(10_000_000), WatchdogState::Tripped(_)));
        assert_eq!(w.late_input(), Some("/kinematic_state"));
        assert_eq!(w.trips, 1);
        w.feed(1, 10_500_000);
        assert_eq!(w.check(11_000_000), &WatchdogState::Ok);
        assert_eq!(w.late_input(), None);
    }

    #[test]
    fn safe_hold_is_continuous_at_entry() {
        let h = SafeHold {
            theta_hold: -0.1,
            tau_hold: 0.2,
            kp: 6.0,
            kd: 1.25,
        };
        assert_eq!(h.torque(-0.1, 0.0), 0.2);
        assert!(h.torque(0.0, 0.0) < 0.2);
    }
}
