//! The fixed-rate tick of a realtime loop: absolute deadlines, so the rate does not drift
//! by the wake-ups' lateness. Used by the simulator's realtime loop and by the bench's
//! timer floor (the same wake-up path without DDS or any loop behind it).

use std::time::{Duration, Instant};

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
/// would miss, given each tick's lateness `late` (in order, 1 tick per `period`): tick k+1
/// misses when the output of tick k, sent `late[k]` after its deadline, arrives after tick
/// k+1 runs, i.e. `late[k] + latency > period + late[k+1]`. With `latency` 0 this is the
/// floor the timer alone sets for any loop on it.
pub fn implied_misses(late: &[Duration], period: Duration, latency: Duration) -> usize {
    late.windows(2)
        .filter(|w| w[0] + latency > period + w[1])
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_late_tick_followed_by_a_prompt_one_is_a_miss() {
        let ms = Duration::from_millis;
        let us = Duration::from_micros;
        let late = [us(10), us(1200), us(5), us(900), us(850)];
        assert_eq!(implied_misses(&late, ms(1), us(0)), 1);
        // 1200 → 5 only: 900 + 200 is not beyond 1000 + 850.
        assert_eq!(implied_misses(&late, ms(1), us(200)), 1);
        // A loop as long as the period also misses 900 → 850.
        assert_eq!(implied_misses(&late, ms(1), us(1000)), 2);
    }

    #[test]
    fn sleep_until_does_not_return_early() {
        let d = Instant::now() + Duration::from_millis(3);
        sleep_until(d, Duration::from_micros(30));
        assert!(Instant::now() >= d);
    }
}
