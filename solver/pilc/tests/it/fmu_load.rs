//! Loading an FMU: what pilc refuses before it unpacks or loads anything, and how it says so;
//! the FMI 3.0 FMU drives the learner exactly as the FMI 2.0 one.

use std::error::Error;

use pilc::config::Config;
use pilc::error::chain;
use pilc::plant::{
    ArchiveError, FmiVersion, FmuFile, FmuPlant, LibraryProblem, PlantError, PlantOverrides,
};
use pilc::schedule::run_schedule;

use crate::common::{altered_fmu, packaged_fmu, packaged_fmu3, write_zip, LIBRARY};

fn open(path: &std::path::Path) -> Result<FmuFile, PlantError> {
    FmuFile::open(path, &PlantOverrides::default())
}

/// The library problem of opening `path`.
fn library_problem(path: &std::path::Path) -> LibraryProblem {
    match open(path) {
        Err(PlantError::Library { problem, .. }) => *problem,
        Err(e) => panic!("not a library problem: {}", chain(&e)),
        Ok(_) => panic!("{} opened", path.display()),
    }
}

/// Each part of the one-line message appears once.
fn said_once(e: &(dyn Error + 'static)) -> String {
    let line = chain(e);
    for part in line.split(": ") {
        assert_eq!(
            line.matches(part).count(),
            1,
            "`{part}` repeated in: {line}"
        );
    }
    line
}

/// An archive's entries: (name, bytes).
type Entries = Vec<(String, Vec<u8>)>;

fn md_only(xml: &str) -> Entries {
    vec![("modelDescription.xml".into(), xml.as_bytes().to_vec())]
}

/// A library cut to a third (a truncated download) would be mapped past its end by the
/// loader, and the first touch kills the process with SIGBUS: pilc refuses it when it opens
/// the FMU, before anything loads it.
#[test]
fn a_truncated_library_is_refused_before_it_is_loaded() {
    let d = tempfile::tempdir().unwrap();
    let fmu = altered_fmu(&d.path().join("cut.fmu"), |entries| {
        let lib = entries.iter_mut().find(|(n, _)| n == LIBRARY).unwrap();
        let third = lib.1.len() / 3;
        lib.1.truncate(third);
    });
    match library_problem(&fmu) {
        LibraryProblem::Truncated { end, len, .. } => assert!(end > len, "{end} <= {len}"),
        p => panic!("{p}"),
    }
    let e = open(&fmu).err().unwrap();
    let line = said_once(&e);
    assert!(
        line.contains("cut.fmu: its library binaries/linux64/BallScrewStage.so cannot be loaded: it is cut short"),
        "{line}"
    );
}

/// Every other cheap way a library cannot load: not there, a folder, empty, another
/// machine's, no shared library.
#[test]
fn a_library_that_cannot_load_is_named_for_what_is_wrong() {
    let d = tempfile::tempdir().unwrap();
    let with = |name: &str, change: &dyn Fn(&mut Entries)| {
        altered_fmu(&d.path().join(name), |e| change(e))
    };
    let lib = |e: &mut Entries| e.iter().position(|(n, _)| n == LIBRARY).unwrap();
    let missing = with("missing.fmu", &|e| {
        let k = lib(e);
        e[k].0 = "binaries/win64/BallScrewStage.dll".into();
    });
    match library_problem(&missing) {
        LibraryProblem::Missing { present } => {
            assert!(
                present.contains("binaries/win64/BallScrewStage.dll"),
                "{present}"
            )
        }
        p => panic!("{p}"),
    }
    let folder = with("folder.fmu", &|e| {
        let k = lib(e);
        e.remove(k);
        e.push((format!("{LIBRARY}/inside"), b"x".to_vec()));
    });
    assert!(matches!(library_problem(&folder), LibraryProblem::Folder));
    let empty = with("empty.fmu", &|e| {
        let k = lib(e);
        e[k].1.clear();
    });
    assert!(matches!(library_problem(&empty), LibraryProblem::Empty));
    let arm = with("arm.fmu", &|e| {
        let k = lib(e);
        // e_machine (bytes 18-19, little-endian): EM_AARCH64.
        e[k].1[18..20].copy_from_slice(&183u16.to_le_bytes());
    });
    assert!(matches!(
        library_problem(&arm),
        LibraryProblem::Machine { found: 183, .. }
    ));
    let exec = with("exec.fmu", &|e| {
        let k = lib(e);
        // e_type (bytes 16-17): ET_EXEC.
        e[k].1[16..18].copy_from_slice(&2u16.to_le_bytes());
    });
    assert!(matches!(
        library_problem(&exec),
        LibraryProblem::NotShared(2)
    ));
    let text = with("text.fmu", &|e| {
        let k = lib(e);
        e[k].1 = b"#!/bin/sh\necho not a library\n".to_vec();
    });
    assert!(matches!(library_problem(&text), LibraryProblem::NotElf(_)));
}

#[test]
fn an_fmu_without_model_description_names_the_file() {
    let d = tempfile::tempdir().unwrap();
    let fmu = altered_fmu(&d.path().join("nomd.fmu"), |e| {
        e.retain(|(n, _)| n != "modelDescription.xml")
    });
    let e = open(&fmu).err().unwrap();
    assert!(
        matches!(&e, PlantError::Archive { source, .. } if matches!(**source, ArchiveError::NoModelDescription)),
        "{e:?}"
    );
    let line = said_once(&e);
    assert!(
        line.contains("nomd.fmu is not a loadable FMU: it has no modelDescription.xml"),
        "{line}"
    );
}

/// A model description cut short: its parser's message, once (the XML parsers put their
/// cause's text into their message and return the cause as well).
#[test]
fn a_truncated_model_description_gives_its_parse_message_once() {
    let d = tempfile::tempdir().unwrap();
    let fmu = altered_fmu(&d.path().join("half.fmu"), |e| {
        let md = e
            .iter_mut()
            .find(|(n, _)| n == "modelDescription.xml")
            .unwrap();
        md.1.truncate(3000);
    });
    let e = open(&fmu).err().unwrap();
    assert!(matches!(e, PlantError::ModelDescription { .. }), "{e:?}");
    let line = said_once(&e);
    assert!(
        line.starts_with(&format!(
            "{}: cannot read its modelDescription.xml: ",
            fmu.display()
        )),
        "{line}"
    );
    assert!(line.contains("not closed"), "{line}");
}

/// FMUs of a kind pilc does not drive, each named for what it is, in one sentence.
#[test]
fn an_fmu_of_another_kind_is_named_for_what_it_is() {
    let d = tempfile::tempdir().unwrap();
    let cases = [
        (
            r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}"><ModelExchange modelIdentifier="M"/><ModelVariables/></fmiModelDescription>"#,
            "is an FMI 2.0 FMU for Model Exchange only: pilc drives FMI 2.0 and FMI 3.0 FMUs for Co-Simulation",
        ),
        (
            r#"<fmiModelDescription fmiVersion="1.0" modelName="M" modelIdentifier="M" guid="{g}"><ModelVariables/></fmiModelDescription>"#,
            "is an FMI 1.0 FMU (Model Exchange): pilc drives",
        ),
        (
            r#"<fmiModelDescription fmiVersion="1.0" modelName="M" modelIdentifier="M" guid="{g}"><Implementation><CoSimulation_StandAlone><Capabilities/></CoSimulation_StandAlone></Implementation><ModelVariables/></fmiModelDescription>"#,
            "is an FMI 1.0 FMU (Co-Simulation): pilc drives",
        ),
        (
            r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{g}"><ModelExchange modelIdentifier="M"/><ModelVariables/></fmiModelDescription>"#,
            "is an FMI 3.0 FMU for Model Exchange only: pilc drives",
        ),
    ];
    for (k, (xml, want)) in cases.into_iter().enumerate() {
        let fmu = d.path().join(format!("kind{k}.fmu"));
        write_zip(&fmu, &md_only(xml));
        let e = open(&fmu).err().unwrap();
        assert!(matches!(e, PlantError::Unsupported { .. }), "{e:?}");
        let line = said_once(&e);
        assert!(line.contains(want), "{line}");
        assert!(!line.contains("unknown field"), "{line}");
    }
}

