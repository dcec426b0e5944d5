//! Structure-aware fuzzing of the C3D reader: a valid file (angles and events, each processor
//! type) with one field changed, a header word, a parameter record's name length, group id,
//! offset, type, dimensions or data, a count, the event times or labels, the point data, or
//! the file's length. Import and analysis must return Ok or an error, never panic, and never
//! allocate without bound: this binary's allocator refuses to hold more than 1 GiB, so an
//! allocation sized by a hostile count aborts the test instead of passing unnoticed.
//!
//! Crashes found are kept below as named regression tests.

mod c3d_support;
mod gait_support;

use std::alloc::System;
use std::sync::OnceLock;

use c3d_support::{C3dSpec, Layout, Processor, Value, chars, param, walking_rows};
use kinematics::gait::{self, AnalysisOptions, Format, ImportError, ImportOptions};
use proptest::prelude::*;

#[global_allocator]
static ALLOCATOR: cap::Cap<System> = cap::Cap::new(System, 1 << 30);

const PROCESSORS: [Processor; 3] = [Processor::Intel, Processor::Dec, Processor::Mips];

/// Three seconds of walking with flat-pair events, float or integer data.
fn base_spec(processor: Processor, float: bool) -> C3dSpec {
    let mut spec = C3dSpec::angles(100.0, &walking_rows(100.0, 3.0, 1.1));
    spec.processor = processor;
    spec.scale = if float { -1.0 } else { 0.01 };
    let strikes = [0.0f32, 0.0, 0.0, 1.1, 0.0, 2.2, 0.0, 0.55, 0.0, 1.65];
    spec.with_events(
        &[
            "Foot Strike",
            "Foot Strike",
            "Foot Strike",
            "Foot Strike",
            "Foot Strike",
        ],
        &["Left", "Left", "Left", "Right", "Right"],
        Value::F32(strikes.to_vec()),
    )
}

fn bases() -> &'static Vec<(Vec<u8>, Layout)> {
    static BASES: OnceLock<Vec<(Vec<u8>, Layout)>> = OnceLock::new();
    BASES.get_or_init(|| {
        PROCESSORS
            .iter()
            .flat_map(|&p| [true, false].map(|float| base_spec(p, float).build_with_layout()))
            .collect()
    })
}

/// Import, then analyse what imports: Ok or a clear error, never a panic; what imports holds
/// finite angles within the limit on an increasing time axis.
fn import_and_analyse(bytes: &[u8]) {
    let options = ImportOptions {
        format: Format::C3d,
        sample_rate_hz: Some(100.0),
        ..ImportOptions::default()
    };
    match gait::import(bytes, &options) {
        Ok(recording) => {
            for values in recording.channels().values() {
                assert_eq!(values.len(), recording.times_s().len());
                assert!(values.iter().all(|v| v.is_finite() && v.abs() <= 180.0));
            }
            assert!(recording.times_s().windows(2).all(|w| w[1] > w[0]));
            for event in recording.events() {
                assert!(event.time_s.is_finite());
            }
            for warning in recording.warnings() {
                assert!(!warning.message.contains('\u{1b}'), "{}", warning.message);
            }
            if let Ok(analysis) = gait::analyze(&recording, &AnalysisOptions::default()) {
                serde_json::to_string(&analysis).unwrap();
            }
        }
        Err(err) => assert_clear(&err),
    }
}

fn assert_clear(err: &ImportError) {
    let message = err.to_string();
    assert!(!message.is_empty());
    assert!(message.len() < 64 * 1024, "{} bytes", message.len());
    assert!(!message.contains('\u{1b}'), "{message}");
}

#[derive(Debug, Clone)]
enum Field {
    NameLength,
    GroupId,
    Offset,
    Kind,
    DimCount,
    Dim(usize),
    Data(usize),
}

fn field() -> impl Strategy<Value = Field> {
    prop_oneof![
        Just(Field::NameLength),
        Just(Field::GroupId),
        Just(Field::Offset),
        Just(Field::Kind),
        Just(Field::DimCount),
        (0usize..3).prop_map(Field::Dim),
        (0usize..64).prop_map(Field::Data),
    ]
}

