//! The C3D binary layout, read defensively: the 512-byte header, the parameter section (groups
//! and typed, dimensioned parameters), and 3D point samples in float or scaled-integer form
//! for the three processor types (Intel, DEC, MIPS).
//!
//! Why not `c3dio::C3d::from_bytes`: c3dio 0.8 trusts the header's block numbers and event
//! counts when slicing (`bytes[512..512 * (data_start - 1)]`, header event slots past 18), so
//! a malformed upload panics instead of failing, and it reads event times only from the
//! header's 18 slots, not from the `EVENT:TIMES` parameter that Vicon Nexus writes. Every
//! offset here is checked; c3dio's writer is used by the tests to produce files.
//!
//! What a file cannot do here: make the reader allocate or index by a count it states (every
//! count and offset is checked against the file's real size first), or make it slow
//! (parameters are indexed once by `GROUP:NAME`, groups by id; the record walk only moves
//! forward: linear in the section's size, measured in `benches/c3d_params.rs`). A record
//! offset that points at no record, as in some SGI files whose writer swapped its bytes, is
//! replaced by the record's own end. Trials beyond 65,535 frames, which the 16-bit header
//! cannot count, take their frames from `TRIAL:ACTUAL_START_FIELD` / `ACTUAL_END_FIELD`.
//! A data section that holds fewer whole frames than stated is read as far as it goes (as
//! ezc3d reads it), and the import warns.

use std::collections::HashMap;

use super::error::{ImportError, MAX_SAMPLES};
use crate::excerpt::excerpt;

const BLOCK: usize = 512;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Processor {
    Intel,
    Dec,
    Mips,
}

pub(crate) struct C3dFile<'a> {
    bytes: &'a [u8],
    processor: Processor,
    header: Header,
    parameters: Vec<Parameter<'a>>,
    /// `GROUP:NAME` (upper case) -> place in `parameters`: one lookup is O(1), not a scan.
    index: HashMap<String, usize>,
}

struct Header {
    point_count: u16,
    analog_per_frame: u16,
    first_frame: u16,
    last_frame: u16,
    scale: f32,
    data_start_block: u16,
    frame_rate: f32,
}

struct Parameter<'a> {
    group: String,
    name: String,
    /// -1 char, 1 byte, 2 int16, 4 float.
    kind: i8,
    dims: Vec<usize>,
    data: &'a [u8],
}

/// Where the point data is and how to decode it.
pub(crate) struct PointLayout {
    pub labels: Vec<String>,
    pub frames: usize,
    /// The frames the header and `POINT:FRAMES` state when the data section holds fewer
    /// whole frames (a file cut short, or a writer that kept the count of the whole capture):
    /// only the frames present are read, and the import says so.
    pub stated_frames: Option<usize>,
    pub first_frame: usize,
    pub rate_hz: f64,
    float: bool,
    scale: f64,
    data_offset: usize,
    frame_bytes: usize,
}

fn invalid(reason: impl Into<String>, offset: usize) -> ImportError {
    ImportError::InvalidC3d {
        reason: reason.into(),
        offset,
    }
}

fn take<const N: usize>(bytes: &[u8], at: usize, what: &str) -> Result<[u8; N], ImportError> {
    at.checked_add(N)
        .and_then(|end| bytes.get(at..end))
        .and_then(|s| s.try_into().ok())
        .ok_or_else(|| invalid(format!("the file ends inside {what}"), at))
}

impl Processor {
    fn i16(self, b: [u8; 2]) -> i16 {
        match self {
            Processor::Mips => i16::from_be_bytes(b),
            _ => i16::from_le_bytes(b),
        }
    }

    fn u16(self, b: [u8; 2]) -> u16 {
        self.i16(b) as u16
    }

    fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            // VAX F-float: word-swapped, exponent bias two higher than IEEE (value / 4).
            Processor::Dec => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
        }
    }
}

