//! The fixed-rate tick of a realtime loop: absolute deadlines, so the rate does not drift
//! by the wake-ups' lateness, and what to do when a wake-up is late anyway ([`Overrun`]).
//! Used by the simulator's realtime loop and by the bench's timer floor (the same wake-up
//! path without DDS or any loop behind it).

use std::time::{Duration, Instant};

crate::param_enum! {
    /// What a tick does when it wakes more than [`Schedule::REPHASE_AFTER`] of a period late
    /// (the host stalled the thread or its CPU): sim_robot's `realtime_overrun`.
    pub enum Overrun {
        /// Keep the grid: the next ticks stay where they were, so they follow the late one
        /// closely (back to back after a stall of several periods), as a hardware clock would.
        /// The loop's window for the late tick's output is cut by the lateness.
        CatchUp = "catch_up",
        /// Restart the grid at the late tick: the next tick is a whole period after it. The
        /// simulated world waits out the stall instead of running ahead of its controller, so
        /// every window is at least 90 % of a period; simulated time lags the wall clock by the
        /// lateness, which [`Schedule::lag`] adds up.
        Rephase = "rephase",
    }
}

impl Overrun {
    /// The policy's name, as parameters and reports spell it (`catch_up`, `rephase`).
    pub fn name(self) -> &'static str {
        self.as_str()
    }
}

impl std::str::FromStr for Overrun {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::parse(s)
            .ok_or_else(|| format!("overrun policy '{s}': expected 'catch_up' or 'rephase'"))
    }
}

/// One wake-up of a [`Schedule`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tick {
    /// How late it woke against its deadline.
    pub lateness: Duration,
    /// Whether the grid was restarted at it ([`Overrun::Rephase`]).
    pub rephased: bool,
}

/// Ticks `k = 0, 1, …` a period apart from `start`, with an [`Overrun`] policy.
#[derive(Clone, Debug)]
pub struct Schedule {
    period: Duration,
    spin: Duration,
    overrun: Overrun,
    /// The grid: tick `k` is due at `anchor + (k - anchor_k) * period`.
    anchor: Instant,
    anchor_k: u64,
    rephased: u64,
    lag: Duration,
}

impl Schedule {
    /// Lateness beyond which [`Overrun::Rephase`] restarts the grid: a tenth of a period
    /// (below it the window stays at least 90 % of a period, and sim time does not drift by
    /// the ordinary wake-up jitter).
    pub const REPHASE_AFTER: u32 = 10;

    /// Tick 0 is due at `start`; each sleeps to `spin` before its deadline, then spins.
    pub fn new(start: Instant, period: Duration, spin: Duration, overrun: Overrun) -> Self {
        Self {
            period,
            spin,
            overrun,
            anchor: start,
            anchor_k: 0,
            rephased: 0,
            lag: Duration::ZERO,
        }
    }

    /// When tick `k` is due (ticks are waited for in increasing order).
    pub fn deadline(&self, k: u64) -> Instant {
        self.anchor + self.period * k.saturating_sub(self.anchor_k) as u32
    }

    /// Sleeps until tick `k` is due and returns how it went.
    pub fn wait(&mut self, k: u64) -> Tick {
        let deadline = self.deadline(k);
        sleep_until(deadline, self.spin);
        self.woke(k, deadline, Instant::now())
    }

    /// Books tick `k`, due at `deadline`, as woken at `now`: the policy's decision.
    fn woke(&mut self, k: u64, deadline: Instant, now: Instant) -> Tick {
        let lateness = now.saturating_duration_since(deadline);
        let rephased =
            self.overrun == Overrun::Rephase && lateness > self.period / Self::REPHASE_AFTER;
        if rephased {
            self.anchor = now;
            self.anchor_k = k;
            self.rephased += 1;
            self.lag += lateness;
        }
        Tick { lateness, rephased }
    }

    /// How many ticks restarted the grid.
    pub fn rephased(&self) -> u64 {
        self.rephased
    }

    /// How far the grid has fallen behind the one from `start` (the sum of the lateness
    /// of the rephased ticks): simulated time behind the wall clock.
    pub fn lag(&self) -> Duration {
        self.lag
    }
}

/// Sets the calling thread's timer slack to 1 ns (the default 50 µs lets the kernel
/// coalesce wake-ups that late). Only affects this thread.
pub fn tight_timer_slack() {
    // SAFETY: prctl(PR_SET_TIMERSLACK) takes a plain integer; it only affects this thread.
    unsafe {
        libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong);
    }
}

