//! Single key presses from a terminal: standard input out of canonical mode (no line
//! buffering, no echo) while a [`RawKeys`] lives, restored when it is dropped. What
//! `bag_play` uses for `ros2 bag play`'s keys (space: pause/resume, right arrow: the next
//! message).

/// Standard input's terminal settings as they were, put back on drop.
pub struct RawKeys {
    saved: libc::termios,
}

impl RawKeys {
    /// Standard input delivers each key as it is pressed; `None` where it is not a
    /// terminal (a pipe, a file) or the terminal cannot be set.
    pub fn enable() -> Option<Self> {
        // SAFETY: isatty, tcgetattr and tcsetattr read and write the termios struct we
        // pass for file descriptor 0; nothing else is touched.
        unsafe {
            if libc::isatty(0) != 1 {
                return None;
            }
            let mut t: libc::termios = std::mem::zeroed();
            if libc::tcgetattr(0, &mut t) != 0 {
                return None;
            }
            let saved = t;
            t.c_lflag &= !(libc::ICANON | libc::ECHO);
            t.c_cc[libc::VMIN] = 1;
            t.c_cc[libc::VTIME] = 0;
            if libc::tcsetattr(0, libc::TCSANOW, &t) != 0 {
                return None;
            }
            Some(Self { saved })
        }
    }
}

impl Drop for RawKeys {
    fn drop(&mut self) {
        // SAFETY: puts back the settings tcgetattr returned for the same descriptor.
        unsafe {
            libc::tcsetattr(0, libc::TCSANOW, &self.saved);
        }
    }
}

/// A key of interest, from the bytes a terminal sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    Space,
    Right,
    Char(u8),
}

/// Splits terminal input into keys: the right arrow is `ESC [ C` (or `ESC O C`); other
/// escape sequences are skipped.
#[derive(Debug, Default)]
pub struct KeyReader {
    escape: Vec<u8>,
}

impl KeyReader {
    /// The key `byte` completes, if any.
    pub fn feed(&mut self, byte: u8) -> Option<Key> {
        if !self.escape.is_empty() {
            self.escape.push(byte);
            return match self.escape.as_slice() {
                [0x1b, b'[' | b'O'] => None,
                [0x1b, b'[' | b'O', b'C'] => {
                    self.escape.clear();
                    Some(Key::Right)
                }
                // Parameters of a longer sequence: wait for its final byte.
                [0x1b, b'[', .., last] if !(0x40..=0x7e).contains(last) => None,
                _ => {
                    self.escape.clear();
                    None
                }
            };
        }
        match byte {
            0x1b => {
                self.escape.push(byte);
                None
            }
            b' ' => Some(Key::Space),
            b => Some(Key::Char(b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_the_right_arrow_are_read_and_other_sequences_skipped() {
        let mut r = KeyReader::default();
        let keys: Vec<Key> = b" s\x1b[C\x1b[1;5Dq\x1bOC"
            .iter()
            .filter_map(|&b| r.feed(b))
            .collect();
        assert_eq!(
            keys,
            [
                Key::Space,
                Key::Char(b's'),
                Key::Right,
                Key::Char(b'q'),
                Key::Right
            ]
        );
    }
}
