//! Imports a PBF file without the CLI (and its GPU dependencies), for measuring time and
//! memory: `cargo run -p protrude-osm --example import -- FILE.osm.pbf OUT_DIR [RESOLUTION]`.

use protrude_osm::{import_file, no_progress, ImportOptions};
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(input), Some(out)) = (args.first(), args.get(1)) else {
        eprintln!("usage: import FILE.osm.pbf OUT_DIR [RESOLUTION_M]");
        return ExitCode::FAILURE;
    };
    let mut options = ImportOptions::default();
    if let Some(r) = args.get(2) {
        match r.parse() {
            Ok(r) => options.resolution_m = r,
            Err(_) => {
                eprintln!("error: resolution '{r}' is not a number");
                return ExitCode::FAILURE;
            }
        }
    }
    match import_file(&PathBuf::from(input), &PathBuf::from(out), &options, &mut no_progress) {
        Ok(report) => {
            print!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
