//! proptest strategies for fuzz sequences: mostly plausible calls (so that sequences get deep
//! into the state machine), with bad arguments mixed in.

use cross_tests::fuzz::harness::{BLOBS, INSTANCES, STATES};
use cross_tests::fuzz::ops::*;
use proptest::collection::vec;
use proptest::prelude::*;

/// Every operation the strategies generate (`Op::kind`).
pub const KINDS: [&str; 25] = [
    "Instantiate",
    "FreeInstance",
    "SetDebugLogging",
    "Setup",
    "EnterInit",
    "ExitInit",
    "Terminate",
    "Reset",
    "GetReal",
    "SetReal",
    "GetInteger",
    "SetInteger",
    "GetBoolean",
    "SetBoolean",
    "GetString",
    "SetString",
    "DoStep",
    "Status",
    "Unsupported",
    "GetState",
    "SetState",
    "FreeState",
    "StateSize",
    "Serialize",
    "Deserialize",
];

/// Values that break naive code: NaN, infinities, signed zeros, subnormals, extremes.
pub fn special() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(-f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(-5e-324),
        Just(f64::MAX),
        Just(f64::MIN),
        Just(1e300),
        Just(-1e300),
        Just(f64::EPSILON),
        any::<f64>(),
    ]
}

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        2 => 1e-7..1e-1f64,
        2 => special(),
    ]
}

/// Mostly slot 0 (instantiated first), sometimes 1; slot 2 is rarely instantiated.
fn slot() -> impl Strategy<Value = usize> {
    prop_oneof![14 => Just(0usize), 5 => Just(1usize), 1 => 0..INSTANCES]
}

fn vr() -> impl Strategy<Value = Vr> {
    prop_oneof![
        8 => (0usize..64).prop_map(Vr::Known),
        1 => prop_oneof![Just(u32::MAX), Just(14u32), Just(1000u32), any::<u32>()]
            .prop_map(Vr::Raw),
    ]
}

fn arrays() -> impl Strategy<Value = Arrays> {
    (
        vec(vr(), 0..5),
        prop::bool::weighted(0.05),
        prop::bool::weighted(0.05),
    )
        .prop_map(|(vrs, null_vr, null_values)| Arrays {
            vrs,
            null_vr,
            null_values,
        })
}

fn name() -> impl Strategy<Value = Name> {
    prop_oneof![
        8 => "[a-zA-Z0-9_ %]{1,12}".prop_map(|s| Name::Bytes(s.into_bytes())),
        1 => vec(any::<u8>(), 1..16).prop_map(Name::Bytes),
        1 => "\\PC{1,6}".prop_map(|s| Name::Bytes(s.into_bytes())),
        1 => Just(Name::Empty),
        1 => Just(Name::Null),
    ]
}

fn guid() -> impl Strategy<Value = Guid> {
    prop_oneof![
        12 => Just(Guid::Right),
        1 => Just(Guid::Null),
        1 => Just(Guid::Empty),
        1 => "[ -~]{0,3}".prop_map(Guid::Suffixed),
        1 => any::<usize>().prop_map(Guid::Changed),
        1 => "[ -~]{0,40}".prop_map(Guid::Other),
    ]
}

fn instantiate() -> impl Strategy<Value = Op> {
    (
        slot(),
        name(),
        prop_oneof![12 => Just(1i32), 1 => Just(0i32), 1 => any::<i32>()],
        guid(),
        any::<bool>(),
        prop_oneof![
            12 => Just(Callbacks::Full),
            2 => Just(Callbacks::LoggerOnly),
            1 => Just(Callbacks::NoLogger),
            1 => Just(Callbacks::Null),
        ],
        any::<bool>(),
        prop::bool::weighted(0.3),
    )
        .prop_map(
            |(slot, name, fmu_type, guid, null_resources, callbacks, visible, logging_on)| {
                Op::Instantiate {
                    slot,
                    name,
                    fmu_type,
                    guid,
                    null_resources,
                    callbacks,
                    visible,
                    logging_on,
                }
            },
        )
}

