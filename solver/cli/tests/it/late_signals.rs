//! A signal once a command's output is written: the output is kept whole and the one message
//! says what was written. `pilc identify` interrupted while it writes its results (after the
//! last experiment) keeps them and says so in identified.json, with exit 130; `pilc
//! feedforward` and `pilc export` stopped at once after writing name the files they wrote.

use std::io::{BufRead, Read};
use std::os::fd::{FromRawFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use crate::run_integrity::leftovers;
use crate::{ok, pilc, pilc_in, signal, stderr};

/// A pipe whose buffer is already full: a process writing to it blocks at its first write
/// until the reader drains it. Returns (read end, write end) and the bytes put in.
fn full_pipe() -> (std::fs::File, OwnedFd, usize) {
    let mut fds = [0; 2];
    // SAFETY: pipe(2) writes two new descriptors into an array of two.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0, "pipe");
    // SAFETY: both descriptors are new and owned by nobody else.
    let (read, write) = unsafe {
        (
            std::fs::File::from_raw_fd(fds[0]),
            OwnedFd::from_raw_fd(fds[1]),
        )
    };
    let set_nonblocking = |on: bool| {
        // SAFETY: fcntl(2) on a descriptor this function owns.
        unsafe {
            let flags = libc::fcntl(fds[1], libc::F_GETFL);
            let flags = if on {
                flags | libc::O_NONBLOCK
            } else {
                flags & !libc::O_NONBLOCK
            };
            assert_eq!(libc::fcntl(fds[1], libc::F_SETFL, flags), 0, "fcntl");
        }
    };
    set_nonblocking(true);
    let chunk = [b'.'; 4096];
    let mut filled = 0;
    // Pages first, then single bytes: a write of up to a page is refused whole when it does
    // not fit, so the last page fills only byte by byte.
    for len in [chunk.len(), 1] {
        loop {
            // SAFETY: writes from a live buffer of at least `len` bytes.
            let n = unsafe { libc::write(fds[1], chunk.as_ptr().cast(), len) };
            if n <= 0 {
                break;
            }
            filled += n as usize;
        }
    }
    // The child must block, not fail, on the full pipe.
    set_nonblocking(false);
    (read, write, filled)
}

/// Waits until `path` exists (the command wrote it), at most 60 s.
fn wait_for(path: &Path, child: &mut Child) {
    let start = Instant::now();
    while !path.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "pilc ended before it wrote {}",
            path.display()
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{} never came",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Runs `pilc ARGS` in `root` with its standard output and error one full pipe: it blocks at
/// its first message, which comes after `written` is in place. Then interrupts it and returns
/// its exit status and what it wrote on either.
fn interrupt_after_writing(root: &Path, args: &[&str], written: &Path) -> (Option<i32>, String) {
    let (mut read, write, filled) = full_pipe();
    let also = write.try_clone().unwrap();
    let mut child = pilc_in(root)
        .args(args)
        .stdout(Stdio::from(also))
        .stderr(Stdio::from(write))
        .spawn()
        .unwrap();
    wait_for(written, &mut child);
    signal(child.id(), libc::SIGINT);
    // The handler's thread takes its lock and blocks on the same full pipe; draining before it
    // does would let the command finish first, which is a different moment to test.
    std::thread::sleep(Duration::from_millis(300));
    let mut err = Vec::new();
    read.read_to_end(&mut err).unwrap();
    let status = child.wait().unwrap();
    (
        status.code(),
        String::from_utf8_lossy(&err[filled..]).into_owned(),
    )
}

/// The lines that say how the process ended.
fn outcome(err: &str) -> Vec<&str> {
    err.lines()
        .filter(|l| l.starts_with("interrupted") || l.starts_with("error:"))
        .collect()
}

/// A run folder of two prop-pilc trials on the embedded model, to deploy from.
fn learned_run(root: &Path) -> PathBuf {
    ok(pilc(
        root,
        &[
            "run",
            "--plant",
            "embedded",
            "--methods",
            "prop-pilc",
            "--trials",
            "2",
            "--out",
            "learned",
            "-q",
            "--no-report",
        ],
    ));
    root.join("learned")
}

#[test]
fn feedforward_stopped_after_writing_names_the_file() {
    let d = tempfile::tempdir().unwrap();
    learned_run(d.path());
    let out = d.path().join("f.csv");
    let (code, err) = interrupt_after_writing(
        d.path(),
        &["feedforward", "learned", "--out", "f.csv"],
        &out,
    );
    assert_eq!(code, Some(130), "{err}");
    let lines = outcome(&err);
    assert_eq!(lines.len(), 1, "one outcome: {err}");
    assert!(
        lines[0].contains("after it wrote") && lines[0].contains("f.csv"),
        "the message names the file written: {err}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("t_s,r_m,f_A\n"), "written whole");
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
}

#[test]
fn export_stopped_after_writing_names_the_files() {
    let d = tempfile::tempdir().unwrap();
    learned_run(d.path());
    let source = d.path().join("c/pilc_feedforward.c");
    let (code, err) =
        interrupt_after_writing(d.path(), &["export", "learned", "--c", "c"], &source);
    assert_eq!(code, Some(130), "{err}");
    let lines = outcome(&err);
    assert_eq!(lines.len(), 1, "one outcome: {err}");
    assert!(
        lines[0].contains("pilc_feedforward.h") && lines[0].contains("pilc_feedforward.c"),
        "the message names both files: {err}"
    );
    assert!(d.path().join("c/pilc_feedforward.h").is_file());
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
}

/// A signal after identify's last experiment, while it writes its results and report: all of
/// it is kept, identified.json says it was interrupted, and the exit status is 130.
#[test]
fn identify_interrupted_after_its_last_experiment_keeps_everything() {
    let d = tempfile::tempdir().unwrap();
    let mut child = pilc_in(d.path())
        .args(["identify", "--plant", "embedded", "--out", "id"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        assert!(
            out.read_line(&mut line).unwrap() > 0,
            "pilc ended before its friction result: {seen}"
        );
        seen += &line;
        // The friction test's result is the last line before the files are written.
        if line.starts_with("  T_c/K_T") {
            break;
        }
    }
    signal(child.id(), libc::SIGINT);
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    let lines = outcome(&err);
    assert_eq!(lines.len(), 1, "one outcome: {err}");
    assert!(lines[0].contains("after the last experiment"), "{err}");
    assert_eq!(leftovers(d.path()), Vec::<PathBuf>::new());
    let id: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.path().join("id/identified.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(id["completed"], true, "every experiment finished");
    assert_eq!(id["stopped"], "interrupted");
    assert!(id["error"]
        .as_str()
        .unwrap()
        .contains("after the last experiment"));
    assert!(d.path().join("id/report.html").is_file(), "the report too");
}
