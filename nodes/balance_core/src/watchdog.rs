//! Input deadlines for the controller: when an input is older than its deadline the
//! watchdog trips with a reason naming the input, and the controller holds posture with
//! damping ([`SafeHold`]) until every input is fresh again.

/// The watchdog's verdict.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WatchdogState {
    Ok,
    /// An input was late; the reason names it. The state stays tripped until every input
    /// has been fresh for the recovery time ([`Watchdog::recovering`] meanwhile).
    Tripped(String),
}

/// What a [`Watchdog::check`] changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    None,
    /// It tripped (the `trips`-th time).
    Tripped,
    /// It recovered (the `recoveries`-th time) after being tripped for `tripped_ns`.
    Recovered {
        tripped_ns: u64,
    },
}

/// One guarded input: when it last arrived and when its last gap longer than the deadline
/// ended (it arrived after being late), in ns of the watchdog's clock.
#[derive(Debug, Clone)]
struct Guarded {
    name: String,
    last: Option<u64>,
    gap_end: u64,
}

/// Tracks when each named input was last received (in nanoseconds of any monotonic clock).
///
/// Hysteresis: an input older than `deadline_ns` at a check trips it at once; it clears
/// only once every input has been fresh (no gap longer than the deadline, whether a check
/// saw the gap or not) for `recover_ns`. A loaded machine whose inputs are late now and
/// then thus gives one trip and one recovery per burst instead of one per late sample.
/// The price: after a real outage the law resumes `recover_ns` later. With `recover_ns`
/// 0 it clears at the first check that finds no input late.
#[derive(Debug, Clone)]
pub struct Watchdog {
    pub deadline_ns: u64,
    pub recover_ns: u64,
    inputs: Vec<Guarded>,
    state: WatchdogState,
    /// The input the trip names (index into `inputs`).
    late: Option<usize>,
    /// When it tripped, and the last check that found an input late.
    tripped_at: u64,
    late_seen: u64,
    /// How many times it tripped, and recovered.
    pub trips: u64,
    pub recoveries: u64,
}

impl Watchdog {
    pub fn new(deadline_ns: u64, recover_ns: u64, inputs: &[&str]) -> Self {
        Self {
            deadline_ns,
            recover_ns,
            inputs: inputs
                .iter()
                .map(|n| Guarded {
                    name: n.to_string(),
                    last: None,
                    gap_end: 0,
                })
                .collect(),
            state: WatchdogState::Ok,
            late: None,
            tripped_at: 0,
            late_seen: 0,
            trips: 0,
            recoveries: 0,
        }
    }

    /// Input `i` arrived at `now`.
    pub fn feed(&mut self, i: usize, now: u64) {
        if let Some(slot) = self.inputs.get_mut(i) {
            if slot
                .last
                .is_some_and(|t| now.saturating_sub(t) > self.deadline_ns)
            {
                slot.gap_end = now;
            }
            slot.last = Some(now);
        }
    }

    /// The state at `now`, and what changed. It does not trip before every input has
    /// arrived once: the loop has not started (the law does not run without them), and a
    /// hold then would answer a simulator's step-0 handshake, whose re-sends leave the
    /// inputs that did come 200 ms old, for a loop whose other path is not connected (a
    /// run over a lossy link fell so: the hold recovered, and no command came without the
    /// CoP).
    pub fn check(&mut self, now: u64) -> Transition {
        if self.inputs.iter().any(|g| g.last.is_none()) {
            self.late = None;
            return Transition::None;
        }
        let late = self
            .inputs
            .iter()
            .enumerate()
            .find_map(|(i, g)| match g.last {
                Some(t) if now.saturating_sub(t) > self.deadline_ns => Some((
                    i,
                    format!(
                        "{} older than {:.3} s (last {:.3} s ago)",
                        g.name,
                        self.deadline_ns as f64 * 1e-9,
                        now.saturating_sub(t) as f64 * 1e-9
                    ),
                )),
                _ => None,
            });
        self.late = late.as_ref().map(|(i, _)| *i);
        match (late, &self.state) {
            (Some((_, reason)), WatchdogState::Ok) => {
                self.trips += 1;
                self.tripped_at = now;
                self.late_seen = now;
                self.state = WatchdogState::Tripped(reason);
                Transition::Tripped
            }
            (Some((_, reason)), WatchdogState::Tripped(_)) => {
                self.late_seen = now;
                self.state = WatchdogState::Tripped(reason);
                Transition::None
            }
            (None, WatchdogState::Ok) => Transition::None,
            (None, WatchdogState::Tripped(_)) => {
                if now.saturating_sub(self.fresh_since()) < self.recover_ns {
                    return Transition::None;
                }
                self.recoveries += 1;
                self.state = WatchdogState::Ok;
                Transition::Recovered {
                    tripped_ns: now.saturating_sub(self.tripped_at),
                }
            }
        }
    }

    /// Since when every input has been fresh (the end of the last gap or late check).
    fn fresh_since(&self) -> u64 {
        self.inputs
            .iter()
            .map(|g| g.gap_end)
            .fold(self.late_seen, u64::max)
    }

