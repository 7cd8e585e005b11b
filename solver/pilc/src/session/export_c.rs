//! `pilc export --c`: the learned P-ILC feedforward as C99 for a real-time controller, for any
//! `[bases]` list. `f[k]` from `r[k]`, `r_dot[k]`, `r_ddot[k]` (and, when the list has them, the
//! jerk, the snap and the user columns, inputs as the trajectory generator gives them) in
//! constant time, causally, without allocation; the state of b_rf (eq. 18) is a small struct
//! shared by every b_rf-based term. The arithmetic is that of `BasisFn::column` and
//! `basis::feedforward`, operation for operation, so a compiler that does not contract
//! multiply-adds (ISO C modes, e.g. `gcc -std=c99`) reproduces `pilc feedforward` to the last
//! bit. No library call, except sin and cos for the periodic terms.

use sha2::{Digest, Sha256};

use crate::basis::{BasisFn, BasisSet, REST_REL_TOL};
use crate::method::Method;

/// The C header's file name.
pub const C_HEADER_FILE: &str = "pilc_feedforward.h";
/// The C source's file name.
pub const C_SOURCE_FILE: &str = "pilc_feedforward.c";

/// What goes into the C files.
#[derive(Clone, Debug)]
pub struct CExport<'a> {
    /// A P-ILC method.
    pub method: Method,
    /// Its basis functions (the session's `[bases]` list).
    pub bases: &'a BasisSet,
    /// The learned theta, one per basis function.
    pub theta: &'a [f64],
    /// The global slope width of b_rf \[m\] (a b_rf entry without its own x_mu uses it).
    pub x_mu: f64,
    /// One line saying where the numbers come from (session, trial), for the comment.
    pub provenance: String,
}

/// An argument of `pilc_ff_step` beyond r, r_dot, r_ddot: its C name and what it is.
struct Input {
    name: String,
    doc: String,
}

impl CExport<'_> {
    /// Identifies this export: the header and the source must carry the same one.
    fn id(&self) -> String {
        let mut h = Sha256::new();
        h.update(self.method.name().as_bytes());
        h.update(self.bases.describe().as_bytes());
        for v in self.theta.iter().chain([&self.x_mu]) {
            h.update(v.to_bits().to_le_bytes());
        }
        h.update(self.provenance.as_bytes());
        let d = h.finalize();
        format!("0x{:02x}{:02x}{:02x}{:02x}UL", d[0], d[1], d[2], d[3])
    }

    fn functions(&self) -> &[BasisFn] {
        self.bases.functions()
    }

    /// True when a periodic term needs sin or cos, or b_dahl exp, of the C library.
    fn uses_math(&self) -> bool {
        self.functions().iter().any(|f| {
            matches!(
                f,
                BasisFn::BRfSin { .. } | BasisFn::BRfCos { .. } | BasisFn::BDahl { .. }
            )
        })
    }

    /// The arguments of `pilc_ff_step` after r, r_dot, r_ddot: jerk, snap, then each user
    /// column once, in list order.
    fn extra_inputs(&self) -> Vec<Input> {
        let mut out: Vec<Input> = Vec::new();
        let mut add = |name: String, doc: String| {
            if !out.iter().any(|i| i.name == name) {
                out.push(Input { name, doc });
            }
        };
        for f in self.functions() {
            match f {
                BasisFn::RDddot => add("r_dddot".into(), "jerk [m/s^3]".into()),
                BasisFn::RDdddot => add("r_ddddot".into(), "snap [m/s^4]".into()),
                _ => {}
            }
        }
        for f in self.functions() {
            if let BasisFn::Column { name } = f {
                add(column_arg(name), format!("the reference's column `{name}`"));
            }
        }
        out
    }

    /// `, double r_dddot, double col_load`.
    fn extra_params(&self) -> String {
        self.extra_inputs()
            .iter()
            .map(|i| format!(", double {}", i.name))
            .collect()
    }

    /// The expression of term k (theta_k times its function).
    fn term(&self, k: usize, f: &BasisFn) -> String {
        let th = format!("PILC_FF_THETA_{}", k + 1);
        let level = || format!("pilc_ff_level(s, sign, PILC_FF_X_MU_{})", k + 1);
        let wave = |w: &str| {
            format!(
                "({} * {w}(PILC_FF_TAU * r / PILC_FF_LAMBDA_{})) * {th}",
                level(),
                k + 1
            )
        };
        match f {
            BasisFn::RDdot => format!("r_ddot * {th}"),
            BasisFn::RDot => format!("r_dot * {th}"),
            BasisFn::BRf { .. } => format!("{} * {th}", level()),
            BasisFn::BDahl { .. } => format!(
                "pilc_ff_dahl(s, sign, PILC_FF_X_E_{0}, PILC_FF_X_0_{0}) * {th}",
                k + 1
            ),
            BasisFn::RDddot => format!("r_dddot * {th}"),
            BasisFn::RDdddot => format!("r_ddddot * {th}"),
            BasisFn::SignRDot => format!("sign * {th}"),
            BasisFn::BRfSin { .. } => wave("sin"),
            BasisFn::BRfCos { .. } => wave("cos"),
            BasisFn::Column { name } => format!("{} * {th}", column_arg(name)),
        }
    }
}