impl<'a> C3dFile<'a> {
    pub(crate) fn parse(bytes: &'a [u8]) -> Result<C3dFile<'a>, ImportError> {
        let [parameter_block, magic] = take::<2>(bytes, 0, "the header")?;
        if magic != 0x50 {
            return Err(ImportError::NotC3d { found: magic });
        }
        if parameter_block < 2 {
            return Err(invalid(
                "the parameter section must start at block 2 or later",
                0,
            ));
        }
        let parameter_start = (parameter_block as usize - 1) * BLOCK;
        let [_, _, _, processor_byte] = take::<4>(bytes, parameter_start, "the parameter section")?;
        let processor = match processor_byte {
            84 => Processor::Intel,
            85 => Processor::Dec,
            86 => Processor::Mips,
            other => {
                return Err(invalid(
                    format!("unknown processor type {other} (84, 85 or 86 expected)"),
                    parameter_start + 3,
                ));
            }
        };
        let head = take::<BLOCK>(bytes, 0, "the header")?;
        let word = |n: usize| processor.u16([head[2 * (n - 1)], head[2 * (n - 1) + 1]]);
        let float = |n: usize| {
            let at = 2 * (n - 1);
            processor.f32([head[at], head[at + 1], head[at + 2], head[at + 3]])
        };
        let header = Header {
            point_count: word(2),
            analog_per_frame: word(3),
            first_frame: word(4),
            last_frame: word(5),
            scale: float(7),
            data_start_block: word(9),
            frame_rate: float(11),
        };
        let parameters = parse_parameters(bytes, parameter_start + 4, processor)?;
        let mut index = HashMap::with_capacity(parameters.len());
        for (i, p) in parameters.iter().enumerate() {
            // The first of two parameters with the same name is the one read.
            index.entry(key(&p.group, &p.name)).or_insert(i);
        }
        Ok(C3dFile {
            bytes,
            processor,
            header,
            parameters,
            index,
        })
    }

    fn parameter(&self, group: &str, name: &str) -> Option<&Parameter<'a>> {
        self.index
            .get(&key(group, name))
            .map(|&i| &self.parameters[i])
    }

    /// Every numeric value of a parameter, as f64 (chars are not numbers: None).
    pub(crate) fn numbers(&self, group: &str, name: &str) -> Option<Vec<f64>> {
        let p = self.parameter(group, name)?;
        let values = match p.kind {
            1 => p.data.iter().map(|&b| b as f64).collect(),
            2 => p
                .data
                .chunks_exact(2)
                .map(|c| self.processor.i16([c[0], c[1]]) as f64)
                .collect(),
            4 => p
                .data
                .chunks_exact(4)
                .map(|c| self.processor.f32([c[0], c[1], c[2], c[3]]) as f64)
                .collect(),
            _ => return None,
        };
        Some(values)
    }

    /// The dimensions of a parameter, e.g. `[2, n]` for `EVENT:TIMES`.
    pub(crate) fn dims(&self, group: &str, name: &str) -> Option<&[usize]> {
        self.parameter(group, name).map(|p| p.dims.as_slice())
    }

    /// A count parameter (`POINT:USED`, `POINT:FRAMES`): int16 read as unsigned, a byte, or a
    /// float (saturated: a count of 1e19 becomes `usize::MAX`, which the caller then refuses
    /// against the file's size).
    pub(crate) fn count(&self, group: &str, name: &str) -> Option<usize> {
        let p = self.parameter(group, name)?;
        match p.kind {
            1 => p.data.first().map(|&b| b as usize),
            2 => {
                let c = p.data.get(..2)?;
                Some(self.processor.u16([c[0], c[1]]) as usize)
            }
            4 => {
                let c = p.data.get(..4)?;
                let v = self.processor.f32([c[0], c[1], c[2], c[3]]) as f64;
                (v.is_finite() && v >= 0.0).then_some(v as usize)
            }
            _ => None,
        }
    }

