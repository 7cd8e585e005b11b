//! Standard output that a closed pipe (`pilc run | head -1`) silences instead of panicking: the
//! run goes on and writes its files, it only stops printing. Every command prints through it.

use std::io::Write;

/// Set once a write to standard output failed (the reader has gone).
static CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Prints `text` and a newline, unless the reader has gone (then nothing more is printed).
pub fn say(text: &str) {
    say_raw(&format!("{text}\n"));
}

/// Prints `text` as it is, unless the reader has gone.
pub fn say_raw(text: &str) {
    use std::sync::atomic::Ordering;
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut stdout = std::io::stdout().lock();
    if stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .is_err()
    {
        CLOSED.store(true, Ordering::Relaxed);
    }
}
