//! The paper's figures (Fig. 9 to 13) of one run folder, as [`Figure`] data.

mod design;
pub mod numbering;
mod results;
mod signals;

use std::collections::BTreeMap;

use crate::plot::{Colour, Figure, Marker, Panel, Rule};
use crate::ReportError;
use pilc::config::Method;
use pilc::design::Design;
use pilc::run_folder::{RunFolder, TrialSeries};

pub use design::gain_curves;
pub use numbering::{Kind, Numbering};

/// A figure's one panel (its PNG is twice this plus the title band: 1520 x 912).
const PANEL: (u32, u32) = (760, 420);
/// Each of panels stacked in one column, and of a grid of two columns.
const STACKED: (u32, u32) = (760, 330);
const GRID: (u32, u32) = (700, 380);
const BLACK: Colour = Colour(20, 20, 20);
const GREY: Colour = Colour(110, 110, 110);

/// The colour of a method in every figure.
pub fn method_colour(m: Method) -> Colour {
    match m {
        Method::SIlc => Colour(31, 119, 180),
        Method::ConvPilc => Colour(255, 127, 14),
        Method::PropPilc => Colour(44, 160, 44),
        Method::NoIlc => Colour(214, 39, 40),
        Method::GradientIlc => Colour(148, 103, 189),
        Method::ConstrainedIlc => Colour(140, 86, 75),
        Method::HybridPilc => Colour(227, 119, 194),
    }
}

/// The marker of a method on per-trial curves (distinct in grey print too).
pub fn method_marker(m: Method) -> Marker {
    match m {
        Method::SIlc => Marker::Circle,
        Method::ConvPilc => Marker::Square,
        Method::PropPilc => Marker::Triangle,
        Method::NoIlc => Marker::Diamond,
        Method::GradientIlc => Marker::TriangleDown,
        Method::ConstrainedIlc => Marker::Plus,
        Method::HybridPilc => Marker::Cross,
    }
}

/// How a method is named in legends.
pub fn method_label(m: Method) -> &'static str {
    match m {
        Method::SIlc => "S-ILC",
        Method::ConvPilc => "Conv. P-ILC",
        Method::PropPilc => "Prop. P-ILC",
        Method::NoIlc => "NO-ILC",
        Method::GradientIlc => "Gradient ILC",
        Method::ConstrainedIlc => "Constrained ILC",
        Method::HybridPilc => "Hybrid P-ILC",
    }
}

/// A reference as the paper names it: `ref2` is "Ref. 2"; a user's own name stays as it is.
pub fn reference_label(name: &str) -> String {
    match name.strip_prefix("ref") {
        Some(n) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => format!("Ref. {n}"),
        _ => name.to_string(),
    }
}

/// What the figures of one run are drawn from.
pub(crate) struct Context<'a> {
    pub rec: &'a RunFolder,
    /// The run's controller and learning filters, rebuilt from its settings.
    pub design: &'a Design,
    pub numbering: Numbering,
    /// "Case 1", "Case 2" or the run's name.
    pub case: String,
    /// (trial before, trial after) for each reference change; the first and the last trial when
    /// the reference never changes.
    pub changes: Vec<(usize, usize)>,
    /// The trial series the figures need, by method and trial (None: no such file).
    pub series: BTreeMap<(Method, usize), Option<TrialSeries>>,
}

impl Context<'_> {
    /// A figure of `panels` in one column.
    pub fn figure(&self, kind: Kind, what: &str, caption: String, panels: Vec<Panel>) -> Figure {
        let (id, title) = numbering::title(self.numbering, kind, what, &self.case);
        let panel_size = if panels.len() > 1 { STACKED } else { PANEL };
        Figure {
            id,
            title,
            caption,
            panels,
            columns: 1,
            panel_size,
        }
    }

    /// A figure of `panels` in two columns.
    pub fn grid(&self, kind: Kind, what: &str, caption: String, panels: Vec<Panel>) -> Figure {
        Figure {
            columns: 2,
            panel_size: GRID,
            ..self.figure(kind, what, caption, panels)
        }
    }

    pub fn series(&self, m: Method, trial: usize) -> Option<&TrialSeries> {
        self.series.get(&(m, trial)).and_then(Option::as_ref)
    }

    /// Dashed vertical lines at the reference changes on a trial axis.
    pub fn change_rules(&self) -> Vec<Rule> {
        self.rec
            .summary
            .settings
            .reference_changes()
            .into_iter()
            .map(|(j, name)| Rule {
                value: j as f64 - 0.5,
                label: format!("{} from trial {j}", reference_label(&name)),
                colour: GREY,
            })
            .collect()
    }

    /// The last trial of the schedule, or of the run when it finished fewer.
    pub fn last_trial(&self) -> usize {
        self.rec.summary.settings.total_trials().max(1)
    }
}

