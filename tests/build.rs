//! Generates one closed-loop test per file in `scenarios/`, so a new scenario is flown by
//! the suite against its own `[expect]` (and its recorded summary) without a line of test
//! code.

use std::fmt::Write;
use std::path::Path;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("scenarios/ is readable")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "toml").then(|| path.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    names.sort();
    let mut code = String::new();
    for name in &names {
        let ident = name.replace('-', "_");
        writeln!(
            code,
            "#[test]\nfn {ident}() {{\n    swarm_tests::golden::fly_shipped({name:?});\n}}\n"
        )
        .unwrap();
    }
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("shipped_scenarios.rs");
    std::fs::write(out, code).expect("OUT_DIR is writable");
}
