//! Errors name what the user typed: an `--out` that cannot be written says `cannot write --out
//! DIR` and why, and `pilc report` on a summary.json that is not JSON says so, with its line
//! and column.

use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;

use crate::{assert_error, pilc, pilc_in};

const RUN: [&str; 7] = [
    "run",
    "--plant",
    "embedded",
    "--methods",
    "s-ilc",
    "--trials",
    "1",
];

#[test]
fn an_out_that_cannot_be_written_is_named_as_given() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("file"), "").unwrap();
    let o = pilc(d.path(), &[&RUN[..], &["--out", "file/o"]].concat());
    assert_error(&o, "cannot write --out file/o: ");
    assert_error(&o, "file is a file, not a folder");

    let o = pilc(d.path(), &[&RUN[..], &["--out", "/proc/pilc-o"]].concat());
    assert_error(
        &o,
        "cannot write --out /proc/pilc-o: /proc takes no new files",
    );

    // A read-only folder (as root, pilc runs as nobody: root writes anywhere).
    std::fs::set_permissions(d.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    let ro = d.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let mut c = pilc_in(d.path());
    c.args([&RUN[..], &["--out", "ro/o"]].concat());
    // SAFETY: geteuid(2) only reads the process's user id.
    if unsafe { libc::geteuid() } == 0 {
        c.uid(65534).gid(65534);
    }
    let o = c.output().unwrap();
    assert_error(&o, "cannot write --out ro/o: ");
    assert_error(&o, "ro takes no new files: Permission denied");
    assert!(!ro.join("o").exists());
    assert_eq!(
        std::fs::read_dir(&ro).unwrap().count(),
        0,
        "nothing left in ro"
    );

    // `pilc init` takes --out as `pilc run` does.
    let o = pilc(d.path(), &["init", "--out", "file/s"]);
    assert_error(&o, "cannot write --out file/s: ");
}

#[test]
fn a_summary_that_is_not_json_is_told_apart_from_another_version() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("o");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(
        dir.join("summary.json"),
        "{\n  \"schema_version\": 1,\n  oops\n}\n",
    )
    .unwrap();
    let o = pilc(d.path(), &["report", "o"]);
    assert_error(&o, "summary.json: not valid JSON: ");
    assert_error(&o, "at line 3 column 3");
    std::fs::write(dir.join("summary.json"), "garbage").unwrap();
    assert_error(&pilc(d.path(), &["report", "o"]), "at line 1 column 1");
    std::fs::write(dir.join("summary.json"), "{\"schema_version\": 99}").unwrap();
    assert_error(
        &pilc(d.path(), &["report", "o"]),
        "written by another version of pilc (schema_version 99",
    );
}
