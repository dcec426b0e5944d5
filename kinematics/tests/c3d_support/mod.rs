//! A small C3D writer for the C3D tests: every field under the test's control (processor,
//! parameter types and dimensions, event layouts c3dio cannot write, such as a flat list of
//! (minutes, seconds) pairs), and the byte offset of every field, so a fuzz test can change one.
//! It follows the C3D specification; `a_built_file_is_a_real_c3d` in c3d_hardening.rs checks
//! that c3dio reads what it writes.

#![allow(dead_code)]

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    fn code(self) -> u8 {
        match self {
            Processor::Intel => 84,
            Processor::Dec => 85,
            Processor::Mips => 86,
        }
    }

    pub fn i16(self, v: i16) -> [u8; 2] {
        match self {
            Processor::Mips => v.to_be_bytes(),
            _ => v.to_le_bytes(),
        }
    }

    pub fn f32(self, v: f32) -> [u8; 4] {
        match self {
            Processor::Intel => v.to_le_bytes(),
            Processor::Mips => v.to_be_bytes(),
            // VAX F-float: IEEE with an exponent two higher, 16-bit halves swapped.
            Processor::Dec => {
                let b = (v * 4.0).to_le_bytes();
                [b[2], b[3], b[0], b[1]]
            }
        }
    }
}

/// A parameter's value: its type code, dimensions and data bytes are derived from it.
#[derive(Debug, Clone)]
pub enum Value {
    /// Strings padded to the longest: dims `[length, count]` (`[length]` for one string).
    Chars(Vec<String>),
    I16(Vec<i16>),
    F32(Vec<f32>),
    /// One value with no dimensions (a scalar).
    ScalarI16(i16),
    ScalarF32(f32),
    /// Any type code, dimensions and data, as a test states them.
    Raw {
        kind: i8,
        dims: Vec<u8>,
        data: Vec<u8>,
    },
}

#[derive(Debug, Clone)]
pub struct Param {
    pub group: String,
    pub name: String,
    pub value: Value,
}

pub fn param(group: &str, name: &str, value: Value) -> Param {
    Param {
        group: group.into(),
        name: name.into(),
        value,
    }
}

pub fn chars(values: &[&str]) -> Value {
    Value::Chars(values.iter().map(|s| s.to_string()).collect())
}

/// A file to build: points (x, y, z, residual per point per frame) and parameters.
#[derive(Debug, Clone)]
pub struct C3dSpec {
    pub processor: Processor,
    pub rate_hz: f32,
    pub first_frame: u16,
    /// Negative: float data; positive: 16-bit integers times this scale.
    pub scale: f32,
    pub labels: Vec<String>,
    /// frames[f][p] = [x, y, z, residual]; a negative residual marks the sample invalid.
    pub frames: Vec<Vec<[f32; 4]>>,
    /// Parameters besides POINT:USED, FRAMES, SCALE, RATE, DATA_START and LABELS; one named
    /// like those replaces its value.
    pub extra: Vec<Param>,
}

/// Where each field of a built file is, for changing one.
#[derive(Debug, Clone, Default)]
pub struct Layout {
    pub parameter_start: usize,
    /// Per parameter record, in file order: (group, name, record start, type byte).
    pub records: Vec<Record>,
    pub data_start: usize,
}

#[derive(Debug, Clone)]
pub struct Record {
    pub group: String,
    pub name: String,
    /// The name-length byte; the group id is the next byte.
    pub start: usize,
    /// The 16-bit offset to the next record.
    pub offset_at: usize,
    /// The type byte (parameters only), then the dimension count and dimensions.
    pub kind_at: Option<usize>,
    pub data: std::ops::Range<usize>,
}

