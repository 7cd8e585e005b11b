//! The command line's words for the library's errors: where an error is about something the
//! user gave as a flag, the line names the flag (`--out`, `--measured`, `--force`, ...).

use std::error::Error;

use pilc::error::chain;
use pilc::learner::LearnError;
use pilc::run_folder::RunFolderError;
use pilc::session::SessionError;
use pilc::sweep::SweepError;

/// The `error:` line of `e`: its chain of causes, said in the command line's words.
pub fn error_line(e: &(dyn Error + 'static)) -> String {
    if let Some(e) = e.downcast_ref::<RunFolderError>() {
        return run_folder(e).unwrap_or_else(|| chain(e));
    }
    if let Some(e) = e.downcast_ref::<SweepError>() {
        return match e {
            SweepError::Exists(dir) => format!(
                "{} already exists: pass --resume to go on with it, --overwrite to replace it, \
                 or choose another --out",
                dir.display()
            ),
            SweepError::OtherSweep(dir) => format!(
                "{} holds another sweep (or shard): --resume continues only the same spec",
                dir.display()
            ),
            e => chain(e),
        };
    }
    if let Some(e) = e.downcast_ref::<LearnError>() {
        return learn(e).unwrap_or_else(|| chain(e));
    }
    if let Some(e) = e.downcast_ref::<SessionError>() {
        return session(e).unwrap_or_else(|| chain(e));
    }
    chain(e)
}

/// `e` in the library's words where [`error_line`] would name `--out`: for a folder given as
/// an argument (`pilc step DIR`).
pub fn not_out(e: crate::Failure) -> crate::Failure {
    match e.downcast_ref::<RunFolderError>() {
        Some(RunFolderError::Unwritable { .. }) => chain(e.as_ref()).into(),
        _ => e,
    }
}

fn run_folder(e: &RunFolderError) -> Option<String> {
    match e {
        RunFolderError::Exists(dir) => Some(format!(
            "{} already exists: choose another --out, or pass --overwrite to replace it",
            dir.display()
        )),
        RunFolderError::Unwritable { dest, source } => Some(format!(
            "cannot write --out {}: {}",
            dest.display(),
            chain(source)
        )),
        _ => None,
    }
}

fn learn(e: &LearnError) -> Option<String> {
    match e {
        LearnError::NotConvergent(_) | LearnError::CurrentLimit { .. } => {
            Some(format!("{e} (--force on the command line)"))
        }
        _ => None,
    }
}

fn session(e: &SessionError) -> Option<String> {
    match e {
        SessionError::RunFolder(e) => run_folder(e),
        SessionError::Learn(e) => learn(e),
        SessionError::Measured {
            method,
            path,
            source,
        } => Some(format!(
            "--measured {}={}: {}",
            method.name(),
            path.display(),
            chain(source)
        )),
        SessionError::LearnedBefore { .. } | SessionError::SameContent { .. } => {
            Some(format!("--measured {e}"))
        }
        SessionError::MeasuredTwice(m) => Some(format!("--measured names {} twice", m.name())),
        SessionError::MeasuredMissing { methods, .. } => Some(format!(
            "{e} (give --measured <method>=FILE for each of {})",
            methods
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", ")
        )),
        SessionError::UnknownNextReference { name, .. } => Some(format!("--reference {name}: {e}")),
        _ => None,
    }
}