/// The C argument of a user column: `col_` and its name with every other character than
/// ASCII letters and digits as `_`.
fn column_arg(name: &str) -> String {
    let id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    format!("col_{id}")
}

/// A double as a C literal that reads back as the same double (shortest round trip).
fn lit(v: f64) -> String {
    assert!(v.is_finite(), "C literals of finite values only");
    zmij::Buffer::new().format(v).to_string()
}

/// `pilc_feedforward.h`.
pub fn c_header(e: &CExport) -> String {
    let b = e.bases;
    let mut defines = String::new();
    let names = b.parameter_names();
    let units = b.parameter_units();
    for (k, (((name, unit), th), f)) in names
        .iter()
        .zip(&units)
        .zip(e.theta)
        .zip(b.functions())
        .enumerate()
    {
        defines += &format!(
            "#define PILC_FF_THETA_{} {}  /* {name} [{unit}]: {} */\n",
            k + 1,
            lit(*th),
            f.fn_name()
        );
    }
    for (k, f) in b.functions().iter().enumerate() {
        if let BasisFn::BRf { .. } | BasisFn::BRfSin { .. } | BasisFn::BRfCos { .. } = f {
            defines += &format!(
                "#define PILC_FF_X_MU_{} {}  /* slope width of term {}'s b_rf [m] */\n",
                k + 1,
                lit(f.x_mu_or(e.x_mu)),
                k + 1
            );
        }
        if let BasisFn::BDahl { .. } = f {
            let (x_e, x_0) = crate::basis::dahl_constants(f.x_region_or(e.x_mu));
            defines += &format!(
                "#define PILC_FF_X_E_{0} {1}  /* term {0}'s b_dahl: x_region / ln 40 [m] */\n\
                 #define PILC_FF_X_0_{0} {2}  /* its travel before the first reversal: x_e ln 2 [m] */\n",
                k + 1,
                lit(x_e),
                lit(x_0)
            );
        }
        if let BasisFn::BRfSin { lambda, .. } | BasisFn::BRfCos { lambda, .. } = f {
            defines += &format!(
                "#define PILC_FF_LAMBDA_{} {}  /* period in r of term {} [m] */\n",
                k + 1,
                lit(*lambda),
                k + 1
            );
        }
    }
    let formula = b
        .functions()
        .iter()
        .enumerate()
        .map(|(k, f)| format!("THETA_{} {}[k]", k + 1, f.fn_name()))
        .collect::<Vec<_>>()
        .join(" + ");
    let extra = e.extra_inputs();
    let extra_doc: String = extra
        .iter()
        .map(|i| format!(", {} {}", i.name, i.doc))
        .collect();
    let extra_call: String = extra.iter().map(|i| format!(", {}[k]", i.name)).collect();
    let math = if e.uses_math() {
        "Dependency-free C99 but for sin, cos and exp of the C library (link with -lm); no allocation,\n \
         * constant time per sample. Equal to pilc's to the last bit where both use the same libm."
    } else {
        "Dependency-free C99: no library call, no allocation, constant time per sample."
    };
    format!(
        r#"/* {C_HEADER_FILE}: the feedforward current learned by pilc ({method}: {list}).
 * Generated by pilc {version} (`pilc export --c`) from {provenance}.
 * {math}
 *
 *   f[k] = {formula}   [A]
 *
 * b_rf[k] = s[k] min(2 x_r[k] / x_mu - 1, 1), with s[k] the sign of r_dot[k] (0 at rest:
 * |r_dot[k]| <= rest_speed) and x_r[k] the travel since the last reversal of the motion (before
 * the first: x_mu/2 + |r[k] - r[0]|); sign_r_dot[k] = s[k]; b_rf_sin[k] = b_rf[k]
 * sin(2 pi r[k] / lambda), b_rf_cos likewise; b_dahl[k] = s[k] (1 - 2 exp(-x_r[k] / x_e)) with
 * x_e = x_region / ln 40 (before the first reversal x_r = x_e ln 2 + |r[k] - r[0]|). pilc counts r_dot as rest where |r_dot| <= 1e-12
 * times the motion's peak |r_dot|: pass rest_speed = PILC_FF_REST_REL_TOL * peak speed to
 * reproduce `pilc feedforward` exactly, or a standstill threshold of the drive. The reference's
 * derivatives (and user columns) are inputs, as the trajectory generator gives them.
 *
 * Use, once per motion (one trial: the state starts at its first sample):
 *     pilc_ff_state ff;
 *     pilc_ff_init(&ff, PILC_FF_REST_REL_TOL * peak_speed);
 *     each sample k:  i[k] = u_feedback[k] + pilc_ff_step(&ff, r[k], r_dot[k], r_ddot[k]{extra_call});
 * Compiled without contracted multiply-adds (an ISO C mode such as -std=c99, no -ffast-math),
 * the result equals pilc's to the last bit.
 */
#ifndef PILC_FEEDFORWARD_H
#define PILC_FEEDFORWARD_H

#ifdef __cplusplus
extern "C" {{
#endif

/* Identifies this export: {C_SOURCE_FILE} refuses to compile with a header of another. */
#define PILC_FF_EXPORT_ID {id}

#define PILC_FF_N_THETA {n}
{defines}#define PILC_FF_X_MU {x_mu}  /* slope width of pilc_ff_b_rf [m] */
#define PILC_FF_REST_REL_TOL {rest}  /* pilc's rest threshold, relative to the peak |r_dot| */

/* The causal state of b_rf. */
typedef struct pilc_ff_state {{
    double rest_speed; /* |r_dot| at or below this is rest [m/s] */
    double origin;     /* r[0] before the first reversal, then r at the sample before the last [m] */
    double r_prev;     /* r of the previous sample [m] */
    double travel;     /* |r - origin| at the last sample [m] */
    int direction;     /* sign of the last nonzero r_dot: -1 or +1; 0 before any motion */
    int reversed;      /* 1 once the motion has reversed */
    int started;       /* 1 once the first sample has been seen */
}} pilc_ff_state;

/* Starts a motion. rest_speed >= 0 [m/s] (a negative value counts as 0). */
void pilc_ff_init(pilc_ff_state *s, double rest_speed);

/* b_rf[k] with PILC_FF_X_MU (dimensionless, in [-1, 1]) for the next sample; advances the state. */
double pilc_ff_b_rf(pilc_ff_state *s, double r, double r_dot);

/* f[k] [A] for the next sample from r [m], r_dot [m/s], r_ddot [m/s^2]{extra_doc}; advances the state. */
double pilc_ff_step(pilc_ff_state *s, double r, double r_dot, double r_ddot{extra_params});

#ifdef __cplusplus
}}
#endif

#endif /* PILC_FEEDFORWARD_H */
"#,
        method = e.method.name(),
        list = b.describe(),
        version = env!("CARGO_PKG_VERSION"),
        provenance = e.provenance.replace("*/", "* /"),
        id = e.id(),
        n = b.len(),
        x_mu = lit(e.x_mu),
        rest = lit(REST_REL_TOL),
        extra_params = e.extra_params(),
    )
}