impl C3dSpec {
    /// Plug-in Gait style angles: hip and knee flexion of both sides plus one marker, from
    /// `(hip_left, knee_left, hip_right, knee_right)` per frame.
    pub fn angles(rate_hz: f32, rows: &[[f64; 4]]) -> C3dSpec {
        let labels = [
            "LHipAngles",
            "LKneeAngles",
            "RHipAngles",
            "RKneeAngles",
            "LASI",
        ];
        C3dSpec {
            processor: Processor::Intel,
            rate_hz,
            first_frame: 1,
            scale: -1.0,
            labels: labels.iter().map(|l| l.to_string()).collect(),
            frames: rows
                .iter()
                .map(|r| {
                    let mut frame: Vec<[f32; 4]> =
                        r.iter().map(|&v| [v as f32, 2.0, -3.0, 0.0]).collect();
                    frame.push([120.0, 350.0, 900.0, 1.0]);
                    frame
                })
                .collect(),
            extra: vec![
                param("POINT", "UNITS", chars(&["mm"])),
                param("POINT", "ANGLE_UNITS", chars(&["deg"])),
            ],
        }
    }

    /// Adds `EVENT:USED`, `LABELS`, `CONTEXTS` and `TIMES` (as `times` states them).
    pub fn with_events(mut self, labels: &[&str], contexts: &[&str], times: Value) -> C3dSpec {
        self.extra.extend([
            param("EVENT", "USED", Value::ScalarI16(labels.len() as i16)),
            param("EVENT", "LABELS", chars(labels)),
            param("EVENT", "CONTEXTS", chars(contexts)),
            param("EVENT", "TIMES", times),
        ]);
        self
    }

    pub fn build(&self) -> Vec<u8> {
        self.build_with_layout().0
    }

    pub fn build_with_layout(&self) -> (Vec<u8>, Layout) {
        let p = self.processor;
        let points = self.labels.len();
        let frames = self.frames.len();
        let float = self.scale < 0.0;
        let mut params = vec![
            param("POINT", "USED", Value::ScalarI16(points as i16)),
            param("POINT", "FRAMES", Value::ScalarI16(frames as i16)),
            param("POINT", "SCALE", Value::ScalarF32(self.scale)),
            param("POINT", "RATE", Value::ScalarF32(self.rate_hz)),
            param("POINT", "DATA_START", Value::ScalarI16(0)),
            param("POINT", "LABELS", Value::Chars(self.labels.clone())),
        ];
        // An extra parameter named like a built-in one takes its place (a test's own count).
        let builtins = params.len();
        for q in &self.extra {
            match params[..builtins]
                .iter_mut()
                .find(|b| b.group == q.group && b.name == q.name)
            {
                Some(builtin) => builtin.value = q.value.clone(),
                None => params.push(q.clone()),
            }
        }
        let mut groups: Vec<String> = Vec::new();
        for q in &params {
            if !groups.contains(&q.group) {
                groups.push(q.group.clone());
            }
        }

        let mut section = vec![0x01, 0x50, 0, p.code()];
        let mut layout = Layout {
            parameter_start: 512,
            ..Layout::default()
        };
        let mut data_start_at = 0;
        let record = |section: &mut Vec<u8>, name: &str, id: i8, body: &[u8]| {
            let start = section.len();
            section.push(name.len() as u8);
            section.push(id as u8);
            section.extend(name.as_bytes());
            let offset_at = section.len();
            // The offset counts from its own first byte to the next record.
            let next = 2 + body.len() + 1;
            section.extend(p.i16(next as i16));
            section.extend(body);
            section.push(0); // no description
            (start, offset_at)
        };
        for (g, group) in groups.iter().enumerate() {
            let (start, offset_at) = record(&mut section, group, -(g as i8 + 1), &[]);
            layout.records.push(Record {
                group: group.clone(),
                name: String::new(),
                start: 512 + start,
                offset_at: 512 + offset_at,
                kind_at: None,
                data: 0..0,
            });
        }
        for q in &params {
            let id = groups.iter().position(|g| *g == q.group).unwrap() as i8 + 1;
            let (kind, dims, data) = encode(p, &q.value);
            let mut body = vec![kind as u8, dims.len() as u8];
            body.extend(&dims);
            let data_in_body = body.len();
            body.extend(&data);
            let (start, offset_at) = record(&mut section, &q.name, id, &body);
            let data_at = 512 + offset_at + 2 + data_in_body;
            if q.group == "POINT" && q.name == "DATA_START" {
                data_start_at = data_at - 512;
            }
            layout.records.push(Record {
                group: q.group.clone(),
                name: q.name.clone(),
                start: 512 + start,
                offset_at: 512 + offset_at,
                kind_at: Some(512 + offset_at + 2),
                data: data_at..data_at + data.len(),
            });
        }
        // The last record's offset is 0: the end of the section.
        let last = layout.records.last().unwrap().offset_at - 512;
        section[last..last + 2].copy_from_slice(&p.i16(0));
        section.resize(section.len().div_ceil(512) * 512, 0);
        let blocks = section.len() / 512;
        section[2] = blocks as u8;
        let data_block = 2 + blocks;
        section[data_start_at..data_start_at + 2].copy_from_slice(&p.i16(data_block as i16));

        let mut header = vec![0u8; 512];
        let mut word = |n: usize, bytes: &[u8]| {
            header[2 * (n - 1)..2 * (n - 1) + bytes.len()].copy_from_slice(bytes);
        };
        word(1, &[0x02, 0x50]);
        word(2, &p.i16(points as i16));
        word(3, &p.i16(0));
        word(4, &p.i16(self.first_frame as i16));
        word(
            5,
            &p.i16((self.first_frame as usize + frames).saturating_sub(1) as i16),
        );
        word(6, &p.i16(10));
        word(7, &p.f32(self.scale));
        word(9, &p.i16(data_block as i16));
        word(11, &p.f32(self.rate_hz));

        let mut data = Vec::new();
        for frame in &self.frames {
            for sample in frame {
                if float {
                    for v in sample {
                        data.extend(p.f32(*v));
                    }
                } else {
                    for v in &sample[..3] {
                        data.extend(p.i16((v / self.scale).round() as i16));
                    }
                    data.extend(p.i16(if sample[3] < 0.0 {
                        -1
                    } else {
                        sample[3] as i16
                    }));
                }
            }
        }
        data.resize(data.len().div_ceil(512) * 512, 0);
        let mut bytes = header;
        bytes.extend(section);
        layout.data_start = bytes.len();
        bytes.extend(data);
        (bytes, layout)
    }
}

