//! The stage's part of documentation/index.html: equations and friction models. The header,
//! the variable table and the capabilities come from the glue ([`fmu_export::doc`]).

use fmu_export::doc::esc;

use crate::stage::FRICTION_TYPE;

/// The complete HTML page.
pub fn index_html() -> String {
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
    let model = format!(
        r#"<h2>Equations</h2>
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
<p>Parameters marked (&gt; 0) must be strictly positive: a value &lt;= 0 is rejected with
fmi2Error.</p>"#
    );
    fmu_export::doc::index_html::<crate::Stage>(&model)
}
