//! What every fuzz case shares: the loaded library, the variable table and log categories of
//! modelDescription.xml, and what a fresh instance does (the reference of the reset check).

use std::ffi::c_int;

use fmi::fmi2::schema::{Causality, ScalarVariableElement, Variability};
use fmi::traits::FmiImport;

use super::ext::Extra;
use super::oracle::{Role, Ty, Var};
use crate::capi::{Instance, Loaded, OK};
use crate::H;

/// Steps of the fixed input sequence the reset check runs (two reversals of the current).
pub const CHECK_STEPS: usize = 60;
/// Stop time the reset check sets up \[s\].
pub const CHECK_STOP: f64 = 1.0;

/// Inputs `[i, T_ext]` of step k of the fixed sequence.
pub fn check_inputs(k: usize) -> [f64; 2] {
    let phase = 2.0 * std::f64::consts::PI * k as f64;
    [8.0 * (phase / 40.0).sin(), 0.3 * (phase / 25.0).cos()]
}

pub struct Fixture {
    pub fmu: Loaded,
    pub extra: Extra,
    pub vars: Vec<Var>,
    /// Log categories of modelDescription.xml.
    pub categories: Vec<String>,
    /// Every variable of a fresh instance in Initialization Mode (integers as f64).
    pub fresh: Vec<f64>,
    /// Outputs (table order of [`Fixture::outputs`]) after each step of the fixed sequence.
    pub reference: Vec<Vec<f64>>,
    /// Size of a serialized FMU state, and where its f64 values start.
    pub state_size: usize,
    pub values_offset: usize,
    /// The bytes before the values of a good serialized state (magic, version, payload
    /// length, GUID).
    pub header: Vec<u8>,
}

impl Fixture {
    pub fn new() -> Self {
        let fmu = Loaded::new();
        // SAFETY: the library of the FMU under test.
        let extra = unsafe { Extra::load(&fmu.lib_path) }.unwrap_or_else(|e| panic!("{e}"));
        let md = fmu.import.model_description();
        let vars = md
            .model_variables
            .variables
            .iter()
            .map(|v| Var {
                name: v.name.clone(),
                vr: v.value_reference,
                ty: match v.elem {
                    ScalarVariableElement::Real(_) => Ty::Real,
                    ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => {
                        Ty::Integer
                    }
                    ScalarVariableElement::Boolean(_) => Ty::Boolean,
                    ScalarVariableElement::String => Ty::String,
                },
                role: match (&v.causality, &v.variability) {
                    (Causality::Input, _) => Role::Input,
                    (Causality::Output, _) => Role::Output,
                    (Causality::Parameter, Some(Variability::Fixed)) => Role::FixedParameter,
                    _ => Role::Other,
                },
            })
            .collect::<Vec<_>>();
        // An alias (a later variable on the value reference of an earlier one of the same C
        // type, such as a switch's read-only Enumeration alias) is the same value: the oracle
        // tracks each value once, under the first name.
        let vars: Vec<Var> = vars
            .iter()
            .enumerate()
            .filter(|(k, v)| !vars[..*k].iter().any(|u| u.vr == v.vr && u.ty == v.ty))
            .map(|(_, v)| v.clone())
            .collect();
        assert!(
            vars.iter().all(|v| matches!(v.ty, Ty::Real | Ty::Integer) && v.role != Role::Other),
            "the fuzz oracle knows Real/Integer inputs, outputs and fixed parameters only: {vars:?}"
        );
        let categories = md
            .log_categories
            .as_ref()
            .map(|c| c.categories.iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default();
        let mut fixture = Fixture {
            fresh: Vec::new(),
            reference: Vec::new(),
            state_size: 0,
            values_offset: 16 + fmu.guid.as_bytes().len(),
            header: Vec::new(),
            fmu,
            extra,
            vars,
            categories,
        };
        fixture.run_fresh();
        fixture
    }

    /// Records what a fresh instance does: its variables, the fixed sequence, its state size.
    fn run_fresh(&mut self) {
        let fixture = self;
        let inst = fixture.fmu.instance("fixture", false);
        assert_eq!(inst.setup(), OK);
        assert_eq!(inst.enter_init(), OK);
        fixture.fresh = fixture.read_all(&inst);
        assert_eq!(inst.exit_init(), OK);
        let (i, t_ext) = (fixture.vr("i"), fixture.vr("T_ext"));
        for k in 0..CHECK_STEPS {
            assert_eq!(inst.set_real(&[i, t_ext], &check_inputs(k)), OK);
            assert_eq!(inst.do_step(k as f64 * H, H), OK);
            let (status, out) = inst.get_real(&fixture.outputs());
            assert_eq!(status, OK);
            fixture.reference.push(out);
        }
        let x = fixture.reference.iter().map(|o| o[0]);
        let (lo, hi) = x.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        assert!(hi - lo > 1e-6, "the fixed sequence does not move the stage");
        let s = inst.get_state();
        let bytes = inst.serialize(s);
        inst.free_state(s);
        fixture.state_size = bytes.len();
        let off = fixture.values_offset;
        assert_eq!(
            &bytes[16..off],
            fixture.fmu.guid.as_bytes(),
            "GUID at bytes 16.."
        );
        assert_eq!(
            (bytes.len() - off) % 8,
            0,
            "whole f64 values after the GUID"
        );
        let header = bytes[..off].to_vec();
        drop(inst);
        fixture.header = header;
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .vr
    }

    /// Value references of the outputs, in table order.
    pub fn outputs(&self) -> Vec<u32> {
        self.vars
            .iter()
            .filter(|v| v.role == Role::Output)
            .map(|v| v.vr)
            .collect()
    }

    /// Every variable through fmi2GetReal / fmi2GetInteger (asserting fmi2OK).
    pub fn read_all(&self, inst: &Instance) -> Vec<f64> {
        self.vars
            .iter()
            .map(|v| match v.ty {
                Ty::Real => {
                    let (status, x) = inst.get_real(&[v.vr]);
                    assert_eq!(status, OK, "fmi2GetReal {}", v.name);
                    x[0]
                }
                _ => {
                    let (status, x) = inst.get_integer(&[v.vr]);
                    assert_eq!(status, OK, "fmi2GetInteger {}", v.name);
                    f64::from(x[0] as c_int)
                }
            })
            .collect()
    }
}

impl Default for Fixture {
    fn default() -> Self {
        Self::new()
    }
}
