//! `index.html` of a sweep folder: what was run, the RMS error over the runs, the paper's
//! claims per run, the figures and the runs that failed.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use super::table::{median, SweepRow, SweepTable};
use crate::figures::method_label;
use crate::page::{esc, STYLE};
use crate::plot::Figure;
use crate::FIGURES_DIR;

/// A number with at most 6 significant digits, as written by hand (`0.0000125`, `3.2`).
fn short(v: f64) -> String {
    let v: f64 = format!("{v:.5e}").parse().unwrap_or(v);
    let (plain, sci) = (format!("{v}"), format!("{v:e}"));
    if sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

pub(super) fn page(t: &SweepTable, figs: &[Figure]) -> String {
    let r = &t.record;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8><meta name=viewport \
         content=\"width=device-width\"><title>pilc sweep</title><style>{STYLE}</style></head>\
         <body><h1>pilc sweep</h1>"
    );
    let shard = r.shard.map_or(String::new(), |s| {
        format!(" This folder is shard {s} of the sweep's {} runs.", r.runs)
    });
    let methods: Vec<&str> = r.methods.iter().map(|m| method_label(*m)).collect();
    let total = t.rows.iter().map(|x| x.run).collect::<BTreeSet<_>>().len();
    let _ = writeln!(
        out,
        "<p>{total} runs, each with {} ({}).{shard} Varied: {}.</p>",
        methods.join(", "),
        if methods.len() == 1 {
            "one method"
        } else {
            "every method on the same plant"
        },
        varied_text(t)
    );
    let _ = writeln!(
        out,
        "{}",
        if r.complete {
            "<p class=ok>Every run of this folder finished.</p>".to_string()
        } else {
            format!(
                "<p class=cut><b>Incomplete:</b> {} runs of this folder finished; \
                 <code>pilc sweep SPEC --out DIR --resume</code> goes on with the others.</p>",
                r.finished
            )
        }
    );
    summary_table(&mut out, t);
    claims_table(&mut out, t);
    for f in figs {
        let id = esc(&f.id);
        let _ = writeln!(
            out,
            "<figure id=\"{id}\"><img src=\"{FIGURES_DIR}/{id}.svg\" alt=\"{0}\" width={w} \
             height={h}><figcaption><b>{0}.</b> {1} (<a href=\"{FIGURES_DIR}/{id}.png\">PNG</a>, \
             <a href=\"{FIGURES_DIR}/{id}.svg\">SVG</a>)</figcaption></figure>",
            esc(&f.title),
            esc(&f.caption),
            w = f.size().0,
            h = f.size().1,
        );
    }
    failures(&mut out, t);
    let _ = writeln!(
        out,
        "<hr><p>Written by pilc {} from <a href=\"results.csv\">results.csv</a> and \
         <a href=\"sweep.json\">sweep.json</a> (sweep {}).</p></body></html>",
        esc(&r.pilc_version),
        esc(&r.fingerprint)
    );
    out
}

fn varied_text(t: &SweepTable) -> String {
    let each = t.record.varied.iter().enumerate().map(|(k, name)| {
        let l = t.levels(k);
        match (l.first(), l.last()) {
            (Some(a), Some(b)) if l.len() > 1 => format!(
                "<code>{}</code> ({} values from {} to {})",
                esc(name),
                l.len(),
                short(*a),
                short(*b)
            ),
            (Some(a), _) => format!("<code>{}</code> = {}", esc(name), short(*a)),
            _ => format!("<code>{}</code>", esc(name)),
        }
    });
    let v: Vec<String> = each.collect();
    if v.is_empty() {
        "nothing (one run of the base)".into()
    } else {
        v.join(", ")
    }
}

/// Median and worst RMS per method and reported trial.
fn summary_table(out: &mut String, t: &SweepTable) {
    let trials = &t.record.report_trials;
    let _ = write!(
        out,
        "<h2>RMS error over the runs [µm]</h2><div class=wide><table><tr><th class=l \
         rowspan=2>method</th><th rowspan=2>runs with a value</th>"
    );
    for j in trials {
        let _ = write!(out, "<th colspan=2>after trial {j}</th>");
    }
    let _ = write!(out, "</tr><tr>");
    for _ in trials {
        let _ = write!(out, "<th>median</th><th>worst (run)</th>");
    }
    let _ = writeln!(out, "</tr>");
    for &m in &t.record.methods {
        let rows: Vec<&SweepRow> = t.rows.iter().filter(|r| r.method == m).collect();
        let with = rows
            .iter()
            .filter(|r| r.rms.iter().any(Option::is_some))
            .count();
        let _ = write!(
            out,
            "<tr><td class=l>{}</td><td>{with}</td>",
            method_label(m)
        );
        for k in 0..trials.len() {
            let vals: Vec<(usize, f64)> = rows
                .iter()
                .filter_map(|r| Some((r.run, r.rms[k]?)))
                .collect();
            let med = median(vals.iter().map(|v| v.1).collect());
            let worst = vals.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
            match (med, worst) {
                (Some(md), Some((run, w))) => {
                    let _ = write!(
                        out,
                        "<td>{:.4}</td><td>{:.4} ({run})</td>",
                        md * 1e6,
                        w * 1e6
                    );
                }
                _ => {
                    let _ = write!(out, "<td>-</td><td>-</td>");
                }
            }
        }
        let _ = writeln!(out, "</tr>");
    }
    let _ = writeln!(out, "</table></div>");
}

