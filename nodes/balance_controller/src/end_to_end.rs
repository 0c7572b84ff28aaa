//! The loop's end-to-end timing in the controller status. Only the side where the
//! commands arrive can time sensor sample -> command received and see a step taken
//! before its command: sim_robot reports both on `loop_timing` (balance_msgs/LoopTiming,
//! a few times a second; a robot driver can publish the same). Every law copies the
//! newest report into each `controller/status` (`end_to_end_*`); with none yet, the
//! latency is NaN and the counts 0.

use balance_msgs::{ControllerStatus, LoopTiming};
use dds_link::{qos, Input, Publisher, RosNode};
use node_runtime::logging::Repeated;

/// The newest usable `loop_timing` report.
pub struct EndToEnd {
    input: Input<LoopTiming>,
    newest: Option<LoopTiming>,
    bad: Repeated,
}

impl EndToEnd {
    /// Subscribes to `loop_timing` (reliable, as sim_robot publishes it).
    pub fn new(node: &mut RosNode) -> anyhow::Result<Self> {
        let sub = node.subscription::<LoopTiming>("loop_timing", qos::default_qos())?;
        Ok(Self {
            input: Input::new(sub, "loop_timing"),
            newest: None,
            bad: Repeated::default(),
        })
    }

    /// Takes the waiting reports; keeps the newest one that makes sense.
    fn poll(&mut self) {
        while let Some(t) = self.input.take() {
            match check(&t.msg) {
                Ok(()) => self.newest = Some(t.msg),
                Err(why) => {
                    if let Some(n) = self.bad.hit() {
                        log::warn!("ignoring a loop_timing report ({n} so far): {why}");
                    }
                }
            }
        }
    }

    /// `status` with the newest report's figures.
    fn fill(&self, status: &mut ControllerStatus) {
        match &self.newest {
            Some(r) => {
                status.end_to_end_latency = r.loop_latency;
                status.end_to_end_deadline_misses = r.deadline_misses;
                status.end_to_end_steps = r.steps;
            }
            None => {
                status.end_to_end_latency = f64::NAN;
                status.end_to_end_deadline_misses = 0;
                status.end_to_end_steps = 0;
            }
        }
    }

    /// Polls, fills `status` and publishes it on `controller/status`.
    pub fn publish(
        &mut self,
        publisher: &Publisher<ControllerStatus>,
        mut status: ControllerStatus,
    ) -> anyhow::Result<()> {
        self.poll();
        self.fill(&mut status);
        dds_link::publish(publisher, status, "controller/status")
    }
}

/// Why a report cannot be used: a latency that is negative or infinite (NaN means none
/// yet), or more misses than steps.
fn check(r: &LoopTiming) -> Result<(), String> {
    for (name, v) in [
        ("loop_latency", r.loop_latency),
        ("loop_latency_max", r.loop_latency_max),
    ] {
        if v.is_infinite() || v < 0.0 {
            return Err(format!(
                "{name} = {v} s: expected a latency >= 0 s, or NaN for none"
            ));
        }
    }
    if r.deadline_misses > r.steps {
        return Err(format!(
            "deadline_misses = {} of steps = {}: expected at most one miss per step",
            r.deadline_misses, r.steps
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check;
    use balance_msgs::LoopTiming;

    fn report(latency: f64, steps: u64, misses: u64) -> LoopTiming {
        LoopTiming {
            loop_latency: latency,
            loop_latency_max: latency,
            steps,
            deadline_misses: misses,
            ..Default::default()
        }
    }

    #[test]
    fn a_report_is_checked_before_it_reaches_the_status() {
        assert!(check(&report(2.7e-4, 100, 1)).is_ok());
        assert!(
            check(&report(f64::NAN, 0, 0)).is_ok(),
            "NaN: no command yet"
        );
        let e = check(&report(-1e-3, 100, 0)).unwrap_err();
        assert!(e.contains("loop_latency = -0.001"), "{e}");
        assert!(check(&report(f64::INFINITY, 100, 0)).is_err());
        let e = check(&report(1e-4, 10, 11)).unwrap_err();
        assert!(e.contains("deadline_misses = 11 of steps = 10"), "{e}");
    }
}
