//! sim_robot's trajectory CSV as the tests read it (through the `csv` crate, as any
//! spreadsheet or pandas user would), and the comparison of a run with a reference
//! trajectory recorded before a behaviour-preserving change (issue #23).

use std::path::Path;

/// Reads `path` as CSV with a header line, or panics naming the file.
fn records(path: &Path) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let head = reader
        .headers()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .iter()
        .map(String::from)
        .collect();
    let rows = reader
        .records()
        .enumerate()
        .map(|(i, r)| r.unwrap_or_else(|e| panic!("{} row {}: {e}", path.display(), i + 1)))
        .collect();
    (head, rows)
}

/// One row of sim_robot's planar trajectory CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub t: f64,
    pub theta: f64,
    pub theta_dot: f64,
    pub foot_angle: f64,
    pub tau: f64,
    pub heel: f64,
    pub toe: f64,
    pub cop: f64,
    pub slope: f64,
    pub contact: String,
    pub fell: bool,
    pub latency_us: f64,
    /// The row exactly as written, for bit-for-bit comparisons.
    pub raw: String,
}

/// The planar trajectory CSV (`model: planar`), one [`Row`] per step.
pub fn read_csv(path: &Path) -> Vec<Row> {
    let (_, rows) = records(path);
    rows.iter()
        .map(|f| {
            let text = |i: usize| f.get(i).unwrap_or_default();
            let n = |i: usize| text(i).parse::<f64>().unwrap_or(f64::NAN);
            Row {
                t: n(0),
                theta: n(1),
                theta_dot: n(2),
                foot_angle: n(3),
                tau: n(4),
                heel: n(5),
                toe: n(6),
                cop: n(7),
                slope: n(8),
                contact: text(11).to_string(),
                fell: text(12) == "true",
                latency_us: n(13),
                raw: f.iter().collect::<Vec<_>>().join(","),
            }
        })
        .collect()
}

/// A CSV with a header line (sim_robot's `model: urdf` trajectory), read by column name.
pub struct Table {
    head: Vec<String>,
    rows: Vec<csv::StringRecord>,
}

impl Table {
    pub fn read(path: &Path) -> Self {
        let (head, rows) = records(path);
        Self { head, rows }
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The column names, in order.
    pub fn names(&self) -> &[String] {
        &self.head
    }

    /// The column `name` as text.
    pub fn text(&self, name: &str) -> Vec<&str> {
        let c = self
            .head
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}: {:?}", self.head));
        self.rows
            .iter()
            .map(|r| r.get(c).unwrap_or_default())
            .collect()
    }

    /// The column `name` as numbers.
    pub fn column(&self, name: &str) -> Vec<f64> {
        self.text(name)
            .iter()
            .map(|v| {
                v.parse()
                    .unwrap_or_else(|_| panic!("{name}: `{v}` is not a number"))
            })
            .collect()
    }
}

/// The environment variable that makes [`check_reference`] write the reference instead
/// of comparing with it (the test then fails, so a written reference is never a pass).
pub const WRITE_REFERENCE_VAR: &str = "BALANCE_WRITE_REFERENCE";

/// The largest difference [`check_reference`] accepts between a run and its reference,
/// in each column's own SI unit. The reference was recorded on one machine; on it a run
/// is bit-identical (the lockstep graph is deterministic), and elsewhere libm's
/// CPU-dispatched sin/cos/exp may differ in the last bit, which a stable closed loop
/// keeps far below this.
pub const REFERENCE_TOLERANCE: f64 = 1e-9;

/// Compares the trajectory CSV `trajectory` with the reference `tests/reference/{name}.csv`
/// (every `every`-th row of the trajectory of the code before a behaviour-preserving
/// change, the columns but `skip`, the values as sim_robot wrote them, which parse to the
/// same bits): numbers within [`REFERENCE_TOLERANCE`], other values equal as text.
/// Returns (values compared, values bit-identical, largest difference).
pub fn check_reference(
    trajectory: &Path,
    name: &str,
    every: usize,
    skip: &[&str],
) -> (usize, usize, f64) {
    let reference = crate::root().join(format!("tests/reference/{name}.csv"));
    let (head, rows) = records(trajectory);
    let keep: Vec<usize> = (0..head.len())
        .filter(|&c| !skip.contains(&head[c].as_str()))
        .collect();
    let picked: Vec<Vec<&str>> = rows
        .iter()
        .step_by(every)
        .map(|r| keep.iter().map(|&c| r.get(c).unwrap_or_default()).collect())
        .collect();
    if std::env::var_os(WRITE_REFERENCE_VAR).is_some() {
        let mut w = csv::Writer::from_path(&reference)
            .unwrap_or_else(|e| panic!("{}: {e}", reference.display()));
        w.write_record(keep.iter().map(|&c| head[c].as_str()))
            .and_then(|_| picked.iter().try_for_each(|r| w.write_record(r)))
            .and_then(|_| w.flush().map_err(csv::Error::from))
            .unwrap_or_else(|e| panic!("{}: {e}", reference.display()));
        panic!(
            "{} written from {} ({} rows); unset {WRITE_REFERENCE_VAR} to compare",
            reference.display(),
            trajectory.display(),
            picked.len()
        );
    }
    let (ref_head, ref_rows) = records(&reference);
    let names: Vec<&str> = keep.iter().map(|&c| head[c].as_str()).collect();
    assert_eq!(
        names,
        ref_head.iter().map(String::as_str).collect::<Vec<_>>(),
        "the columns of {} differ from {}",
        trajectory.display(),
        reference.display()
    );
    assert_eq!(
        picked.len(),
        ref_rows.len(),
        "{} has {} rows (every {every}th), {} has {}",
        trajectory.display(),
        picked.len(),
        reference.display(),
        ref_rows.len()
    );
    let (mut compared, mut identical, mut largest) = (0, 0, 0.0f64);
    for (k, (run, want)) in picked.iter().zip(&ref_rows).enumerate() {
        for (c, (a, b)) in run.iter().zip(want.iter()).enumerate() {
            compared += 1;
            let at = || format!("row {} column {}", k * every, names[c]);
            match (a.parse::<f64>(), b.parse::<f64>()) {
                (Ok(x), Ok(y)) if x.is_nan() || y.is_nan() => {
                    assert!(x.is_nan() && y.is_nan(), "{}: {a} vs {b}", at());
                    identical += 1;
                }
                (Ok(x), Ok(y)) => {
                    let d = (x - y).abs();
                    assert!(
                        d <= REFERENCE_TOLERANCE,
                        "{}: {x} vs the reference's {y} ({d:e} > {REFERENCE_TOLERANCE:e})",
                        at()
                    );
                    largest = largest.max(d);
                    identical += usize::from(x.to_bits() == y.to_bits());
                }
                _ => {
                    assert_eq!(a, &b, "{}", at());
                    identical += 1;
                }
            }
        }
    }
    println!(
        "{name}: {compared} values against tests/reference/{name}.csv, {identical} bit-identical, largest difference {largest:e} (tolerance {REFERENCE_TOLERANCE:e})"
    );
    (compared, identical, largest)
}
