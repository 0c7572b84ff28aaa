//! `robot_probe`: what the robot-model library computes for a URDF at a configuration,
//! as JSON, for users and tests.
//!
//!   robot_probe URDF [--q joint=value ...] [--frames a,b,...] [--pendulum j1,j2] [--gravity 9.81]
//!                    [--base x y z qx qy qz qw]
//!
//! Prints the joint order, total mass, CoM, CoM Jacobian (3 x nv, rows), the generalised
//! gravity g(q), the mass matrix M(q), and for each frame asked its world position,
//! rotation (rows) and translational Jacobian (LOCAL_WORLD_ALIGNED), and with
//! `--pendulum` the body above those pivot joints as one pendulum. Joints not given are
//! 0. With `--base` the root link floats (Pinocchio's free flyer) at that pose: the
//! velocity order (`velocity_order`) then starts with the six base coordinates
//! `base_vx .. base_wz` (root-frame linear and angular velocity) and every Jacobian,
//! g and M have those leading columns; a URDF with a `floating` joint floats without it
//! too (its motion the identity unless `--base` gives it). The joint limits are printed.
//! Bad input (a bad URDF, an unknown joint or frame,
//! a non-finite value, a base quaternion that is not of unit norm): a message naming it,
//! exit 2.

use clap::Parser;
use nalgebra::DMatrix;
use robot_model::floating::{base_pose, BASE_DOF};
use robot_model::{Data, Model, Root};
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
    /// Pivot joints: print the body above them (outside their subtrees) as one pendulum
    /// about the first one's axis — its mass, CoM, the CoM's distance from the axis and the
    /// inertia about it (`Model::pendulum`; Ito 2017's M, L and I, the controller's
    /// `model.*`).
    #[arg(long, value_delimiter = ',')]
    pendulum: Vec<String>,
    /// Floating-base pose `x y z qx qy qz qw` [m, unit quaternion]: the root link floats.
    #[arg(long, num_args = 7, allow_hyphen_values = true)]
    base: Vec<f64>,
}

fn rows(m: &DMatrix<f64>) -> Value {
    json!((0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<_>>())
        .collect::<Vec<_>>())
}

/// The six base coordinates of a floating model's velocity, in Pinocchio's order.
const BASE_NAMES: [&str; BASE_DOF] = [
    "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
];

/// Joint values from `name=value` items, 0 for joints not named.
fn joint_values(model: &Model, items: &[String]) -> Result<Vec<f64>, String> {
    let mut q = vec![0.0; model.nq()];
    for item in items {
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
    Ok(q)
}

/// JSON has no infinity: an unbounded limit is null.
fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn probe(cli: &Cli) -> Result<Value, String> {
    let model = Model::from_file(&cli.urdf).map_err(|e| e.to_string())?;
    let q = joint_values(&model, &cli.q)?;
    let base = match cli.base.as_slice() {
        // A URDF floating joint floats the model: its motion is the identity unless given.
        [] if model.floating_joint.is_some() => Some(nalgebra::Isometry3::identity()),
        [] => None,
        b => {
            let b: [f64; 7] = b
                .try_into()
                .map_err(|_| format!("--base: {} values, expected x y z qx qy qz qw", b.len()))?;
            Some(base_pose(&b).map_err(|e| format!("--base: {e}"))?)
        }
    };
    let (model, base) = match base {
        Some(b) => (model.with_root(Root::FreeFlyer), b),
        None => (model, nalgebra::Isometry3::identity()),
    };
    let nv = model.nv();
    let err = |e: robot_model::ComputeError| e.to_string();
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(3, nv);
    let mut g = vec![0.0; nv];
    let mut mm = DMatrix::zeros(nv, nv);
    model.forward(&mut data, &base, &q).map_err(err)?;
    model.gravity(&mut data, cli.gravity, &mut g).map_err(err)?;
    model.mass_matrix(&mut data, &mut mm).map_err(err)?;
    model.com_jacobian(&data, &mut jac).map_err(err)?;
    let jcom = rows(&jac);
    let mut frames = serde_json::Map::new();
    for f in &cli.frames {
        let b = model.frame_index(f).map_err(|e| e.to_string())?;
        let p = model.frame_jacobian(&data, b, &mut jac).map_err(err)?;
        let r = model
            .frame_placement(&data, b)
            .rotation
            .to_rotation_matrix();
        frames.insert(
            f.clone(),
            json!({
                "position": [p.x, p.y, p.z],
                "rotation": (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect::<Vec<_>>(),
                "jacobian": rows(&jac),
            }),
        );
    }
    let pendulum = if cli.pendulum.is_empty() {
        Value::Null
    } else {
        let pivots: Vec<&str> = cli.pendulum.iter().map(String::as_str).collect();
        let p = model
            .pendulum(&data, &pivots)
            .map_err(|e| format!("--pendulum: {e}"))?;
        json!({"pivots": pivots, "mass": p.mass, "com": [p.com.x, p.com.y, p.com.z], "com_distance": p.com_distance, "inertia": p.inertia})
    };
    let velocity_order: Vec<&str> = BASE_NAMES[..model.base_dof()]
        .iter()
        .copied()
        .chain(model.joint_names.iter().map(String::as_str))
        .collect();
    Ok(json!({
        "robot": model.name,
        "joint_order": model.joint_names,
        "velocity_order": velocity_order,
        "base": (model.root == Root::FreeFlyer).then(|| {
            let (t, r) = (base.translation.vector, base.rotation);
            [t.x, t.y, t.z, r.i, r.j, r.k, r.w]
        }),
        "q": q,
        "limits": model.joint_names.iter().zip(&model.limits).map(|(n, l)| {
            (n.clone(), json!({"lower": finite_or_null(l.lower), "upper": finite_or_null(l.upper), "effort": l.effort, "velocity": l.velocity}))
        }).collect::<serde_json::Map<_, _>>(),
        "total_mass": model.total_mass,
        "com": [data.com.x, data.com.y, data.com.z],
        "com_jacobian": jcom,
        "gravity_torques": g,
        "mass_matrix": rows(&mm),
        "frames": frames,
        "pendulum": pendulum,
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
