//! Validates the workspace's `shaders/` with naga, so a shader error fails
//! `cargo build` (with the file, line and message), not a run: the
//! standalone shaders as they are, and every SPH pass composed with every
//! structure's neighbour module (the compositions the library compiles;
//! `src/compose.rs` defines them for both).

use std::path::Path;

#[path = "src/compose.rs"]
#[allow(dead_code)]
mod compose;

fn validate(name: &str, source: &str) -> bool {
    match naga::front::wgsl::parse_str(source) {
        Err(e) => {
            eprintln!("{}", e.emit_to_string_with_path(source, name));
            false
        }
        Ok(module) => {
            let mut validator = naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            );
            match validator.validate(&module) {
                Ok(_) => true,
                Err(e) => {
                    eprintln!("{}", e.emit_to_string_with_path(source, name));
                    false
                }
            }
        }
    }
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    println!("cargo:rerun-if-changed={}", dir.display());
    let Ok(entries) = std::fs::read_dir(&dir) else {
        println!("cargo:warning=no shaders/ folder at {}", dir.display());
        return;
    };
    for entry in entries.filter_map(Result::ok) {
        println!("cargo:rerun-if-changed={}", entry.path().display());
    }
    let read = |name: &str| std::fs::read_to_string(dir.join(format!("{name}.wgsl"))).ok();
    let mut failed = false;
    for name in compose::STANDALONE {
        match read(name) {
            Some(source) => failed |= !validate(&format!("shaders/{name}.wgsl"), &source),
            None => {
                eprintln!("shaders/{name}.wgsl is missing");
                failed = true;
            }
        }
    }
    for structure in compose::STRUCTURES {
        for pass in compose::SPH_PASSES {
            let name =
                format!("shaders/sph_prelude.wgsl + neighbours_{structure}.wgsl + {pass}.wgsl");
            match compose::compose(read, structure, pass) {
                Some(source) => failed |= !validate(&name, &source),
                None => {
                    eprintln!("{name}: a file is missing");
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
