//! The packaged FMU driven by another tool's importer, the `fmi` crate 0.8 (rust-fmi), against
//! `ballscrew_model::Plant` advanced with the same inputs.
//!
//! Tolerance: none. The FMU and the reference call the same `Plant::advance` with the same
//! arguments (the input held over the step, h = 1e-3 passed through unchanged), so every output
//! must agree bit for bit; any difference means the FMU computes something else.

use ballscrew_model::{FrictionModel, Params};
use cross_tests::{
    assert_bitwise_eq, assert_moves_and_reverses, import_fmu, params, reference, t_k, Drive,
    Sample, Vrs, H, N,
};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariableElement, Variability};
use fmi::traits::{FmiImport, FmiStatus};

fn vrs_of(import: &Fmi2Import) -> Vrs {
    Vrs::from_md(import.model_description())
}

fn init(inst: &mut InstanceCS) {
    Common::setup_experiment(inst, None, 0.0, Some(3.0)).expect("setup_experiment");
    Common::enter_initialization_mode(inst).expect("enter_initialization_mode");
    Common::exit_initialization_mode(inst).expect("exit_initialization_mode");
}

fn outputs(inst: &mut InstanceCS, vrs: &Vrs) -> Sample {
    let mut v = [0.0; 3];
    Common::get_real(inst, &vrs.outputs(), &mut v).expect("get_real outputs");
    Sample::from_array(v)
}

/// Steps k0..k1 (t = k Ts, h = Ts) with the inputs of `drive`: the outputs after each step.
fn run(inst: &mut InstanceCS, vrs: &Vrs, drive: Drive, k0: usize, k1: usize) -> Vec<Sample> {
    (k0..k1)
        .map(|k| {
            Common::set_real(inst, &[vrs.i, vrs.t_ext], &[drive.i(k), drive.t_ext(k)])
                .expect("set_real inputs");
            inst.do_step(t_k(k), H, true)
                .unwrap_or_else(|e| panic!("do_step at k = {k}: {e}"));
            outputs(inst, vrs)
        })
        .collect()
}

/// Samples 0..=n from a freshly initialised instance.
fn trajectory(inst: &mut InstanceCS, vrs: &Vrs, drive: Drive, n: usize) -> Vec<Sample> {
    let mut out = vec![outputs(inst, vrs)];
    out.extend(run(inst, vrs, drive, 0, n));
    out
}

#[test]
fn model_description_as_specified() {
    let import = import_fmu();
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    assert!(!md.guid.is_empty(), "empty GUID");
    let cs = md.co_simulation.as_ref().expect("no <CoSimulation>");
    assert_eq!(cs.model_identifier, "BallScrewStage");
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    let de = md
        .default_experiment
        .as_ref()
        .expect("no <DefaultExperiment>");
    assert_eq!(de.start_time, Some(0.0));
    assert_eq!(de.stop_time, Some(3.0));
    assert_eq!(de.step_size, Some(1e-3));

    let var = |name: &str| md.model_variable_by_name(name).unwrap();
    for name in ["i", "T_ext"] {
        assert_eq!(var(name).causality, Causality::Input, "{name}");
    }
    for name in ["x", "v", "T_f"] {
        assert_eq!(var(name).causality, Causality::Output, "{name}");
    }
    for name in ["J", "D", "K_T", "R", "T_c", "x_region", "x_mu"] {
        let v = var(name);
        assert_eq!(v.causality, Causality::Parameter, "{name}");
        assert_eq!(v.variability, Some(Variability::Fixed), "{name}");
        assert!(matches!(v.elem, ScalarVariableElement::Real(_)), "{name}");
    }
    let fm = var("friction_model");
    assert_eq!(fm.causality, Causality::Parameter);
    assert_eq!(fm.variability, Some(Variability::Fixed));
    assert!(matches!(fm.elem, ScalarVariableElement::Integer(_)));
    // Its Enumeration alias: the same value reference, read-only.
    let alias = var("friction_model_enum");
    assert_eq!(alias.value_reference, fm.value_reference);
    assert_eq!(alias.causality, Causality::CalculatedParameter);
    assert!(matches!(alias.elem, ScalarVariableElement::Enumeration));

    // Start values of the parameters are the protocol's defaults.
    let p = Params::default();
    for (name, want) in [
        ("J", p.j),
        ("D", p.d),
        ("K_T", p.k_t),
        ("R", p.r),
        ("T_c", p.t_c),
        ("x_region", p.x_region),
        ("x_mu", p.x_mu),
        ("T_ext", 0.0),
    ] {
        match &var(name).elem {
            ScalarVariableElement::Real(r) => assert_eq!(r.start, Some(want), "start of {name}"),
            other => panic!("{name} is not Real: {other:?}"),
        }
    }
}

#[test]
fn version_and_platform() {
    let import = import_fmu();
    let inst = import.instantiate_cs("version", false, false).unwrap();
    assert_eq!(Common::get_version(&inst), "2.0");
    assert_eq!(Common::get_types_platform(&inst), "default");
}