    pub fn state(&self) -> &WatchdogState {
        &self.state
    }

    /// Tripped, no input late any more, but not yet fresh for the recovery time.
    pub fn recovering(&self) -> bool {
        matches!(self.state, WatchdogState::Tripped(_)) && self.late.is_none()
    }

    /// The name of the input the last `check` found late (the first late one in the order
    /// given to [`Watchdog::new`]), if any: which input a trip is about, without parsing
    /// its reason.
    pub fn late_input(&self) -> Option<&str> {
        self.late
            .and_then(|i| self.inputs.get(i))
            .map(|g| g.name.as_str())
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

    const MS: u64 = 1_000_000;

    #[test]
    fn trips_names_the_input_and_recovers() {
        let mut w = Watchdog::new(5 * MS, 0, &["/cop", "/kinematic_state"]);
        assert_eq!(w.check(100), Transition::None);
        assert_eq!(w.state(), &WatchdogState::Ok);
        w.feed(0, 0);
        w.feed(1, 0);
        assert_eq!(w.check(4 * MS), Transition::None);
        w.feed(1, 4 * MS);
        assert_eq!(w.check(6 * MS), Transition::Tripped);
        match w.state() {
            WatchdogState::Tripped(r) => assert!(r.starts_with("/cop older than 0.005 s"), "{r}"),
            s => panic!("{s:?}"),
        }
        assert_eq!(w.trips, 1);
        assert_eq!(w.late_input(), Some("/cop"));
        // The cop comes back, kinematic_state is late now: still tripped, naming it.
        w.feed(0, 10 * MS);
        assert_eq!(w.check(10 * MS), Transition::None);
        assert!(matches!(w.state(), WatchdogState::Tripped(_)));
        assert_eq!(w.late_input(), Some("/kinematic_state"));
        assert_eq!(w.trips, 1);
        w.feed(1, 10_500_000);
        assert_eq!(
            w.check(11 * MS),
            Transition::Recovered { tripped_ns: 5 * MS }
        );
        assert_eq!(w.state(), &WatchdogState::Ok);
        assert_eq!(w.late_input(), None);
        assert_eq!((w.trips, w.recoveries), (1, 1));
    }

    #[test]
    fn does_not_trip_before_every_input_has_come() {
        let mut w = Watchdog::new(5 * MS, 0, &["kinematic_state", "cop"]);
        w.feed(0, 0);
        // kinematic_state 200 ms old, the cop never seen: the loop has not started.
        assert_eq!(w.check(200 * MS), Transition::None);
        assert_eq!(w.state(), &WatchdogState::Ok);
        assert_eq!(w.late_input(), None);
        // Once both have come, a late one trips it.
        w.feed(1, 200 * MS);
        assert_eq!(w.check(201 * MS), Transition::Tripped);
        assert_eq!(w.late_input(), Some("kinematic_state"));
    }

    #[test]
    fn recovers_only_after_every_input_was_fresh_for_the_recovery_time() {
        let mut w = Watchdog::new(5 * MS, 20 * MS, &["cop", "kinematic_state"]);
        w.feed(0, 0);
        w.feed(1, 0);
        assert_eq!(w.check(6 * MS), Transition::Tripped);
        // Both back at 7 ms: recovering, not yet recovered.
        w.feed(0, 7 * MS);
        w.feed(1, 7 * MS);
        for t in (8..27).map(|k| k * MS) {
            w.feed(0, t);
            w.feed(1, t);
            assert_eq!(w.check(t), Transition::None, "at {t}");
            assert!(w.recovering());
        }
        // A gap the checks never saw (kinematic_state 6 ms late, fed before the next
        // check) restarts the recovery time from its end.
        w.feed(0, 30 * MS);
        w.feed(1, 33 * MS);
        w.feed(0, 33 * MS);
        assert_eq!(w.check(33 * MS), Transition::None);
        for t in (34..53).map(|k| k * MS) {
            w.feed(0, t);
            w.feed(1, t);
            assert_eq!(w.check(t), Transition::None, "at {t}");
        }
        w.feed(0, 53 * MS);
        w.feed(1, 53 * MS);
        assert_eq!(
            w.check(53 * MS),
            Transition::Recovered {
                tripped_ns: 47 * MS
            }
        );
        assert!(!w.recovering());
        assert_eq!((w.trips, w.recoveries), (1, 1));
        // Late again after the recovery: a second trip. A late input while it recovers
        // is the same trip going on, naming that input.
        w.feed(0, 54 * MS);
        assert_eq!(w.check(60 * MS), Transition::Tripped);
        w.feed(1, 61 * MS);
        w.feed(0, 61 * MS);
        assert_eq!(w.check(62 * MS), Transition::None);
        w.feed(0, 69 * MS);
        assert_eq!(w.check(70 * MS), Transition::None);
        assert_eq!(w.late_input(), Some("kinematic_state"));
        assert_eq!((w.trips, w.recoveries), (2, 1));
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
