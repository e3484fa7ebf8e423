//! The binary's help, run as a user would; also what makes Cargo build `swarm` for the
//! workspace's end-to-end suite.

use std::process::Command;

#[test]
fn help_explains_every_subcommand() {
    let output = Command::new(env!("CARGO_BIN_EXE_swarm"))
        .arg("--help")
        .output()
        .unwrap();
    assert!(output.status.success());
    let help = String::from_utf8(output.stdout).unwrap();
    for subcommand in ["run", "check", "bench", "world", "agent"] {
        assert!(
            help.contains(subcommand),
            "--help does not mention `{subcommand}`:\n{help}"
        );
    }
    assert!(
        help.contains("NED"),
        "the frame convention is explained:\n{help}"
    );
    let output = Command::new(env!("CARGO_BIN_EXE_swarm"))
        .args(["run", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(output.stdout).unwrap();
    assert!(
        help.contains("--clock") && help.contains("Exit code"),
        "{help}"
    );
}