/// Counts that once overflowed or allocated without bound, and ordinary ones.
fn count_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<i16>().prop_map(Value::ScalarI16),
        prop::sample::select(vec![
            0.0f32,
            -1.0,
            1.0,
            65_535.0,
            65_536.0,
            2_000_001.0,
            1e9,
            1e17,
            1e19,
            f32::MAX,
            f32::INFINITY,
            f32::NAN,
        ])
        .prop_map(Value::ScalarF32),
        (
            any::<i8>(),
            prop::collection::vec(any::<u8>(), 0..4),
            prop::collection::vec(any::<u8>(), 0..16)
        )
            .prop_map(|(kind, dims, data)| Value::Raw { kind, dims, data }),
    ]
}

fn count_name() -> impl Strategy<Value = (&'static str, &'static str)> {
    prop::sample::select(vec![
        ("POINT", "USED"),
        ("POINT", "FRAMES"),
        ("POINT", "DATA_START"),
        ("POINT", "SCALE"),
        ("POINT", "RATE"),
        ("EVENT", "USED"),
        ("EVENT", "TIMES"),
        ("EVENT", "LABELS"),
        ("EVENT", "CONTEXTS"),
        ("POINT", "LABELS"),
        ("POINT", "ANGLE_UNITS"),
        ("POINT", "ANGLES"),
        ("POINT", "UNITS"),
        ("TRIAL", "ACTUAL_START_FIELD"),
        ("TRIAL", "ACTUAL_END_FIELD"),
    ])
}

fn event_time() -> impl Strategy<Value = f32> {
    prop_oneof![
        -5.0f32..10.0,
        prop::sample::select(vec![
            0.0f32,
            2.99,
            3.0,
            f32::NAN,
            f32::INFINITY,
            -f32::INFINITY,
            1e30,
            -0.0
        ]),
    ]
}

fn apply(bytes: &mut [u8], layout: &Layout, record: usize, field: &Field, value: u16) {
    let r = &layout.records[record % layout.records.len()];
    let byte = value as u8;
    let at = match *field {
        Field::NameLength => Some(r.start),
        Field::GroupId => Some(r.start + 1),
        Field::Offset => {
            bytes[r.offset_at..r.offset_at + 2].copy_from_slice(&value.to_le_bytes());
            None
        }
        Field::Kind => r.kind_at,
        Field::DimCount => r.kind_at.map(|k| k + 1),
        Field::Dim(i) => r.kind_at.map(|k| k + 2 + i),
        Field::Data(i) => (!r.data.is_empty()).then(|| r.data.start + i % r.data.len()),
    };
    if let Some(at) = at
        && at < bytes.len()
    {
        bytes[at] = byte;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn a_changed_header_word_is_read_or_refused(base in 0usize..6, word in 0usize..256, value: u16) {
        let (bytes, _) = &bases()[base];
        let mut bytes = bytes.clone();
        bytes[2 * word..2 * word + 2].copy_from_slice(&value.to_le_bytes());
        import_and_analyse(&bytes);
    }

    #[test]
    fn a_changed_parameter_record_is_read_or_refused(
        base in 0usize..6, record: usize, field in field(), value: u16,
    ) {
        let (bytes, layout) = &bases()[base];
        let mut bytes = bytes.clone();
        apply(&mut bytes, layout, record, &field, value);
        import_and_analyse(&bytes);
    }

    #[test]
    fn a_changed_count_type_or_dimension_is_read_or_refused(
        processor in 0usize..3, float: bool, (group, name) in count_name(), value in count_value(),
    ) {
        let mut spec = base_spec(PROCESSORS[processor], float);
        spec.extra.retain(|p| !(p.group == group && p.name == name));
        spec.extra.push(param(group, name, value));
        import_and_analyse(&spec.build());
    }

    #[test]
    fn changed_events_are_read_or_refused(
        processor in 0usize..3,
        times in prop::collection::vec(event_time(), 0..24),
        labels in prop::collection::vec("[A-Za-z \u{1b}]{0,12}", 0..8),
        contexts in prop::collection::vec(prop::sample::select(vec!["Left", "Right", "", "General", "l"]), 0..8),
        used in prop::option::of(-2i16..30),
        two_by_n: bool,
    ) {
        let mut spec = base_spec(PROCESSORS[processor], true);
        spec.extra.retain(|p| p.group != "EVENT");
        let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
        spec.extra.push(param("EVENT", "LABELS", chars(&labels)));
        spec.extra.push(param("EVENT", "CONTEXTS", chars(&contexts)));
        if let Some(used) = used {
            spec.extra.push(param("EVENT", "USED", Value::ScalarI16(used)));
        }
        let p = PROCESSORS[processor];
        let times = if two_by_n && times.len() % 2 == 0 && times.len() < 500 {
            Value::Raw {
                kind: 4,
                dims: vec![2, (times.len() / 2) as u8],
                data: times.iter().flat_map(|&t| p.f32(t)).collect(),
            }
        } else {
            Value::F32(times)
        };
        spec.extra.push(param("EVENT", "TIMES", times));
        import_and_analyse(&spec.build());
    }

    #[test]
    fn changed_point_data_or_a_cut_file_is_read_or_refused(
        base in 0usize..6,
        damage in prop::collection::vec((any::<usize>(), any::<u8>()), 1..16),
        cut: Option<usize>,
    ) {
        let (bytes, layout) = &bases()[base];
        let mut bytes = bytes.clone();
        let data = bytes.len() - layout.data_start;
        for (at, value) in damage {
            bytes[layout.data_start + at % data] = value;
        }
        if let Some(cut) = cut {
            bytes.truncate(cut % (bytes.len() + 1));
        }
        import_and_analyse(&bytes);
    }
}

/// The real files of tests/fixtures/recordings/real/c3d (several vendors and processors).
fn real_files() -> &'static Vec<Vec<u8>> {
    static FILES: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    FILES.get_or_init(|| {
        let dir = gait_support::fixture("real/c3d");
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "c3d"))
            .collect();
        paths.sort();
        paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn a_real_file_with_its_header_or_parameters_changed_is_read_or_refused(
        file: usize,
        damage in prop::collection::vec((0usize..8192, any::<u8>()), 1..4),
    ) {
        let files = real_files();
        let mut bytes = files[file % files.len()].clone();
        for (at, value) in damage {
            let at = at % bytes.len();
            bytes[at] = value;
        }
        import_and_analyse(&bytes);
    }
}