/// Sleeps until `deadline`: the OS sleep to `spin` before it, then a busy wait (each µs of
/// spin costs 0.1 % of a core at 1 kHz). Returns at once when the deadline has passed.
pub fn sleep_until(deadline: Instant, spin: Duration) {
    let now = Instant::now();
    if deadline > now + spin + Duration::from_micros(20) {
        std::thread::sleep(deadline - now - spin);
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

/// How many ticks a loop with `latency` from one tick's output to the next tick's input
/// would miss, given when each tick woke (`woke`, in order, from any origin): tick k+1
/// misses when the output of tick k arrives after tick k+1 runs, i.e. when
/// `woke[k] + latency > woke[k+1]`. This is the floor the timer alone sets for any loop
/// with that latency on it.
pub fn implied_misses(woke: &[Duration], latency: Duration) -> usize {
    woke.windows(2)
        .filter(|w| matches!(w, [a, b] if *a + latency > *b))
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_late_tick_followed_by_a_prompt_one_is_a_miss() {
        let us = Duration::from_micros;
        // Lateness 10, 1200, 5, 900, 850 µs on a 1 ms grid.
        let woke = [us(10), us(2200), us(2005), us(3900), us(4850)];
        assert_eq!(implied_misses(&woke, us(0)), 1);
        // 2200 → 2005 only: 3900 + 200 is not beyond 4850.
        assert_eq!(implied_misses(&woke, us(200)), 1);
        // A loop as long as the period also misses 3900 → 4850.
        assert_eq!(implied_misses(&woke, us(1000)), 2);
    }

    /// Books wake-ups at the given offsets [µs] from `t0` for ticks 0, 1, …, returning
    /// each tick's deadline offset [µs] and whether it rephased.
    fn book(overrun: Overrun, woke_us: &[u64]) -> (Vec<(u64, bool)>, Schedule) {
        let t0 = Instant::now();
        let mut s = Schedule::new(t0, Duration::from_millis(1), Duration::ZERO, overrun);
        let out = woke_us
            .iter()
            .enumerate()
            .map(|(k, &w)| {
                let due = s.deadline(k as u64);
                let tick = s.woke(k as u64, due, t0 + Duration::from_micros(w));
                ((due - t0).as_micros() as u64, tick.rephased)
            })
            .collect();
        (out, s)
    }

    #[test]
    fn catch_up_keeps_the_grid_after_a_stall() {
        // Tick 1 woke 2.5 ms late; ticks 2 and 3 stay due at 2 and 3 ms.
        let (ticks, s) = book(Overrun::CatchUp, &[0, 3500, 3510, 3520, 4000]);
        let due: Vec<u64> = ticks.iter().map(|t| t.0).collect();
        assert_eq!(due, vec![0, 1000, 2000, 3000, 4000]);
        assert!(ticks.iter().all(|t| !t.1));
        assert_eq!((s.rephased(), s.lag()), (0, Duration::ZERO));
    }

    #[test]
    fn rephase_restarts_the_grid_at_a_late_tick_only() {
        // 50 µs late is jitter (kept); 2.5 ms late restarts the grid at 3.5 ms.
        let (ticks, s) = book(Overrun::Rephase, &[50, 3500, 4520, 5500]);
        assert_eq!(
            ticks,
            vec![(0, false), (1000, true), (4500, false), (5500, false)]
        );
        assert_eq!(s.rephased(), 1);
        assert_eq!(s.lag(), Duration::from_micros(2500));
        // Just over a tenth of a period also rephases; a tenth exactly does not.
        let (ticks, _) = book(Overrun::Rephase, &[0, 1100, 2201]);
        assert_eq!(ticks, vec![(0, false), (1000, false), (2000, true)]);
    }

    #[test]
    fn overrun_policy_parses_and_names_the_choices() {
        assert_eq!("rephase".parse(), Ok(Overrun::Rephase));
        assert_eq!("catch_up".parse(), Ok(Overrun::CatchUp));
        for o in [Overrun::CatchUp, Overrun::Rephase] {
            assert_eq!(o.name().parse(), Ok(o));
        }
        let e = "skip".parse::<Overrun>().unwrap_err();
        assert!(e.contains("'skip'") && e.contains("catch_up") && e.contains("rephase"));
    }

    #[test]
    fn sleep_until_does_not_return_early() {
        let d = Instant::now() + Duration::from_millis(3);
        sleep_until(d, Duration::from_micros(30));
        assert!(Instant::now() >= d);
    }
}

/// A low rate in the samples' time (their stamps), for what a node publishes beside its
/// loop (`/tf`, markers): due once per period, at the first stamp on or after each point
/// of a grid of the period from 0, so 100 Hz of a 1 kHz loop is every tenth step and a
/// lockstep run gives the same stamps whatever the wall clock does. A stamp behind the
/// last due one (a re-sent step) is not due.
#[derive(Debug, Clone)]
pub struct StampGrid {
    period_ns: u64,
    next_ns: u64,
}

impl StampGrid {
    /// `rate` Hz; `None` for a rate of 0 or less (never due) or not finite.
    pub fn hz(rate: f64) -> Option<Self> {
        (rate > 0.0 && rate.is_finite()).then(|| Self {
            period_ns: ((1e9 / rate).round() as u64).max(1),
            next_ns: 0,
        })
    }

    /// True, once per period, when `stamp_ns` has reached the next point of the grid.
    pub fn due(&mut self, stamp_ns: u64) -> bool {
        if stamp_ns < self.next_ns {
            return false;
        }
        self.next_ns = (stamp_ns / self.period_ns)
            .saturating_add(1)
            .saturating_mul(self.period_ns);
        true
    }
}

#[cfg(test)]
mod stamp_grid_tests {
    use super::StampGrid;

    #[test]
    fn due_every_tenth_millisecond_step_and_not_for_a_resent_one() {
        let mut g = StampGrid::hz(100.0).unwrap();
        let due: Vec<u64> = (0..=30u64)
            .map(|k| k * 1_000_000)
            .filter(|&ns| g.due(ns))
            .collect();
        assert_eq!(due, vec![0, 10_000_000, 20_000_000, 30_000_000]);
        assert!(!g.due(30_000_000), "a re-sent step is not due again");
        // A gap: due at the first stamp after it, then back on the grid.
        assert!(g.due(57_000_000));
        assert!(!g.due(59_000_000));
        assert!(g.due(60_000_000));
        assert!(StampGrid::hz(0.0).is_none() && StampGrid::hz(f64::NAN).is_none());
    }
}
