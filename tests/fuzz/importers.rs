//! The importers with the real recordings mutated: several random changes to one file of
//! `tests/fixtures/recordings/{real,layouts,winter2009}`, imported with every format (auto by
//! content and name, CSV, `.mot`, C3D) and what imports analysed. Never a panic, never an
//! allocation without bound (the binary's capped allocator), and each outcome either a
//! recording that keeps its promises or an error with a short, non-empty message.

use std::path::Path;
use std::sync::OnceLock;

use kinematics::gait::{
    self, AnalysisOptions, Channel, Format, ImportOptions, Joint, MAX_SAMPLE_RATE_HZ,
    MIN_SAMPLE_RATE_HZ,
};
use kinematics::mechanism::Side;
use proptest::prelude::*;
use proptest::sample::Index;

/// A real file: its name and bytes.
struct Real {
    name: String,
    bytes: Vec<u8>,
}

/// Every recording in the three folders (not the scripts, READMEs and truths beside them).
fn corpus() -> &'static Vec<Real> {
    static CORPUS: OnceLock<Vec<Real>> = OnceLock::new();
    CORPUS.get_or_init(|| {
        let root = super::repository().join("tests/fixtures/recordings");
        let mut files = Vec::new();
        for folder in ["real", "layouts", "winter2009"] {
            collect(&root.join(folder), &mut files);
        }
        files.sort_by(|a, b| a.name.cmp(&b.name));
        assert!(files.len() >= 30, "{} real files", files.len());
        files
    })
}

fn collect(dir: &Path, files: &mut Vec<Real>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            collect(&path, files);
            continue;
        }
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ["c3d", "csv", "mot", "sto", "txt"].contains(&ext) {
            files.push(Real {
                name: path.file_name().unwrap().to_string_lossy().into_owned(),
                bytes: std::fs::read(&path).unwrap(),
            });
        }
    }
}