/// An entry that would land outside the FMU's folder ("zip slip") is refused, and nothing
/// is written outside.
#[test]
fn an_entry_outside_the_folder_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let name = format!("escaped-{}.txt", std::process::id());
    let escaped = std::env::temp_dir().join("pilc-fmu-escape").join(&name);
    for entry in [
        format!("../../pilc-fmu-escape/{name}"),
        format!("{}", escaped.display()),
    ] {
        let fmu = altered_fmu(&d.path().join("slip.fmu"), |e| {
            e.push((entry.clone(), b"outside".to_vec()))
        });
        let e = open(&fmu).err().unwrap();
        assert!(
            matches!(&e, PlantError::Archive { source, .. } if matches!(**source, ArchiveError::UnsafeEntry(_))),
            "{entry}: {e:?}"
        );
        assert!(!escaped.exists(), "{} written", escaped.display());
    }
}

/// Case 1 through the FMI 3.0 FMU gives the FMI 2.0 FMU's results bitwise: the same model
/// behind either FMI layer, set up, stepped and reset (from its FMU state) the same way.
#[test]
fn case1_through_fmi3_equals_fmi2_bitwise() {
    let mut c = Config::case(1).unwrap();
    c.set_total_trials(6);
    let run = |path: &std::path::Path| {
        let mut plant = FmuPlant::load(path, &c.plant, c.trial_length).unwrap();
        run_schedule(&c, &mut plant, |_| {}).unwrap().summary
    };
    let file3 = open(&packaged_fmu3()).unwrap();
    assert_eq!(file3.version(), FmiVersion::V3);
    let (a, b) = (run(&packaged_fmu()), run(&packaged_fmu3()));
    assert!(a.error.is_none() && b.error.is_none());
    assert_eq!(a.theta_true, b.theta_true);
    assert_eq!(a.plant_parameters, b.plant_parameters);
    assert_eq!(a.methods.len(), b.methods.len());
    let mut compared = 0;
    for ((ma, ta), (mb, tb)) in a.methods.iter().zip(&b.methods) {
        assert_eq!(ma, mb);
        assert_eq!(ta.trials.len(), tb.trials.len());
        for (x, y) in ta.trials.iter().zip(&tb.trials) {
            assert_eq!(
                x.rms_m.to_bits(),
                y.rms_m.to_bits(),
                "{ma:?} trial {}",
                x.trial
            );
            assert_eq!(
                x.max_m.to_bits(),
                y.max_m.to_bits(),
                "{ma:?} trial {}",
                x.trial
            );
            let bits = |t: &Option<Vec<f64>>| {
                t.as_ref()
                    .map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            };
            assert_eq!(
                bits(&x.theta_next),
                bits(&y.theta_next),
                "{ma:?} trial {}",
                x.trial
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 18, "6 trials of 3 methods");
    let reset = |s: &pilc::run_folder::Summary| s.plant.fmu.as_ref().unwrap().reset;
    assert_eq!(reset(&a), reset(&b), "the same reset strategy");
}

/// The folder an FMU is unpacked in lives as long as a file or instance of it, and no
/// longer.
#[test]
fn the_unpacked_folder_goes_with_the_last_user() {
    let file = open(&packaged_fmu3()).unwrap();
    let dir = file.unpacked_dir().to_path_buf();
    assert!(
        dir.starts_with(pilc::plant::unpack_root()),
        "{}",
        dir.display()
    );
    let plant = file
        .instantiate(1.0, pilc::plant::FmuLog::Problems)
        .unwrap();
    drop(file);
    assert!(dir.is_dir(), "the instance still uses it");
    drop(plant);
    assert!(!dir.exists(), "{} left", dir.display());
}
