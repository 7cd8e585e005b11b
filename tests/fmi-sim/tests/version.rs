//! The binary is fmi-sim at the version the cross-tool tests were checked with.
#![allow(missing_docs)]

#[test]
fn reports_the_pinned_fmi_sim_version() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fmi-sim"))
        .arg("--version")
        .output()
        .expect("run fmi-sim");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("fmi-sim 0.7.0"),
        "{out:?}"
    );
}
