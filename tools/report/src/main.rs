//! `report`: figures and summaries of recorded experiments.
//!
//!   report figures BAG_DIR... -o OUT [--labels a,b,...]
//!   report band BAG_DIR... -o OUT --after T --threshold X --lean-joints a,b [--lean-sign S]
//!   report sweep CONFIG -o OUT --param node:name --values v1,v2,... [--realtime] [-p node:name:=value ...]
//!
//! `figures` reads each bag (an experiment's `bag/` or the experiment directory itself)
//! and writes theta, cop, forces, torque and overview figures (PNG + SVG) overlaying the
//! runs, summary.json and summary.txt; for runs of a floating-base robot (`model: urdf`,
//! a `/sim/robot_state` topic) the figures are com, height, cop, contacts, slope and
//! overview. `sweep` runs launch_scripts/experiment.sh once per
//! value (progress and ETA on stderr), then does the same over all runs. `band` realigns
//! repeated floating-base runs as Ito 2017 Sec. 4.4 does and draws the mean and 95 %
//! band of the lean and the CoP (band.png/svg, band.json).

use clap::{Parser, Subcommand};
use report::animate::{self, Tree};
use report::figures::{self, Panel};
use report::robot::{self, RobotRun, RobotSummary};
use report::series::Run;
use report::summary::{self, Summary};
use report::ReportError;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "report",
    version,
    about = "Figures and summaries of recorded experiments"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Figures and summaries of recorded bags.
    Figures {
        /// Bag directories (or experiment directories holding `bag/`).
        #[arg(required = true)]
        bags: Vec<PathBuf>,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
        /// One label per bag (default: the directory names).
        #[arg(long, value_delimiter = ',')]
        labels: Vec<String>,
        /// Settling band around the final angle [rad].
        #[arg(long, default_value_t = 0.002)]
        settle_band: f64,
        /// A robot run's summary also gives the CoP x range over `FROM,TO` [s] (e.g. from
        /// the law's start to the board's change).
        #[arg(long, value_parser = parse_window, value_name = "FROM,TO")]
        window: Option<(f64, f64)>,
    },
    /// Mean and 95 % band of repeated robot runs, realigned (Ito 2017 Sec. 4.4, Fig. 14).
    Band {
        /// Bag directories (or experiment directories holding `bag/`) of `model: urdf` runs.
        #[arg(required = true)]
        bags: Vec<PathBuf>,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
        /// Realign at the first CoP x beyond `threshold` after this time [s].
        #[arg(long)]
        after: f64,
        /// The CoP threshold [m]: positive, x above it (toward the toes); negative, below
        /// it. Where it is never passed: the largest excursion that way.
        #[arg(long, allow_hyphen_values = true)]
        threshold: f64,
        /// The joints whose mean angle is the lean θ.
        #[arg(long, value_delimiter = ',', required = true)]
        lean_joints: Vec<String>,
        /// The lean's sign (θ = sign × mean of the joints).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        lean_sign: f64,
        /// The window around the alignment instant [s].
        #[arg(long, default_value_t = -2.0, allow_hyphen_values = true)]
        from: f64,
        #[arg(long, default_value_t = 8.0)]
        to: f64,
    },
    /// Ito 2017's robot figures as the paper draws them (Figs. 11–13; 14 (a, b) with the
    /// runs overlaid): (a) one ankle's angle, (b) the CoP's x, on the experiment's time
    /// axis, the protocol's events as broken lines, the foot's ends dotted. Writes
    /// OUTPUT/ankle_cop.png and .svg.
    AnkleCop {
        /// Bag directories (or experiment directories holding `bag/`) of `model: urdf` runs.
        #[arg(required = true)]
        bags: Vec<PathBuf>,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
        /// One label per bag (default: the directory names).
        #[arg(long, value_delimiter = ',')]
        labels: Vec<String>,
        /// The ankle drawn.
        #[arg(long, default_value = "r_ankle_pitch")]
        joint: String,
        /// Its sign in the figure (-1: positive as the Gifu-like biped's body inclines forward).
        #[arg(long, default_value_t = -1.0, allow_hyphen_values = true)]
        joint_sign: f64,
        /// The time axis [s].
        #[arg(long, value_parser = parse_window, value_name = "FROM,TO", default_value = "0,20")]
        time: (f64, f64),
        /// Times of the broken vertical lines [s] (Sec. 4.2: the law at 2 s, the board at 10 s).
        #[arg(long, value_delimiter = ',', default_values_t = [2.0, 10.0])]
        marks: Vec<f64>,
        /// The foot's end from the ankle [m], dotted at ± (the Gifu-like model's soles end
        /// at ±0.08 m; the paper's Fig. 13 names 0.06 m for its robot, whose feet are
        /// 160 mm long too).
        #[arg(long, default_value_t = 0.08)]
        cop_limit: f64,
    },
    /// Hyon 2007 Fig. 10 from a run of the full-body law: the CoM and the desired CoP in
    /// x and y, the vertical forces on the soles' fore and rear corners (measured; the
    /// paper draws the desired ones), the pushes marked. Writes OUTPUT/fig10.png, .svg
    /// and fig10.json (each push's excursions, how much later the CoM follows the CoP,
    /// the heels' largest share of the load).
    HyonFig10 {
        /// The run (directory, or experiment directory holding `bag/`).
        bag: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Hyon 2007 Fig. 8 from a run of the full-body law with a leg reach
    /// (`config/hyon2007_leg_reach.yaml`): the swinging foot's x, y, z with their targets,
    /// the CoM's x, y with the CoM target (the support sole's centre), in the state
    /// estimator's world frame. Writes OUTPUT/fig8.png, .svg and fig8.json (the foot's
    /// largest distance from its target and its range, the CoM's from its target).
    HyonFig8 {
        /// The run (directory, or experiment directory holding `bag/`).
        bag: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Hyon 2007 Fig. 13 from a run of the full-body law pushed sideways
    /// (`config/hyon2007_lateral.yaml`): the CoM and the desired CoP in y and x, each
    /// foot's desired and measured vertical load, the pushes marked. Writes
    /// OUTPUT/fig13.png, .svg and fig13.json (when each foot was off the ground, the
    /// largest lateral excursions, where the CoM ended).
    HyonFig13 {
        /// The run (directory, or experiment directory holding `bag/`).
        bag: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Hyon 2007 Fig. 11 from a run of the full-body law with an arm shaken
    /// (`config/hyon2007_arm_shake.yaml`): the force on the robot, the CoM, the arms'
    /// joints and the torso's and legs' pitch joints from their starts, the desired and
    /// measured normal forces' sums. Writes OUTPUT/fig11.png, .svg and fig11.json (the
    /// CoM's largest excursion and in the last 2 s, each joint's, the arms' drift over the
    /// second half).
    HyonFig11 {
        /// The run (directory, or experiment directory holding `bag/`).
        bag: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Hyon 2007 Figs. 14–16 from a run of the full-body law pushed at one segment (the
    /// chest, the pelvis, a shank: `sim_robot`'s `pushes.frames`): the push, the first
    /// four joints to yield over the push's first 0.3 s with when each moved 5 mrad, the
    /// CoM from its start. Writes OUTPUT/fig14-16.png, .svg and fig14-16.json (the whole
    /// yield order, as `yield-order` prints it, the push's start and peak, the CoM's
    /// largest and final distance from its start).
    #[command(name = "hyon-fig14-16")]
    HyonFig14To16 {
        /// The run (directory, or experiment directory holding `bag/`).
        bag: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Hyon 2007 Fig. 6 from a run of the full-body law (the balanced squat): the CoM
    /// (x, y, z) and the CoP (x, y), each beside its desired value, from their starts.
    /// Writes OUTPUT/fig6.png, .svg and fig6.json (the depth reached and asked, the
    /// largest tracking errors).
    HyonFig6 {
        /// The run (directory, or experiment directory holding `bag/`).
        bag: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Hyon 2007 Figs. 14–16, which segment yields first: the joints in the order in which
    /// each first moves more than `threshold` from where it was when the push began, as
    /// JSON on stdout ([[joint, seconds after the push], ...]).
    YieldOrder {
        /// The run (directory, or experiment directory holding `bag/`) of `model: urdf`.
        bag: PathBuf,
        /// When the push began [s] (default: the run's first push).
        #[arg(long)]
        after: Option<f64>,
        /// How far a joint must move [rad].
        #[arg(long, default_value_t = 0.005)]
        threshold: f64,
    },
    /// Two runs compared message by message (matched by header stamp): a summary table
    /// (diff.md, and on stdout) and, for JointState topics, a figure of both runs and
    /// their difference (diff.png, diff.svg). Exit 0: identical; 3: they differ.
    Diff {
        /// The first bag (directory, or experiment directory holding `bag/`).
        a: PathBuf,
        /// The second bag.
        b: PathBuf,
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
        /// Only these topics (default: every stamped topic in both).
        #[arg(long, num_args = 1.., value_name = "TOPIC")]
        topics: Vec<String>,
        /// Labels of the two runs, `A,B` (default: a,b).
        #[arg(long, value_delimiter = ',')]
        labels: Vec<String>,
    },
    /// The robot drawn from the bag's TF, side, front and top views, as a GIF: links,
    /// CoM, CoP, support polygon, contact forces, the push, the time and the disturbance.
    /// Exit 2 for a bag without /tf.
    Animate {
        /// The bag (directory, or experiment directory holding `bag/`).
        bag: PathBuf,
        /// The GIF to write.
        #[arg(short = 'o', long)]
        output: PathBuf,
        /// Simulated time between frames [s] (the GIF plays in real time).
        #[arg(long, default_value_t = 0.01)]
        every: f64,
        /// First time drawn [s].
        #[arg(long, default_value_t = 0.0)]
        start: f64,
        /// Last time drawn [s] (default: the end of the run).
        #[arg(long)]
        end: Option<f64>,
        /// Which TF tree to draw.
        #[arg(long, value_enum, default_value_t = Tree::Auto)]
        tree: Tree,
        /// Image size, WIDTHxHEIGHT [px].
        #[arg(long, default_value = "960x360", value_parser = parse_size)]
        size: (u32, u32),
    },
    /// Ito 2017 Sec. 3: Figs. 4-9 simulated in process (the controller node's update) for
    /// I = M L² and the I identified from Fig. 4, the foot pinned and free; writes
    /// `<plant>/figN.png|svg`, `sec3.json` and `claims.md` (every statement of Sec. 3,
    /// ours beside it).
    ItoSec3 {
        /// Output directory.
        #[arg(short = 'o', long)]
        output: PathBuf,
    },
    /// Runs one experiment per parameter value, then the overlay figures.
    Sweep {
        /// The experiment's parameter file.
        config: PathBuf,
        /// Output directory: one experiment directory per value, figures at the top.
        #[arg(short = 'o', long)]
        output: PathBuf,
        /// The swept parameter, `node:name` (e.g. balance_controller:kf).
        #[arg(long)]
        param: String,
        /// The values, comma separated.
        #[arg(long, value_delimiter = ',', required = true)]
        values: Vec<String>,
        /// Run the graph in real time instead of lockstep.
        #[arg(long)]
        realtime: bool,
        /// Further overrides for every run, `node:name:=value`.
        #[arg(short = 'p', value_name = "OVERRIDE")]
        overrides: Vec<String>,
        /// Parameter files layered on CONFIG for every run (experiment.sh --params-file).
        #[arg(long = "params-file", value_name = "FILE")]
        params_files: Vec<PathBuf>,
        /// Settling band around the final angle [rad].
        #[arg(long, default_value_t = 0.002)]
        settle_band: f64,
        /// As `figures --window`.
        #[arg(long, value_parser = parse_window, value_name = "FROM,TO")]
        window: Option<(f64, f64)>,
        /// The experiment script.
        #[arg(long, default_value = "launch_scripts/experiment.sh")]
        experiment: PathBuf,
    },
}

/// `FROM,TO` [s], two finite times with FROM < TO.
fn parse_window(s: &str) -> Result<(f64, f64), String> {
    let parsed = s
        .split_once(',')
        .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)));
    match parsed {
        Some((a, b)) if a.is_finite() && b.is_finite() && a < b => Ok((a, b)),
        _ => Err(format!(
            "`{s}`: expected FROM,TO in seconds with FROM < TO, e.g. 2.5,10"
        )),
    }
}

/// `WIDTHxHEIGHT`, each from 200 to 4000 pixels.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once('x')
        .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 960x360"))?;
    let px = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|n| (200..=4000).contains(n))
            .ok_or_else(|| {
                format!("`{v}` in `{s}`: expected a whole number of pixels, 200 to 4000")
            })
    };
    Ok((px(w)?, px(h)?))
}

