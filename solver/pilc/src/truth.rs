//! What P-ILC's theta means physically for a ball-screw stage (eq. 19): the feedforward
//! `f = J/(R K_T) r_ddot + D/(R K_T) r_dot + T_c/K_T b_rf`. The one place where plant
//! parameters become the true theta.

use crate::plant::Parameters;

/// The plant parameters the true theta is made of, by their FMU names.
pub const PARAMETERS: [&str; 5] = ["J", "D", "K_T", "R", "T_c"];

/// `[J/(R K_T), D/(R K_T), T_c/K_T]` [A s^2/m, A s/m, A].
pub fn theta(j: f64, d: f64, k_t: f64, r: f64, t_c: f64) -> [f64; 3] {
    [j / (r * k_t), d / (r * k_t), t_c / k_t]
}

/// The true theta of a plant that reports J, D, K_T, R and T_c; None when any is missing.
pub fn theta_true(parameters: &Parameters) -> Option<[f64; 3]> {
    let [j, d, k_t, r, t_c] = PARAMETERS.map(|name| parameters.get(name).copied());
    Some(theta(j?, d?, k_t?, r?, t_c?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn protocol_defaults_and_missing_parameters() {
        let mut p: Parameters = [("J", 0.015), ("D", 0.1), ("K_T", 0.715), ("R", 1.91e-3)]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        assert_eq!(theta_true(&p), None, "T_c missing");
        p.insert("T_c".into(), 3.2);
        let th = theta_true(&p).unwrap();
        // docs/protocol.md: [10.984, 73.225, 4.4755] to the digits quoted.
        for (got, want, tol) in [
            (th[0], 10.984, 1e-3),
            (th[1], 73.225, 1e-3),
            (th[2], 4.4755, 1e-4),
        ] {
            assert!((got - want).abs() < tol, "{got} vs {want}");
        }
    }
}