/// `pilc_feedforward.c`.
pub fn c_source(e: &CExport) -> String {
    let fns = e.functions();
    let used = |f: fn(&BasisFn) -> bool| fns.iter().any(f);
    let mut unused = String::new();
    for (name, is_used) in [
        (
            "r",
            used(|f| matches!(f, BasisFn::BRfSin { .. } | BasisFn::BRfCos { .. })),
        ),
        ("r_dot", used(|f| matches!(f, BasisFn::RDot))),
        ("r_ddot", used(|f| matches!(f, BasisFn::RDdot))),
    ] {
        if !is_used {
            unused += &format!("    (void){name};\n");
        }
    }
    let needs_sign = used(|f| f.is_friction());
    let track = if needs_sign {
        "    double sign = pilc_ff_track(s, r, r_dot);\n"
    } else {
        "    (void)pilc_ff_track(s, r, r_dot); /* kept in step for a later switch of method */\n"
    };
    let terms: Vec<String> = fns.iter().enumerate().map(|(k, f)| e.term(k, f)).collect();
    let step_body = format!("{unused}{track}    return {};", terms.join("\n        + "));
    let math: &str = if e.uses_math() {
        &format!(
            "#include <math.h>\n\n/* 2 pi, as pilc's std::f64::consts::TAU. */\n#define PILC_FF_TAU {}\n",
            lit(std::f64::consts::TAU)
        )
    } else {
        ""
    };
    format!(
        r#"/* {C_SOURCE_FILE}: see {C_HEADER_FILE}. Generated by pilc {version}. */
#include "{C_HEADER_FILE}"
{math}
#if PILC_FF_EXPORT_ID != {id}
#error "pilc_feedforward.c and pilc_feedforward.h come from different exports: export both again"
#endif

void pilc_ff_init(pilc_ff_state *s, double rest_speed)
{{
    s->rest_speed = rest_speed > 0.0 ? rest_speed : 0.0;
    s->origin = 0.0;
    s->r_prev = 0.0;
    s->travel = 0.0;
    s->direction = 0;
    s->reversed = 0;
    s->started = 0;
}}

/* Advances the state by one sample; returns the sign of r_dot (0 at rest). */
static double pilc_ff_track(pilc_ff_state *s, double r, double r_dot)
{{
    double speed = r_dot < 0.0 ? -r_dot : r_dot;
    double sign = speed <= s->rest_speed ? 0.0 : (r_dot > 0.0 ? 1.0 : -1.0);
    double d;
    if (!s->started) {{
        s->origin = r;
        s->r_prev = r;
        s->started = 1;
    }}
    if (sign != 0.0) {{
        int dir = sign > 0.0 ? 1 : -1;
        if (s->direction != 0 && dir != s->direction) {{
            /* A reversal: the travel counts from the sample before it. */
            s->origin = s->r_prev;
            s->reversed = 1;
        }}
        s->direction = dir;
    }}
    s->r_prev = r;
    d = r - s->origin;
    if (d < 0.0) {{
        d = -d;
    }}
    s->travel = d;
    return sign;
}}

/* b_rf of the tracked sample for the slope width x_mu. */
static double pilc_ff_level(const pilc_ff_state *s, double sign, double x_mu)
{{
    double x_r = s->reversed ? s->travel : 0.5 * x_mu + s->travel;
    double level = 2.0 * x_r / x_mu - 1.0;
    if (level > 1.0) {{
        level = 1.0;
    }}
    return sign * level;
}}

{dahl}double pilc_ff_b_rf(pilc_ff_state *s, double r, double r_dot)
{{
    double sign = pilc_ff_track(s, r, r_dot);
    return pilc_ff_level(s, sign, PILC_FF_X_MU);
}}

double pilc_ff_step(pilc_ff_state *s, double r, double r_dot, double r_ddot{extra_params})
{{
{step_body}
}}
"#,
        version = env!("CARGO_PKG_VERSION"),
        id = e.id(),
        extra_params = e.extra_params(),
        dahl = if used(|f| matches!(f, BasisFn::BDahl { .. })) {
            DAHL_C
        } else {
            ""
        },
    )
}

