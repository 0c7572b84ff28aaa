//! `report ito-sec3`: Figs. 4-9 of Ito 2017 Sec. 3 and the table of its statements, from
//! the in-process loop (`planar_sim::ito_sec3`, the controller node's `update`), for four
//! plants: `I = M L²` and the identified `I`, each with the foot pinned (the paper's
//! assumption) and free to tip.

use crate::figures::{self, Line, Panel};
use crate::ReportError;
use planar_sim::ito_sec3::{
    claims::claims, identify_inertia, point_mass_inertia, run_all, table1_params, FigureRuns,
    Identification, Run, DURATION,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One simulated plant.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// Its directory under the output.
    pub dir: String,
    /// A column heading.
    pub title: String,
    pub inertia: f64,
    pub pinned_foot: bool,
}

/// The four plants, the identified `I` from `id`.
pub fn settings(id: &Identification) -> Vec<Setting> {
    let mut out = Vec::new();
    for (name, inertia) in [
        ("point_mass", point_mass_inertia()),
        ("identified", id.inertia),
    ] {
        for pinned_foot in [true, false] {
            let foot = if pinned_foot { "pinned" } else { "free" };
            out.push(Setting {
                dir: format!("{name}_{foot}"),
                title: format!("I = {inertia:.4}, {foot} foot"),
                inertia,
                pinned_foot,
            });
        }
    }
    out
}

fn line(
    label: String,
    r: &Run,
    color: usize,
    dashed: bool,
    f: &dyn Fn(&planar_sim::planar_loop::Sample) -> f64,
) -> Line {
    Line {
        label,
        points: r.samples.iter().map(|s| (s.t, f(s))).collect(),
        color,
        dashed,
    }
}

fn theta_panel(f: &FigureRuns, title: &str) -> Panel {
    Panel {
        title: format!("{title}: body angle θ"),
        y_label: "θ [rad]".into(),
        lines: f
            .runs
            .iter()
            .enumerate()
            .map(|(i, r)| line(r.case.label.clone(), r, i, false, &|s| s.theta))
            .collect(),
    }
}

fn forces_panel(f: &FigureRuns, title: &str, which: &[usize], toe: bool) -> Panel {
    let mut lines = Vec::new();
    for &i in which {
        if let Some(r) = f.run(i) {
            lines.push(line(format!("{} F_H", r.case.label), r, i, false, &|s| {
                s.forces.heel
            }));
            if toe {
                lines.push(line(format!("{} F_T", r.case.label), r, i, true, &|s| {
                    s.forces.toe
                }));
            }
        }
    }
    Panel {
        title: format!(
            "{title}: {}",
            if toe {
                "heel F_H (solid) and toe F_T (dashed) forces"
            } else {
                "heel force F_H"
            }
        ),
        y_label: "force [N]".into(),
        lines,
    }
}

/// The panels of one figure, as the paper's sub-figures.
pub fn panels(f: &FigureRuns) -> Vec<Panel> {
    let all: Vec<usize> = (0..f.runs.len()).collect();
    let title = f.figure.title;
    match f.figure.id {
        "fig4" => {
            // (b) and (c) show K_f = 0 and 0.075, as the paper's solid and broken lines.
            let two = [0, 3];
            let mut torque = Vec::new();
            for (k, &i) in two.iter().enumerate() {
                if let Some(r) = f.run(i) {
                    torque.push(line(r.case.label.clone(), r, i, k == 0, &|s| s.tau));
                }
            }
            vec![
                theta_panel(f, title),
                forces_panel(f, "Fig. 4b", &two, true),
                Panel {
                    title: "Fig. 4c: ankle torque (K_f = 0 broken)".into(),
                    y_label: "τ [N m]".into(),
                    lines: torque,
                },
            ]
        }
        "fig7" => vec![
            theta_panel(f, title),
            forces_panel(f, "Fig. 7b", &all, false),
        ],
        "fig8" => vec![
            Panel {
                title: "Fig. 8a: the slope angle α(t) of the external force".into(),
                y_label: "α [rad]".into(),
                lines: f
                    .runs
                    .iter()
                    .enumerate()
                    .map(|(i, r)| {
                        let d = r.case.disturbance();
                        Line {
                            label: r.case.label.clone(),
                            points: r
                                .samples
                                .iter()
                                .map(|s| (s.t, d.slope_angle(s.t)))
                                .collect(),
                            color: i,
                            dashed: false,
                        }
                    })
                    .collect(),
            },
            theta_panel(f, "Fig. 8b"),
            forces_panel(f, "Fig. 8c", &all, false),
        ],
        "fig9" => vec![
            theta_panel(f, title),
            forces_panel(f, "Fig. 9b", &all, true),
        ],
        _ => vec![theta_panel(f, title)],
    }
}

/// The numbers of one run, as written to `sec3.json`.
#[derive(Debug, Serialize)]
struct RunRecord<'a> {
    figure: &'a str,
    case: &'a str,
    kd: f64,
    kp: f64,
    kf: f64,
    final_theta: f64,
    settling_time_2pct: Option<f64>,
    settling_time_5pct: Option<f64>,
    inverse_response: f64,
    overshoot: f64,
    min_heel_force: f64,
    min_heel_force_at: f64,
    first_contact_force_zero: Option<f64>,
    fell: Option<f64>,
    final_torque: f64,
}