    /// A character parameter as strings: dims `[length, count]` hold `count` strings.
    pub(crate) fn strings(&self, group: &str, name: &str) -> Option<Vec<String>> {
        let p = self.parameter(group, name)?;
        if p.kind != -1 {
            return None;
        }
        let length = p.dims.first().copied().unwrap_or(p.data.len()).max(1);
        Some(
            p.data
                .chunks(length)
                .map(|c| {
                    String::from_utf8_lossy(c)
                        .trim()
                        .trim_matches('\0')
                        .to_string()
                })
                .collect(),
        )
    }

    /// The point section: labels, frames, rate and where the samples are. Every count is
    /// checked against the file's size before anything is allocated for it.
    pub(crate) fn point_layout(&self) -> Result<PointLayout, ImportError> {
        let h = &self.header;
        let point_count = self
            .count("POINT", "USED")
            .unwrap_or(h.point_count as usize);
        let data_start = self
            .count("POINT", "DATA_START")
            .filter(|&b| b >= 2)
            .unwrap_or(h.data_start_block as usize);
        if data_start < 2 {
            return Err(invalid(
                "the data section must start at block 2 or later",
                16,
            ));
        }
        let data_offset = (data_start - 1)
            .checked_mul(BLOCK)
            .filter(|&o| o <= self.bytes.len())
            .ok_or_else(|| {
                invalid(
                    format!(
                        "the data section starts at block {data_start}, past the end of the file \
                         ({} bytes)",
                        self.bytes.len()
                    ),
                    16,
                )
            })?;
        // A point takes at least 8 bytes a frame (four 16-bit words).
        let room = self.bytes.len() - data_offset;
        if point_count > room / 8 {
            return Err(invalid(
                format!(
                    "POINT:USED says {point_count} points, more than the {room} bytes of the \
                     data section can hold"
                ),
                data_offset,
            ));
        }
        let mut labels = self.strings("POINT", "LABELS").unwrap_or_default();
        // Labels beyond 255 continue in LABELS2, LABELS3, ...: read only as many as there are
        // points, so a file cannot make this loop long.
        for n in 2.. {
            if labels.len() >= point_count {
                break;
            }
            match self.strings("POINT", &format!("LABELS{n}")) {
                Some(more) => labels.extend(more),
                None => break,
            }
        }
        labels.truncate(point_count);
        labels.resize(point_count, String::new());
        let scale = self
            .numbers("POINT", "SCALE")
            .and_then(|v| v.first().copied())
            .unwrap_or(h.scale as f64);
        let rate_hz = self
            .numbers("POINT", "RATE")
            .and_then(|v| v.first().copied())
            .unwrap_or(h.frame_rate as f64);
        let header_frames = (h.last_frame as usize + 1).saturating_sub(h.first_frame as usize);
        let mut frames = self
            .count("POINT", "FRAMES")
            .filter(|&f| f > 0)
            .unwrap_or(header_frames);
        let mut first_frame = h.first_frame.max(1) as usize;
        // Beyond 65,535 frames the 16-bit header and POINT:FRAMES cannot say how many there
        // are: Vicon states the trial's first and last frames in 32 bits in the TRIAL group.
        if let Some((first, last)) = self.trial_frames()
            && (last - first >= u16::MAX as usize || last > u16::MAX as usize)
        {
            frames = last - first + 1;
            first_frame = first.max(1);
        }
        if frames > MAX_SAMPLES {
            return Err(ImportError::TooManySamples {
                limit: MAX_SAMPLES,
                found: frames,
            });
        }
        let float = scale < 0.0;
        let width = if float { 4 } else { 2 };
        let frame_bytes = point_count
            .checked_mul(4)
            .and_then(|words| words.checked_add(h.analog_per_frame as usize))
            .and_then(|words| words.checked_mul(width))
            .filter(|&b| b <= room)
            .ok_or_else(|| {
                invalid(
                    format!(
                        "a frame of {point_count} points and {} analog samples does not fit in \
                         the data section's {room} bytes",
                        h.analog_per_frame
                    ),
                    data_offset,
                )
            })?;
        // The frames stated and the frames present: as ezc3d does, a data section shorter
        // than the stated count is read as far as it holds whole frames (Kyowa Dengyo and
        // NDI Optotrak files state more frames than they hold). One frame at least fits: a
        // section too short for one was refused above.
        let fits = frames.checked_mul(frame_bytes).is_some_and(|n| n <= room);
        let mut stated_frames = None;
        if !fits {
            stated_frames = Some(frames);
            frames = room / frame_bytes;
        }
        Ok(PointLayout {
            labels,
            frames,
            stated_frames,
            first_frame,
            rate_hz,
            float,
            scale: scale.abs(),
            data_offset,
            frame_bytes,
        })
    }