/// `report animate`: the scenes of the bag, then the GIF.
fn animate(bag: &Path, output: &Path, o: &animate::Options) -> Result<u8, anyhow::Error> {
    if !(o.every.is_finite() && o.every >= 0.001) {
        return Err(anyhow::anyhow!(
            "--every {}: expected at least 0.001 s",
            o.every
        ));
    }
    let scenes = animate::scenes(&bag_dir(bag), o)?;
    if scenes.is_empty() {
        return Err(anyhow::anyhow!(
            "{}: no frame between --start {} and --end {}",
            bag.display(),
            o.start,
            o.end
        ));
    }
    eprintln!(
        "report animate: {} frames of {}",
        scenes.len(),
        bag.display()
    );
    animate::write_gif(&scenes, output, o)?;
    println!("{}", output.display());
    Ok(0)
}

fn bag_dir(p: &Path) -> PathBuf {
    if p.join("bag").join(rosbag::metadata::FILE_NAME).exists() {
        p.join("bag")
    } else {
        p.to_path_buf()
    }
}

fn label_of(p: &Path) -> String {
    let p = if p.ends_with("bag") {
        p.parent().unwrap_or(p)
    } else {
        p
    };
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Writes `text` to stdout; a closed pipe (`report ... | head`) is not an error.
fn say(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// `report diff`: the comparison, written and printed; exit 3 when the runs differ.
fn diff(
    a: &Path,
    b: &Path,
    out: &Path,
    topics: &[String],
    labels: &[String],
) -> anyhow::Result<u8> {
    let l = match labels {
        [] => ["a", "b"],
        [x, y] => [x.as_str(), y.as_str()],
        _ => anyhow::bail!("--labels {}: expected two, A,B", labels.join(",")),
    };
    report::font::register()?;
    let d = report::diff::compare(&bag_dir(a), &bag_dir(b), topics, l)?;
    if d.topics.is_empty() {
        anyhow::bail!(
            "{} and {} share no stamped topic{}",
            a.display(),
            b.display(),
            if topics.is_empty() {
                ""
            } else {
                " of those asked for"
            }
        );
    }
    let files = report::diff::write(&d, l, out)?;
    say(&report::diff::table(&d, l));
    for f in files {
        eprintln!("report: wrote {}", f.display());
    }
    Ok(if d.topics.iter().all(report::diff::TopicDiff::same) {
        0
    } else {
        3
    })
}

/// The runs of the bags: all of the planar model or all of a floating-base robot.
enum Runs {
    Planar(Vec<Run>),
    Robot(Vec<RobotRun>),
}

fn load_runs(bags: &[PathBuf], labels: &[String]) -> Result<Runs, ReportError> {
    let mut planar = Vec::new();
    let mut robot = Vec::new();
    for (i, b) in bags.iter().enumerate() {
        let label = labels.get(i).cloned().unwrap_or_else(|| label_of(b));
        let dir = bag_dir(b);
        match RobotRun::load(&dir, &label)? {
            Some(r) => robot.push(r),
            None => planar.push(Run::load(&dir, &label)?),
        }
    }
    match (planar.is_empty(), robot.is_empty()) {
        (_, true) => Ok(Runs::Planar(planar)),
        (true, false) => Ok(Runs::Robot(robot)),
        (false, false) => Err(ReportError::MixedRuns {
            planar: planar.iter().map(|r| r.label.clone()).collect(),
            robot: robot.iter().map(|r| r.label.clone()).collect(),
        }),
    }
}

/// Writes each panel as its own figure and all of them stacked as `overview`.
fn write_panels(
    out: &Path,
    names: &[&str],
    panels: Vec<Panel>,
    shade: &[(f64, f64)],
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    let mut all: Vec<Panel> = Vec::new();
    for (name, panel) in names.iter().zip(panels) {
        written.extend(figures::write(
            &out.join(name),
            std::slice::from_ref(&panel),
            shade,
        )?);
        all.push(panel);
    }
    written.extend(figures::write(&out.join("overview"), &all, shade)?);
    Ok(written)
}

/// Loads the runs, writes every figure and the summaries.
fn figures(
    bags: &[PathBuf],
    labels: &[String],
    out: &Path,
    band: f64,
    window: Option<(f64, f64)>,
) -> Result<(), ReportError> {
    figure_dir(out)?;
    // Shade where the disturbance acts in the first run (a sweep shares it, or not: then
    // the overlays show each run's own onset in its curves).
    let (written, json, table) = match load_runs(bags, labels)? {
        Runs::Planar(runs) => {
            let shade = runs[0].disturbance_intervals();
            let names = ["theta", "cop", "forces", "torque"];
            let written = write_panels(out, &names, figures::paper_panels(&runs), &shade)?;
            let sums: Vec<Summary> = runs.iter().map(|r| summary::summarise(r, band)).collect();
            (
                written,
                serde_json::to_string_pretty(&sums),
                summary::table(&sums),
            )
        }
        Runs::Robot(runs) => {
            let shade = runs[0].disturbance_intervals();
            let mut names = vec!["com", "height", "cop", "contacts", "slope"];
            let mut panels = robot::robot_panels(&runs);
            if let Some(p) =
                report::task::task_panel(runs.iter().map(|r| (r.label.as_str(), &r.task)))
            {
                names.push("task");
                panels.push(p);
            }
            let written = write_panels(out, &names, panels, &shade)?;
            let sums: Vec<RobotSummary> =
                runs.iter().map(|r| robot::summarise(r, window)).collect();
            (
                written,
                serde_json::to_string_pretty(&sums),
                robot::table(&sums),
            )
        }
    };
    let write = |name: &str, text: &str| {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| ReportError::Io {
            path: p.display().to_string(),
            source: e,
        })
    };
    write("summary.json", &json.unwrap_or_default())?;
    write("summary.txt", &table)?;
    say(&table);
    for w in written {
        say(&format!("figure: {}\n", w.display()));
    }
    say(&format!(
        "summary: {}\n",
        out.join("summary.json").display()
    ));
    Ok(())
}

/// Creates the output directory `out` and registers the figures' font.
fn figure_dir(out: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(out).map_err(|e| ReportError::io(out, e))?;
    report::font::register()
}

/// Draws Ito's Figs. 11–14 (a, b) of the robot runs of `bags`: ankle_cop.png/svg.
fn ankle_cop(
    bags: &[PathBuf],
    labels: &[String],
    out: &Path,
    f: &report::robot::AnkleCopFigure,
) -> Result<(), ReportError> {
    figure_dir(out)?;
    let Runs::Robot(runs) = load_runs(bags, labels)? else {
        return Err(ReportError::AnkleCop(
            "the bags are planar runs: it takes runs of model: urdf (a /sim/robot_state topic)"
                .into(),
        ));
    };
    let (panels, axes) =
        report::robot::ankle_cop_panels(&runs, f).map_err(ReportError::AnkleCop)?;
    for w in figures::write_with_axes(&out.join("ankle_cop"), &panels, &axes, &[])? {
        say(&format!("figure: {}\n", w.display()));
    }
    Ok(())
}

/// The robot run in `bag` for the subcommand `what`; a planar run is an error naming both.
fn robot_run(bag: &Path, what: &str) -> Result<RobotRun, ReportError> {
    let dir = bag_dir(bag);
    RobotRun::load(&dir, &label_of(bag))?.ok_or_else(|| ReportError::NotRobotRun {
        path: dir.display().to_string(),
        what: what.to_string(),
    })
}

fn yield_order(bag: &Path, after: Option<f64>, threshold: f64) -> Result<(), ReportError> {
    let run = robot_run(bag, "yield-order")?;
    let after = match after {
        Some(t) => t,
        None => run
            .disturbance_intervals()
            .first()
            .map(|i| i.0)
            .ok_or_else(|| {
                ReportError::YieldOrder(format!(
                    "{}: no push in the run: give --after",
                    bag.display()
                ))
            })?,
    };
    let order = report::robot::yield_order(&run, after, threshold);
    say(&format!(
        "{}\n",
        serde_json::to_string(&order).unwrap_or_default()
    ));
    Ok(())
}

/// A Hyon figure `name` of the robot run in `bag`: `make` gives its panels, their axes
/// and its numbers; writes OUT/<name>.png, .svg and .json and prints the JSON.
fn hyon_figure<S: serde::Serialize>(
    bag: &Path,
    out: &Path,
    name: &str,
    make: impl Fn(&RobotRun) -> Result<(Vec<figures::Panel>, Vec<figures::Axes>, S), String>,
) -> Result<(), ReportError> {
    figure_dir(out)?;
    let run = robot_run(bag, &format!("hyon-{name}"))?;
    let (panels, axes, numbers) =
        make(&run).map_err(|e| ReportError::HyonFigure(format!("hyon-{name}: {e}")))?;
    let json = serde_json::to_string_pretty(&numbers).unwrap_or_default();
    for w in figures::write_with_axes(&out.join(name), &panels, &axes, &[])? {
        say(&format!("figure: {}\n", w.display()));
    }
    let p = out.join(format!("{name}.json"));
    std::fs::write(&p, &json).map_err(|e| ReportError::Io {
        path: p.display().to_string(),
        source: e,
    })?;
    say(&format!("{json}\n"));
    Ok(())
}

/// Realigns the robot runs of `bags` and writes band.png/svg and band.json.
#[allow(clippy::too_many_arguments)]
fn band(
    bags: &[PathBuf],
    out: &Path,
    after: f64,
    threshold: f64,
    lean_joints: &[String],
    lean_sign: f64,
    window: (f64, f64),
) -> Result<(), ReportError> {
    figure_dir(out)?;
    let Runs::Robot(runs) = load_runs(bags, &[])? else {
        return Err(ReportError::Band(
            "the bags are planar runs: band takes runs of model: urdf (a /sim/robot_state topic)"
                .into(),
        ));
    };
    let r = report::band::realign(
        &runs,
        after,
        threshold,
        lean_joints,
        lean_sign,
        window.0,
        window.1,
        0.001,
    )
    .map_err(ReportError::Band)?;
    let written = figures::write(&out.join("band"), &report::band::band_panels(&r), &[])?;
    let p = out.join("band.json");
    std::fs::write(&p, serde_json::to_string(&r).unwrap_or_default()).map_err(|e| {
        ReportError::Io {
            path: p.display().to_string(),
            source: e,
        }
    })?;
    say(&format!(
        "{} runs realigned at {:?} s\n",
        r.labels.len(),
        r.align_times
    ));
    for w in written {
        say(&format!("figure: {}\n", w.display()));
    }
    say(&format!("band: {}\n", p.display()));
    Ok(())
}

fn fmt_secs(s: f64) -> String {
    if s >= 90.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{s:.0} s")
    }
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    config: &Path,
    out: &Path,
    param: &str,
    values: &[String],
    realtime: bool,
    overrides: &[String],
    params_files: &[PathBuf],
    band: f64,
    window: Option<(f64, f64)>,
    experiment: &Path,
) -> anyhow::Result<()> {
    let (node, name) = param.split_once(':').ok_or_else(|| {
        anyhow::anyhow!("--param `{param}`: expected node:name, e.g. balance_controller:kf")
    })?;
    let short = name.rsplit('.').next().unwrap_or(name);
    std::fs::create_dir_all(out)?;
    let started = Instant::now();
    let mut dirs = Vec::new();
    let mut labels = Vec::new();
    for (i, v) in values.iter().enumerate() {
        let label = format!("{short}={v}");
        let dir = out.join(&label);
        if dir.exists() {
            anyhow::bail!("{} exists: choose a new output directory", dir.display());
        }
        eprint!("[{}/{}] {label} ... ", i + 1, values.len());
        let t0 = Instant::now();
        let mut c = Command::new(experiment);
        c.arg(config).arg(&dir);
        if realtime {
            c.arg("--realtime");
        }
        for f in params_files {
            c.arg("--params-file").arg(f);
        }
        c.args(["-p", &format!("{node}:{name}:={v}")]);
        for o in overrides {
            c.args(["-p", o]);
        }
        let output = c
            .output()
            .map_err(|e| anyhow::anyhow!("{}: {e}", experiment.display()))?;
        let outcome = std::fs::read_to_string(dir.join("outcome.txt")).unwrap_or_default();
        let done = i + 1;
        let per = started.elapsed().as_secs_f64() / done as f64;
        eprintln!(
            "{} in {:.1} s (ETA {})",
            outcome.trim(),
            t0.elapsed().as_secs_f64(),
            fmt_secs(per * (values.len() - done) as f64)
        );
        match output.status.code() {
            Some(0) | Some(3) => {}
            _ => anyhow::bail!(
                "{label}: the experiment failed ({}):\n{}",
                output.status,
                String::from_utf8_lossy(&output.stderr)
            ),
        }
        dirs.push(dir);
        labels.push(label);
    }
    figures(&dirs, &labels, out, band, window)?;
    eprintln!(
        "sweep: {} runs in {}",
        values.len(),
        fmt_secs(started.elapsed().as_secs_f64())
    );
    Ok(())
}

