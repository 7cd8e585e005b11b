//! Fuzzing the FMI 2.0 C ABI of the packaged FMU: random sequences of calls with random
//! arguments through the real exported functions (`cross_tests::fuzz`), with a fixed seed and
//! case budget so that `cargo test` is deterministic.
//!
//! `FUZZ_CASES` (default 3000) sets the number of sequences, `FUZZ_LEN` (default 120) the most
//! calls generated per sequence, `FUZZ_SEED` (u64) the seed. A long run:
//! `FUZZ_CASES=100000 FUZZ_SEED=1 cargo test -p cross-tests --test it fuzz::fuzz_c_abi -- --nocapture`
//! (`FUZZ_STATS=1` adds the statuses per operation, `FUZZ_TRACE=1` prints every call).
//! A failure is shrunk by proptest and printed as the minimal sequence of operations; keep it
//! as a test below.

mod strategy;

use std::cell::{Cell, RefCell};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

use cross_tests::capi::{ERROR, FALSE, OK, TRUE};
use cross_tests::fuzz::ops::*;
use cross_tests::fuzz::{Counts, Fixture, Harness};
use proptest::test_runner::{Config, RngAlgorithm, TestError, TestRng, TestRunner};

const DEFAULT_CASES: u32 = 3000;
const DEFAULT_LEN: usize = 120;
const DEFAULT_SEED: u64 = 0x00F0_2A1B_5EED_0006;

fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v} does not parse")),
        Err(_) => default,
    }
}

thread_local! {
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

/// Panic messages are not printed on a thread while QUIET is set (a finding panics in every
/// case proptest runs while it shrinks; the minimal one is reported once at the end).
fn quiet_panics() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !QUIET.with(Cell::get) {
            default(info);
        }
    }));
}

/// Runs one sequence: every operation, then the final reset check and clean-up.
fn run(fx: &Fixture, ops: &[Op]) -> Counts {
    let mut h = Harness::new(fx);
    for op in ops {
        h.apply(op);
    }
    h.finish();
    std::mem::take(&mut h.counts)
}