/// Text that numbers, delimiters and encodings go wrong with.
const INSERTS: &[&[u8]] = &[
    b"1e308",
    b"-1e309",
    b"1e-400",
    b"NaN",
    b"nan",
    b"inf",
    b"-Infinity",
    b"99999999999999999999999999999",
    b"-0",
    b"0x1F",
    b"1,5",
    b",",
    b";",
    b"\t",
    b" ",
    b"\r",
    b"\r\n",
    b"\n\n",
    b"\0",
    b"\xff\xfe",
    b"\xc3",
    b"\xed\xa0\x80",
    b"\xef\xbb\xbf",
    b"endheader\n",
    b"nRows=999999999\n",
    b"DataRate=0\n",
    b"inDegrees=no\n",
    b"Sample rate: 1e9 Hz\n",
    b"time,L Hip,L Knee\n",
    b"\"",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Up to 16 bytes set to random values.
    Flip(Vec<(Index, u8)>),
    /// The file cut at a point.
    Truncate(Index),
    /// This file up to a point, then another real file from a point.
    Splice(Index, Index, Index),
    /// A line written twice (`n` times).
    DuplicateLine(Index, usize),
    DeleteLine(Index),
    /// Text inserted at a point.
    Insert(Index, &'static [u8]),
    /// A run of digits at a point made huge.
    HugeNumber(Index, usize),
    /// Every one of one delimiter replaced by another.
    Delimiter(u8, u8),
    /// A little-endian word overwritten (C3D headers and parameters).
    Word(Index, u16),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let delimiter = prop::sample::select(vec![b',', b'\t', b' ', b';', b'\n', b'.', b'|']);
    prop_oneof![
        3 => prop::collection::vec((any::<Index>(), any::<u8>()), 1..16).prop_map(Mutation::Flip),
        2 => any::<Index>().prop_map(Mutation::Truncate),
        1 => (any::<Index>(), any::<Index>(), any::<Index>())
            .prop_map(|(a, f, b)| Mutation::Splice(a, f, b)),
        1 => (any::<Index>(), 1usize..2000).prop_map(|(i, n)| Mutation::DuplicateLine(i, n)),
        1 => any::<Index>().prop_map(Mutation::DeleteLine),
        2 => (any::<Index>(), prop::sample::select(INSERTS)).prop_map(|(i, t)| Mutation::Insert(i, t)),
        1 => (any::<Index>(), 20usize..400).prop_map(|(i, n)| Mutation::HugeNumber(i, n)),
        1 => (delimiter.clone(), delimiter).prop_map(|(a, b)| Mutation::Delimiter(a, b)),
        2 => (any::<Index>(), any::<u16>()).prop_map(|(i, w)| Mutation::Word(i, w)),
    ]
}

fn mutate(bytes: &mut Vec<u8>, mutation: &Mutation) {
    let at = |i: &Index, len: usize| i.index(len + 1);
    match mutation {
        Mutation::Flip(flips) => {
            if !bytes.is_empty() {
                for (i, b) in flips {
                    let i = i.index(bytes.len());
                    bytes[i] = *b;
                }
            }
        }
        Mutation::Truncate(i) => bytes.truncate(at(i, bytes.len())),
        Mutation::Splice(a, file, b) => {
            let other = &corpus()[file.index(corpus().len())].bytes;
            bytes.truncate(at(a, bytes.len()));
            bytes.extend_from_slice(&other[at(b, other.len())..]);
        }
        Mutation::DuplicateLine(i, n) => {
            let mut lines = split_lines(bytes);
            let k = i.index(lines.len());
            let line = lines[k].clone();
            // At most 8 MiB more: a recording's size is bounded by the upload limit, and
            // doubling a 1 MB line 2000 times would test only this test's own memory.
            let n = (*n).min((8 << 20) / line.len().max(1));
            for _ in 0..n {
                lines.insert(k, line.clone());
            }
            *bytes = lines.concat();
        }
        Mutation::DeleteLine(i) => {
            let mut lines = split_lines(bytes);
            let k = i.index(lines.len());
            lines.remove(k);
            *bytes = lines.concat();
        }
        Mutation::Insert(i, text) => {
            let k = at(i, bytes.len());
            bytes.splice(k..k, text.iter().copied());
        }
        Mutation::HugeNumber(i, n) => {
            // The first digit at or after the point gets n more digits.
            let k = at(i, bytes.len());
            if let Some(d) = bytes[k..].iter().position(u8::is_ascii_digit) {
                let k = k + d;
                bytes.splice(k..k, std::iter::repeat_n(b'9', *n));
            }
        }
        Mutation::Delimiter(from, to) => {
            for b in bytes.iter_mut() {
                if b == from {
                    *b = *to;
                }
            }
        }
        Mutation::Word(i, w) => {
            if bytes.len() >= 2 {
                let k = i.index(bytes.len() - 1);
                bytes[k..k + 2].copy_from_slice(&w.to_le_bytes());
            }
        }
    }
}

/// The lines of `bytes`, each with its `\n` (at least one, possibly empty, line).
fn split_lines(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut lines: Vec<Vec<u8>> = bytes
        .split_inclusive(|&b| b == b'\n')
        .map(<[u8]>::to_vec)
        .collect();
    if lines.is_empty() {
        lines.push(Vec::new());
    }
    lines
}

/// The options each mutated file is imported with: auto-detection with and without its name,
/// and each format forced; the Winter file's columns also mapped (its names are its own).
fn options(name: &str) -> Vec<ImportOptions> {
    let winter = vec![
        (
            "hip_flex_filt6Hz_deg".to_string(),
            Channel::new(Joint::Hip, Side::Right),
        ),
        (
            "knee_flex_filt6Hz_deg".to_string(),
            Channel::new(Joint::Knee, Side::Right),
        ),
    ];
    let mut all = vec![
        ImportOptions {
            file_name: Some(name.to_string()),
            ..ImportOptions::default()
        },
        ImportOptions::default(),
        ImportOptions {
            file_name: Some(name.to_string()),
            mapping: winter,
            ..ImportOptions::default()
        },
    ];
    for format in [Format::Csv, Format::Mot, Format::C3d] {
        all.push(ImportOptions {
            format,
            sample_rate_hz: Some(100.0),
            ..ImportOptions::default()
        });
    }
    all
}

/// Import and analyse: Ok with every promise kept, or an error with a clear message.
pub fn check(bytes: &[u8], options: &ImportOptions) -> Result<(), TestCaseError> {
    match gait::import(bytes, options) {
        Ok(recording) => {
            let rate = recording.sample_rate_hz();
            prop_assert!(
                (MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&rate),
                "rate {rate}"
            );
            prop_assert!(recording.times_s().iter().all(|t| t.is_finite()));
            prop_assert!(recording.times_s().windows(2).all(|w| w[1] > w[0]));
            for values in recording.channels().values() {
                prop_assert_eq!(values.len(), recording.samples());
                prop_assert!(values.iter().all(|v| v.is_finite() && v.abs() <= 180.0));
            }
            for event in recording.events() {
                prop_assert!(event.time_s.is_finite());
            }
            match gait::analyze(&recording, &AnalysisOptions::default()) {
                Ok(analysis) => {
                    prop_assert!(analysis.cadence_steps_per_min.is_finite());
                    prop_assert!(analysis.cycle_duration_s.mean.is_finite());
                    for curve in analysis
                        .mean_cycle
                        .values()
                        .chain(analysis.sd_cycle.values())
                    {
                        prop_assert!(curve.iter().all(|v| v.is_finite()));
                    }
                    serde_json::to_string(&analysis).unwrap();
                }
                Err(err) => clear(&err.to_string())?,
            }
        }
        Err(err) => {
            clear(&err.to_string())?;
            serde_json::to_string(&err).unwrap();
        }
    }
    Ok(())
}

fn clear(message: &str) -> Result<(), TestCaseError> {
    prop_assert!(!message.trim().is_empty());
    prop_assert!(
        message.len() < 4096,
        "{} bytes: {}",
        message.len(),
        &message[..message.floor_char_boundary(400)]
    );
    prop_assert!(!message.contains('\u{1b}'), "{message}");
    Ok(())
}

proptest! {
    #![proptest_config(super::config(600))]

    #[test]
    fn a_real_file_with_random_changes_imports_or_is_refused_clearly(
        file in any::<Index>(),
        mutations in prop::collection::vec(mutation(), 1..5),
    ) {
        let real = &corpus()[file.index(corpus().len())];
        let mut bytes = real.bytes.clone();
        for m in &mutations {
            mutate(&mut bytes, m);
        }
        for options in options(&real.name) {
            check(&bytes, &options)?;
        }
    }
}

#[test]
fn every_real_file_unchanged_passes_the_check() {
    for real in corpus() {
        for options in options(&real.name) {
            check(&real.bytes, &options).unwrap_or_else(|e| panic!("{}: {e}", real.name));
        }
    }
}
