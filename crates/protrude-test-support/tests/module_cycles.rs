//! No module of any crate of the workspace imports a module that imports it back,
//! directly or around a loop (see `protrude_test_support::module_graph` for what counts
//! as an import).

use protrude_test_support::module_graph::{cycles, display, read_crate};
use std::path::Path;

#[test]
fn no_crate_has_a_module_import_loop() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut loops = Vec::new();
    let mut read = 0;
    for entry in std::fs::read_dir(&crates).unwrap() {
        let src = entry.unwrap().path().join("src");
        if !src.is_dir() {
            continue;
        }
        read += 1;
        let graph = read_crate(&src).unwrap();
        for cycle in cycles(&graph) {
            let names: Vec<String> = cycle.iter().map(|m| display(m)).collect();
            loops.push(format!("{}: {}", src.display(), names.join(" -> ")));
        }
    }
    assert!(read >= 9, "read only {read} crates under {}", crates.display());
    assert!(loops.is_empty(), "modules that import each other:\n{}", loops.join("\n"));
}
