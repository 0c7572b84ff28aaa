//! The floating base's three inputs matched: a joint state is estimated from once, with
//! the IMU sample and the contact flags (a CoP) of its own stamp (`sync: stamp`, lockstep)
//! or the newest of each (`sync: newest`, realtime). No DDS here: the state estimator
//! node offers what its subscriptions take, and so does the balance controller that
//! composes the estimator (its CoP from `load_cells` in its own process).

use balance_msgs::{CenterOfPressure, Imu, JointState};
use std::time::{Duration, Instant};

/// The newest sample of each input and which joint state was estimated from last.
#[derive(Debug, Default)]
pub struct FloatingSync {
    joints: Option<JointState>,
    /// A joint state arrived that has not been estimated from (a re-sent one included).
    new_joints: bool,
    imu: Option<Imu>,
    cop: Option<CenterOfPressure>,
    done: Option<u64>,
    waiting_since: Option<Instant>,
}

impl FloatingSync {
    /// A joint state arrived.
    pub fn joints(&mut self, msg: JointState) {
        self.joints = Some(msg);
        self.new_joints = true;
    }

    /// An IMU sample arrived.
    pub fn imu(&mut self, msg: Imu) {
        self.imu = Some(msg);
    }

    /// A CoP arrived; a stale notice for a step already measured does not replace its CoP
    /// (`CenterOfPressure::replaces`).
    pub fn cop(&mut self, msg: CenterOfPressure) {
        if msg.replaces(self.cop.as_ref()) {
            self.cop = Some(msg);
        }
    }

    /// The samples to estimate from, when they are ready (`exact`: all three stamped
    /// alike; else the newest of each), for a joint state not yet estimated from. A
    /// re-sent joint state (a simulator's step-0 handshake) is answered again.
    pub fn ready(&mut self, exact: bool) -> Option<(&JointState, &Imu, &CenterOfPressure)> {
        let (j, i, c) = (
            self.joints.as_ref()?,
            self.imu.as_ref()?,
            self.cop.as_ref()?,
        );
        let stamp = j.header.stamp.nanos();
        let fresh = self.new_joints && self.done.is_none_or(|d| stamp >= d);
        let matched = i.header.stamp.nanos() == stamp && c.header.stamp.nanos() == stamp;
        if !fresh || (exact && !matched) {
            return None;
        }
        self.done = Some(stamp);
        self.new_joints = false;
        self.waiting_since = None;
        Some((j, i, c))
    }

    /// What the newest joint state still waits for, once it has waited over a second (and
    /// then once a second).
    pub fn stalled(&mut self) -> Option<String> {
        let j = self.joints.as_ref()?;
        let stamp = j.header.stamp.nanos();
        if !self.new_joints || self.done.is_some_and(|d| stamp < d) {
            return None;
        }
        let since = *self.waiting_since.get_or_insert_with(Instant::now);
        if since.elapsed() < Duration::from_secs(1) {
            return None;
        }
        self.waiting_since = Some(Instant::now());
        let of = |s: Option<u64>| {
            s.map_or("none yet".to_string(), |s| {
                format!("{:.3} s", s as f64 * 1e-9)
            })
        };
        Some(format!(
            "joint_states stamped {:.3} s waits for imu (newest {}) and cop (newest {}) of its stamp (sync: stamp)",
            stamp as f64 * 1e-9,
            of(self.imu.as_ref().map(|m| m.header.stamp.nanos())),
            of(self.cop.as_ref().map(|m| m.header.stamp.nanos())),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_msgs::{Header, Time};

    fn header(ns: u64) -> Header {
        Header {
            stamp: Time::from_nanos(ns),
            frame_id: String::new(),
        }
    }

    fn joints(ns: u64) -> JointState {
        JointState {
            header: header(ns),
            ..Default::default()
        }
    }

    fn imu(ns: u64) -> Imu {
        Imu {
            header: header(ns),
            ..Default::default()
        }
    }

    fn cop(ns: u64) -> CenterOfPressure {
        CenterOfPressure {
            header: header(ns),
            valid: true,
            ..Default::default()
        }
    }

    #[test]
    fn by_stamp_waits_for_all_three_and_answers_each_joint_state_once() {
        let mut s = FloatingSync::default();
        s.joints(joints(2));
        s.imu(imu(2));
        assert!(s.ready(true).is_none(), "no CoP yet");
        s.cop(cop(1));
        assert!(s.ready(true).is_none(), "the CoP of another stamp");
        assert!(s.ready(false).is_some(), "newest: any stamps");
        s.joints(joints(2));
        s.cop(cop(2));
        let (j, i, c) = s.ready(true).expect("matched");
        assert_eq!(
            (
                j.header.stamp.nanos(),
                i.header.stamp.nanos(),
                c.header.stamp.nanos()
            ),
            (2, 2, 2)
        );
        assert!(s.ready(true).is_none(), "answered once");
        // The same stamp re-sent is answered again; an older one is not.
        s.joints(joints(2));
        assert!(s.ready(true).is_some());
        s.joints(joints(1));
        assert!(s.ready(false).is_none());
    }
}
