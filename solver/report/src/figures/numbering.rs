//! Which of the paper's figure numbers a run's figures carry.
//!
//! The paper draws Fig. 9 (the learning filters' gains) once, Case 1 as Fig. 10 (references),
//! Fig. 11 (basis functions) and Fig. 12(a)-(k) (results), and Case 2 as Fig. 13(a) (references),
//! 13(b) (RMS error) and 13(c) (maximum error). A run's figure carries the paper's number, in its
//! title and its file name, where the paper shows that figure for the run's case; any other
//! figure (Case 2's basis functions, signals, theta and friction, and every figure of Case 3 or
//! of a custom config) is named after what it shows and says which paper figure it is drawn like.
//! Fig. 9 is the design's figure in every run (drawn for the run's own design).

use pilc::config::Config;

/// The paper's numbering that applies to a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Numbering {
    /// The schedule is Case 1's (ref1, then ref2), possibly cut short.
    Case1,
    /// The schedule is Case 2's (ref3, then ref4), possibly cut short.
    Case2,
    /// Case 3 or any other schedule.
    Other,
}

/// The figures of the report, in the paper's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The learning filters' gains against frequency (the paper's Fig. 9).
    Gain,
    /// The references of the schedule.
    References,
    /// The basis functions on each reference.
    Basis,
    /// RMS error against trial.
    Rms,
    /// Maximum error against trial.
    MaxError,
    /// Tracking error and feedforward around the `k`-th (from 1) reference change.
    Signals(usize),
    /// The estimated theta against trial.
    Theta,
    /// Friction and its compensation around the `k`-th reference change.
    Friction(usize),
}

impl Numbering {
    /// Case 1 when the schedule's references, in order, are ref1 then ref2 (or ref1 alone),
    /// both the built-in ones; Case 2 likewise for ref3 and ref4.
    pub fn of(settings: &Config) -> Self {
        let mut seq: Vec<&str> = Vec::new();
        for p in settings.schedule.iter().filter(|p| p.trials > 0) {
            if seq.last() != Some(&p.reference.as_str()) {
                seq.push(&p.reference);
            }
        }
        let builtin = seq.iter().all(|r| !settings.references.contains_key(*r));
        let is = |case: [&str; 2]| builtin && !seq.is_empty() && case.starts_with(&seq);
        if is(["ref1", "ref2"]) {
            Numbering::Case1
        } else if is(["ref3", "ref4"]) {
            Numbering::Case2
        } else {
            Numbering::Other
        }
    }

    /// "Case 1", "Case 2", or the run's own name (`case3` written "Case 3").
    pub fn case_name(self, run_name: &str) -> String {
        match self {
            Numbering::Case1 => "Case 1".into(),
            Numbering::Case2 => "Case 2".into(),
            Numbering::Other => match run_name.strip_prefix("case") {
                Some(n) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => {
                    format!("Case {n}")
                }
                _ => run_name.to_string(),
            },
        }
    }

    /// The file stem and the paper's number of a figure, e.g. `("fig13b", Some("Fig. 13(b)"))`;
    /// None where the paper does not show this figure for this case.
    pub fn name(self, kind: Kind) -> (String, Option<&'static str>) {
        use Kind::*;
        use Numbering::*;
        let numbered = |id: &str, n: &'static str| (id.to_string(), Some(n));
        let named = |id: String| (id, None);
        match (self, kind) {
            (_, Gain) => numbered("fig09", "Fig. 9"),
            (Case1, References) => numbered("fig10", "Fig. 10"),
            (Case1, Basis) => numbered("fig11", "Fig. 11"),
            (Case1, Rms) => numbered("fig12a", "Fig. 12(a)"),
            (Case1, MaxError) => numbered("fig12b", "Fig. 12(b)"),
            (Case1, Signals(1)) => numbered("fig12c-f", "Fig. 12(c)-(f)"),
            (Case1, Theta) => numbered("fig12g-i", "Fig. 12(g)-(i)"),
            (Case1, Friction(1)) => numbered("fig12j-k", "Fig. 12(j), (k)"),
            (Case2, References) => numbered("fig13a", "Fig. 13(a)"),
            (Case2, Rms) => numbered("fig13b", "Fig. 13(b)"),
            (Case2, MaxError) => numbered("fig13c", "Fig. 13(c)"),
            (_, References) => named("references".into()),
            (_, Basis) => named("basis".into()),
            (_, Rms) => named("rms".into()),
            (_, MaxError) => named("max-error".into()),
            (_, Signals(k)) => named(format!("signals-{k}")),
            (_, Theta) => named("theta".into()),
            (_, Friction(k)) => named(format!("friction-{k}")),
        }
    }
}