// Regression tests: the crashes issue 7 reported, and those this fuzzing found.

#[test]
fn point_used_1e17_as_a_float_is_refused_without_allocating() {
    // Issue 7: "memory allocation failed", an abort no catch_unwind survives (here the capped
    // allocator would abort the test binary).
    let mut spec = base_spec(Processor::Intel, true);
    spec.extra
        .push(param("POINT", "USED", Value::ScalarF32(1e17)));
    let err = gait::import(&spec.build(), &ImportOptions::default()).unwrap_err();
    assert!(matches!(err, ImportError::InvalidC3d { .. }), "{err}");
}

#[test]
fn point_used_1e19_as_a_float_is_refused() {
    // Issue 7: "capacity overflow" panic.
    let mut spec = base_spec(Processor::Mips, false);
    spec.extra
        .push(param("POINT", "USED", Value::ScalarF32(1e19)));
    let err = gait::import(&spec.build(), &ImportOptions::default()).unwrap_err();
    assert!(matches!(err, ImportError::InvalidC3d { .. }), "{err}");
}

#[test]
fn a_group_id_0x80_is_read_or_refused() {
    // Issue 7: `-id` overflowed for i8 -128.
    let (bytes, layout) = &bases()[0];
    for record in 0..layout.records.len() {
        let mut bytes = bytes.clone();
        apply(&mut bytes, layout, record, &Field::GroupId, 0x80);
        import_and_analyse(&bytes);
    }
}

#[test]
fn an_event_count_of_1e19_is_no_overflow() {
    // Found by this fuzzing: `2 * EVENT:USED` overflowed for a float count.
    let mut spec = base_spec(Processor::Intel, true);
    spec.extra
        .retain(|p| p.name != "USED" || p.group != "EVENT");
    spec.extra
        .push(param("EVENT", "USED", Value::ScalarF32(1e19)));
    import_and_analyse(&spec.build());
}
