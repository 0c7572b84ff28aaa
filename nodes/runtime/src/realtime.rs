//! Real-time scheduling when the user has the rights: SCHED_FIFO for the process (set
//! before the DDS threads start, so they inherit it) and mlockall. Without the rights the
//! node says so in one log line and runs with the normal scheduler.

/// What could be applied.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RealtimeReport {
    pub fifo: Result<u8, String>,
    pub mlockall: Result<(), String>,
}

/// Applies `priority` (0: leave the scheduler alone) and `lock` to the calling thread
/// (threads created afterwards inherit the policy) and logs the outcome.
pub fn apply(priority: u8, lock: bool) -> Option<RealtimeReport> {
    if priority == 0 && !lock {
        return None;
    }
    let fifo = if priority == 0 {
        Err("not requested".to_string())
    } else {
        let param = libc::sched_param {
            sched_priority: i32::from(priority),
        };
        // SAFETY: plain syscall on the calling thread with a valid parameter struct.
        let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
        if rc == 0 {
            Ok(priority)
        } else {
            Err(std::io::Error::last_os_error().to_string())
        }
    };
    let mlockall = if lock {
        // SAFETY: plain syscall with constant flags.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        if rc == 0 {
            Ok(())
        } else {
            Err(std::io::Error::last_os_error().to_string())
        }
    } else {
        Err("not requested".to_string())
    };
    match &fifo {
        Ok(p) => log::info!("real-time scheduling: SCHED_FIFO priority {p}"),
        Err(e) if priority > 0 => log::warn!(
            "real-time scheduling: SCHED_FIFO {priority} refused ({e}); running with the normal scheduler (needs CAP_SYS_NICE or an rtprio limit)"
        ),
        Err(_) => {}
    }
    match &mlockall {
        Ok(()) => log::info!("memory locked (mlockall)"),
        Err(e) if lock => log::warn!(
            "mlockall refused ({e}); memory may be paged (needs CAP_IPC_LOCK or a memlock limit)"
        ),
        Err(_) => {}
    }
    Some(RealtimeReport { fifo, mlockall })
}
