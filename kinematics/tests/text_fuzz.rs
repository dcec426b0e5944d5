//! Structure-aware fuzzing of the text formats (issue 7): valid goniometer CSV, OpenSim `.mot`
//! and Vicon Nexus CSV files with one thing changed (a cell, a header value, the separator,
//! the rate line, the units line, the line endings, a huge cell, a byte-order mark, a line
//! dropped or doubled, the file cut short, stray bytes). Import must never panic and must
//! return either a recording that keeps every promise (finite angles within 180 degrees,
//! strictly increasing finite times, a rate in range) or an error with a short message; the
//! analysis of what imports must not panic either. Each crash found is kept below as a named
//! regression test.

use kinematics::gait::{
    self, AnalysisOptions, ImportOptions, MAX_SAMPLE_RATE_HZ, MIN_SAMPLE_RATE_HZ,
};
use proptest::prelude::*;

#[derive(Debug, Clone, Copy)]
enum Kind {
    Csv,
    Mot,
    Nexus,
}

fn pattern(frame: usize) -> (f64, f64) {
    let p = std::f64::consts::TAU * frame as f64 / 110.0;
    (
        10.0 + 20.0 * p.cos(),
        30.0 - 28.0 * (2.0 * p + 0.5).cos() * (0.5 + 0.5 * (p - 1.0).sin()),
    )
}

/// A valid file of the kind: 4 s at 100 Hz, both legs.
fn valid(kind: Kind) -> String {
    let frames = 400;
    let mut out = String::new();
    match kind {
        Kind::Csv => {
            out.push_str(
                "Sample rate: 100 Hz\nUnits: deg\ntime,L Hip,L Knee,R Hip,R Knee,Force (N)\n",
            );
            for f in 0..frames {
                let (h, k) = pattern(f);
                let (hl, kl) = pattern(f + 55);
                out.push_str(&format!(
                    "{:.2},{hl:.4},{kl:.4},{h:.4},{k:.4},{}\n",
                    f as f64 / 100.0,
                    f % 13
                ));
            }
        }
        Kind::Mot => {
            out.push_str(
                "Coordinates\nversion=1\nnRows=400\nnColumns=6\ninDegrees=yes\nDataRate=100\n\
                 endheader\ntime\tpelvis_tilt\thip_flexion_r\tknee_angle_r\thip_flexion_l\tknee_angle_l\n",
            );
            for f in 0..frames {
                let (h, k) = pattern(f);
                let (hl, kl) = pattern(f + 55);
                out.push_str(&format!(
                    "{:.2}\t2.0\t{h:.4}\t{:.4}\t{hl:.4}\t{:.4}\n",
                    f as f64 / 100.0,
                    -k,
                    -kl
                ));
            }
        }
        Kind::Nexus => {
            out.push_str(
                "Model Outputs\n100\n,,P:LHipAngles,,,P:LKneeAngles,,,P:RHipAngles,,,P:RKneeAngles,,,P:RKneeMoment,,\n\
                 Frame,Sub Frame,X,Y,Z,X,Y,Z,X,Y,Z,X,Y,Z,X,Y,Z\n\
                 ,,deg,deg,deg,deg,deg,deg,deg,deg,deg,deg,deg,deg,N.mm/kg,N.mm/kg,N.mm/kg\n",
            );
            for f in 0..frames {
                let (h, k) = pattern(f);
                let (hl, kl) = pattern(f + 55);
                out.push_str(&format!(
                    "{},0,{hl:.4},1,2,{kl:.4},1,2,{h:.4},1,2,{k:.4},1,2,,,\n",
                    f + 1
                ));
            }
            out.push_str(
                "\nTrajectories\n100\n,,P:LKNE,,\nFrame,Sub Frame,X,Y,Z\n,,mm,mm,mm\n1,0,1,2,3\n",
            );
        }
    }
    out
}

