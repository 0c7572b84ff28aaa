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

/// Puts this process's threads whose name starts with `prefix` back on the normal
/// scheduler (SCHED_OTHER, nice 0), and returns how many. For threads that inherited the
/// node's SCHED_FIFO but are off the loop's path: at an equal FIFO priority a thread is
/// never preempted, so their bursts of work (DDS discovery answering a joining
/// participant) would hold the loop's threads off their CPU for as long as they last.
pub fn demote_threads(prefix: &str) -> std::io::Result<usize> {
    let mut n = 0;
    // A thread may end while it is listed: its entry or its files are then skipped.
    for task in std::fs::read_dir("/proc/self/task")?.flatten() {
        let Some(tid) = task
            .file_name()
            .to_str()
            .and_then(|s| s.parse::<libc::pid_t>().ok())
        else {
            continue;
        };
        let comm = std::fs::read_to_string(task.path().join("comm")).unwrap_or_default();
        if !comm.starts_with(prefix) {
            continue;
        }
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: plain syscall on a thread of this process with a valid parameter struct.
        if unsafe { libc::sched_setscheduler(tid, libc::SCHED_OTHER, &param) } != 0 {
            return Err(std::io::Error::last_os_error());
        }
        n += 1;
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;

    fn policy_of(name: &str) -> Option<i32> {
        // The test harness's other threads come and go while this lists them: one that
        // has ended is skipped, not taken for the end of the list.
        for task in std::fs::read_dir("/proc/self/task").ok()?.flatten() {
            let Ok(comm) = std::fs::read_to_string(task.path().join("comm")) else {
                continue;
            };
            if comm.trim() == name {
                let tid: libc::pid_t = task.file_name().to_str()?.parse().ok()?;
                // SAFETY: plain syscall on a thread of this process.
                return Some(unsafe { libc::sched_getscheduler(tid) });
            }
        }
        None
    }

    /// A thread named `name` that asks for SCHED_FIFO 1 (granted where the test may, e.g.
    /// as root), says so, and waits for `release`.
    fn worker(
        name: &str,
        ready: mpsc::Sender<bool>,
        release: mpsc::Receiver<()>,
    ) -> std::thread::JoinHandle<()> {
        std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                let param = libc::sched_param { sched_priority: 1 };
                // SAFETY: plain syscall on the calling thread with a valid parameter.
                let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
                let _ = ready.send(rc == 0);
                let _ = release.recv();
            })
            .unwrap()
    }

    #[test]
    fn demote_threads_puts_only_the_named_threads_on_the_normal_scheduler() {
        let (ready, granted) = mpsc::channel();
        let (free_a, release_a) = mpsc::channel();
        let (free_b, release_b) = mpsc::channel();
        let a = worker("offloop worker", ready.clone(), release_a);
        let b = worker("loop worker", ready, release_b);
        let fifo = granted.recv().unwrap() && granted.recv().unwrap();
        assert_eq!(demote_threads("offloop").unwrap(), 1);
        assert_eq!(policy_of("offloop worker"), Some(libc::SCHED_OTHER));
        if fifo {
            assert_eq!(policy_of("loop worker"), Some(libc::SCHED_FIFO));
        }
        free_a.send(()).unwrap();
        free_b.send(()).unwrap();
        a.join().unwrap();
        b.join().unwrap();
    }
}
