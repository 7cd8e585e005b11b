//! `pilc export`: what a session's (or a `pilc run` folder's) P-ILC learned, for deployment: dependency-free C99 for a
//! real-time controller (`--c OUTDIR`), and the controller with the learned feedforward as an
//! FMI 2.0 co-simulation FMU (`--fmu OUT.fmu`): a copy of the packaged generic
//! PilcController.fmu whose modelDescription.xml carries the session's values as start values
//! (and a GUID derived from them), which its library reads at fmi2Instantiate.

use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use clap::Args;

use fmu_export::fmi2::starts;
use fmu_export::log::chain;
use pilc::basis::{BasisFn, REST_REL_TOL};
use pilc::config::Method;
use pilc::session::{
    c_header, c_source, CExport, ControllerFile, Learned, C_HEADER_FILE, C_SOURCE_FILE,
};

use crate::{interrupt, Failure};

#[derive(Args)]
pub struct ExportArgs {
    /// The session folder, or the folder of a `pilc run` (the theta after its last trial).
    dir: PathBuf,
    /// A P-ILC method of the folder: prop-pilc, conv-pilc or hybrid-pilc (its theta; the
    /// methods that learn a time signal have no parameters to export).
    #[arg(long, default_value = "prop-pilc")]
    method: String,
    /// Write pilc_feedforward.h and pilc_feedforward.c into this folder (made if missing).
    #[arg(long, value_name = "OUTDIR")]
    c: Option<PathBuf>,
    /// Write the controller and the learned feedforward as an FMI 2.0 co-simulation FMU.
    #[arg(long, value_name = "OUT.fmu")]
    fmu: Option<PathBuf>,
    /// The generic controller FMU to copy (default: the PilcController.fmu that `cargo xtask
    /// fmu` packaged beside this pilc).
    #[arg(long)]
    template: Option<PathBuf>,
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

fn export_c(session: &Learned, method: Method, dir: &Path, overwrite: bool) -> Result<(), Failure> {
    let theta = session.theta(method)?;
    let bases = session
        .config()
        .bases
        .of(method)
        .ok_or("S-ILC has no basis functions")?;
    let e = CExport {
        method,
        bases,
        theta,
        x_mu: session.config().x_mu,
        provenance: format!(
            "{}, {} theta estimated from trial {}",
            session.describe(),
            method.name(),
            session.learned_trials(method)
        ),
    };
    let files = [(C_HEADER_FILE, c_header(&e)), (C_SOURCE_FILE, c_source(&e))];
    for (name, _) in &files {
        check_free(&dir.join(name), overwrite)?;
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    for (name, text) in &files {
        let path = dir.join(name);
        interrupt::write_file(&path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    crate::out::say(&format!(
        "wrote {} and {} ({} theta of trial {})",
        dir.join(C_HEADER_FILE).display(),
        dir.join(C_SOURCE_FILE).display(),
        method.name(),
        session.learned_trials(method)
    ));
    Ok(())
}

/// theta_1..3 and x_mu of PilcController.fmu for the method's list: the FMU computes
/// r_ddot, r_dot and one b_rf, so the list must be [r_ddot, r_dot] or [r_ddot, r_dot, b_rf].
fn fmu_theta(session: &Learned, method: Method) -> Result<([f64; 3], f64), Failure> {
    let theta = session.theta(method)?;
    let config = session.config();
    let set = config
        .bases
        .of(method)
        .ok_or("S-ILC has no basis functions")?;
    let x_mu = match set.functions() {
        [BasisFn::RDdot, BasisFn::RDot] => config.x_mu,
        [BasisFn::RDdot, BasisFn::RDot, f @ BasisFn::BRf { .. }] => f.x_mu_or(config.x_mu),
        _ => {
            return Err(format!(
                "--fmu: PilcController.fmu computes the bases [r_ddot, r_dot] and [r_ddot, r_dot, \
                 b_rf] only; {}'s list is [{}]: export it with --c instead",
                method.name(),
                set.describe()
            )
            .into())
        }
    };
    let mut th = [0.0; 3];
    th[..theta.len()].copy_from_slice(theta);
    Ok((th, x_mu))
}

/// The start values of the session's controller FMU: theta (Conv. P-ILC: theta_3 = 0), x_mu,
/// the rest speed of the next trial's reference (pilc's rule, 1e-12 of its peak |r_dot|), Ts
/// and C(z).
fn fmu_values(session: &Learned, method: Method) -> Result<BTreeMap<String, f64>, Failure> {
    let (theta, x_mu) = fmu_theta(session, method)?;
    let (label, reference) = session.reference(session.next_reference())?;
    let (sig, _) = session.feedforward_for(method, &label, &reference)?;
    let peak = sig.r_dot.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let c = ControllerFile::of(session.design());
    if c.num.len() != 3 || c.den.len() != 3 {
        return Err(format!(
            "the controller has order {}; PilcController.fmu runs a second-order C(z)",
            c.den.len() - 1
        )
        .into());
    }
    let mut v = BTreeMap::new();
    for (name, th) in ["theta_1", "theta_2", "theta_3"].iter().zip(theta) {
        v.insert(name.to_string(), th);
    }
    v.insert("x_mu".into(), x_mu);
    v.insert("rest_speed".into(), REST_REL_TOL * peak);
    v.insert("ts".into(), c.ts_s);
    for (k, b) in c.num.iter().enumerate() {
        v.insert(format!("pid_b{k}"), *b);
    }
    v.insert("pid_a1".into(), c.den[1]);
    v.insert("pid_a2".into(), c.den[2]);
    Ok(v)
}

/// Where `cargo xtask fmu` puts the generic controller FMU for this pilc.
fn packaged_template() -> Option<PathBuf> {
    crate::run::packaged_fmu().map(|p| p.with_file_name("PilcController.fmu"))
}

/// The generic controller FMU to copy: `--template`, or the packaged one.
fn template_of(template: Option<&Path>) -> Result<PathBuf, Failure> {
    Ok(match template {
        Some(t) if t.is_file() => t.to_path_buf(),
        Some(t) => return Err(format!("--template {}: no such file", t.display()).into()),
        None => packaged_template().filter(|p| p.is_file()).ok_or_else(|| {
            format!(
                "no PilcController.fmu packaged at {} (`cargo xtask fmu` packages it); or give \
                 --template",
                packaged_template().unwrap_or_default().display()
            )
        })?,
    })
}

fn export_fmu(
    session: &Learned,
    method: Method,
    out: &Path,
    template: &Path,
    overwrite: bool,
) -> Result<(), Failure> {
    check_free(out, overwrite)?;
    let values = fmu_values(session, method)?;
    let bad = |e: &dyn std::fmt::Display| format!("{}: {e}", template.display());
    let file = std::fs::File::open(template).map_err(|e| bad(&e))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| bad(&e))?;
    let mut entries = Vec::new();
    for k in 0..zip.len() {
        let mut f = zip.by_index(k).map_err(|e| bad(&e))?;
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).map_err(|e| bad(&e))?;
        let name = f.name().map_err(|e| bad(&e))?.to_string();
        entries.push((name, f.unix_mode().unwrap_or(0o644), bytes));
    }
    let md = entries
        .iter_mut()
        .find(|(n, _, _)| n == "modelDescription.xml")
        .ok_or_else(|| bad(&"no modelDescription.xml"))?;
    let xml = String::from_utf8(std::mem::take(&mut md.2)).map_err(|e| bad(&e))?;
    if !xml.contains("modelName=\"PilcController\"") {
        return Err(bad(&"not a PilcController FMU").into());
    }
    let new = starts::with_starts(&xml, &values).map_err(|e| bad(&chain(&e)))?;
    let (guid, _) = starts::read_starts(&new).map_err(|e| bad(&chain(&e)))?;
    md.2 = new.into_bytes();
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut w = zip::ZipWriter::new(&mut buf);
        for (name, mode, bytes) in &entries {
            let options = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Deflated)
                .unix_permissions(*mode);
            w.start_file(name.as_str(), options)
                .and_then(|()| w.write_all(bytes).map_err(Into::into))
                .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
        }
        w.finish()
            .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    }
    interrupt::write_file(out, &buf.into_inner())
        .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    crate::out::say(&format!(
        "wrote {} ({} theta of trial {}, rest_speed for {}; GUID {guid})",
        out.display(),
        method.name(),
        session.learned_trials(method),
        session.next_reference()
    ));
    Ok(())
}

pub fn cmd_export(args: &ExportArgs) -> Result<(), Failure> {
    interrupt::stop_at_once();
    interrupt::set_left_on_stop("nothing written");
    let method = Method::parse(&args.method)?;
    if args.c.is_none() && args.fmu.is_none() {
        return Err("nothing to export: give --c OUTDIR and/or --fmu OUT.fmu".into());
    }
    let session = Learned::open(&args.dir)?;
    // Every check before anything is written.
    session.theta(method)?;
    let template = match &args.fmu {
        Some(path) => {
            check_free(path, args.overwrite)?;
            fmu_theta(&session, method)?;
            Some(template_of(args.template.as_deref())?)
        }
        None => None,
    };
    if let Some(dir) = &args.c {
        export_c(&session, method, dir, args.overwrite)?;
    }
    if let (Some(out), Some(template)) = (&args.fmu, &template) {
        export_fmu(&session, method, out, template, args.overwrite)?;
    }
    Ok(())
}
