//! The per-run summary: final posture, settling time within a band, minimum contact
//! force, whether and when it fell, watchdog events.

use crate::series::Run;
use serde::Serialize;

/// What a run did, in numbers.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    pub label: String,
    pub duration: f64,
    /// θ at the last sample [rad].
    pub final_theta: f64,
    /// The band [rad] around final_theta used for the settling time.
    pub settle_band: f64,
    /// First time after which |θ − final_theta| stays within the band [s]; `None` when
    /// the robot fell.
    pub settling_time: Option<f64>,
    /// min over the run of min(F_H, F_T) [N] (Ito's tipping criterion: > 0 keeps the
    /// foot flat) and when it happened.
    pub min_contact_force: f64,
    pub min_contact_force_at: f64,
    pub max_abs_torque: f64,
    pub fell: bool,
    pub fell_at: Option<f64>,
    pub watchdog_events: usize,
}

/// Summarises `run`; `band` is the settling band [rad].
pub fn summarise(run: &Run, band: f64) -> Summary {
    let last = run.truth[run.truth.len() - 1];
    let fell_at = run.truth.iter().find(|s| s.fell).map(|s| s.t);
    let settling_time = if fell_at.is_some() {
        None
    } else {
        let outside = run
            .truth
            .iter()
            .rposition(|s| (s.theta - last.theta).abs() > band);
        Some(match outside {
            None => run.truth[0].t,
            Some(i) => run.truth[(i + 1).min(run.truth.len() - 1)].t,
        })
    };
    let (min_f, min_at) = run
        .truth
        .iter()
        .map(|s| (s.heel.min(s.toe), s.t))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    Summary {
        label: run.label.clone(),
        duration: last.t - run.truth[0].t,
        final_theta: last.theta,
        settle_band: band,
        settling_time,
        min_contact_force: min_f,
        min_contact_force_at: min_at,
        max_abs_torque: run.torque.iter().map(|(_, e)| e.abs()).fold(0.0, f64::max),
        fell: fell_at.is_some(),
        fell_at,
        watchdog_events: run.watchdog.len(),
    }
}

/// A short fixed-width table of summaries.
pub fn table(rows: &[Summary]) -> String {
    let mut s = format!(
        "{:<24} {:>10} {:>12} {:>12} {:>10} {:>10} {:>6} {:>8}\n",
        "run", "θ_end", "settle [s]", "min F [N]", "at [s]", "max|τ|", "fell", "watchdog"
    );
    for r in rows {
        let settle = r
            .settling_time
            .map_or("-".to_string(), |t| format!("{t:.3}"));
        let fell = r.fell_at.map_or("no".to_string(), |t| format!("{t:.2}s"));
        s.push_str(&format!(
            "{:<24} {:>10.5} {:>12} {:>12.3} {:>10.3} {:>10.4} {:>6} {:>8}\n",
            r.label,
            r.final_theta,
            settle,
            r.min_contact_force,
            r.min_contact_force_at,
            r.max_abs_torque,
            fell,
            r.watchdog_events
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::series::TruthSample;

    fn run(theta: impl Fn(f64) -> f64, fell_after: Option<f64>) -> Run {
        let truth = (0..=1000)
            .map(|k| {
                let t = k as f64 * 0.01;
                TruthSample {
                    t,
                    theta: theta(t),
                    heel: 10.0 + t,
                    toe: 20.0 - t,
                    cop: 0.0,
                    slope: 0.1,
                    force_x: 0.0,
                    force_y: 0.0,
                    fell: fell_after.is_some_and(|f| t >= f),
                }
            })
            .collect();
        Run {
            label: "x".into(),
            truth,
            torque: vec![(0.0, -0.5), (1.0, 0.25)],
            watchdog: vec![],
        }
    }

    #[test]
    fn settling_time_of_an_exponential_is_its_closed_form() {
        // θ = −0.1 (1 − e^{−t/τ}), τ = 1 s: |θ − θ_end| < 0.002 from t = τ ln(0.1/0.002) on
        // (θ_end itself is 4.5e-6 short of −0.1 at t = 10 s).
        let s = summarise(&run(|t| -0.1 * (1.0 - (-t).exp()), None), 0.002);
        let want = (0.1f64 / 0.002).ln();
        assert!((s.settling_time.unwrap() - want).abs() < 0.011, "{s:?}");
        assert!((s.final_theta + 0.1).abs() < 1e-4);
        assert_eq!(s.min_contact_force, 10.0);
        assert_eq!(s.min_contact_force_at, 0.0);
        assert_eq!(s.max_abs_torque, 0.5);
        assert!(!s.fell);
    }

    #[test]
    fn a_fall_has_no_settling_time() {
        let s = summarise(&run(|t| t, Some(3.0)), 0.002);
        assert_eq!(s.fell_at, Some(3.0));
        assert!(s.settling_time.is_none());
        assert!(table(&[s]).contains("3.00s"));
    }
}
