//! `report diff A B`: two runs' messages matched by header stamp, topic by topic: how many
//! are in both, bit-identical, only in one; the first difference and what differs; and for
//! `sensor_msgs/JointState` topics (commands, joint states) a figure of both runs' values
//! and their difference over time. What a regression found by `bag_replay` looks like.

use crate::figures::{self, Line, Panel};
use crate::ReportError;
use rosbag::replay::{difference, header_stamp_ns};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One bag's messages of the compared topics: topic → (type, stamp → first message).
type ByStamp = BTreeMap<String, (String, BTreeMap<u64, Vec<u8>>)>;

fn read(bag: &Path, topics: &[String]) -> Result<ByStamp, ReportError> {
    let mut out = ByStamp::new();
    rosbag::for_each_message(bag, |m| {
        if !topics.is_empty() && !topics.iter().any(|t| t == m.topic) {
            return Ok::<(), ReportError>(());
        }
        // Unstamped messages (a type without a header) cannot be matched: left out.
        if let Some(s) = header_stamp_ns(m.data) {
            let e = out
                .entry(m.topic.to_string())
                .or_insert_with(|| (m.type_name.to_string(), BTreeMap::new()));
            e.1.entry(s).or_insert_with(|| m.data.to_vec());
        }
        Ok(())
    })?;
    Ok(out)
}

/// What the comparison of one topic found.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicDiff {
    pub topic: String,
    pub type_name: String,
    /// Stamps in both runs, and of those, bit-identical.
    pub matched: u64,
    pub identical: u64,
    pub only_a: u64,
    pub only_b: u64,
    /// The first stamp in both that differs [s], and how.
    pub first: Option<(f64, String)>,
    /// JointState: the largest |difference| of any effort, position or velocity.
    pub max_abs: Option<f64>,
}

impl TopicDiff {
    pub fn same(&self) -> bool {
        self.identical == self.matched && self.only_a == 0 && self.only_b == 0
    }
}

/// The comparison of two bags.
pub struct Diff {
    pub topics: Vec<TopicDiff>,
    /// Per JointState topic, the figure's panels.
    pub panels: Vec<Panel>,
}

fn joint_state(bytes: &[u8]) -> Option<balance_msgs::JointState> {
    balance_msgs::cdr::decode(bytes).ok()
}

