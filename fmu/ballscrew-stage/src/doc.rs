//! The stage's part of documentation/index.html: equations and friction models. The header,
//! the variable table and the capabilities come from the glue ([`fmu_export::doc`]).

use fmu_export::doc::esc;

use crate::stage::FRICTION_TYPE;

/// Every master this FMU was run against, with the test that runs it (paths in the repository):
/// (master, FMI version, what the test shows, test). The README lists the same (a test checks).
pub const MASTERS: [(&str, &str, &str, &str); 6] = [
    (
        "fmpy 0.3.32",
        "2.0",
        "validate_fmu; simulate_fmu against the plant, the FMI Cross-Check kit, FMU states",
        "tests/python/test_simulate.py",
    ),
    (
        "fmpy 0.3.32",
        "3.0",
        "validate_fmu; FMI 3.0 simulation equals the FMI 2.0 one; bad input gets fmi3Error",
        "tests/python/test_fmi3.py",
    ),
    (
        "fmi-sim 0.7 (rust-fmi)",
        "2.0",
        "the Cross-Check kit; friction_model set with --init-values",
        "tests/python/test_fmi_sim.py",
    ),
    (
        "the fmi crate 0.8 (rust-fmi)",
        "2.0",
        "every output bit for bit the plant's; parameters, reset, FMU states",
        "tests/tests/it/fmi_importer.rs",
    ),
    (
        "libcosim (libcosimpy 0.0.6)",
        "2.0",
        "friction_model set as an Integer; friction off and 1 A give the closed form to 1e-12 m",
        "tests/python/test_libcosim.py",
    ),
    (
        "its own C ABI (libloading), fuzzed",
        "2.0",
        "state machine, NULL, NaN, wrong GUID, threads; 3000 random call sequences",
        "tests/tests/it/c_abi.rs",
    ),
];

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
    let masters: String = MASTERS
        .iter()
        .map(|(master, fmi, what, test)| {
            format!(
                "<tr><td>{}</td><td>{fmi}</td><td>{}</td><td><code>{test}</code></td></tr>\n",
                esc(master),
                esc(what)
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
<h2>Experiment-like effects (all off by default)</h2>
<p><b>Two-inertia drive train</b> (<code>f_res</code> &gt; 0): J_m dw_m/dt = K_T i - T_k,
J_l dw/dt = T_k - D w - T_f(th) - T_ext, T_k = k (th_m - th) + c (w_m - w), J_l = J - J_m,
k = w_r^2 J_red, c = 2 zeta_res w_r J_red, w_r = 2 pi f_res, J_red = J_m J_l / J: the current
on the motor side, friction, D, T_ext and the encoder on the table side.
<b>Encoder</b>: x = q_enc round(x_true / q_enc). <b>Current noise</b>: one sample of
N(0, noise_std^2) per doStep added to i, from ChaCha8 seeded with <code>noise_seed</code>; its
position is part of the FMU state. <b>Coulomb ripple</b>: T_f times
1 + ripple_amplitude sin(2 pi x_true / ripple_wavelength).</p>
<p>Parameters marked (&gt; 0) must be strictly positive: a value &lt;= 0 is rejected with
fmi2Error. <code>T_c</code> may be 0: the axis is then frictionless whatever the law.</p>
<h2>Masters it was run against</h2>
<table>
<tr><th>master</th><th>FMI</th><th>what the test shows</th><th>test</th></tr>
{masters}</table>
<p>The library is built for glibc 2.17 (x86_64 Linux from RHEL/CentOS 7 on):
<code>tests/tests/it/glibc.rs</code> reads the newest GLIBC_ version it needs.</p>"#
    );
    fmu_export::doc::index_html::<crate::Stage>(&model, true)
}
