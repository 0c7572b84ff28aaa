//! Waits for data on several subscriptions at once (mio). A wait returns after at most
//! its timeout (mio rounds up to whole milliseconds, so this does not pace a loop; it
//! only bounds how long a node sleeps between looking at its deadlines and signals).

use rustdds::mio1::{event::Source, Events, Interest, Poll, Token};
use std::time::Duration;

/// A poll over registered subscriptions.
pub struct Poller {
    poll: Poll,
    events: Events,
}

impl Poller {
    pub fn new() -> std::io::Result<Self> {
        Ok(Self {
            poll: Poll::new()?,
            events: Events::with_capacity(16),
        })
    }

    /// Registers a subscription under `token`.
    pub fn register<S: Source>(&mut self, source: &mut S, token: usize) -> std::io::Result<()> {
        self.poll
            .registry()
            .register(source, Token(token), Interest::READABLE)
    }

    /// Waits until something is readable or `timeout` passes. Callers drain every
    /// subscription afterwards (events are edge-triggered).
    pub fn wait(&mut self, timeout: Duration) -> std::io::Result<()> {
        match self.poll.poll(&mut self.events, Some(timeout)) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Ok(()),
            Err(e) => Err(e),
        }
    }
}