#[derive(Debug, Serialize)]
struct SettingRecord<'a> {
    setting: &'a str,
    inertia: f64,
    pinned_foot: bool,
    runs: Vec<RunRecord<'a>>,
    claims: Vec<ClaimRecord>,
}

#[derive(Debug, Serialize)]
struct ClaimRecord {
    id: &'static str,
    holds: bool,
    ours: String,
}

#[derive(Debug, Serialize)]
struct IdentificationRecord {
    inertia: f64,
    tolerance: f64,
    routh_hurwitz_bound: f64,
    point_mass: f64,
    ratio: f64,
    uniform_rod: f64,
}

/// What was written.
pub struct Written {
    pub files: Vec<PathBuf>,
    pub identification: Identification,
    /// `claims.md`'s text.
    pub table: String,
}

fn write_text(path: &Path, text: &str) -> Result<PathBuf, ReportError> {
    std::fs::write(path, text).map_err(|e| ReportError::io(path, e))?;
    Ok(path.to_path_buf())
}

fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// Runs everything and writes the figures (`<setting>/figN.png|svg`), `sec3.json` and
/// `claims.md` under `out`.
pub fn write(out: &Path) -> Result<Written, ReportError> {
    let sim = |message: String| ReportError::Figure {
        path: out.display().to_string(),
        message,
    };
    let id = identify_inertia(1e-4, true).ok_or_else(|| {
        sim("no inertia up to 10 M L² makes Fig. 4's K_f = 0.3 run rotate the foot".into())
    })?;
    let mut files = Vec::new();
    let mut records = Vec::new();
    let list = claims();
    let mut verdicts: Vec<Vec<(bool, String)>> = vec![Vec::new(); list.len()];
    let all = settings(&id);
    let mut results = Vec::new();
    for s in &all {
        let dir = out.join(&s.dir);
        std::fs::create_dir_all(&dir).map_err(|e| ReportError::io(&dir, e))?;
        let runs =
            run_all(&table1_params(s.inertia, s.pinned_foot)).map_err(|e| sim(e.to_string()))?;
        for f in &runs {
            files.extend(figures::write(&dir.join(f.figure.id), &panels(f), &[])?);
        }
        results.push(runs);
    }
    for (s, runs) in all.iter().zip(&results) {
        let mut claim_records = Vec::new();
        for (k, c) in list.iter().enumerate() {
            let v = c
                .evaluate(runs)
                .ok_or_else(|| sim(format!("claim {}: a run it needs is missing", c.id)))?;
            verdicts[k].push((v.holds, v.ours.clone()));
            claim_records.push(ClaimRecord {
                id: c.id,
                holds: v.holds,
                ours: v.ours,
            });
        }
        let run_records = runs
            .iter()
            .flat_map(|f| {
                f.runs.iter().map(move |r| {
                    let m = &r.metrics;
                    RunRecord {
                        figure: f.figure.id,
                        case: &r.case.label,
                        kd: r.case.gains.kd,
                        kp: r.case.gains.kp,
                        kf: r.case.gains.kf,
                        final_theta: m.final_theta,
                        settling_time_2pct: m.settling_time,
                        settling_time_5pct: m.settling_time_5,
                        inverse_response: m.inverse_response,
                        overshoot: m.overshoot,
                        min_heel_force: m.min_heel.0,
                        min_heel_force_at: m.min_heel.1,
                        first_contact_force_zero: m.first_rotation,
                        fell: m.fell,
                        final_torque: m.final_torque,
                    }
                })
            })
            .collect();
        records.push(SettingRecord {
            setting: &s.dir,
            inertia: s.inertia,
            pinned_foot: s.pinned_foot,
            runs: run_records,
            claims: claim_records,
        });
    }
    let json = serde_json::json!({
        "duration": DURATION,
        "identification": IdentificationRecord {
            inertia: id.inertia,
            tolerance: id.tolerance,
            routh_hurwitz_bound: id.routh_hurwitz_bound,
            point_mass: id.point_mass,
            ratio: id.ratio,
            uniform_rod: id.uniform_rod,
        },
        "settings": records,
    });
    let text = serde_json::to_string_pretty(&json).map_err(|e| sim(e.to_string()))?;
    files.push(write_text(&out.join("sec3.json"), &text)?);
    let mut table = String::from("| Figure | Paper | ");
    table += &all
        .iter()
        .map(|s| s.title.clone())
        .collect::<Vec<_>>()
        .join(" | ");
    table += " |\n|---|---|";
    table += &"---|".repeat(all.len());
    table += "\n";
    for (c, v) in list.iter().zip(&verdicts) {
        table += &format!("| {} | {} <br>`{}` |", c.figure, cell(c.paper), c.id);
        for (holds, ours) in v {
            table += &format!(" {} {} |", if *holds { "✓" } else { "✗" }, cell(ours));
        }
        table += "\n";
    }
    files.push(write_text(&out.join("claims.md"), &table)?);
    Ok(Written {
        files,
        identification: id,
        table,
    })
}