    /// `TRIAL:ACTUAL_START_FIELD` and `ACTUAL_END_FIELD`: two 16-bit words each (low, high),
    /// when both are there and the end is not before the start.
    fn trial_frames(&self) -> Option<(usize, usize)> {
        let field = |name: &str| {
            let words = self.numbers("TRIAL", name)?;
            let word = |i: usize| words.get(i).map(|&w| w as i16 as u16 as usize);
            Some(word(0)? | (word(1).unwrap_or(0) << 16))
        };
        let (first, last) = (field("ACTUAL_START_FIELD")?, field("ACTUAL_END_FIELD")?);
        (first >= 1 && last >= first).then_some((first, last))
    }

    /// The first component of a point at a frame, or None when the file marks it invalid
    /// (negative residual word). `point_layout` checked that every frame is in the file.
    pub(crate) fn point_x(&self, layout: &PointLayout, point: usize, frame: usize) -> Option<f64> {
        let at = layout.data_offset + frame * layout.frame_bytes;
        let b = self.bytes;
        if layout.float {
            let at = at + point * 16;
            let read = |o: usize| self.processor.f32([b[o], b[o + 1], b[o + 2], b[o + 3]]);
            let residual = read(at + 12);
            (residual >= 0.0).then(|| read(at) as f64)
        } else {
            let at = at + point * 8;
            let read = |o: usize| self.processor.i16([b[o], b[o + 1]]);
            (read(at + 6) >= 0).then(|| read(at) as f64 * layout.scale)
        }
    }
}

/// The index key of a parameter: `GROUP:NAME`, upper case (C3D names are case-insensitive).
fn key(group: &str, name: &str) -> String {
    // One allocation: this runs for every parameter of the section.
    let mut key = String::with_capacity(group.len() + 1 + name.len());
    key.push_str(group);
    key.push(':');
    key.push_str(name);
    key.make_ascii_uppercase();
    key
}

/// One record of the parameter section as found: a group (negative id) or a parameter.
struct Record {
    id: i8,
    name: String,
    /// Where the 16-bit offset to the next record is.
    offset_at: usize,
    /// The next record's place as the offset states it (None: the last record).
    stated_next: Option<usize>,
}

/// Group and parameter names are printable ASCII (the specification says A-Z, 0-9 and `_`;
/// some writers use lower case or other signs).
fn is_name(bytes: &[u8]) -> bool {
    !bytes.is_empty() && bytes.iter().all(|&b| b.is_ascii_graphic() || b == b' ')
}

fn read_record(
    bytes: &[u8],
    at: usize,
    processor: Processor,
) -> Result<Option<Record>, ImportError> {
    let Ok([name_length, id]) = take::<2>(bytes, at, "a parameter record") else {
        return Ok(None);
    };
    let (name_length, id) = (name_length as i8, id as i8);
    if name_length == 0 || id == 0 {
        return Ok(None);
    }
    let n = name_length.unsigned_abs() as usize;
    let name_at = at + 2;
    let name = bytes
        .get(name_at..name_at + n)
        .ok_or_else(|| invalid("the file ends inside a parameter name", name_at))?;
    let offset_at = name_at + n;
    let next = processor.i16(take::<2>(bytes, offset_at, "a parameter offset")?);
    Ok(Some(Record {
        id,
        name: String::from_utf8_lossy(name).trim().to_string(),
        offset_at,
        stated_next: (next > 0).then(|| offset_at + next as usize),
    }))
}

