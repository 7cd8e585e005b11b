//! Long work with the GIL released and Ctrl-C heard: the work runs on a thread of its own while
//! the calling thread waits for its progress with the GIL released, taking it back every
//! [`POLL`] to run Python's signal handlers. A `KeyboardInterrupt` (or an exception of the
//! progress callback) sets the work's stop flag; the work then ends at its next check (a
//! run: after the trial under way) and the exception is handed back with its result.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::sync::Mutex;
use std::time::Duration;

use pyo3::prelude::*;

/// How often the waiting thread runs Python's signal handlers.
const POLL: Duration = Duration::from_millis(50);

/// Runs `work` on another thread and waits for it with the GIL released. Each count `work`
/// sends goes to `on_progress` on this thread, with the GIL. Returns what `work` returned and
/// the first exception raised meanwhile (a `KeyboardInterrupt`, or `on_progress`'s), after
/// which `stop` is set and `on_progress` no longer called.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    mut on_progress: impl FnMut(Python<'_>, usize) -> PyResult<()>,
    work: impl FnOnce(Sender<usize>) -> T + Send,
) -> (T, Option<PyErr>) {
    let (tx, rx) = mpsc::channel();
    let rx = Mutex::new(rx);
    std::thread::scope(|scope| {
        let handle = scope.spawn(move || work(tx));
        let mut raised: Option<PyErr> = None;
        let fail = |e: PyErr, raised: &mut Option<PyErr>| {
            stop.store(true, Ordering::SeqCst);
            raised.get_or_insert(e);
        };
        loop {
            let message = py.detach(|| {
                rx.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .recv_timeout(POLL)
            });
            match message {
                Ok(n) if raised.is_none() => {
                    if let Err(e) = on_progress(py, n) {
                        fail(e, &mut raised);
                    }
                }
                Ok(_) | Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => break,
            }
            if raised.is_none() {
                if let Err(e) = py.check_signals() {
                    fail(e, &mut raised);
                }
            }
        }
        let out = py.detach(|| handle.join());
        match out {
            Ok(out) => (out, raised),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// Runs Python's signal handlers once more: the exception of a signal that came while the
/// GIL was released and nobody looked (before files are put in place).
pub fn pending_signal(py: Python<'_>) -> Option<PyErr> {
    py.check_signals().err()
}
