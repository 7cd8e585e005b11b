//! The README's command summary (the first code block of its section "The learner") lists every
//! command and every flag that `--help` shows, and every flag has help text of its own.

use std::collections::BTreeMap;
use std::path::Path;

use crate::{ok, pilc};

/// `pilc ARGS --help` as text.
fn help(args: &[&str]) -> String {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = ok(pilc(d, &[args, &["--help"]].concat()));
    String::from_utf8(o.stdout).unwrap()
}

/// The subcommands a help text lists under `Commands:` (without `help`).
fn commands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .filter(|c| c != "help")
        .collect()
}

/// Each long flag of a help text (`--out`, ...) with the text that explains it, without
/// `--help` and `--version`.
fn flags(help: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let mut current: Option<usize> = None;
    for line in help.lines() {
        let indent = line.len() - line.trim_start().len();
        let text = line.trim();
        if text.starts_with('-') && indent <= 6 {
            // `--out <OUT>  Its text` (the short form puts the text on the flag's line).
            let (spec, same_line) = text.split_once("  ").unwrap_or((text, ""));
            current = spec
                .split([' ', ','])
                .find(|t| t.starts_with("--"))
                .map(|t| t.to_string())
                .filter(|f| f != "--help" && f != "--version")
                .map(|f| {
                    out.push((f, format!("{} ", same_line.trim())));
                    out.len() - 1
                });
        } else if let Some(k) = current {
            out[k].1.push_str(text);
            out[k].1.push(' ');
        }
    }
    out
}

/// The README's command summary: each entry (a `pilc ...` line and its continuation lines) by
/// its command (`run`, `sweep merge`, ...).
fn summary() -> BTreeMap<String, String> {
    let readme = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    let text = std::fs::read_to_string(readme).unwrap();
    let section = &text[text.find("\n## The learner").expect("the section")..];
    let block = section
        .split("```sh\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a code block");
    let mut entries: BTreeMap<String, String> = BTreeMap::new();
    let mut current = String::new();
    for line in block.lines() {
        if let Some(rest) = line.strip_prefix("pilc ") {
            let words: Vec<&str> = rest.split_whitespace().collect();
            current = match words.as_slice() {
                [c, "merge", ..] => format!("{c} merge"),
                [c, ..] => c.to_string(),
                [] => panic!("an empty entry"),
            };
        }
        assert!(
            !current.is_empty(),
            "a line before the first command: {line}"
        );
        let entry = entries.entry(current.clone()).or_default();
        entry.push_str(line);
        entry.push('\n');
    }
    entries
}

/// Whether `entry` has the flag `flag` as a word of its own (`--out` is not `--out-dir`).
fn lists(entry: &str, flag: &str) -> bool {
    entry.match_indices(flag).any(|(k, _)| {
        !entry[k + flag.len()..].starts_with(|c: char| c.is_ascii_alphanumeric() || c == '-')
    })
}

#[test]
fn every_flag_of_every_command_is_in_the_readme_summary_with_help_text() {
    let summary = summary();
    let mut commands: Vec<Vec<String>> =
        commands(&help(&[])).into_iter().map(|c| vec![c]).collect();
    for c in commands.clone() {
        for sub in self::commands(&help(&[&c[0]])) {
            commands.push(vec![c[0].clone(), sub]);
        }
    }
    assert!(commands.len() >= 11, "{commands:?}");
    let mut missing = Vec::new();
    for c in &commands {
        let args: Vec<&str> = c.iter().map(String::as_str).collect();
        let name = c.join(" ");
        let text = help(&args);
        let entry = summary.get(&name);
        if entry.is_none() {
            missing.push(format!("pilc {name} (no entry)"));
        }
        for (flag, explained) in flags(&text) {
            assert!(
                !explained.trim().is_empty(),
                "pilc {name} {flag} has no help text:\n{text}"
            );
            if entry.is_some_and(|e| !lists(e, &flag)) {
                missing.push(format!("pilc {name} {flag}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not in the README's command summary: {missing:?}"
    );
}

/// Every estimator option the library takes is in `pilc run --help` (and `pilc init --help`).
#[test]
fn the_estimator_help_names_every_option() {
    for cmd in ["run", "init"] {
        let text = help(&[cmd]);
        let (_, explained) = flags(&text)
            .into_iter()
            .find(|(f, _)| f == "--estimator")
            .expect("--estimator");
        for option in ["paper", "motion-rows", "filtered", "average"] {
            let mut settings = pilc::estimator::EstimatorSettings::default();
            settings
                .parse_options(option)
                .expect("an option the library takes");
            assert!(
                explained.contains(&format!("`{option}`")),
                "pilc {cmd} --estimator does not name `{option}`: {explained}"
            );
        }
    }
}
