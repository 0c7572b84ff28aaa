//! trajectory.csv, one row a step, through the `csv` crate (quoting of any field that
//! needs it, e.g. a URDF joint name with a comma, and one writer for both plants). The
//! numbers keep the formats the readers and the recorded references expect: the time
//! with 9 decimals (whole nanoseconds), values in Rust's shortest round-trip exponent
//! form (`{:e}`, parses back to the same bits). A row reuses one string buffer: nothing
//! is allocated per step once the first row is written.

use std::fmt::{Display, Write as _};
use std::fs::File;

/// A CSV file being written, or none (`output_csv` empty).
pub struct CsvOut {
    out: Option<csv::Writer<File>>,
    buf: String,
}

impl CsvOut {
    /// Creates `path` with the `header` row; an empty path writes nothing.
    pub fn create<I, S>(path: &str, header: I) -> csv::Result<Self>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<[u8]>,
    {
        let out = if path.is_empty() {
            None
        } else {
            let mut w = csv::WriterBuilder::new().from_path(path)?;
            w.write_record(header)?;
            Some(w)
        };
        Ok(Self {
            out,
            buf: String::new(),
        })
    }

    /// True when rows are written.
    pub fn is_open(&self) -> bool {
        self.out.is_some()
    }

    fn field(&mut self, f: impl FnOnce(&mut String) -> std::fmt::Result) -> csv::Result<()> {
        if let Some(w) = &mut self.out {
            self.buf.clear();
            // Writing into a String cannot fail.
            let _ = f(&mut self.buf);
            w.write_field(&self.buf)?;
        }
        Ok(())
    }

    /// A time in nanoseconds as seconds with 9 decimals.
    pub fn time(&mut self, ns: u64) -> csv::Result<()> {
        self.field(|b| write!(b, "{:.9}", ns as f64 * 1e-9))
    }

    /// A number in the shortest round-trip exponent form.
    pub fn number(&mut self, x: f64) -> csv::Result<()> {
        self.field(|b| write!(b, "{x:e}"))
    }

    /// Any other value as it displays (a name, a flag, a latency).
    pub fn text(&mut self, x: impl Display) -> csv::Result<()> {
        self.field(|b| write!(b, "{x}"))
    }

    /// Ends the row.
    pub fn end_row(&mut self) -> csv::Result<()> {
        if let Some(w) = &mut self.out {
            w.write_record(None::<&[u8]>)?;
        }
        Ok(())
    }

    /// Flushes what is buffered.
    pub fn finish(&mut self) -> std::io::Result<()> {
        if let Some(w) = &mut self.out {
            w.flush()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_the_formats_the_references_read_and_names_are_quoted() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let p = path.to_str().unwrap();
        let mut c = CsvOut::create(p, ["t", "q_a,b", "fell"]).unwrap();
        assert!(c.is_open());
        c.time(1_234_000_000).unwrap();
        c.number(-0.1).unwrap();
        c.text(false).unwrap();
        c.end_row().unwrap();
        c.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "t,\"q_a,b\",fell\n1.234000000,-1e-1,false\n");
        let none = CsvOut::create("", ["t"]).unwrap();
        assert!(!none.is_open());
    }
}
