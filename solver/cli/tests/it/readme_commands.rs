//! Every `pilc` command the README prints runs as printed: the untagged ```sh blocks that call
//! `pilc` (each block in its own folder, line after line) and every inline `pilc ...` span with
//! arguments, each in a fresh folder with the packaged FMUs where the README says they are
//! (`target/fmu/`) and `examples/` beside it. Spans with placeholders (`DIR`, `FILE.toml`,
//! `[--flag]`, `a|b`) are a syntax, not a command; a bare `pilc SUB` names a command, which must
//! exist. `pilc bench` commands must parse (they time the machine for minutes; `pilc bench` has
//! its own tests); the tagged blocks run in the Python tests (`machine-example`,
//! `deploy-example`, `fmpy-snippet`).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common;

fn readme() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    std::fs::read_to_string(path).unwrap()
}

/// The untagged ```sh blocks that run `pilc`.
fn sh_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line.trim_end() != "```sh" {
            continue;
        }
        let body: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "```").collect();
        let body = body.join("\n");
        if body.lines().any(|l| l.trim_start().starts_with("pilc ")) {
            blocks.push(body);
        }
    }
    blocks
}

/// The inline code spans that start with `pilc `, outside code blocks.
fn inline_commands(text: &str) -> Vec<String> {
    let mut spans = Vec::new();
    let mut in_block = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        if in_block {
            continue;
        }
        for (k, span) in line.split('`').enumerate() {
            if k % 2 == 1 && span.starts_with("pilc ") && !spans.iter().any(|s| s == span) {
                spans.push(span.to_string());
            }
        }
    }
    spans
}

/// Whether `command` is a syntax with placeholders rather than a command to type.
fn has_placeholder(command: &str) -> bool {
    command.contains('[')
        || command.contains('<')
        || command.contains("...")
        || command.split_whitespace().any(|word| {
            let name = word.split(['.', '/', '=']).next().unwrap_or("");
            (!name.is_empty() && name.chars().all(|c| c.is_ascii_uppercase() || c == '_'))
                || (word.contains('|') && word != "|")
        })
}

/// A folder as the README's commands expect it: `examples/` and `target/fmu/` of this checkout.
fn workspace() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::os::unix::fs::symlink(root.join("examples"), d.path().join("examples")).unwrap();
    std::fs::create_dir(d.path().join("target")).unwrap();
    let fmu_dir = common::packaged_fmu().parent().unwrap().to_path_buf();
    std::os::unix::fs::symlink(fmu_dir, d.path().join("target/fmu")).unwrap();
    d
}

/// Runs `script` with bash in `dir`, the pilc under test first on PATH.
fn run_script(dir: &Path, script: &str) -> std::process::Output {
    let pilc = PathBuf::from(env!("CARGO_BIN_EXE_pilc"));
    let path = format!(
        "{}:{}",
        pilc.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("bash")
        .args(["-euo", "pipefail", "-c", script])
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .unwrap()
}

fn check(script: &str, o: &std::process::Output) {
    assert!(
        o.status.success(),
        "the README's\n{script}\nfailed ({}):\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn the_readme_has_commands_to_check() {
    let text = readme();
    assert!(
        sh_blocks(&text).len() >= 2,
        "the README's sh blocks are found"
    );
    let runnable = inline_commands(&text)
        .into_iter()
        .filter(|c| !has_placeholder(c))
        .count();
    assert!(runnable >= 5, "the README's inline commands are found");
    assert!(has_placeholder(
        "pilc export DIR --method prop-pilc --c OUTDIR"
    ));
    assert!(has_placeholder("pilc run [--case 1|2|3]"));
    assert!(!has_placeholder("pilc run --case 1 --no-report"));
    assert!(!has_placeholder("pilc run | head"));
}

#[test]
fn every_sh_block_runs_as_printed() {
    for block in sh_blocks(&readme()) {
        // A block of command syntax (the command summary) is not run.
        let commands: Vec<&str> = block
            .lines()
            .filter(|l| l.trim_start().starts_with("pilc "))
            .collect();
        if commands.iter().any(|c| has_placeholder(c)) {
            let typed: Vec<&&str> = commands.iter().filter(|c| !has_placeholder(c)).collect();
            for c in typed {
                let d = workspace();
                check(c, &run_script(d.path(), c));
            }
            continue;
        }
        let d = workspace();
        check(&block, &run_script(d.path(), &block));
    }
}

#[test]
fn every_inline_command_runs_as_printed() {
    for command in inline_commands(&readme()) {
        if has_placeholder(&command) {
            continue;
        }
        let d = workspace();
        let words: Vec<&str> = command.split_whitespace().collect();
        let names_only = words[1..]
            .iter()
            .all(|w| w.chars().all(|c| c.is_ascii_lowercase()));
        let script = match words.as_slice() {
            // A bare command name (`pilc step`, `pilc sweep merge`): the command exists.
            _ if names_only => format!("{command} --help"),
            // Parses as printed (clap checks every value before it prints the help).
            [_, "bench", ..] => format!("{command} --help"),
            _ => command.clone(),
        };
        eprintln!("README: {script}");
        check(&script, &run_script(d.path(), &script));
    }
}
