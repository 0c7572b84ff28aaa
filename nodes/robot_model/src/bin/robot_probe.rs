//! `robot_probe`: what the robot-model library computes for a URDF at a configuration,
//! as JSON, for users and tests.
//!
//!   robot_probe URDF [--q joint=value ...] [--frames a,b,...] [--gravity 9.81]
//!
//! Prints the joint order, total mass, CoM, CoM Jacobian (3 x nq, rows), the generalised
//! gravity g(q), the mass matrix M(q), and for each frame asked its world position,
//! rotation (rows) and translational Jacobian (LOCAL_WORLD_ALIGNED). Joints not given are
//! 0. Not yet: a floating-base pose (`--base` is refused). Bad input (a bad
//! URDF, an unknown joint or frame, a non-finite value): a message naming it, exit 2.

use clap::Parser;
use nalgebra::DMatrix;
use robot_model::{Data, Model};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::ExitCode;

/// Kinematics and gravity of a URDF at a configuration, as JSON.
#[derive(Parser, Debug)]
#[command(name = "robot_probe", version, about)]
struct Cli {
    /// The URDF file.
    urdf: PathBuf,
    /// Joint values, `name=value` [rad or m]; repeat or comma-separate.
    #[arg(long = "q", value_delimiter = ',')]
    q: Vec<String>,
    /// Frames (link names) whose placement and Jacobian to print.
    #[arg(long, value_delimiter = ',')]
    frames: Vec<String>,
    /// Gravitational acceleration along −z [m/s²].
    #[arg(long, default_value_t = 9.81)]
    gravity: f64,
    /// Floating-base pose `x y z qx qy qz qw` (not supported yet: refused).
    #[arg(long, num_args = 7, allow_hyphen_values = true)]
    base: Vec<f64>,
}

fn rows(m: &DMatrix<f64>) -> Value {
    json!((0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<_>>())
        .collect::<Vec<_>>())
}

fn probe(cli: &Cli) -> Result<Value, String> {
    if !cli.base.is_empty() {
        return Err("--base: floating-base models are not supported yet (fixed base only)".into());
    }
    let model = Model::from_file(&cli.urdf).map_err(|e| e.to_string())?;
    let n = model.nq();
    let mut q = vec![0.0; n];
    for item in &cli.q {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("--q `{item}`: expected joint=value"))?;
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("--q {name}: `{value}` is not a finite number"))?;
        let i = model.joint_index(name.trim()).map_err(|e| e.to_string())?;
        q[i] = v;
    }
    let mut data = Data::new(&model);
    model.forward(&q, &mut data);
    let mut jac = DMatrix::zeros(3, n);
    let mut g = vec![0.0; n];
    model.gravity_torques(&data, cli.gravity, &mut jac, &mut g);
    let mut mm = DMatrix::zeros(n, n);
    let mut composite = vec![nalgebra::Matrix6::zeros(); model.bodies.len()];
    model.mass_matrix_crba(&data, &mut composite, &mut mm);
    model.com_jacobian(&data, &mut jac);
    let jcom = rows(&jac);
    let mut frames = serde_json::Map::new();
    for f in &cli.frames {
        let b = model.body_index(f).map_err(|e| e.to_string())?;
        let p = model.frame_jacobian(&data, b, &mut jac);
        let r = data.placements[b].rotation.to_rotation_matrix();
        frames.insert(
            f.clone(),
            json!({
                "position": [p.x, p.y, p.z],
                "rotation": (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
                "jacobian": rows(&jac),
            }),
        );
    }
    Ok(json!({
        "robot": model.name,
        "joint_order": model.joint_names,
        "q": q,
        "total_mass": model.total_mass,
        "com": [data.com.x, data.com.y, data.com.z],
        "com_jacobian": jcom,
        "gravity_torques": g,
        "mass_matrix": rows(&mm),
        "frames": frames,
    }))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match probe(&cli) {
        Ok(v) => {
            println!("{v}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("robot_probe: {e}");
            ExitCode::from(2)
        }
    }
}
