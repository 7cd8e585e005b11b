//! Standard output that a closed pipe (`pilc run | head -1`) silences instead of panicking: the
//! run goes on and writes its files, it only stops printing.

use std::cell::Cell;
use std::io::Write;

#[derive(Default)]
pub struct Out {
    closed: Cell<bool>,
}

impl Out {
    /// Prints `line` and a newline, unless the reader has gone.
    pub fn line(&self, line: &str) {
        if self.closed.get() {
            return;
        }
        let mut stdout = std::io::stdout().lock();
        if writeln!(stdout, "{line}")
            .and_then(|()| stdout.flush())
            .is_err()
        {
            self.closed.set(true);
        }
    }
}
