//! Real-time scheduling when the user has the rights: SCHED_FIFO for the process (set
//! before the DDS threads start, so they inherit it) and mlockall. Without the rights the
//! node says so in one log line and runs with the normal scheduler.

/// Pins the calling thread (and the threads it creates later) to `cpus`; logs the
/// outcome. Empty: no change.
pub fn pin(cpus: &[usize]) -> Result<(), String> {
    if cpus.is_empty() {
        return Ok(());
    }
    // SAFETY: cpu_set_t is plain data; CPU_ZERO/CPU_SET write within it; the syscall
    // reads `size_of::<cpu_set_t>()` bytes of it.
    let rc = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_ZERO(&mut set);
        for &c in cpus {
            if c >= libc::CPU_SETSIZE as usize {
                return Err(format!(
                    "--cpus {c}: expected a CPU number below {}",
                    libc::CPU_SETSIZE
                ));
            }
            libc::CPU_SET(c, &mut set);
        }
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
    };
    if rc == 0 {
        log::info!("pinned to CPUs {cpus:?}");
        Ok(())
    } else {
        let e = std::io::Error::last_os_error().to_string();
        log::warn!("cannot pin to CPUs {cpus:?} ({e}); running unpinned");
        Err(e)
    }
}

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
