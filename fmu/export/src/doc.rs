//! `documentation/index.html` of an FMU: the model's own text (equations, modes) between a
//! generated header and the variable table, both taken from the [`Model`]'s table.

use crate::model::vars::{enum_alias_name, Kind, Variable};
use crate::model::Model;
use crate::xml::{real, switch_description};

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn row<M: Model>(v: &Variable<M>, fresh: &M) -> String {
    let mut description = esc(v.description);
    let (ty, unit, start, min, max) = match &v.kind {
        Kind::Real {
            unit,
            min,
            max,
            get,
            ..
        } => (
            "Real",
            unit.unwrap_or(""),
            v.has_start().then(|| real(get(fresh))),
            min.map(real),
            max.map(real),
        ),
        Kind::Switch {
            declared_type, get, ..
        } => {
            let (lo, hi) = M::INFO.enum_type(declared_type).range();
            description = format!(
                "{}; FMI 2.0: Integer, and <code>{}</code> its Enumeration alias \
                 ({}, read-only); FMI 3.0: Enumeration",
                esc(&switch_description(v, declared_type)),
                esc(&enum_alias_name(v.name)),
                esc(declared_type)
            );
            (
                "Integer",
                "",
                v.has_start().then(|| get(fresh).to_string()),
                Some(lo.to_string()),
                Some(hi.to_string()),
            )
        }
    };
    let initial = v.initial.map(|i| i.as_str()).unwrap_or("");
    let cells = [
        format!("<code>{}</code>", esc(v.name)),
        v.vr.to_string(),
        v.causality.as_str().into(),
        v.variability.as_str().into(),
        initial.into(),
        esc(ty),
        start.unwrap_or_default(),
        esc(unit),
        min.unwrap_or_default(),
        max.unwrap_or_default(),
        description,
    ];
    let cells: String = cells.iter().map(|c| format!("<td>{c}</td>")).collect();
    format!("<tr>{cells}</tr>\n")
}

/// The whole page: `model_html` (trusted HTML written by the model crate) after the header,
/// then the variable table and the capabilities of the glue. `fmi3`: the library also exports
/// FMI 3.0 ([`crate::export_fmi3!`]), and the page serves both FMUs.
pub fn index_html<M: Model>(model_html: &str, fmi3: bool) -> String {
    let versions = if fmi3 {
        "FMI 2.0 and FMI 3.0 Co-Simulation (one library in both FMUs), GUID and \
         instantiationToken"
    } else {
        "FMI 2.0 Co-Simulation, GUID"
    };
    let fresh = M::new();
    let rows: String = M::variables().iter().map(|v| row(v, &fresh)).collect();
    let e = &M::INFO.experiment;
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{id}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}
table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px}}</style></head>
<body>
<h1>{id}</h1>
<p>{desc}</p>
<p>{versions} <code>{guid}</code>. Default experiment: {t0} s to {t1} s,
step {h} s.</p>
{model_html}
<h2>Variables</h2>
<table>
<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>initial</th><th>type</th>
<th>start</th><th>unit</th><th>min</th><th>max</th><th>description</th></tr>
{rows}</table>
<p>Fixed parameters can be set only before initialization ends; a value the model rejects
gets fmi2Error (fmi3Error) with a log message naming the variable. In FMI 3.0 a Real is a
Float64, a switch an Enumeration (fmi3Get/SetInt64), and <code>time</code> is the independent
variable.</p>
<h2>Capabilities</h2>
<p>Variable communication step size; FMU state get/set/serialize (versioned format); reset
returns to start values. Not supported: model exchange, input and output derivatives,
fmi2CancelStep (fmi2DoStep is synchronous); in FMI 3.0 also event mode, clocks,
intermediate update, early return and scheduled execution.</p>
</body>
</html>
"#,
        id = M::MODEL_IDENTIFIER,
        desc = esc(M::INFO.description),
        guid = M::GUID,
        t0 = real(e.start_time),
        t1 = real(e.stop_time),
        h = real(e.step_size),
    )
}
