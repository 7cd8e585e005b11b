//! `pilc export`: what a session's P-ILC learned, for deployment: dependency-free C99 for a
//! real-time controller (`--c OUTDIR`).

use std::path::{Path, PathBuf};

use clap::Args;

use pilc::config::Method;
use pilc::run_folder::write_atomic;
use pilc::session::{c_header, c_source, CExport, Session, C_HEADER_FILE, C_SOURCE_FILE};

use crate::{interrupt, Failure};

#[derive(Args)]
pub struct ExportArgs {
    /// The session folder.
    dir: PathBuf,
    /// A P-ILC method of the session: prop-pilc or conv-pilc.
    #[arg(long, default_value = "prop-pilc")]
    method: String,
    /// Write pilc_feedforward.h and pilc_feedforward.c into this folder (made if missing).
    #[arg(long, value_name = "OUTDIR")]
    c: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    overwrite: bool,
}

/// Refuses to replace `path` unless `overwrite`.
fn check_free(path: &Path, overwrite: bool) -> Result<(), Failure> {
    if path.exists() && !overwrite {
        return Err(format!(
            "{} already exists: choose another output, or pass --overwrite to replace it",
            path.display()
        )
        .into());
    }
    Ok(())
}

fn export_c(session: &Session, method: Method, dir: &Path, overwrite: bool) -> Result<(), Failure> {
    let theta = session.theta(method)?;
    let e = CExport {
        method,
        theta,
        x_mu: session.config().x_mu,
        provenance: format!(
            "session {}, {} theta estimated from trial {}",
            session.dir.display(),
            method.name(),
            session.state.learned_trials()
        ),
    };
    let files = [(C_HEADER_FILE, c_header(&e)), (C_SOURCE_FILE, c_source(&e))];
    for (name, _) in &files {
        check_free(&dir.join(name), overwrite)?;
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    for (name, text) in &files {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    println!(
        "wrote {} and {} ({} theta of trial {})",
        dir.join(C_HEADER_FILE).display(),
        dir.join(C_SOURCE_FILE).display(),
        method.name(),
        session.state.learned_trials()
    );
    Ok(())
}

pub fn cmd_export(args: &ExportArgs) -> Result<(), Failure> {
    interrupt::stop_at_once();
    let method = Method::parse(&args.method)?;
    let Some(c_dir) = &args.c else {
        return Err("nothing to export: give --c OUTDIR".into());
    };
    let session = Session::open(&args.dir)?;
    export_c(&session, method, c_dir, args.overwrite)
}