/// The one thing changed.
#[derive(Debug, Clone)]
enum Mutation {
    /// Line (modulo the line count), field (modulo its fields), new text.
    Cell(usize, usize, String),
    /// The value after the first `=` or `:` of a header line, or the Nexus rate line.
    HeaderValue(usize, String),
    /// Every `,` and `\t` of one line (or all lines) becomes this separator.
    Separator(Option<usize>, char),
    LineEndings(&'static str),
    Bom(&'static [u8]),
    DropLine(usize),
    DoubleLine(usize),
    CutAt(usize),
    InsertBytes(usize, Vec<u8>),
}

fn replacement() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("abc".to_string()),
        Just("NaN".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("1e-320".to_string()),
        Just("1,5".to_string()),
        Just("\"".to_string()),
        Just("0".to_string()),
        Just("1e300".to_string()),
        Just("\u{1b}[31m".to_string()),
        Just("deg".to_string()),
        Just("rad".to_string()),
        Just("no".to_string()),
        Just("Model Outputs".to_string()),
        Just("endheader".to_string()),
        (1usize..200_000).prop_map(|n| "9".repeat(n)),
        (1usize..100_000).prop_map(|n| "x".repeat(n)),
        "[ -~]{0,12}",
        any::<f64>().prop_map(|x| format!("{x}")),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<usize>(), replacement()).prop_map(|(l, f, t)| Mutation::Cell(l, f, t)),
        2 => (0usize..8, replacement()).prop_map(|(l, t)| Mutation::HeaderValue(l, t)),
        1 => (prop::option::of(any::<usize>()), prop::sample::select(vec![',', ';', '\t', ' ', '|']))
            .prop_map(|(l, c)| Mutation::Separator(l, c)),
        1 => prop::sample::select(vec!["\r\n", "\r", "\n\n", "\u{2028}"]).prop_map(Mutation::LineEndings),
        1 => prop::sample::select(vec![&b"\xEF\xBB\xBF"[..], &b"\xFF\xFE"[..], &b"\xFE\xFF"[..], &b"\xEF\xBB"[..]])
            .prop_map(Mutation::Bom),
        1 => any::<usize>().prop_map(Mutation::DropLine),
        1 => any::<usize>().prop_map(Mutation::DoubleLine),
        1 => any::<usize>().prop_map(Mutation::CutAt),
        1 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..16)).prop_map(|(at, b)| Mutation::InsertBytes(at, b)),
    ]
}

fn mutate(text: &str, mutation: &Mutation) -> Vec<u8> {
    let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
    let n = lines.len();
    match mutation {
        Mutation::Cell(line, field, new) => {
            let line = &mut lines[line % n];
            let sep = if line.contains('\t') { '\t' } else { ',' };
            let mut fields: Vec<&str> = line.split(sep).collect();
            let k = field % fields.len();
            fields[k] = new;
            *line = fields.join(&sep.to_string());
        }
        Mutation::HeaderValue(line, new) => {
            let line = &mut lines[line % n.min(8)];
            *line = match line.find(['=', ':']) {
                Some(at) => format!("{}{new}", &line[..=at]),
                None => new.clone(),
            };
        }
        Mutation::Separator(line, sep) => {
            let change = |l: &mut String| *l = l.replace([',', '\t'], &sep.to_string());
            match line {
                Some(k) => change(&mut lines[k % n]),
                None => lines.iter_mut().for_each(change),
            }
        }
        Mutation::LineEndings(ending) => return lines.join(ending).into_bytes(),
        Mutation::Bom(bom) => {
            let mut out = bom.to_vec();
            out.extend_from_slice(text.as_bytes());
            return out;
        }
        Mutation::DropLine(k) => {
            lines.remove(k % n);
        }
        Mutation::DoubleLine(k) => {
            let line = lines[k % n].clone();
            lines.insert(k % n, line);
        }
        Mutation::CutAt(at) => {
            let bytes = text.as_bytes();
            return bytes[..at % bytes.len()].to_vec();
        }
        Mutation::InsertBytes(at, inserted) => {
            let mut bytes = text.as_bytes().to_vec();
            let at = at % bytes.len();
            bytes.splice(at..at, inserted.iter().copied());
            return bytes;
        }
    }
    lines.join("\n").into_bytes()
}

/// Import, and analyse what imports: never a panic, and every promise kept.
fn check(bytes: &[u8], options: &ImportOptions) -> Result<(), TestCaseError> {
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
            if let Ok(analysis) = gait::analyze(&recording, &AnalysisOptions::default()) {
                prop_assert!(analysis.cadence_steps_per_min.is_finite());
                prop_assert!(analysis.cycle_duration_s.mean.is_finite());
                prop_assert!(analysis.cycle_duration_s.sd.is_finite());
                for curve in analysis
                    .mean_cycle
                    .values()
                    .chain(analysis.sd_cycle.values())
                {
                    prop_assert!(curve.iter().all(|v| v.is_finite()));
                }
                prop_assert!(analysis.range_of_motion_deg.values().all(|v| v.is_finite()));
                serde_json::to_string(&analysis).unwrap();
            }
        }
        Err(err) => {
            let message = err.to_string();
            prop_assert!(!message.is_empty());
            prop_assert!(
                message.len() < 4000,
                "{} bytes: {}",
                message.len(),
                &message[..400]
            );
            serde_json::to_string(&err).unwrap();
        }
    }
    Ok(())
}