fn ito_sec3(out: &Path) -> Result<(), ReportError> {
    figure_dir(out)?;
    let started = Instant::now();
    let w = report::ito_sec3::write(out)?;
    let id = &w.identification;
    println!(
        "I identified from Fig. 4 (K_f = 0.3 rotates the foot within 15 s): {:.4} kg m² ({:.2} M L²; Routh-Hurwitz bound {:.4}; uniform rod {:.4})",
        id.inertia, id.ratio, id.routh_hurwitz_bound, id.uniform_rod
    );
    print!("{}", w.table);
    eprintln!(
        "ito-sec3: {} files in {} under {}",
        w.files.len(),
        fmt_secs(started.elapsed().as_secs_f64()),
        out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.cmd {
        Cmd::Figures {
            bags,
            output,
            labels,
            settle_band,
            window,
        } => figures(&bags, &labels, &output, settle_band, window)
            .map(|()| 0)
            .map_err(anyhow::Error::from),
        Cmd::Band {
            bags,
            output,
            after,
            threshold,
            lean_joints,
            lean_sign,
            from,
            to,
        } => band(
            &bags,
            &output,
            after,
            threshold,
            &lean_joints,
            lean_sign,
            (from, to),
        )
        .map(|()| 0)
        .map_err(anyhow::Error::from),
        Cmd::AnkleCop {
            bags,
            output,
            labels,
            joint,
            joint_sign,
            time,
            marks,
            cop_limit,
        } => ankle_cop(
            &bags,
            &labels,
            &output,
            &report::robot::AnkleCopFigure {
                joint,
                sign: joint_sign,
                time,
                marks,
                cop_limit,
            },
        )
        .map(|()| 0)
        .map_err(anyhow::Error::from),
        Cmd::YieldOrder {
            bag,
            after,
            threshold,
        } => yield_order(&bag, after, threshold)
            .map(|()| 0)
            .map_err(anyhow::Error::from),
        Cmd::HyonFig10 { bag, output } => hyon_figure(&bag, &output, "fig10", report::fig10::fig10)
            .map(|()| 0)
            .map_err(anyhow::Error::from),
        Cmd::HyonFig8 { bag, output } => hyon_figure(&bag, &output, "fig8", report::fig8::fig8)
            .map(|()| 0)
            .map_err(anyhow::Error::from),
        Cmd::HyonFig13 { bag, output } => hyon_figure(&bag, &output, "fig13", report::fig13::fig13)
            .map(|()| 0)
            .map_err(anyhow::Error::from),
        Cmd::HyonFig11 { bag, output } => hyon_figure(&bag, &output, "fig11", report::fig11::fig11)
            .map(|()| 0)
            .map_err(anyhow::Error::from),
        Cmd::HyonFig14To16 { bag, output } => {
            hyon_figure(&bag, &output, "fig14-16", report::fig14_16::fig14_16)
                .map(|()| 0)
                .map_err(anyhow::Error::from)
        }
        Cmd::HyonFig6 { bag, output } => hyon_figure(&bag, &output, "fig6", report::fig6::fig6)
            .map(|()| 0)
            .map_err(anyhow::Error::from),
        Cmd::Diff {
            a,
            b,
            output,
            topics,
            labels,
        } => diff(&a, &b, &output, &topics, &labels),
        Cmd::Animate {
            bag,
            output,
            every,
            start,
            end,
            tree,
            size,
        } => animate(
            &bag,
            &output,
            &animate::Options {
                every,
                start,
                end: end.unwrap_or(f64::INFINITY),
                tree,
                size,
            },
        ),
        Cmd::ItoSec3 { output } => ito_sec3(&output).map(|()| 0).map_err(anyhow::Error::from),
        Cmd::Sweep {
            config,
            output,
            param,
            values,
            realtime,
            overrides,
            params_files,
            settle_band,
            window,
            experiment,
        } => sweep(
            &config,
            &output,
            &param,
            &values,
            realtime,
            &overrides,
            &params_files,
            settle_band,
            window,
            &experiment,
        )
        .map(|()| 0),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("report: {e:#}");
            ExitCode::from(if e.downcast_ref::<ReportError>().is_some() {
                2
            } else {
                1
            })
        }
    }
}
