//! A spawned process the test owns: killed and reaped when the handle is dropped, so a
//! test that fails half-way leaves no node, recorder or player running on its domain
//! (the domains are reused by later tests: a stray player there once answered another
//! test's step 0). `Child` is reached through `Deref`, so `wait`, `kill`, `id` and
//! [`crate::interrupt`] work on it as on a `Child`.

use std::ops::{Deref, DerefMut};
use std::process::{Child, Output};

/// A [`Child`] killed (SIGKILL) and reaped on drop unless it has exited.
#[derive(Debug)]
pub struct Spawned(Option<Child>);

impl Spawned {
    pub fn new(child: Child) -> Self {
        Self(Some(child))
    }

    /// Waits for it to exit, collecting the stdout and stderr it was given pipes for.
    pub fn wait_with_output(mut self) -> std::io::Result<Output> {
        match self.0.take() {
            Some(c) => c.wait_with_output(),
            None => Err(std::io::Error::other("the process was already taken")),
        }
    }
}

impl Deref for Spawned {
    type Target = Child;
    fn deref(&self) -> &Child {
        self.0
            .as_ref()
            .expect("a Spawned holds its child until dropped")
    }
}

impl DerefMut for Spawned {
    fn deref_mut(&mut self) -> &mut Child {
        self.0
            .as_mut()
            .expect("a Spawned holds its child until dropped")
    }
}

impl Drop for Spawned {
    fn drop(&mut self) {
        if let Some(c) = &mut self.0 {
            if matches!(c.try_wait(), Ok(None)) {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}