/// Loads every (method, trial) series in `wanted`, on up to as many threads as there are cores
/// (each CSV is parsed on its own).
fn load_all(
    rec: &RunFolder,
    wanted: Vec<(Method, usize)>,
) -> Result<BTreeMap<(Method, usize), Option<TrialSeries>>, ReportError> {
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunks: Vec<&[(Method, usize)]> = wanted
        .chunks(wanted.len().div_ceil(workers).max(1))
        .collect();
    let loaded = std::thread::scope(|scope| {
        let handles: Vec<_> = chunks
            .iter()
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(m, j)| Ok(((m, j), rec.load_series(m, j)?)))
                        .collect::<Result<Vec<_>, ReportError>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a CSV reader does not panic"))
            .collect::<Result<Vec<_>, ReportError>>()
    })?;
    Ok(loaded.into_iter().flatten().collect())
}

/// Every figure of the report, in the paper's order: Fig. 9, the references, the basis
/// functions, RMS and maximum error, the signals around each reference change, theta, and the
/// friction around each reference change.
pub fn figures(rec: &RunFolder) -> Result<Vec<Figure>, ReportError> {
    let s = &rec.summary.settings;
    let mut out = Vec::new();
    figures_each(rec, &Design::new(&s.nominal, &s.design)?, &mut |k, f| {
        out.push((k, f))
    })?;
    out.sort_by_key(|(k, _)| *k);
    Ok(out.into_iter().map(|(_, f)| f).collect())
}

/// [`figures`], handed to `emit` with their place in that order one by one as each is made (so
/// that drawing can start before the last is ready), with the run's design already built. The
/// figures that need no trial CSV come first, while the CSVs load on another thread.
pub fn figures_each(
    rec: &RunFolder,
    design: &Design,
    emit: &mut dyn FnMut(usize, Figure),
) -> Result<(), ReportError> {
    let settings = &rec.summary.settings;
    let numbering = Numbering::of(settings);
    let mut changes: Vec<(usize, usize)> = settings
        .reference_changes()
        .into_iter()
        .map(|(j, _)| (j - 1, j))
        .collect();
    if changes.is_empty() {
        changes.push(settings.before_after());
    }
    // A run with `--signals none` kept no trial signals: no signal or friction figure then.
    let kept = rec.summary.signals != pilc::run_folder::SignalFormat::None;
    if !kept {
        changes.clear();
    }
    let mut wanted: Vec<(Method, usize)> = Vec::new();
    for &m in &settings.methods {
        for &(b, a) in &changes {
            for j in [b, a] {
                if !wanted.contains(&(m, j)) {
                    wanted.push((m, j));
                }
            }
        }
    }
    let n = changes.len();
    let mut ctx = Context {
        rec,
        design,
        numbering,
        case: numbering.case_name(&rec.summary.case),
        series: BTreeMap::new(),
        changes,
    };
    let (series, first) = std::thread::scope(|scope| {
        let loading = scope.spawn(|| load_all(rec, wanted));
        let first = (|| -> Result<(), ReportError> {
            emit(0, design::gain(&ctx));
            let (references, basis) = design::references_and_basis(&ctx)?;
            emit(1, references);
            emit(2, basis);
            emit(3, results::errors(&ctx, Kind::Rms));
            emit(4, results::errors(&ctx, Kind::MaxError));
            emit(5 + n, results::theta(&ctx));
            Ok(())
        })();
        let series = loading.join().expect("a CSV reader does not panic");
        (series, first)
    });
    first?;
    ctx.series = series?;
    for k in 0..n {
        emit(5 + k, signals::signals(&ctx, k));
    }
    for k in 0..n {
        emit(6 + n + k, signals::friction(&ctx, k));
    }
    Ok(())
}
