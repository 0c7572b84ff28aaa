//! A node's timing statistics: one fixed-size [`Histogram`] per measured quantity
//! (receive latency per input, compute time, …) and counters, logged at exit and
//! optionally written as JSON (`--stats FILE`) for the benchmark.

use crate::histogram::Histogram;
use std::path::Path;

/// Named histograms and counters; names are fixed at construction, so recording never
/// allocates.
#[derive(Debug, Default)]
pub struct NodeStats {
    hists: Vec<(&'static str, Histogram)>,
    counters: Vec<(&'static str, u64)>,
}

impl NodeStats {
    /// Statistics with the given histogram and counter names.
    pub fn new(hists: &[&'static str], counters: &[&'static str]) -> Self {
        Self {
            hists: hists.iter().map(|n| (*n, Histogram::new())).collect(),
            counters: counters.iter().map(|n| (*n, 0)).collect(),
        }
    }

    /// The histogram `name` (one of those given to [`NodeStats::new`]).
    pub fn hist(&mut self, name: &str) -> Option<&mut Histogram> {
        self.hists
            .iter_mut()
            .find(|(n, _)| *n == name)
            .map(|(_, h)| h)
    }

    /// Records `ns` into histogram `name`.
    pub fn record(&mut self, name: &str, ns: u64) {
        if let Some(h) = self.hist(name) {
            h.record(ns);
        }
    }

    /// Adds `n` to counter `name`.
    pub fn add(&mut self, name: &str, n: u64) {
        if let Some((_, c)) = self.counters.iter_mut().find(|(c, _)| *c == name) {
            *c += n;
        }
    }

    /// The value of counter `name`.
    pub fn counter(&self, name: &str) -> u64 {
        self.counters
            .iter()
            .find(|(c, _)| *c == name)
            .map_or(0, |(_, v)| *v)
    }

    /// Logs every histogram and counter (at exit).
    pub fn log(&self) {
        for (n, h) in &self.hists {
            if h.count() > 0 {
                log::info!("timing {n}: {}", h.summary_us());
            }
        }
        if !self.counters.is_empty() {
            let c: Vec<String> = self
                .counters
                .iter()
                .map(|(n, v)| format!("{n} {v}"))
                .collect();
            log::info!("counters: {}", c.join(", "));
        }
    }

    /// The statistics as a JSON object.
    pub fn to_json(&self, node: &str) -> String {
        let h: Vec<String> = self
            .hists
            .iter()
            .map(|(n, h)| format!("\"{n}\": {}", h.to_json()))
            .collect();
        let c: Vec<String> = self
            .counters
            .iter()
            .map(|(n, v)| format!("\"{n}\": {v}"))
            .collect();
        format!(
            "{{\"node\": \"{node}\", \"histograms\": {{{}}}, \"counters\": {{{}}}}}\n",
            h.join(", "),
            c.join(", ")
        )
    }

    /// Adds histograms and counters kept elsewhere (an input's latency, a composed
    /// part's figures), each under its name.
    pub fn include(
        &mut self,
        hists: &[(&'static str, &Histogram)],
        counters: &[(&'static str, u64)],
    ) {
        for (name, input) in hists {
            let mut h = Histogram::new();
            h.merge(input);
            self.hists.push((name, h));
        }
        self.counters.extend_from_slice(counters);
    }

    /// Adds `input` (an input's latency histogram) under `name`, then [`Self::finish`].
    pub fn finish_with_input(
        mut self,
        node: &str,
        input: &Histogram,
        name: &'static str,
        path: Option<&Path>,
    ) {
        self.include(&[(name, input)], &[]);
        self.finish(node, path);
    }

    /// Logs the statistics and, when `path` is given, writes them there as JSON.
    pub fn finish(&self, node: &str, path: Option<&Path>) {
        self.log();
        if let Some(p) = path {
            if let Err(e) = std::fs::write(p, self.to_json(node)) {
                log::error!("cannot write the statistics to {}: {e}", p.display());
            }
        }
    }
}