/// Whether a real record (not the end marker) with a readable name starts at `at`.
fn record_starts_at(bytes: &[u8], at: usize) -> bool {
    let Some(&[name_length, id]) = bytes.get(at..at.saturating_add(2)) else {
        return false;
    };
    let n = (name_length as i8).unsigned_abs() as usize;
    n > 0 && id != 0 && bytes.get(at + 2..at + 2 + n).is_some_and(is_name)
}

/// The place right after a record's own content (its description included): where the next
/// record is when the stated offset is wrong.
fn record_end(bytes: &[u8], record: &Record) -> Option<usize> {
    let mut at = record.offset_at + 2;
    if record.id > 0 {
        let [kind, dim_count] = take::<2>(bytes, at, "").ok()?;
        let dims = bytes.get(at + 2..at + 2 + dim_count as usize)?;
        let element = match kind as i8 {
            -1 | 1 => 1usize,
            2 => 2,
            4 => 4,
            _ => return None,
        };
        let length = dims
            .iter()
            .try_fold(element, |size, &d| size.checked_mul(d as usize))?;
        at = (at + 2 + dims.len()).checked_add(length)?;
    }
    let description_length = *bytes.get(at)? as usize;
    Some(at + 1 + description_length)
}

fn parse_parameters(
    bytes: &[u8],
    start: usize,
    processor: Processor,
) -> Result<Vec<Parameter<'_>>, ImportError> {
    // Group names by id (1 to 128): a parameter's group is one index away, whatever the number
    // of group records. A scan of a list of groups per parameter made a section of many
    // one-letter groups quadratic (2.5 MB: over 30 s). The first group of an id is the one.
    let mut groups: Vec<Option<String>> = vec![None; 129];
    let mut records = Vec::new();
    let mut at = start;
    // Every record moves `at` forward by at least its own header, so the walk ends within the
    // file; it is linear in the section's size.
    while let Some(record) = read_record(bytes, at, processor)? {
        if record.id < 0 {
            groups[usize::from(record.id.unsigned_abs())]
                .get_or_insert_with(|| record.name.clone());
        } else {
            records.push((record.id as u8, record.name.clone(), record.offset_at + 2));
        }
        let Some(stated) = record.stated_next else {
            break;
        };
        // An SGI sample file of c3d.org states 0x3F01 for its last record's offset: when the
        // stated place holds no record, the record's own end (a record or the end marker) is
        // where the section goes on.
        at = match record_end(bytes, &record) {
            Some(end) if end != stated && !record_starts_at(bytes, stated) => end,
            _ => stated,
        };
    }
    let mut parameters = Vec::with_capacity(records.len());
    for (id, name, data_at) in records {
        let Some(group) = &groups[usize::from(id)] else {
            continue;
        };
        let [kind, dim_count] = take::<2>(bytes, data_at, "a parameter type")?;
        let kind = kind as i8;
        let dims_at = data_at + 2;
        let dims: Vec<usize> = bytes
            .get(dims_at..dims_at + dim_count as usize)
            .ok_or_else(|| invalid("the file ends inside parameter dimensions", dims_at))?
            .iter()
            .map(|&d| d as usize)
            .collect();
        let element = match kind {
            -1 | 1 => 1,
            2 => 2,
            4 => 4,
            _ => {
                return Err(invalid(
                    format!(
                        "parameter {}:{} has type {kind} (-1, 1, 2 or 4 expected)",
                        excerpt(group),
                        excerpt(&name)
                    ),
                    data_at,
                ));
            }
        };
        let values_at = dims_at + dims.len();
        let end = dims
            .iter()
            .try_fold(element, |size: usize, &d| size.checked_mul(d))
            .and_then(|length| values_at.checked_add(length));
        let data = end
            .and_then(|end| bytes.get(values_at..end))
            .ok_or_else(|| {
                invalid(
                    format!("the file ends inside {}:{}", excerpt(group), excerpt(&name)),
                    values_at,
                )
            })?;
        parameters.push(Parameter {
            group: group.clone(),
            name,
            kind,
            dims,
            data,
        });
    }
    Ok(parameters)
}