fn check_against_plant(friction: Option<FrictionModel>, drive: Drive) {
    let import = import_fmu();
    let vrs = vrs_of(&import);
    let mut inst = import.instantiate_cs("importer", false, false).unwrap();
    if let Some(f) = friction {
        Common::set_integer(&mut inst, &[vrs.friction_model], &[f as i32])
            .expect("set_integer friction_model before initialization");
    }
    init(&mut inst);
    let got = trajectory(&mut inst, &vrs, drive, N);
    let want = reference(params(friction.unwrap_or_default()), drive, N);
    assert_moves_and_reverses("reference", &want);
    assert_bitwise_eq("fmi-crate importer vs Plant", &got, &want);
    Common::terminate(&mut inst).expect("terminate");
}

#[test]
fn dahl_default_matches_plant() {
    check_against_plant(None, Drive::default());
}

#[test]
fn dahl_explicit_matches_plant() {
    check_against_plant(Some(FrictionModel::Dahl), Drive::default());
}

#[test]
fn approx_matches_plant() {
    check_against_plant(Some(FrictionModel::Approx), Drive::default());
}

#[test]
fn no_friction_matches_plant() {
    check_against_plant(Some(FrictionModel::None), Drive::default());
}

#[test]
fn external_torque_input_matches_plant() {
    let drive = Drive {
        gain: 1.0,
        with_ext_torque: true,
    };
    check_against_plant(None, drive);
}

#[test]
fn changed_parameters_match_plant() {
    let import = import_fmu();
    let vrs = vrs_of(&import);
    let p = Params {
        j: 0.02,
        d: 0.15,
        k_t: 0.8,
        r: 2.0e-3,
        t_c: 2.5,
        x_region: 20e-6,
        x_mu: 4e-6,
        friction: FrictionModel::Approx,
        ..Params::default()
    };
    let mut inst = import.instantiate_cs("params", false, false).unwrap();
    Common::set_real(
        &mut inst,
        &[
            vrs.j,
            vrs.d,
            vrs.k_t,
            vrs.r,
            vrs.t_c,
            vrs.x_region,
            vrs.x_mu,
        ],
        &[p.j, p.d, p.k_t, p.r, p.t_c, p.x_region, p.x_mu],
    )
    .expect("set_real parameters");
    Common::set_integer(&mut inst, &[vrs.friction_model], &[2]).unwrap();
    init(&mut inst);
    let got = trajectory(&mut inst, &vrs, Drive::default(), N);
    let want = reference(p, Drive::default(), N);
    assert_ne!(
        want,
        reference(params(FrictionModel::Approx), Drive::default(), N),
        "the changed parameters must change the trajectory"
    );
    assert_bitwise_eq("changed parameters", &got, &want);
}

#[test]
fn reset_reproduces_the_trajectory() {
    let import = import_fmu();
    let vrs = vrs_of(&import);
    let mut inst = import.instantiate_cs("reset", false, false).unwrap();
    Common::set_integer(&mut inst, &[vrs.friction_model], &[2]).unwrap();
    init(&mut inst);
    let first = trajectory(&mut inst, &vrs, Drive::default(), N);
    assert_bitwise_eq(
        "before reset",
        &first,
        &reference(params(FrictionModel::Approx), Drive::default(), N),
    );

    // Reset restores the start values: friction_model is `dahl` again (read in Initialization
    // Mode: FMI 2.0 allows no getter in Instantiated).
    Common::reset(&mut inst).expect("reset");
    Common::setup_experiment(&mut inst, None, 0.0, Some(3.0)).expect("setup_experiment");
    Common::enter_initialization_mode(&mut inst).expect("enter_initialization_mode");
    let mut fm = [-1];
    Common::get_integer(&mut inst, &[vrs.friction_model], &mut fm).expect("get_integer");
    assert_eq!(fm, [1], "friction_model after reset");
    Common::exit_initialization_mode(&mut inst).expect("exit_initialization_mode");
    let dahl = trajectory(&mut inst, &vrs, Drive::default(), N);
    assert_bitwise_eq(
        "after reset (start values)",
        &dahl,
        &reference(params(FrictionModel::Dahl), Drive::default(), N),
    );

    // And with the parameter set again, the first run is reproduced exactly.
    Common::reset(&mut inst).expect("reset");
    Common::set_integer(&mut inst, &[vrs.friction_model], &[2]).unwrap();
    init(&mut inst);
    let again = trajectory(&mut inst, &vrs, Drive::default(), N);
    assert_bitwise_eq("after reset", &again, &first);
}

