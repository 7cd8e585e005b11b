//! The files of an identification folder (besides the figures and the page, which
//! `pilc-report` draws): `identified.json`, `nominal.toml`, `frf.csv`, `friction.csv` and the
//! raw samples of each experiment in the trial-CSV format.

use std::path::Path;

use super::{fit, IdentifyRun};
use crate::config::Config;
use crate::design::DesignSettings;
use crate::plant::PlantOverrides;
use crate::run_folder::{trial_csv, write_atomic, RunFolderError};

/// Columns of `frf.csv`: frequency, measured X/I (magnitude, phase, real, imaginary, standard
/// error) and the fitted ZOH model's magnitude and phase (empty without a fit).
pub const FRF_CSV_HEADER: [&str; 8] = [
    "f_Hz",
    "magnitude_m_per_A",
    "phase_deg",
    "re_m_per_A",
    "im_m_per_A",
    "std_m_per_A",
    "model_magnitude_m_per_A",
    "model_phase_deg",
];

/// Columns of `friction.csv`: time, position, current, the friction estimate
/// `T_f/K_T ~ i - m x_ddot - c x_dot` and the plant's own friction torque (NaN when it has no
/// such output).
pub const FRICTION_CSV_HEADER: [&str; 5] = ["t_s", "x_m", "i_A", "friction_A", "T_f_Nm"];

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunFolderError + '_ {
    move |source| RunFolderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn csv_bytes(header: &[&str], rows: impl Iterator<Item = Vec<f64>>) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut buf = zmij::Buffer::new();
    w.write_record(header).expect("in memory");
    for row in rows {
        let fields: Vec<String> = row
            .into_iter()
            .map(|v| {
                if v.is_finite() {
                    buf.format(v).to_string()
                } else if v.is_nan() {
                    String::new()
                } else {
                    v.to_string()
                }
            })
            .collect();
        w.write_record(&fields).expect("in memory");
    }
    w.into_inner().expect("in memory")
}

/// `nominal.toml`: `x_mu` and `[nominal]` identified, and the `[plant]`, `[truth]` and
/// `[design]` tables of the identification's config where it set them (the same plant at the
/// same Ts). `pilc run
/// --config` reads it; everything else keeps its Case 1 default. None until both experiments
/// have given their numbers.
pub fn nominal_toml(run: &IdentifyRun) -> Option<String> {
    let s = &run.summary;
    let nominal = s.nominal()?;
    let x_mu = s.x_mu_m?;
    // Written by hand to keep [nominal] in the order of (1); the tables carried over go
    // through the toml crate.
    let float = |v: f64| toml::Value::Float(v).to_string();
    let mut table = toml::Table::new();
    let config: &Config = &run.config;
    if config.plant != PlantOverrides::default() {
        table.insert(
            "plant".into(),
            toml::Value::try_from(&config.plant).expect("plant settings serialise"),
        );
    }
    if let Some(truth) = &config.truth {
        table.insert(
            "truth".into(),
            toml::Value::try_from(truth).expect("numbers serialise"),
        );
    }
    if config.design != DesignSettings::default() {
        table.insert(
            "design".into(),
            toml::Value::try_from(&config.design).expect("design settings serialise"),
        );
    }
    let given = |v: Option<f64>, name: &str| match v {
        Some(_) => format!("{name} as given in [identify]"),
        None => format!("{name} = 1 (not given in [identify])"),
    };
    let mut text = format!(
        "# The nominal model identified by pilc identify {} ({}) on\n# {}\n",
        s.pilc_version, s.started, s.plant.description
    );
    text.push_str(&format!(
        "# m = J/(R K_T) = {:.6e} A s^2/m, c = D/(R K_T) = {:.6e} A s/m, T_c/K_T = {:.6e} A,\n\
         # region 1 = {:.6e} m, x_mu = region 1 / 2.\n",
        s.m?, s.c?, s.coulomb?, s.x_region_m?
    ));
    text.push_str(&format!(
        "# {}, {}: the design uses only J/(R K_T) and D/(R K_T).\n\
         # Use: pilc run --config nominal.toml --fmu <the same FMU>\n\n",
        given(s.settings.k_t, "K_T"),
        given(s.settings.r, "R")
    ));
    text.push_str(&format!(
        "x_mu = {}\n# eq. (12) is also evaluated on the response measured here\n\
         measured_frf = \"identified.json\"\n\n[nominal]\nJ = {}\nD = {}\nK_T = {}\nR = {}\n",
        float(x_mu),
        float(nominal.j),
        float(nominal.d),
        float(nominal.k_t),
        float(nominal.r)
    ));
    if !table.is_empty() {
        text.push('\n');
        text.push_str(&toml::to_string(&table).expect("a table serialises"));
    }
    Some(text)
}

/// Writes the identification's files into `dir` (each atomically; `nominal.toml` only when it
/// is complete).
pub fn write_identification(dir: &Path, run: &IdentifyRun) -> Result<(), RunFolderError> {
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        write_atomic(&path, bytes).map_err(io(&path))
    };
    if let Some(rec) = &run.frf_record {
        write("frf_experiment.csv", &trial_csv(rec))?;
    }
    if let Some(rec) = &run.friction_record {
        write("friction_experiment.csv", &trial_csv(rec))?;
        if let Some(d) = &run.friction_estimate {
            let rows = (0..rec.len()).map(|k| vec![rec.t[k], rec.x[k], rec.i[k], d[k], rec.t_f[k]]);
            write("friction.csv", &csv_bytes(&FRICTION_CSV_HEADER, rows))?;
        }
    }
    if let Some(frf) = &run.summary.frf {
        let h = &frf.response;
        let model = frf
            .fit
            .as_ref()
            .map(|f| fit::zoh_response(f.m, f.c, run.summary.ts, &h.freq_hz));
        let rows = (0..h.len()).map(|l| {
            let v = h.value(l);
            let (mm, mp) = model.as_ref().map_or((f64::NAN, f64::NAN), |p| {
                (p[l].norm(), p[l].arg().to_degrees())
            });
            vec![
                h.freq_hz[l],
                v.norm(),
                v.arg().to_degrees(),
                v.re,
                v.im,
                h.std[l],
                mm,
                mp,
            ]
        });
        write("frf.csv", &csv_bytes(&FRF_CSV_HEADER, rows))?;
    }
    if let Some(text) = nominal_toml(run) {
        write("nominal.toml", text.as_bytes())?;
    }
    write("identified.json", run.summary.to_json().as_bytes())
}
