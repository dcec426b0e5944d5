//! A C3D file whose parameter section is as hard to read as its size allows: a walking trial
//! (four Plug-in Gait angle points and a marker, events) whose real parameters come after
//! hundreds of thousands of one-letter groups and one-letter parameters, half of them in
//! groups the file never defines. Shared by the parameter benchmark and its regression test.
//! Written byte by byte from the C3D specification (not with `c3d_support`'s builder, which
//! numbers groups 1 to 127 and cannot repeat a group id).

#![allow(dead_code)]

/// The trial inside the file: what the test checks the import against.
pub struct Trial {
    pub rate_hz: f64,
    /// Per frame: left hip, left knee, right hip, right knee (degrees).
    pub rows: Vec<[f32; 4]>,
    /// Left and right foot strikes, seconds.
    pub strikes: Vec<(bool, f32)>,
}

pub fn trial() -> Trial {
    let rate_hz = 100.0;
    let stride = 1.1;
    let rows = (0..600)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let phase = |offset: f64| std::f64::consts::TAU * (t / stride + offset);
            [
                (20.0 * phase(0.0).cos() + 10.0) as f32,
                (30.0 - 28.0 * phase(0.1).cos()) as f32,
                (20.0 * phase(0.5).cos() + 10.0) as f32,
                (30.0 - 28.0 * phase(0.6).cos()) as f32,
            ]
        })
        .collect();
    let strikes = (0..5)
        .flat_map(|k| {
            let left = k as f32 * stride as f32;
            [(true, left), (false, left + 0.55)]
        })
        .collect();
    Trial {
        rate_hz,
        rows,
        strikes,
    }
}

fn record(section: &mut Vec<u8>, name: &str, id: i8, body: &[u8]) {
    section.push(name.len() as u8);
    section.push(id as u8);
    section.extend(name.as_bytes());
    // From the offset's own first byte to the next record: itself, the body, the description.
    section.extend(((2 + body.len() + 1) as i16).to_le_bytes());
    section.extend(body);
    section.push(0);
}

fn parameter(section: &mut Vec<u8>, group: i8, name: &str, kind: i8, dims: &[u8], data: &[u8]) {
    let mut body = vec![kind as u8, dims.len() as u8];
    body.extend(dims);
    body.extend(data);
    record(section, name, group, &body);
}

fn chars(section: &mut Vec<u8>, group: i8, name: &str, strings: &[&str]) {
    let length = strings.iter().map(|s| s.len()).max().unwrap_or(1);
    let mut data = Vec::new();
    for s in strings {
        let mut b = s.as_bytes().to_vec();
        b.resize(length, b' ');
        data.extend(b);
    }
    parameter(
        section,
        group,
        name,
        -1,
        &[length as u8, strings.len() as u8],
        &data,
    );
}

/// The trial's file with a parameter section of at least `section_bytes` (Intel, float data).
pub fn file(section_bytes: usize) -> Vec<u8> {
    let trial = trial();
    let frames = trial.rows.len();
    let labels = [
        "LHipAngles",
        "LKneeAngles",
        "RHipAngles",
        "RKneeAngles",
        "LASI",
    ];
    let mut section = vec![0x01, 0x50, 0, 84];
    // Filler: one-letter groups (ids 3 to 62, each defined many times over) and one-letter
    // parameters, every other one in a group (63 to 122) the file defines nowhere: a reader
    // that looks a parameter's group up by a scan of the groups pays the whole list for each.
    let mut k = 0usize;
    while section.len() < section_bytes {
        let letter = (b'A' + (k % 26) as u8) as char;
        let name = letter.to_string();
        let id = 3 + (k % 60) as i8; // groups 3..=62 exist
        record(&mut section, &name, -id, &[]);
        let undefined = 63 + (k % 60) as i8; // 63..=122 never do
        let group = if k.is_multiple_of(2) { id } else { undefined };
        parameter(&mut section, group, &name, 1, &[], &[k as u8]);
        k += 1;
    }
    // The real groups and parameters, after all that.
    record(&mut section, "POINT", -1, &[]);
    record(&mut section, "EVENT", -2, &[]);
    let i16s = |v: i16| v.to_le_bytes();
    parameter(&mut section, 1, "USED", 2, &[], &i16s(labels.len() as i16));
    parameter(&mut section, 1, "FRAMES", 2, &[], &i16s(frames as i16));
    parameter(&mut section, 1, "SCALE", 4, &[], &(-1.0f32).to_le_bytes());
    parameter(
        &mut section,
        1,
        "RATE",
        4,
        &[],
        &(trial.rate_hz as f32).to_le_bytes(),
    );
    let data_start_at = section.len() + 2 + "DATA_START".len() + 2 + 2;
    parameter(&mut section, 1, "DATA_START", 2, &[], &i16s(0));
    chars(&mut section, 1, "LABELS", &labels);
    chars(&mut section, 1, "UNITS", &["mm"]);
    chars(&mut section, 1, "ANGLE_UNITS", &["deg"]);
    let n = trial.strikes.len();
    parameter(&mut section, 2, "USED", 2, &[], &i16s(n as i16));
    let contexts: Vec<&str> = trial
        .strikes
        .iter()
        .map(|(left, _)| if *left { "Left" } else { "Right" })
        .collect();
    chars(&mut section, 2, "CONTEXTS", &contexts);
    chars(&mut section, 2, "LABELS", &vec!["Foot Strike"; n]);
    let times: Vec<u8> = trial
        .strikes
        .iter()
        .flat_map(|(_, t)| [0.0f32.to_le_bytes(), t.to_le_bytes()])
        .flatten()
        .collect();
    parameter(&mut section, 2, "TIMES", 4, &[2, n as u8], &times);
    // The record after the last one has a name length and group id of 0: the section's end.
    section.extend([0, 0]);
    section.resize(section.len().div_ceil(512) * 512, 0);
    let blocks = section.len() / 512;
    section[2] = blocks.min(255) as u8;
    let data_block = 2 + blocks;
    section[data_start_at..data_start_at + 2].copy_from_slice(&i16s(data_block as i16));

    let mut header = vec![0u8; 512];
    let mut word = |n: usize, bytes: &[u8]| {
        header[2 * (n - 1)..2 * (n - 1) + bytes.len()].copy_from_slice(bytes);
    };
    word(1, &[0x02, 0x50]);
    word(2, &i16s(labels.len() as i16));
    word(4, &i16s(1));
    word(5, &i16s(frames as i16));
    word(7, &(-1.0f32).to_le_bytes());
    word(9, &i16s(data_block as i16));
    word(11, &(trial.rate_hz as f32).to_le_bytes());
    let mut bytes = header;
    bytes.extend(section);
    for row in &trial.rows {
        for angle in row {
            for v in [*angle, 2.0, -3.0, 0.0] {
                bytes.extend(v.to_le_bytes());
            }
        }
        for v in [120.0f32, 350.0, 900.0, 1.0] {
            bytes.extend(v.to_le_bytes());
        }
    }
    bytes.resize(bytes.len().div_ceil(512) * 512, 0);
    bytes
}