#[test]
fn fmu_state_restores_mid_run() {
    const K: usize = 1234; // inside the second half-period, after the first reversal
    let import = import_fmu();
    let vrs = vrs_of(&import);
    let drive = Drive::default();
    let mut inst = import.instantiate_cs("state", false, false).unwrap();
    init(&mut inst);
    let start = outputs(&mut inst, &vrs);
    let head = run(&mut inst, &vrs, drive, 0, K);
    let at_k = outputs(&mut inst, &vrs);
    let state = inst.get_fmu_state().expect("get_fmu_state");
    let tail = run(&mut inst, &vrs, drive, K, N);

    inst.set_fmu_state(&state).ok().expect("set_fmu_state");
    assert_eq!(
        outputs(&mut inst, &vrs),
        at_k,
        "outputs right after set_fmu_state"
    );
    let tail_again = run(&mut inst, &vrs, drive, K, N);
    assert_bitwise_eq("remainder after set_fmu_state", &tail_again, &tail);

    // The snapshot can be taken again in place (per-trial snapshot pattern) and reused twice.
    inst.set_fmu_state(&state).ok().unwrap();
    inst.update_fmu_state(&state)
        .ok()
        .expect("update_fmu_state");
    inst.set_fmu_state(&state).ok().unwrap();
    assert_bitwise_eq(
        "remainder after update_fmu_state",
        &run(&mut inst, &vrs, drive, K, N),
        &tail,
    );

    let mut whole = vec![start];
    whole.extend(head);
    whole.extend(tail);
    assert_bitwise_eq(
        "whole run",
        &whole,
        &reference(params(FrictionModel::Dahl), drive, N),
    );
}

#[test]
fn serialized_state_restores_mid_run() {
    const K: usize = 1700;
    let import = import_fmu();
    let vrs = vrs_of(&import);
    let drive = Drive {
        gain: 1.0,
        with_ext_torque: true,
    };
    let mut inst = import.instantiate_cs("serialize", false, false).unwrap();
    Common::set_integer(&mut inst, &[vrs.friction_model], &[2]).unwrap();
    init(&mut inst);
    run(&mut inst, &vrs, drive, 0, K);
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst
        .serialize_fmu_state(&state)
        .expect("serialize_fmu_state");
    assert!(!bytes.is_empty());
    let tail = run(&mut inst, &vrs, drive, K, N);
    let want = reference(params(FrictionModel::Approx), drive, N);
    assert_bitwise_eq("remainder before restore", &tail, &want[K + 1..]);

    // Back into the same instance.
    let restored = inst
        .deserialize_fmu_state(&bytes)
        .expect("deserialize_fmu_state");
    inst.set_fmu_state(&restored).ok().expect("set_fmu_state");
    assert_bitwise_eq(
        "remainder after deserialize (same instance)",
        &run(&mut inst, &vrs, drive, K, N),
        &tail,
    );

    // Into another instance that was initialised with the default friction law: the state
    // carries the whole FMU state, parameters included, so the approx run continues there.
    let mut other = import
        .instantiate_cs("serialize-other", false, false)
        .unwrap();
    init(&mut other);
    let restored = other.deserialize_fmu_state(&bytes).expect("deserialize");
    other.set_fmu_state(&restored).ok().expect("set_fmu_state");
    let mut fm = [-1];
    Common::get_integer(&mut other, &[vrs.friction_model], &mut fm).unwrap();
    assert_eq!(fm, [2], "friction_model travels with the serialized state");
    assert_bitwise_eq(
        "remainder after deserialize (other instance)",
        &run(&mut other, &vrs, drive, K, N),
        &tail,
    );

    // Serializing the same state twice gives the same bytes.
    let again = inst.serialize_fmu_state(&state).unwrap();
    assert_eq!(again, bytes);
}

#[test]
fn malformed_serialized_state_is_an_error() {
    let import = import_fmu();
    let mut inst = import.instantiate_cs("malformed", false, false).unwrap();
    init(&mut inst);
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    let mut wrong_magic = bytes.clone();
    wrong_magic[0] ^= 0xff;
    for (what, b) in [
        ("empty", Vec::new()),
        ("truncated", bytes[..bytes.len() - 1].to_vec()),
        ("wrong magic", wrong_magic),
        (
            "garbage",
            (0..bytes.len()).map(|k| (k * 37 + 11) as u8).collect(),
        ),
    ] {
        assert!(
            inst.deserialize_fmu_state(&b).is_err(),
            "deserialize_fmu_state accepted {what} bytes"
        );
    }
}

#[test]
fn wrong_guid_is_an_instantiation_error() {
    let import = import_fmu();
    // Copy the unzipped FMU and patch the GUID in its modelDescription.xml.
    let dir = tempfile::Builder::new()
        .prefix("ballscrew-guid")
        .tempdir()
        .unwrap();
    copy_dir(import.archive_path(), dir.path());
    let xml_path = dir.path().join("modelDescription.xml");
    let xml = std::fs::read_to_string(&xml_path).unwrap();
    let guid = &import.model_description().guid;
    assert!(xml.contains(guid.as_str()));
    let patched = xml.replace(guid.as_str(), "{00000000-0000-0000-0000-000000000000}");
    std::fs::write(&xml_path, &patched).unwrap();
    let bad = <Fmi2Import as FmiImport>::new(dir, &patched).expect("parse patched XML");
    match bad.instantiate_cs("wrong-guid", false, true) {
        Err(fmi::Error::Instantiation) => {}
        Err(e) => panic!("expected Error::Instantiation, got {e}"),
        Ok(_) => panic!("an FMU with a wrong GUID was instantiated"),
    }
    // The genuine one still instantiates.
    assert!(import.instantiate_cs("right-guid", false, true).is_ok());
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}
