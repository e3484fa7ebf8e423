//! Every command the README shows runs as written: the lines of its code blocks that start
//! with `swarm` or `cargo run`, in order, in a fresh directory that has the shipped
//! scenarios, with a short `--duration` for the commands that fly (`run`, `sweep`,
//! `margin`). A command that exits non-zero, or one the README stops showing, fails the
//! test.

use std::path::Path;
use std::process::Stdio;

use swarm_tests::{swarm, temp_dir};

/// The commands of the README's code blocks, as written.
fn readme_commands(readme: &str) -> Vec<String> {
    let mut commands = Vec::new();
    let mut in_block = false;
    for line in readme.lines() {
        if line.starts_with("```") {
            in_block = !in_block;
            continue;
        }
        let line = line.trim();
        if in_block && (line.starts_with("swarm ") || line.starts_with("cargo run ")) {
            commands.push(line.to_owned());
        }
    }
    commands
}

/// The arguments of `swarm` a README line runs: `cargo run … --` stands for the binary
/// this suite built.
fn swarm_arguments(command: &str) -> Vec<String> {
    let words: Vec<&str> = command.split_whitespace().collect();
    let args = match words.first() {
        Some(&"swarm") => &words[1..],
        Some(&"cargo") => {
            let dashes = words
                .iter()
                .position(|w| *w == "--")
                .unwrap_or_else(|| panic!("`{command}` runs no binary (no `--`)"));
            &words[dashes + 1..]
        }
        _ => panic!("`{command}` is not a swarm command"),
    };
    let mut args: Vec<String> = args.iter().map(|w| w.to_string()).collect();
    if matches!(
        args.first().map(String::as_str),
        Some("run" | "sweep" | "margin")
    ) {
        args.extend(["--duration".to_owned(), "0.5".to_owned()]);
    }
    args
}

#[test]
fn the_readme_lists_its_commands() {
    let readme = include_str!("../../../README.md");
    let commands = readme_commands(readme);
    // The two commands a newcomer types first, and one of each tour.
    for expected in [
        "cargo run --release -p swarm -- run scenarios/c1-goal.toml",
        "swarm verify out/c1-goal",
        "swarm replay out/c1-goal --agent 0",
    ] {
        assert!(
            commands.iter().any(|c| c == expected),
            "{expected}: {commands:?}"
        );
    }
    assert!(commands.iter().any(|c| c.starts_with("swarm sweep ")));
    // Negative control: prose and other code are not taken for commands.
    let other = "Run `swarm run x`:\n\n```sh\nexport A=1\n  swarm check a.toml\n```\n";
    assert_eq!(readme_commands(other), ["swarm check a.toml"]);
    assert_eq!(
        swarm_arguments("cargo run --release -p swarm -- run s.toml"),
        ["run", "s.toml", "--duration", "0.5"]
    );
}

#[test]
fn every_command_in_the_readme_runs() {
    let readme = include_str!("../../../README.md");
    let dir = temp_dir();
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    std::os::unix::fs::symlink(&scenarios, dir.path().join("scenarios")).unwrap();
    // The build's `target/`, where the external scenario's program is
    // (`target/release/examples/formation`, which the README builds first).
    let profile_dir = Path::new(swarm().get_program())
        .parent()
        .unwrap()
        .to_owned();
    let target = profile_dir.parent().unwrap();
    std::os::unix::fs::symlink(target, dir.path().join("target")).unwrap();
    for command in readme_commands(readme) {
        let output = swarm()
            .args(swarm_arguments(&command))
            .current_dir(dir.path())
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "`{command}` exited {:?}:\n{}{}",
            output.status.code(),
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
    }
}