fn options_for(kind: Kind) -> ImportOptions {
    ImportOptions {
        file_name: Some(
            match kind {
                Kind::Csv => "walk.csv",
                Kind::Mot => "walk.mot",
                Kind::Nexus => "walk.csv",
            }
            .into(),
        ),
        ..ImportOptions::default()
    }
}

#[test]
fn the_unchanged_files_import() {
    for kind in [Kind::Csv, Kind::Mot, Kind::Nexus] {
        let recording = gait::import(valid(kind).as_bytes(), &options_for(kind)).unwrap();
        assert_eq!(recording.channels().len(), 4, "{kind:?}");
        gait::analyze(&recording, &AnalysisOptions::default()).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 150,
        // Crashes are kept as named tests below, not in a seed file.
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_csv_with_one_thing_changed_imports_or_is_refused_clearly(m in mutation()) {
        check(&mutate(&valid(Kind::Csv), &m), &options_for(Kind::Csv))?;
    }

    #[test]
    fn a_mot_with_one_thing_changed_imports_or_is_refused_clearly(m in mutation()) {
        check(&mutate(&valid(Kind::Mot), &m), &options_for(Kind::Mot))?;
    }

    #[test]
    fn a_nexus_csv_with_one_thing_changed_imports_or_is_refused_clearly(m in mutation()) {
        check(&mutate(&valid(Kind::Nexus), &m), &options_for(Kind::Nexus))?;
    }
}

// --- Regressions: the crashes and stalls of issue 7, each kept as a named test -------------

/// A 4.3 MB CSV of 10,000 columns aborted the process (room reserved for every column times
/// the sample limit): now refused by the column limit before anything is allocated for it.
#[test]
fn regression_ten_thousand_columns_are_refused_not_reserved() {
    let row = vec!["0.5"; 10_000].join(",");
    let text = format!("{row}\n").repeat(110);
    let err = gait::import(text.as_bytes(), &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(err, gait::ImportError::TooManyColumns { .. }),
        "{err}"
    );
}

/// A single 100 MB line took 52 s and 5.7 GB before it was refused; it is refused by its
/// length now, before it is split (10 MB here, to keep the suite light).
#[test]
fn regression_one_huge_line_is_refused_by_its_length() {
    let text = format!("time,R Hip,R Knee\n{}\n", "1,".repeat(5 * 1024 * 1024));
    let err = gait::import(text.as_bytes(), &ImportOptions::default()).unwrap_err();
    assert_eq!(
        err,
        gait::ImportError::LineTooLong {
            line: 2,
            limit: gait::MAX_LINE_BYTES,
            found: 10 * 1024 * 1024
        }
    );
}

/// `--rate 1e300` overflowed the detector's lag arithmetic.
#[test]
fn regression_a_rate_of_1e300_is_refused() {
    let mut text = String::from("R Hip,R Knee\n");
    for f in 0..400 {
        let (h, k) = pattern(f);
        text.push_str(&format!("{h},{k}\n"));
    }
    let options = ImportOptions {
        sample_rate_hz: Some(1e300),
        ..ImportOptions::default()
    };
    let err = gait::import(text.as_bytes(), &options).unwrap_err();
    assert!(
        matches!(err, gait::ImportError::SampleRateOutOfRange { .. }),
        "{err}"
    );
}

/// A 10 MB cell was echoed whole in the error message.
#[test]
fn regression_a_ten_megabyte_cell_is_not_echoed() {
    let mut text = valid(Kind::Csv);
    let at = text.find("\n0.50,").unwrap() + 1;
    text.insert_str(at, &"7".repeat(200_000));
    let message = gait::import(text.as_bytes(), &options_for(Kind::Csv))
        .unwrap_err()
        .to_string();
    assert!(message.len() < 300, "{} bytes", message.len());
}