/// Compares the bags at `a` and `b` on `topics` (empty: every stamped topic in both).
pub fn compare(
    a: &Path,
    b: &Path,
    topics: &[String],
    labels: [&str; 2],
) -> Result<Diff, ReportError> {
    let ra = read(a, topics)?;
    let rb = read(b, topics)?;
    let mut out = Diff {
        topics: Vec::new(),
        panels: Vec::new(),
    };
    for (topic, (type_name, ma)) in &ra {
        let Some((_, mb)) = rb.get(topic) else {
            continue;
        };
        let mut d = TopicDiff {
            topic: topic.clone(),
            type_name: type_name.clone(),
            matched: 0,
            identical: 0,
            only_a: ma.keys().filter(|s| !mb.contains_key(s)).count() as u64,
            only_b: mb.keys().filter(|s| !ma.contains_key(s)).count() as u64,
            first: None,
            max_abs: None,
        };
        let is_js = type_name == "sensor_msgs/msg/JointState";
        // For the figure: per stamp, A's and B's values of the joint that differs most,
        // and the largest |difference| over the joints.
        let mut series: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
        // The names of the flattened values (effort, position, velocity per joint).
        let mut names: Vec<String> = Vec::new();
        for (s, x) in ma {
            let Some(y) = mb.get(s) else { continue };
            d.matched += 1;
            let t = *s as f64 * 1e-9;
            match difference(type_name, x, y) {
                None => d.identical += 1,
                Some(why) => {
                    d.first.get_or_insert((t, why));
                }
            }
            if is_js {
                if let (Some(p), Some(q)) = (joint_state(x), joint_state(y)) {
                    let values = |j: &balance_msgs::JointState| {
                        [&j.effort, &j.position, &j.velocity]
                            .iter()
                            .flat_map(|v| v.iter().copied())
                            .collect::<Vec<f64>>()
                    };
                    let (u, v) = (values(&p), values(&q));
                    if names.is_empty() {
                        for (field, n) in [
                            ("effort", p.effort.len()),
                            ("position", p.position.len()),
                            ("velocity", p.velocity.len()),
                        ] {
                            for j in 0..n {
                                let joint = p.name.get(j).map_or("", String::as_str);
                                names.push(format!("{field}[{j}] ({joint})"));
                            }
                        }
                    }
                    let m = u
                        .iter()
                        .zip(&v)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                    d.max_abs = Some(d.max_abs.map_or(m, |o: f64| o.max(m)));
                    series.push((t, u, v));
                }
            }
        }
        if is_js && !series.is_empty() {
            // The value that differs most over the run.
            let n = series
                .iter()
                .map(|s| s.1.len().min(s.2.len()))
                .min()
                .unwrap_or(0);
            let worst = (0..n)
                .max_by(|&i, &j| {
                    let m = |k: usize| {
                        series
                            .iter()
                            .filter_map(|s| Some((s.1.get(k)? - s.2.get(k)?).abs()))
                            .fold(0.0, f64::max)
                    };
                    m(i).total_cmp(&m(j))
                })
                .unwrap_or(0);
            let pick = |which: usize| -> Vec<(f64, f64)> {
                series
                    .iter()
                    .filter_map(|s| {
                        let v = if which == 0 { &s.1 } else { &s.2 };
                        Some((s.0, *v.get(worst)?))
                    })
                    .collect()
            };
            let name = names
                .get(worst)
                .cloned()
                .unwrap_or_else(|| format!("value {worst}"));
            out.panels.push(Panel {
                title: format!("{topic}: {name}, the value that differs most"),
                y_label: name.split(' ').next().unwrap_or("value").to_string(),
                lines: vec![
                    Line {
                        label: labels[0].to_string(),
                        points: pick(0),
                        color: 0,
                        dashed: false,
                    },
                    Line {
                        label: labels[1].to_string(),
                        points: pick(1),
                        color: 1,
                        dashed: true,
                    },
                ],
            });
            out.panels.push(Panel {
                title: format!(
                    "{topic}: largest |{} - {}| over its values",
                    labels[1], labels[0]
                ),
                y_label: "|difference|".into(),
                lines: vec![Line {
                    label: String::new(),
                    points: series
                        .iter()
                        .map(|s| {
                            let m =
                                s.1.iter()
                                    .zip(&s.2)
                                    .map(|(a, b)| (a - b).abs())
                                    .fold(0.0, f64::max);
                            (s.0, m)
                        })
                        .collect(),
                    color: 3,
                    dashed: false,
                }],
            });
        }
        out.topics.push(d);
    }
    Ok(out)
}

/// The comparison as a Markdown table.
pub fn table(diff: &Diff, labels: [&str; 2]) -> String {
    let mut s = format!(
        "| topic | stamps in both | bit-identical | only in {} | only in {} | max abs diff | first difference |\n|---|---|---|---|---|---|---|\n",
        labels[0], labels[1]
    );
    for d in &diff.topics {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            d.topic,
            d.matched,
            d.identical,
            d.only_a,
            d.only_b,
            d.max_abs.map_or("–".into(), |m| format!("{m:.3e}")),
            d.first
                .as_ref()
                .map_or("–".into(), |(t, w)| format!("{t:.3} s: {w}"))
        );
    }
    s
}

/// Writes `diff.md` and, when there are JointState topics, `diff.png`/`diff.svg` into
/// `out`; returns the files written.
pub fn write(diff: &Diff, labels: [&str; 2], out: &Path) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(out).map_err(|e| ReportError::io(out, e))?;
    let md = out.join("diff.md");
    std::fs::write(&md, table(diff, labels)).map_err(|e| ReportError::io(&md, e))?;
    let mut files = vec![md];
    if !diff.panels.is_empty() {
        files.extend(figures::write(&out.join("diff"), &diff.panels, &[])?);
    }
    Ok(files)
}