fn encode(p: Processor, value: &Value) -> (i8, Vec<u8>, Vec<u8>) {
    match value {
        Value::Chars(strings) => {
            let length = strings.iter().map(String::len).max().unwrap_or(0).max(1);
            let mut data = Vec::new();
            for s in strings {
                let mut b = s.as_bytes().to_vec();
                b.resize(length, b' ');
                data.extend(b);
            }
            let dims = if strings.len() == 1 {
                vec![length as u8]
            } else {
                vec![length as u8, strings.len() as u8]
            };
            (-1, dims, data)
        }
        Value::I16(v) => (
            2,
            vec![v.len() as u8],
            v.iter().flat_map(|&x| p.i16(x)).collect(),
        ),
        Value::F32(v) => (
            4,
            vec![v.len() as u8],
            v.iter().flat_map(|&x| p.f32(x)).collect(),
        ),
        Value::ScalarI16(v) => (2, vec![], p.i16(*v).to_vec()),
        Value::ScalarF32(v) => (4, vec![], p.f32(*v).to_vec()),
        Value::Raw { kind, dims, data } => (*kind, dims.clone(), data.clone()),
    }
}

/// Hip and knee flexion of both sides from Winter's curves (phase 0 at heel strike), the right
/// leg half a stride behind: `seconds` of walking at `stride_s`, heel strikes known exactly.
pub fn walking_rows(rate_hz: f64, seconds: f64, stride_s: f64) -> Vec<[f64; 4]> {
    let (hip, knee) = super::gait_support::winter_curves();
    let n = (seconds * rate_hz).round() as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let left = (t / stride_s).rem_euclid(1.0);
            let right = (t / stride_s + 0.5).rem_euclid(1.0);
            [hip.at(left), knee.at(left), hip.at(right), knee.at(right)]
        })
        .collect()
}