/// b_dahl in C, in the operations of `basis::b_dahl`.
const DAHL_C: &str =
    "/* b_dahl of the tracked sample for x_e = x_region / ln 40 and x_0 = x_e ln 2. */
static double pilc_ff_dahl(const pilc_ff_state *s, double sign, double x_e, double x_0)
{
    double x_r = s->reversed ? s->travel : x_0 + s->travel;
    return sign * (1.0 - 2.0 * exp(-x_r / x_e));
}

";

#[cfg(test)]
mod tests {
    use super::*;

    fn export(method: Method, theta: &[f64]) -> (String, String) {
        let bases = match method {
            Method::PropPilc => BasisSet::proposed(),
            _ => BasisSet::conventional(),
        };
        let e = CExport {
            method,
            bases: &bases,
            theta,
            x_mu: 5e-6,
            provenance: "a test".into(),
        };
        (c_header(&e), c_source(&e))
    }

    #[test]
    fn numbers_round_trip_and_ids_match() {
        let theta = [12.135_912_345_678_9, 79.2237, 1.0 / 3.0];
        let (h, c) = export(Method::PropPilc, &theta);
        for (k, th) in theta.iter().enumerate() {
            let line = h
                .lines()
                .find(|l| l.starts_with(&format!("#define PILC_FF_THETA_{} ", k + 1)))
                .unwrap();
            let v: f64 = line.split_whitespace().nth(2).unwrap().parse().unwrap();
            assert_eq!(v.to_bits(), th.to_bits(), "{line}");
        }
        let id = |text: &str, prefix: &str| {
            let line = text.lines().find(|l| l.starts_with(prefix)).unwrap();
            line.split_whitespace().last().unwrap().to_string()
        };
        assert_eq!(
            id(&h, "#define PILC_FF_EXPORT_ID"),
            id(&c, "#if PILC_FF_EXPORT_ID")
        );
        let (h2, _) = export(Method::PropPilc, &[theta[0], theta[1], 0.5]);
        assert_ne!(
            id(&h, "#define PILC_FF_EXPORT_ID"),
            id(&h2, "#define PILC_FF_EXPORT_ID")
        );
        assert!(!c.contains("malloc") && !c.contains("<math.h>"));
        let (h, c) = export(Method::ConvPilc, &theta[..2]);
        assert!(h.contains("#define PILC_FF_N_THETA 2") && !h.contains("THETA_3"));
        assert!(!c.contains("THETA_3"));
    }
}