/// In how many runs each of the paper's claims 1-3 holds (docs/protocol.md section 7).
fn claims_table(out: &mut String, t: &SweepTable) {
    const CLAIMS: [&str; 3] = [
        "Prop. P-ILC's RMS and max error at least 3x below Conv. P-ILC's, before the reference \
         change and at the last trial",
        "after the reference change Prop. P-ILC stays within 2x of its level before it, while \
         S-ILC's RMS grows at least 3x",
        "on the repeated reference (before the change) S-ILC is below Prop. P-ILC",
    ];
    // The claims are per run: the same in each of its rows.
    let mut per_run: BTreeMap<usize, [Option<bool>; 3]> = BTreeMap::new();
    for r in &t.rows {
        per_run.entry(r.run).or_insert(r.claims);
    }
    let _ = writeln!(
        out,
        "<h2>The paper's claims</h2><table><tr><th class=l>claim</th><th>holds</th><th>fails</th>\
         <th>cannot be judged</th></tr>"
    );
    for (k, text) in CLAIMS.iter().enumerate() {
        let count = |want: Option<bool>| per_run.values().filter(|c| c[k] == want).count();
        let _ = writeln!(
            out,
            "<tr><td class=l>{}. {}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            k + 1,
            esc(text),
            count(Some(true)),
            count(Some(false)),
            count(None)
        );
    }
    let _ = writeln!(
        out,
        "</table><p>Runs per claim (its thresholds: docs/protocol.md section 7). A claim cannot \
         be judged in a run without the methods or trials it compares.</p>"
    );
}

/// Every run that did not finish, with its error, and how many rows carry warnings.
fn failures(out: &mut String, t: &SweepTable) {
    // (run, status, error) -> methods
    let mut failed: BTreeMap<(usize, &str, &str), Vec<&str>> = BTreeMap::new();
    for r in t
        .rows
        .iter()
        .filter(|r| r.status != "ok" || !r.error.is_empty())
    {
        failed
            .entry((r.run, &r.status, &r.error))
            .or_default()
            .push(method_label(r.method));
    }
    let runs: BTreeSet<usize> = failed.keys().map(|k| k.0).collect();
    let _ = writeln!(out, "<h2 id=failed>Runs that failed</h2>");
    if failed.is_empty() {
        let _ = writeln!(out, "<p>None: every run finished.</p>");
    } else {
        let _ = write!(
            out,
            "<p>{} runs (their rows in results.csv have status <code>error</code>: never ran, \
             or <code>stopped</code>: cut short).</p><div class=wide><table><tr><th>run</th>",
            runs.len()
        );
        for name in &t.record.varied {
            let _ = write!(out, "<th>{}</th>", esc(name));
        }
        let _ = writeln!(
            out,
            "<th class=l>methods</th><th class=l>status</th><th class=l>error</th></tr>"
        );
        for ((run, status, error), methods) in &failed {
            let values = t.rows.iter().find(|r| r.run == *run).map(|r| &r.values);
            let _ = write!(out, "<tr><td>{run}</td>");
            for v in values.into_iter().flatten() {
                let _ = write!(out, "<td>{}</td>", short(*v));
            }
            let methods = if methods.len() == t.record.methods.len() {
                "all".to_string()
            } else {
                methods.join(", ")
            };
            let _ = writeln!(
                out,
                "<td class=l>{}</td><td class=l>{}</td><td class=l>{}</td></tr>",
                esc(&methods),
                esc(status),
                esc(error)
            );
        }
        let _ = writeln!(out, "</table></div>");
    }
    let warned = t.rows.iter().filter(|r| r.warnings > 0).count();
    if warned > 0 {
        let _ = writeln!(
            out,
            "<p>{warned} rows carry warnings (column <code>warnings</code> of results.csv: \
             how many the estimator and the run gave).</p>"
        );
    }
}
