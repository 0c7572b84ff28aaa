//! `bag_reindex DIR`: rebuilds `DIR/metadata.yaml` (and the MCAP summary of any file that
//! has none) from the files on disk, for a bag whose recorder was killed, like
//! `ros2 bag reindex`. Exit 0 done, 2 not a bag directory / unreadable.

use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// Rebuilds the metadata of a rosbag2 (MCAP) directory.
#[derive(Parser, Debug)]
#[command(name = "bag_reindex", version, about)]
struct Cli {
    /// The bag directory.
    dir: PathBuf,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match rosbag::reindex(&cli.dir) {
        Ok(report) => {
            for f in &report.files {
                println!(
                    "{}: {} messages{}",
                    f.name,
                    f.messages,
                    if f.rewritten {
                        format!(
                            ", rewritten with a summary ({} -> {} bytes)",
                            f.bytes_before, f.bytes_after
                        )
                    } else {
                        String::new()
                    }
                );
            }
            println!(
                "bag_reindex: {} messages; wrote {}",
                report.message_count,
                cli.dir.join(rosbag::metadata::FILE_NAME).display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("bag_reindex: {e}");
            ExitCode::from(2)
        }
    }
}
