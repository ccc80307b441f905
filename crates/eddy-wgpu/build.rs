//! Validates the workspace's `shaders/` with naga, so a shader error fails
//! `cargo build` (with the file, line and message), not a run: the
//! standalone shaders as they are, and every SPH pass composed with every
//! structure's neighbour module (the compositions the library compiles;
//! `src/compose.rs` defines them for both).

use std::path::Path;

#[path = "src/compose.rs"]
#[allow(dead_code)]
mod compose;

/// The module and its analysis, or the error printed with its place.
fn validate(name: &str, source: &str) -> Option<(naga::Module, naga::valid::ModuleInfo)> {
    let module = match naga::front::wgsl::parse_str(source) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{}", e.emit_to_string_with_path(source, name));
            return None;
        }
    };
    let mut validator = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    );
    match validator.validate(&module) {
        Ok(info) => Some((module, info)),
        Err(e) => {
            eprintln!("{}", e.emit_to_string_with_path(source, name));
            None
        }
    }
}

/// Whether the bindings the composition declares are what its entry
/// points do: each used by some entry point, each writable one written by
/// some entry point (atomics excepted: WGSL allows them only writable). A declaration the pass does
/// not need, or a buffer declared writable that it only reads, is an error
/// in `compose::SPH_PASSES`. (One it needs but lacks fails the parse.)
fn bindings_match(name: &str, module: &naga::Module, info: &naga::valid::ModuleInfo) -> bool {
    use naga::valid::GlobalUse;
    let mut ok = true;
    for (handle, var) in module.global_variables.iter() {
        if var.binding.is_none() {
            continue;
        }
        let used = (0..module.entry_points.len())
            .map(|e| info.get_entry_point(e)[handle])
            .fold(GlobalUse::empty(), |a, b| a | b);
        let var_name = var.name.as_deref().unwrap_or("?");
        let writable = matches!(
            var.space,
            naga::AddressSpace::Storage { access } if access.contains(naga::StorageAccess::STORE)
        );
        // Atomics need read_write storage even where only loaded.
        let atomic = match &module.types[var.ty].inner {
            naga::TypeInner::Array { base, .. } => {
                matches!(module.types[*base].inner, naga::TypeInner::Atomic(_))
            }
            _ => false,
        };
        if used.is_empty() {
            eprintln!(
                "{name}: binds `{var_name}` but no entry point uses it (compose::SPH_PASSES)"
            );
            ok = false;
        } else if writable && !atomic && !used.contains(GlobalUse::WRITE) {
            eprintln!(
                "{name}: binds `{var_name}` read_write but only reads it: list it in `reads` (compose::SPH_PASSES)"
            );
            ok = false;
        }
    }
    ok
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
            Some(source) => failed |= validate(&format!("shaders/{name}.wgsl"), &source).is_none(),
            None => {
                eprintln!("shaders/{name}.wgsl is missing");
                failed = true;
            }
        }
    }
    for structure in compose::STRUCTURES {
        for pass in compose::SPH_PASSES {
            let name = if pass.neighbours {
                format!("shaders/{}.wgsl composed for {structure}", pass.name)
            } else if structure == compose::STRUCTURES[0] {
                format!("shaders/{}.wgsl", pass.name)
            } else {
                // The same module for every structure: checked once.
                continue;
            };
            match compose::compose(read, structure, pass.name) {
                Some(source) => match validate(&name, &source) {
                    Some((module, info)) => failed |= !bindings_match(&name, &module, &info),
                    None => failed = true,
                },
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