fn time() -> impl Strategy<Value = Time> {
    prop_oneof![
        12 => Just(Time::Continue),
        1 => prop_oneof![
            Just(1e-12), Just(-1e-12), Just(1.1e-12), Just(1e-9), Just(1e-6), Just(-1e-3)
        ]
        .prop_map(Time::Offset),
        1 => (-2e-9..2e-9f64).prop_map(Time::Relative),
        1 => special().prop_map(Time::Raw),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => Just(1e-3),
        3 => 1e-6..2e-2f64,
        2 => special(),
        1 => prop_oneof![Just(-1e-3), Just(0.3), Just(1e4), Just(1e10)],
    ]
}

fn into() -> impl Strategy<Value = Into> {
    prop_oneof![
        4 => Just(Into::New),
        3 => (0..STATES).prop_map(Into::Existing),
        1 => Just(Into::NullPointer),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        8 => Just(Mutation::None),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => vec(any::<u8>(), 0..9).prop_map(Mutation::Extend),
        2 => (any::<usize>(), any::<u8>()).prop_map(|(k, b)| Mutation::FlipBit(k, b)),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(k, b)| Mutation::SetByte(k, b)),
        1 => prop_oneof![Just(0u32), Just(2u32), any::<u32>()].prop_map(Mutation::Version),
        1 => any::<u32>().prop_map(Mutation::Length),
        3 => (any::<usize>(), real()).prop_map(|(k, v)| Mutation::Value(k, v)),
    ]
}

fn bytes() -> impl Strategy<Value = Bytes> {
    prop_oneof![
        8 => ((0..BLOBS), mutation()).prop_map(|(k, m)| Bytes::Blob(k, m)),
        1 => vec(any::<u8>(), 0..400).prop_map(Bytes::Random),
        1 => prop_oneof![Just(0usize), Just(64usize), any::<usize>()].prop_map(Bytes::Null),
    ]
}

fn category() -> impl Strategy<Value = Category> {
    prop_oneof![
        6 => (0usize..8).prop_map(Category::Known),
        1 => "[a-zA-Z%]{0,12}".prop_map(Category::Unknown),
        1 => Just(Category::Null),
    ]
}