/// The paper figure a kind is drawn like (Case 1's numbers).
pub fn drawn_like(kind: Kind) -> &'static str {
    match kind {
        Kind::Gain => "Fig. 9",
        Kind::References => "Fig. 10",
        Kind::Basis => "Fig. 11",
        Kind::Rms => "Fig. 12(a)",
        Kind::MaxError => "Fig. 12(b)",
        Kind::Signals(_) => "Fig. 12(c)-(f)",
        Kind::Theta => "Fig. 12(g)-(i)",
        Kind::Friction(_) => "Fig. 12(j), (k)",
    }
}

/// A figure's title: `Fig. 13(b): RMS error against trial (Case 2)`, or for a figure the paper
/// does not show for this case `RMS error against trial (custom; drawn as Fig. 12(a))`.
pub fn title(numbering: Numbering, kind: Kind, what: &str, case: &str) -> (String, String) {
    let (id, number) = numbering.name(kind);
    let title = match number {
        Some(n) if kind == Kind::Gain => format!("{n}: {what}"),
        Some(n) => format!("{n}: {what} ({case})"),
        None => {
            let mut c = what.chars();
            let what: String = c
                .next()
                .map(|f| f.to_uppercase().chain(c).collect())
                .unwrap_or_default();
            format!("{what} ({case}; drawn as {})", drawn_like(kind))
        }
    };
    (id, title)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pilc::config::Phase;

    fn with(refs: &[(&str, usize)]) -> Config {
        let mut c = Config::case(1).unwrap();
        c.schedule = refs
            .iter()
            .map(|(r, n)| Phase {
                reference: r.to_string(),
                trials: *n,
            })
            .collect();
        c
    }

    #[test]
    fn cases_are_recognised_by_their_references() {
        assert_eq!(Numbering::of(&Config::case(1).unwrap()), Numbering::Case1);
        assert_eq!(Numbering::of(&Config::case(2).unwrap()), Numbering::Case2);
        assert_eq!(Numbering::of(&Config::case(3).unwrap()), Numbering::Other);
        // Cut short before the change: still Case 1.
        assert_eq!(Numbering::of(&with(&[("ref1", 2)])), Numbering::Case1);
        // Back to ref1 after ref2, or a redefined ref1: not the paper's Case 1.
        let back = with(&[("ref1", 5), ("ref2", 5), ("ref1", 5)]);
        assert_eq!(Numbering::of(&back), Numbering::Other);
        let mut own = Config::case(1).unwrap();
        own.references
            .insert("ref1".into(), own.reference("ref3").unwrap());
        assert_eq!(Numbering::of(&own), Numbering::Other);
    }

    #[test]
    fn case_2_gets_fig_13_where_the_paper_has_it() {
        let n = Numbering::Case2;
        assert_eq!(n.name(Kind::Rms), ("fig13b".into(), Some("Fig. 13(b)")));
        assert_eq!(n.name(Kind::MaxError).0, "fig13c");
        assert_eq!(n.name(Kind::References).0, "fig13a");
        assert_eq!(n.name(Kind::Signals(1)), ("signals-1".into(), None));
        let (id, t) = title(n, Kind::Rms, "RMS error against trial", "Case 2");
        assert_eq!(id, "fig13b");
        assert_eq!(t, "Fig. 13(b): RMS error against trial (Case 2)");
        let (_, t) = title(n, Kind::Theta, "estimated theta", "Case 2");
        assert_eq!(t, "Estimated theta (Case 2; drawn as Fig. 12(g)-(i))");
        assert_eq!(
            Numbering::Case1.name(Kind::Signals(1)).0,
            "fig12c-f",
            "Case 1's first change"
        );
        assert_eq!(Numbering::Other.name(Kind::Friction(2)).0, "friction-2");
        assert_eq!(Numbering::Other.case_name("case3"), "Case 3");
        assert_eq!(Numbering::Other.case_name("custom"), "custom");
    }
}
