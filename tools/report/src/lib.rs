//! Experiment reports from rosbag2 bags: the series of a run ([`series`]), its summary
//! ([`summary`]) and paper-style figures ([`figures`]); a floating-base robot's run
//! ([`robot`]) has its own series, panels and summary; [`diff`] compares two runs;
//! [`animate`] draws the robot from the bag's TF; [`ito_sec3`] simulates and draws Ito
//! 2017 Sec. 3 (Figs. 4-9) with the table of its statements.

pub mod animate;
pub mod band;
pub mod diff;
pub mod fig10;
pub mod fig11;
pub mod fig13;
pub mod fig14_16;
pub mod fig6;
pub mod fig8;
pub mod figures;
pub mod font;
pub mod ito_sec3;
pub mod robot;
pub mod series;
pub mod summary;
pub mod task;

/// Why a report cannot be made; each case names the bag, topic or file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {message}")]
    Bag { path: String, message: String },
    #[error("{topic}: cannot decode a message: {message}")]
    Decode { topic: String, message: String },
    #[error("{0}: no /sim/ground_truth or /sim/robot_state messages: was this bag recorded next to sim_robot?")]
    NoTruth(String),
    #[error("planar runs {planar:?} and robot runs {robot:?} cannot share one figure: report them separately")]
    MixedRuns {
        planar: Vec<String>,
        robot: Vec<String>,
    },
    #[error("{path}: no /tf of the {tree}: was it recorded with the state estimator (robot_state) or the multibody simulator (tf_rate > 0)?")]
    NoTf { path: String, tree: String },
    #[error("band: {0}")]
    Band(String),
    #[error("ankle-cop: {0}")]
    AnkleCop(String),
    #[error("{0}")]
    HyonFigure(String),
    #[error("{path}: a planar run: {what} takes a run of model: urdf (a /sim/robot_state topic)")]
    NotRobotRun { path: String, what: String },
    #[error("yield-order: {0}")]
    YieldOrder(String),
    #[error("{path}: cannot draw the figure: {message}")]
    Figure { path: String, message: String },
    #[error("no TrueType font for figure text (tried {0}): install fonts-dejavu-core or set BALANCE_FONT")]
    NoFont(String),
    #[error(transparent)]
    Storage(#[from] rosbag::BagError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

impl ReportError {
    /// An I/O failure on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