/// One call.
pub fn op() -> impl Strategy<Value = Op> {
    let s = slot;
    prop_oneof![
        3 => instantiate(),
        1 => s().prop_map(|slot| Op::FreeInstance { slot }),
        1 => (s(), any::<bool>(), vec(category(), 0..4), prop::bool::weighted(0.1)).prop_map(
            |(slot, on, categories, null_array)| Op::SetDebugLogging {
                slot,
                on,
                categories,
                null_array
            }
        ),
        4 => (
            s(),
            prop::option::of(real()),
            prop_oneof![4 => Just(0.0), 1 => real()],
            prop_oneof![2 => Just(None), 2 => Just(Some(3.0)), 1 => prop::option::of(real())],
        )
            .prop_map(|(slot, tolerance, start, stop)| Op::Setup { slot, tolerance, start, stop }),
        4 => s().prop_map(|slot| Op::EnterInit { slot }),
        4 => s().prop_map(|slot| Op::ExitInit { slot }),
        1 => s().prop_map(|slot| Op::Terminate { slot }),
        1 => s().prop_map(|slot| Op::Reset { slot }),
        4 => (s(), arrays()).prop_map(|(slot, arrays)| Op::GetReal { slot, arrays }),
        5 => (s(), arrays(), vec(real(), 0..5))
            .prop_map(|(slot, arrays, values)| Op::SetReal { slot, arrays, values }),
        1 => (s(), arrays()).prop_map(|(slot, arrays)| Op::GetInteger { slot, arrays }),
        2 => (s(), arrays(), vec(prop_oneof![4 => 0..3i32, 1 => any::<i32>()], 0..5))
            .prop_map(|(slot, arrays, values)| Op::SetInteger { slot, arrays, values }),
        1 => (s(), arrays()).prop_map(|(slot, arrays)| Op::GetBoolean { slot, arrays }),
        1 => (s(), arrays(), vec(any::<i32>(), 0..5))
            .prop_map(|(slot, arrays, values)| Op::SetBoolean { slot, arrays, values }),
        1 => (s(), arrays()).prop_map(|(slot, arrays)| Op::GetString { slot, arrays }),
        1 => (s(), arrays(), vec(prop::option::of("[a-z%]{0,6}"), 0..5))
            .prop_map(|(slot, arrays, values)| Op::SetString { slot, arrays, values }),
        12 => (s(), time(), step_size(), any::<bool>())
            .prop_map(|(slot, t, h, no_set_prior)| Op::DoStep { slot, t, h, no_set_prior }),
        2 => (
            s(),
            prop_oneof![
                Just(StatusFn::Status),
                Just(StatusFn::Real),
                Just(StatusFn::Integer),
                Just(StatusFn::Boolean),
                Just(StatusFn::String)
            ],
            prop_oneof![3 => 0..4i32, 1 => any::<i32>()],
            prop::bool::weighted(0.1),
        )
            .prop_map(|(slot, which, kind, null_value)| Op::Status {
                slot,
                which,
                kind,
                null_value
            }),
        1 => (
            s(),
            prop_oneof![
                Just(Unsupported::CancelStep),
                Just(Unsupported::DirectionalDerivative),
                Just(Unsupported::SetRealInputDerivatives),
                Just(Unsupported::GetRealOutputDerivatives),
                Just(Unsupported::SetTime),
                Just(Unsupported::EnterEventMode),
                Just(Unsupported::GetDerivatives)
            ],
        )
            .prop_map(|(slot, which)| Op::Unsupported { slot, which }),
        3 => (s(), into()).prop_map(|(slot, into)| Op::GetState { slot, into }),
        3 => (s(), 0..STATES).prop_map(|(slot, state)| Op::SetState { slot, state }),
        1 => (s(), into()).prop_map(|(slot, state)| Op::FreeState { slot, state }),
        1 => (s(), 0..STATES, prop::bool::weighted(0.1))
            .prop_map(|(slot, state, null_size)| Op::StateSize { slot, state, null_size }),
        3 => (
            s(),
            0..STATES,
            prop_oneof![
                6 => Just(Size::Exact),
                1 => any::<usize>().prop_map(Size::Less),
                1 => any::<usize>().prop_map(Size::More)
            ],
            prop::bool::weighted(0.05),
        )
            .prop_map(|(slot, state, size, null_buffer)| Op::Serialize {
                slot,
                state,
                size,
                null_buffer
            }),
        3 => (s(), bytes(), into())
            .prop_map(|(slot, bytes, into)| Op::Deserialize { slot, bytes, into }),
    ]
}

fn known(vr_index: usize) -> Arrays {
    Arrays {
        vrs: vec![Vr::Known(vr_index)],
        null_vr: false,
        null_values: false,
    }
}

/// A plausible initialization: maybe a reset (from whatever state), setup, enter, maybe a
/// parameter, exit.
fn lifecycle() -> impl Strategy<Value = Vec<Op>> {
    (
        slot(),
        any::<bool>(),
        prop_oneof![Just(None), Just(Some(3.0)), Just(Some(1e6))],
        prop::option::of((5usize..14, real())),
    )
        .prop_map(|(slot, reset, stop, param)| {
            let mut ops = Vec::new();
            if reset {
                ops.push(Op::Reset { slot });
            }
            ops.extend([
                Op::Setup {
                    slot,
                    tolerance: None,
                    start: 0.0,
                    stop,
                },
                Op::EnterInit { slot },
            ]);
            if let Some((k, v)) = param {
                ops.push(Op::SetReal {
                    slot,
                    arrays: known(k),
                    values: vec![v],
                });
            }
            ops.push(Op::ExitInit { slot });
            ops
        })
}

/// A run of good steps with a changing current (vr 0 is `i` in the table order), mostly after
/// a (re-)initialization of the same instance.
fn steps() -> impl Strategy<Value = Vec<Op>> {
    (
        slot(),
        prop::bool::weighted(0.6),
        lifecycle(),
        vec(
            (
                prop_oneof![6 => -8.0..8.0f64, 1 => real()],
                prop::option::weighted(0.2, query()),
            ),
            1..30,
        ),
    )
        .prop_map(|(slot, init, lifecycle, steps)| {
            let mut ops: Vec<Op> = if init {
                lifecycle
                    .into_iter()
                    .map(|op| with_slot(op, slot))
                    .collect()
            } else {
                Vec::new()
            };
            for (i, query) in steps {
                ops.push(Op::SetReal {
                    slot,
                    arrays: known(0),
                    values: vec![i],
                });
                ops.push(Op::DoStep {
                    slot,
                    t: Time::Continue,
                    h: 1e-3,
                    no_set_prior: false,
                });
                ops.extend(query.map(|q| with_slot(q, slot)));
            }
            ops
        })
}