#[test]
fn fuzz_c_abi() {
    let cases = env("FUZZ_CASES", DEFAULT_CASES);
    let len = env("FUZZ_LEN", DEFAULT_LEN);
    let seed = env("FUZZ_SEED", DEFAULT_SEED);
    let fx = Fixture::new();
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 10_000,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key));
    let total = RefCell::new(Counts::default());
    let sequences = Cell::new(0u64);
    let start = Instant::now();
    // proptest catches the panic of a finding, shrinks quietly, and returns the message.
    quiet_panics();
    QUIET.with(|q| q.set(true));
    let result = runner.run(&strategy::sequence(len), |ops| {
        let counts = run(&fx, &ops);
        *total.borrow_mut() += counts;
        sequences.set(sequences.get() + 1);
        Ok(())
    });
    QUIET.with(|q| q.set(false));
    let elapsed = start.elapsed();
    let t = total.into_inner();
    eprintln!(
        "fuzz: seed {seed:#x}, {} sequences without a finding ({} operations, {} FMI calls: {} \
         fmi2Error, {} successful and {} discarded steps, {} deserialized states, {} bitwise \
         reset checks) in {:.1} s",
        sequences.get(),
        t.ops,
        t.calls,
        t.errors,
        t.steps_ok,
        t.discarded,
        t.deserialized,
        t.reset_checks,
        elapsed.as_secs_f64()
    );
    if std::env::var_os("FUZZ_STATS").is_some() {
        for (kind, [ok, discard, error, other]) in &t.by_kind {
            eprintln!("  {kind:16} {ok:9} OK {discard:7} Discard {error:9} Error {other:3} other");
        }
    }
    if let Err(e) = result {
        match e {
            TestError::Fail(why, ops) => panic!(
                "fuzz finding (seed {seed:#x}): {why}\nminimal sequence ({} operations):\n{ops:#?}",
                ops.len()
            ),
            TestError::Abort(why) => panic!("fuzz aborted: {why}"),
        }
    }
    // The budget must reach deep: a fuzzer stuck at fmi2Instantiate would pass vacuously. (Per
    // sequence the default seed gives ~3.8 good steps, ~0.2 deserialized states, ~2.3 reset
    // checks and ~70 rejected calls; the floors are well below that.)
    if cases >= 500 {
        let n = u64::from(cases);
        let floors = [
            ("successful steps", t.steps_ok, n),
            ("deserialized states", t.deserialized, n / 20),
            ("reset checks", t.reset_checks, n),
            ("rejected calls", t.errors, 10 * n),
        ];
        for (what, got, floor) in floors {
            assert!(got >= floor, "only {got} {what} in {cases} sequences");
        }
        // Every operation ran, and each that can succeed did at least once.
        for kind in strategy::KINDS {
            let [ok, discard, error, _] = t.by_kind.get(kind).copied().unwrap_or_default();
            assert!(ok + discard + error > 0, "{kind} never ran");
            assert!(
                kind == "Unsupported" || ok > 0,
                "{kind} never returned fmi2OK"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The harness's checks can fail (run on a tampered fixture, each must report a finding).

fn must_find(fx: &Fixture, ops: &[Op], needle: &str) {
    QUIET.with(|q| q.set(true));
    let result = catch_unwind(AssertUnwindSafe(|| run(fx, ops)));
    QUIET.with(|q| q.set(false));
    let msg = match result {
        Ok(_) => panic!("the harness found nothing, expected `{needle}`"),
        Err(p) => p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default(),
    };
    assert!(msg.contains(needle), "expected `{needle}`, got: {msg}");
}

fn good_instance() -> Op {
    Op::Instantiate {
        slot: 0,
        name: Name::Bytes(b"self-test".to_vec()),
        fmu_type: 1,
        guid: Guid::Right,
        null_resources: false,
        callbacks: Callbacks::Full,
        visible: false,
        logging_on: false,
    }
}

#[test]
fn harness_detects_a_reset_that_is_not_bitwise_fresh() {
    quiet_panics();
    let mut fx = Fixture::new();
    fx.reference[CHECK_STEP][0] = f64::from_bits(fx.reference[CHECK_STEP][0].to_bits() + 1);
    must_find(&fx, &[good_instance()], "FINDING reset check");
}
const CHECK_STEP: usize = 30;

#[test]
fn harness_detects_a_malformed_log_record() {
    quiet_panics();
    let mut fx = Fixture::new();
    fx.categories.retain(|c| c != "logStatusError");
    let ops = [good_instance(), Op::ExitInit { slot: 0 }];
    must_find(&fx, &ops, "malformed log record");
}

#[test]
fn harness_detects_a_wrong_restored_value() {
    // A stored state's shadow that disagrees with the FMU: the next read must be reported.
    quiet_panics();
    let mut fx = Fixture::new();
    let j = fx.vars.iter().position(|v| v.name == "J").unwrap();
    fx.fresh[j] *= 2.0;
    let ops = [
        good_instance(),
        Op::EnterInit { slot: 0 },
        Op::GetReal {
            slot: 0,
            arrays: Arrays {
                vrs: vec![Vr::Known(j)],
                null_vr: false,
                null_values: false,
            },
        },
    ];
    must_find(&fx, &ops, "read as");
}

// ---------------------------------------------------------------------------------------------
// Directed sequences (corner cases a random budget rarely reaches).

fn vr_of(fx: &Fixture, name: &str) -> Vr {
    Vr::Known(fx.vars.iter().position(|v| v.name == name).unwrap())
}

fn one(vr: Vr) -> Arrays {
    Arrays {
        vrs: vec![vr],
        null_vr: false,
        null_values: false,
    }
}

/// FINDING 1 (fmu/export/src/fmi2/api.rs, `do_step`): a step whose end `t + h` overflows to +inf
/// returned fmi2OK. Reached with friction `none`, the stage at rest, `max_substep` = 1e308 (a
/// valid parameter) and t = f64::MAX, h = 1e308: the plant counts its own time from 0, so it
/// stays finite, but the instance's time becomes +inf. Then fmi2LastSuccessfulTime is +inf, the
/// FMU's own serialized state is refused by fmi2DeSerializeFMUstate ("value 1 is not finite"),
/// and since |t - inf| <= 1e-9 * inf any finite communication point "continues" the last step
/// (a step from t = 0 returns fmi2OK, and time goes back to 0.001). Expected: fmi2Error, as for
/// a step past the stop time (fixed in fmu/export/src/fmi2/api.rs; this keeps it fixed).
#[test]
fn finding_1_step_end_overflows_to_infinity() {
    let fx = Fixture::new();
    let ops = [
        good_instance(),
        Op::SetInteger {
            slot: 0,
            arrays: one(vr_of(&fx, "friction_model")),
            values: vec![0],
        },
        Op::SetReal {
            slot: 0,
            arrays: one(vr_of(&fx, "max_substep")),
            values: vec![1e308],
        },
        Op::Setup {
            slot: 0,
            tolerance: None,
            start: f64::MAX,
            stop: None,
        },
        Op::EnterInit { slot: 0 },
        Op::ExitInit { slot: 0 },
        Op::DoStep {
            slot: 0,
            t: Time::Continue,
            h: 1e308,
            no_set_prior: true,
        },
    ];
    run(&fx, &ops);
    // The same through the raw API: the step must be refused, and the time stay finite.
    let inst = fx.fmu.instance("overflow", false);
    assert_eq!(inst.set_integer(&[fx.vr("friction_model")], &[0]), OK);
    assert_eq!(inst.set_real(&[fx.vr("max_substep")], &[1e308]), OK);
    let api = &fx.fmu.api;
    assert_eq!(
        unsafe { (api.setup_experiment)(inst.c, FALSE, 0.0, f64::MAX, FALSE, 0.0) },
        OK
    );
    assert_eq!((inst.enter_init(), inst.exit_init()), (OK, OK));
    assert_eq!(
        unsafe { (api.do_step)(inst.c, f64::MAX, 1e308, TRUE) },
        ERROR
    );
}
