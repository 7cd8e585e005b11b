//! documentation/index.html, generated from the variable table.

use crate::fmi2::vars::{Kind, Variable};
use crate::fmi2::xml::real;
use crate::fmi2::Model;
use crate::stage::{Stage, FRICTION_TYPE};

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn row(v: &Variable<Stage>, fresh: &Stage) -> String {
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
        Kind::Enumeration {
            declared_type, get, ..
        } => (
            *declared_type,
            "",
            v.has_start().then(|| get(fresh).to_string()),
            None,
            None,
        ),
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
        esc(v.description),
    ];
    let cells: String = cells.iter().map(|c| format!("<td>{c}</td>")).collect();
    format!("<tr>{cells}</tr>\n")
}

/// The complete HTML page.
pub fn index_html() -> String {
    let fresh = Stage::new();
    let rows: String = Stage::variables().iter().map(|v| row(v, &fresh)).collect();
    let items: String = FRICTION_TYPE[0]
        .items
        .iter()
        .map(|i| {
            format!(
                "<li><code>{}</code> = {}: {}</li>\n",
                i.name,
                i.value,
                esc(i.description)
            )
        })
        .collect();
    let e = &Stage::INFO.experiment;
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{id}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}
table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px}}</style></head>
<body>
<h1>{id}</h1>
<p>{desc}</p>
<p>FMI 2.0 Co-Simulation, GUID <code>{guid}</code>. Default experiment: {t0} s to {t1} s,
step {h} s.</p>
<h2>Equations</h2>
<pre>
J dw/dt = K_T i - D w - T_f - T_ext        dth/dt = w
x = R th                                   v = R w
</pre>
<p>Inputs are held constant over each communication step (zero-order hold); the FMU integrates
exactly to the end of the step (internal steps of at most <code>max_substep</code>) and the
outputs are those at the new time. Outputs do not depend directly on the inputs. Every trial
starts from th = 0, w = 0, T_f = 0.</p>
<h2>Friction models (<code>friction_model</code>)</h2>
<ul>
{items}</ul>
<p><b>dahl</b>: dT_f/dth = sigma (1 - T_f/T_c sign(dth/dt)), sigma = T_c ln(40) / (x_region/R):
after a reversal from -T_c, T_f = T_c (1 - 2 exp(-sigma |dth| / T_c)), within 5 % of +-T_c after
x_region of stage travel. Rate-independent, integrated exactly in displacement.</p>
<p><b>approx</b>: elasto-plastic element of stiffness 2 T_c R / x_mu saturating at +-T_c, holding
its value at rest: T_f = clamp(T_f_rev + 2 T_c R / x_mu (th - th_rev), -T_c, T_c) on each
monotone branch.</p>
<p><b>none</b>: T_f = 0.</p>
<h2>Variables</h2>
<table>
<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>initial</th><th>type</th>
<th>start</th><th>unit</th><th>min</th><th>max</th><th>description</th></tr>
{rows}</table>
<p>Parameters marked (&gt; 0) must be strictly positive: a value &lt;= 0 is rejected with
fmi2Error. Fixed parameters can be set only before fmi2ExitInitializationMode.</p>
<h2>Capabilities</h2>
<p>Variable communication step size; FMU state get/set/serialize (versioned format);
fmi2Reset returns to start values. Not supported: model exchange, input derivatives,
fmi2CancelStep (fmi2DoStep is synchronous).</p>
</body>
</html>
"#,
        id = crate::MODEL_IDENTIFIER,
        desc = esc(Stage::INFO.description),
        guid = crate::GUID,
        t0 = real(e.start_time),
        t1 = real(e.stop_time),
        h = real(e.step_size),
    )
}