/// A call that leaves a healthy instance healthy when its arguments are good (a getter, a
/// status query, an FMU-state function): interleaved with steps.
fn query() -> impl Strategy<Value = Op> {
    let slot = 0; // with_slot sets the slot of the steps
    prop_oneof![
        3 => arrays().prop_map(move |arrays| Op::GetReal { slot, arrays }),
        1 => arrays().prop_map(move |arrays| Op::GetInteger { slot, arrays }),
        2 => (prop_oneof![Just(StatusFn::Real), Just(StatusFn::Boolean)], 2..4i32)
            .prop_map(move |(which, kind)| Op::Status { slot, which, kind, null_value: false }),
        1 => (0..STATES).prop_map(move |state| Op::StateSize { slot, state, null_size: false }),
        2 => into().prop_map(move |into| Op::GetState { slot, into }),
        1 => (0..STATES).prop_map(move |state| Op::Serialize {
            slot,
            state,
            size: Size::Exact,
            null_buffer: false
        }),
        1 => (any::<bool>(), vec(category(), 0..3)).prop_map(move |(on, categories)| {
            Op::SetDebugLogging { slot, on, categories, null_array: false }
        }),
        1 => Just(Op::Unsupported { slot, which: Unsupported::CancelStep }),
    ]
}

/// The same call on another instance slot.
fn with_slot(mut op: Op, to: usize) -> Op {
    match &mut op {
        Op::Reset { slot }
        | Op::Setup { slot, .. }
        | Op::EnterInit { slot }
        | Op::SetReal { slot, .. }
        | Op::ExitInit { slot }
        | Op::GetReal { slot, .. }
        | Op::GetInteger { slot, .. }
        | Op::Status { slot, .. }
        | Op::StateSize { slot, .. }
        | Op::GetState { slot, .. }
        | Op::Serialize { slot, .. }
        | Op::SetDebugLogging { slot, .. }
        | Op::Unsupported { slot, .. } => *slot = to,
        _ => unreachable!("with_slot of {op:?}"),
    }
    op
}

/// Take a state, serialize it, deserialize (maybe mutated), restore.
fn round_trip() -> impl Strategy<Value = Vec<Op>> {
    (slot(), slot(), 0..STATES, mutation(), into()).prop_map(|(a, b, k, m, into)| {
        vec![
            Op::GetState {
                slot: a,
                into: Into::Existing(k),
            },
            Op::Serialize {
                slot: a,
                state: k,
                size: Size::Exact,
                null_buffer: false,
            },
            Op::Deserialize {
                slot: b,
                bytes: Bytes::Blob(0, m),
                into,
            },
            Op::SetState { slot: b, state: k },
        ]
    })
}

/// A sequence: a plausible instantiation of slot 0 first, then segments of up to `len` calls
/// in all: single random calls, initializations, runs of steps, state round trips.
pub fn sequence(len: usize) -> impl Strategy<Value = Vec<Op>> {
    let good = |slot: usize, logging_on: bool| Op::Instantiate {
        slot,
        name: Name::Bytes(format!("fuzz-{slot}").into_bytes()),
        fmu_type: 1,
        guid: Guid::Right,
        null_resources: false,
        callbacks: Callbacks::Full,
        visible: false,
        logging_on,
    };
    let first = good(0, false);
    let segment = prop_oneof![
        8 => op().prop_map(|op| vec![op]),
        1 => (slot(), prop::bool::weighted(0.2)).prop_map(move |(s, l)| vec![good(s, l)]),
        4 => lifecycle(),
        4 => steps(),
        2 => round_trip(),
    ];
    vec(segment, 1..=len.div_ceil(4).max(1)).prop_map(move |segments| {
        let mut ops = vec![first.clone()];
        ops.extend(segments.into_iter().flatten().take(len));
        ops
    })
}
