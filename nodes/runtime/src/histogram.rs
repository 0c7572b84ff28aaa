//! A fixed-size latency histogram: log-linear buckets from 1 µs to ~17 s (16 sub-buckets
//! per power of two, so a percentile is off by at most 1/16 = 6.25 % of its value), no
//! allocation after construction, cheap enough to record every message in production.

/// Sub-buckets per power of two.
const SUB: usize = 16;
/// Powers of two covered above 1 µs (2^24 µs ≈ 16.8 s).
const OCTAVES: usize = 24;
const BUCKETS: usize = SUB * (OCTAVES + 1);

/// Counts of durations in nanoseconds.
#[derive(Clone)]
pub struct Histogram {
    counts: Box<[u64; BUCKETS]>,
    total: u64,
    sum_ns: u128,
    max_ns: u64,
    min_ns: u64,
}

impl Default for Histogram {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for Histogram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Histogram({})", self.summary_us())
    }
}

fn bucket(ns: u64) -> usize {
    let us = ns / 1000;
    if us < SUB as u64 {
        return us as usize;
    }
    let octave = 63 - us.leading_zeros() as usize; // floor(log2 us) >= 4
    let shift = octave - 4; // SUB = 2^4
    let sub = ((us >> shift) as usize) - SUB;
    (SUB * (octave - 3) + sub).min(BUCKETS - 1)
}

/// The upper edge [ns] of bucket `i` (what a percentile in it reports).
fn upper_ns(i: usize) -> u64 {
    if i < SUB {
        return (i as u64 + 1) * 1000;
    }
    let octave = i / SUB + 3;
    let sub = (i % SUB) as u64;
    ((SUB as u64 + sub + 1) << (octave - 4)) * 1000
}

impl Histogram {
    pub fn new() -> Self {
        Self {
            counts: Box::new([0; BUCKETS]),
            total: 0,
            sum_ns: 0,
            max_ns: 0,
            min_ns: u64::MAX,
        }
    }

    /// Records one duration [ns].
    pub fn record(&mut self, ns: u64) {
        // `bucket` clamps to the last bucket, so the index is always in range.
        if let Some(c) = self.counts.get_mut(bucket(ns)) {
            *c += 1;
        }
        self.total += 1;
        self.sum_ns += u128::from(ns);
        self.max_ns = self.max_ns.max(ns);
        self.min_ns = self.min_ns.min(ns);
    }

    pub fn count(&self) -> u64 {
        self.total
    }

    pub fn max_ns(&self) -> u64 {
        self.max_ns
    }

    pub fn mean_ns(&self) -> f64 {
        if self.total == 0 {
            f64::NAN
        } else {
            self.sum_ns as f64 / self.total as f64
        }
    }

    /// The `q`-quantile (0..=1) [ns]: the upper edge of the bucket holding it, capped at
    /// the maximum seen. NaN when empty.
    pub fn quantile_ns(&self, q: f64) -> f64 {
        if self.total == 0 {
            return f64::NAN;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.total as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return upper_ns(i).min(self.max_ns) as f64;
            }
        }
        self.max_ns as f64
    }

    /// Adds another histogram's counts.
    pub fn merge(&mut self, o: &Histogram) {
        for (a, b) in self.counts.iter_mut().zip(o.counts.iter()) {
            *a += b;
        }
        self.total += o.total;
        self.sum_ns += o.sum_ns;
        self.max_ns = self.max_ns.max(o.max_ns);
        self.min_ns = self.min_ns.min(o.min_ns);
    }

    /// `n, p50, p90, p99, p99.9, max` in µs, for a log line.
    pub fn summary_us(&self) -> String {
        let q = |p| self.quantile_ns(p) / 1e3;
        format!(
            "n {} p50 {:.0} p90 {:.0} p99 {:.0} p99.9 {:.0} max {:.0} us",
            self.total,
            q(0.5),
            q(0.9),
            q(0.99),
            q(0.999),
            self.max_ns as f64 / 1e3
        )
    }

    /// The same figures as a JSON object (µs).
    pub fn to_json(&self) -> String {
        let q = |p| {
            let v = self.quantile_ns(p) / 1e3;
            if v.is_finite() {
                format!("{v:.1}")
            } else {
                "null".into()
            }
        };
        format!(
            "{{\"count\": {}, \"p50_us\": {}, \"p90_us\": {}, \"p99_us\": {}, \"p999_us\": {}, \"max_us\": {:.1}, \"mean_us\": {}}}",
            self.total,
            q(0.5),
            q(0.9),
            q(0.99),
            q(0.999),
            self.max_ns as f64 / 1e3,
            if self.total == 0 { "null".to_string() } else { format!("{:.1}", self.mean_ns() / 1e3) }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_are_contiguous_and_within_6_percent() {
        let mut prev = 0;
        for i in 0..BUCKETS - 1 {
            let u = upper_ns(i);
            assert!(u > prev, "bucket {i}");
            assert_eq!(bucket(u - 1), i, "upper edge of {i}");
            assert_eq!(bucket(u), i + 1, "next after {i}");
            prev = u;
        }
        for ns in [
            1_500u64,
            17_000,
            999_999,
            1_000_000,
            3_700_000,
            12_345_678_901,
        ] {
            let u = upper_ns(bucket(ns)) as f64;
            assert!(
                u >= ns as f64 && u <= ns as f64 * 1.0625 + 1000.0,
                "{ns} -> {u}"
            );
        }
    }

    #[test]
    fn quantiles_of_a_uniform_sample() {
        let mut h = Histogram::new();
        for us in 1..=10_000u64 {
            h.record(us * 1000);
        }
        for (q, want) in [(0.5, 5000.0), (0.99, 9900.0), (0.999, 9990.0)] {
            let got = h.quantile_ns(q) / 1e3;
            assert!(got >= want && got <= want * 1.0625, "q{q}: {got} vs {want}");
        }
        assert_eq!(h.quantile_ns(1.0), 10_000_000.0);
        assert_eq!(h.count(), 10_000);
        assert!(Histogram::new().quantile_ns(0.5).is_nan());
    }
}
