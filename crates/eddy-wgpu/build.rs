//! Validates every WGSL file in the workspace's `shaders/` with naga, so a
//! shader error fails `cargo build` (with the file, line and message), not
//! a run.

use std::path::Path;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    println!("cargo:rerun-if-changed={}", dir.display());
    let Ok(entries) = std::fs::read_dir(&dir) else {
        println!("cargo:warning=no shaders/ folder at {}", dir.display());
        return;
    };
    let mut paths: Vec<_> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    paths.sort();
    let mut failed = false;
    for path in paths {
        println!("cargo:rerun-if-changed={}", path.display());
        let source = match std::fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{}: {e}", path.display());
                failed = true;
                continue;
            }
        };
        let name = path.display().to_string();
        match naga::front::wgsl::parse_str(&source) {
            Err(e) => {
                eprintln!("{}", e.emit_to_string_with_path(&source, &name));
                failed = true;
            }
            Ok(module) => {
                let mut validator = naga::valid::Validator::new(
                    naga::valid::ValidationFlags::all(),
                    naga::valid::Capabilities::default(),
                );
                if let Err(e) = validator.validate(&module) {
                    eprintln!("{}", e.emit_to_string_with_path(&source, &name));
                    failed = true;
                }
            }
        }
    }
    if failed {
        // Build scripts report failure by exit status; the messages above
        // say which shader and where.
        std::process::exit(1);
    }
}
