//! The wire layout as a C header: the copy in `sdk/include/` is what `swarm wire-layout
//! --c-header` generates from this build's layouts, the system C and C++ compilers take
//! it (every size, alignment and offset asserted), and a header whose layout drifted from
//! the Rust types does not compile.

use std::path::{Path, PathBuf};
use std::process::Command;

use swarm_schemas::wire_layout::{c_header, layouts};
use swarm_tests::temp_dir;

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sdk/include/swarm_wire.h")
}

#[test]
fn the_shipped_header_is_the_generated_one() {
    let generated = c_header(&layouts());
    swarm_tests::assert_blessed(
        &shipped(),
        &generated,
        "what `swarm wire-layout --c-header` prints",
        "c_header",
    );
    let printed = swarm_tests::swarm()
        .args(["wire-layout", "--c-header"])
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&printed.stdout), generated);
}

/// A C program that includes `header` and prints the size of a frame entry, compiled by
/// `compiler` (`cc` or `c++`); its output, or the compiler's error.
fn compile_and_run(header: &str, compiler: &str, dir: &Path) -> Result<String, String> {
    std::fs::write(dir.join("swarm_wire.h"), header).unwrap();
    let source = dir.join("sizes.c");
    std::fs::write(
        &source,
        "#include <stdio.h>\n#include \"swarm_wire.h\"\nint main(void) {\n    \
         printf(\"%zu %zu\\n\", sizeof(swarm_VehicleState), offsetof(swarm_Command, vector));\n    \
         return 0;\n}\n",
    )
    .unwrap();
    let exe = dir.join(format!("sizes-{compiler}"));
    let mut build = Command::new(compiler);
    if compiler == "c++" {
        build.args(["-x", "c++", "-std=c++11"]);
    } else {
        build.arg("-std=c11");
    }
    let built = build
        .args(["-Wall", "-Werror", "-o"])
        .arg(&exe)
        .arg(&source)
        .output()
        .unwrap_or_else(|e| panic!("the system's {compiler} runs: {e}"));
    if !built.status.success() {
        return Err(String::from_utf8_lossy(&built.stderr).into_owned());
    }
    let ran = Command::new(&exe).output().unwrap();
    Ok(String::from_utf8_lossy(&ran.stdout).into_owned())
}

#[test]
fn c_and_cpp_compilers_take_the_header_and_refuse_a_drifted_one() {
    let dir = temp_dir();
    let header = c_header(&layouts());
    let command = layouts().into_iter().find(|l| l.name == "Command").unwrap();
    let vector = command.fields.iter().find(|f| f.name == "vector").unwrap();
    let expected = format!("112 {}\n", vector.offset);
    for compiler in ["cc", "c++"] {
        assert_eq!(
            compile_and_run(&header, compiler, dir.path()),
            Ok(expected.clone())
        );
    }
    // Negative control: a header that says the velocity lies elsewhere fails to compile.
    let drifted = header.replace(
        "offsetof(swarm_VehicleState, velocity) == 24",
        "offsetof(swarm_VehicleState, velocity) == 32",
    );
    assert_ne!(drifted, header);
    let refused = compile_and_run(&drifted, "cc", dir.path()).unwrap_err();
    assert!(refused.contains("VehicleState.velocity"), "{refused}");
}
