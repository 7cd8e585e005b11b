//! `pilc feedforward`: the feedforward a session or a `pilc run` folder has learned, for any
//! reference: `t_s,r_m,f_A` with P-ILC's theta of the last trial (S-ILC from a run folder: the
//! signal its last trial learned, for a trial of the same length).

use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;

use pilc::config::Method;
use pilc::session::{feedforward_csv, table_csv, Learned};

use crate::{interrupt, Failure};

#[derive(Args)]
pub struct FeedforwardArgs {
    /// The session folder, or the folder of a `pilc run` (what it learned after its last
    /// trial).
    dir: PathBuf,
    /// A method of the folder: prop-pilc, conv-pilc or hybrid-pilc (any reference; hybrid
    /// P-ILC adds its residual on the reference it learned it on), or from a run folder s-ilc,
    /// no-ilc, gradient-ilc, constrained-ilc (the signal each learned for its next trial).
    #[arg(long, default_value = "prop-pilc")]
    method: String,
    /// A reference by name (ref1 .. ref6, or of the session's config) or a CSV file with header
    /// `t,r` (s, m; sampled at Ts over its own span). Default: the next trial's.
    #[arg(long)]
    reference: Option<String>,
    /// Output CSV (`t_s,r_m,f_A`); `-` writes to standard output.
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing output file.
    #[arg(long)]
    overwrite: bool,
    /// Also write the reference's derivatives, `r_dot_mps` and `r_ddot_mps2` (the inputs of
    /// the C function and of the controller FMU).
    #[arg(long)]
    derivatives: bool,
}

pub fn cmd_feedforward(args: &FeedforwardArgs) -> Result<(), Failure> {
    interrupt::stop_at_once();
    interrupt::set_left_on_stop("nothing written");
    let method = Method::parse(&args.method)?;
    let session = Learned::open(&args.dir)?;
    let name = match &args.reference {
        Some(r) => r.clone(),
        None => session.next_reference().to_string(),
    };
    let (label, reference) = session.reference(&name)?;
    let (sig, f) = session.feedforward_for(method, &label, &reference)?;
    let ts = session.config().design.ts;
    let bytes = if args.derivatives {
        table_csv(
            ts,
            &[
                ("r_m", &sig.r),
                ("f_A", &f),
                ("r_dot_mps", &sig.r_dot),
                ("r_ddot_mps2", &sig.r_ddot),
            ],
        )
    } else {
        feedforward_csv(ts, &sig.r, &f)
    };
    let to_stdout = args.out.as_os_str() == "-";
    if !to_stdout {
        if args.out.exists() && !args.overwrite {
            return Err(format!(
                "{} already exists: choose another --out, or pass --overwrite to replace it",
                args.out.display()
            )
            .into());
        }
        interrupt::write_file(&args.out, &bytes)
            .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    } else {
        let mut out = std::io::stdout().lock();
        // A closed pipe (`| head`) is not an error of ours.
        let _ = out.write_all(&bytes).and_then(|()| out.flush());
    }
    let peak = f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let limit = session.config().current_limit;
    if peak > limit {
        eprintln!("warning: the feedforward reaches {peak:.3} A, above current_limit = {limit} A");
    }
    let learned = session.learned_trials(method);
    if learned == 0 {
        eprintln!("note: the session has not learned a trial yet: theta is zero, so is f");
    }
    if !to_stdout {
        let from = if session.config().bases.of(method).is_some() {
            "theta"
        } else {
            "learned"
        };
        eprintln!(
            "wrote {}: {} feedforward for {label}, {} samples, {from} from trial {learned}, peak |f| = {peak:.4} A",
            args.out.display(),
            method.name(),
            sig.len()
        );
    }
    Ok(())
}
