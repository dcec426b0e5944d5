//! Canonical joint-angle channels and the header spellings that map to them.
//!
//! A recording's columns are matched by name, case-insensitively, after splitting the name into
//! words (`LHipAngles` -> `l hip angles`, `hip_flexion_r` -> `hip flexion r`). A name maps to a
//! channel when its words are exactly one side word, one joint word and any number of words
//! that only say "sagittal angle" (flexion, angle, ...). Anything else (`R Hip Abduction`,
//! `Knee Moment`) is left unmapped: the caller maps it explicitly or it is ignored with a
//! warning, never guessed. C3D point labels in Plug-in Gait style (`LKneeAnglesV`,
//! `LKneeAngles_N18`) are reduced to their name first (`plug_in_gait_angle_name`).

use std::cmp::Ordering;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::mechanism::Side;

/// The joints a recording may carry. Hip and knee are what the fit needs; the ankle is kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Joint {
    Hip,
    Knee,
    Ankle,
}

impl Joint {
    pub const ALL: [Joint; 3] = [Joint::Hip, Joint::Knee, Joint::Ankle];

    /// The sagittal motion the channel measures, positive in the clinical direction.
    pub fn motion(self) -> &'static str {
        match self {
            Joint::Hip => "hip_flexion",
            Joint::Knee => "knee_flexion",
            Joint::Ankle => "ankle_dorsiflexion",
        }
    }

    /// Values a healthy or pathological gait rarely leaves (degrees); outside them is a
    /// warning, not an error: a sensor offset or a sign convention is more likely than a leg.
    pub fn typical_range_deg(self) -> (f64, f64) {
        match self {
            Joint::Hip => (-40.0, 80.0),
            Joint::Knee => (-20.0, 100.0),
            Joint::Ankle => (-50.0, 50.0),
        }
    }
}

/// One canonical channel: a joint's sagittal angle on one side, in degrees, flexion positive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Channel {
    pub joint: Joint,
    pub side: Side,
}

impl Channel {
    pub const ALL: [Channel; 6] = [
        Channel::new(Joint::Hip, Side::Left),
        Channel::new(Joint::Hip, Side::Right),
        Channel::new(Joint::Knee, Side::Left),
        Channel::new(Joint::Knee, Side::Right),
        Channel::new(Joint::Ankle, Side::Left),
        Channel::new(Joint::Ankle, Side::Right),
    ];

    pub const fn new(joint: Joint, side: Side) -> Channel {
        Channel { joint, side }
    }

    /// `hip_flexion_left`, `knee_flexion_right`, `ankle_dorsiflexion_left`, ...
    pub fn name(self) -> String {
        format!("{}_{}", self.joint.motion(), self.side)
    }

    /// The channel a column name stands for, if it is one of the recognised spellings.
    pub fn recognise(name: &str) -> Option<Channel> {
        let words = words(name);
        let mut side = None;
        let mut joint = None;
        for word in &words {
            if let Some(s) = side_word(word) {
                if side.replace(s).is_some() {
                    return None;
                }
            } else if let Some(j) = joint_word(word) {
                if joint.replace(j).is_some() {
                    return None;
                }
            } else if let Some((s, j)) = side_joint_word(word) {
                if side.replace(s).is_some() || joint.replace(j).is_some() {
                    return None;
                }
            } else if !is_filler(word) {
                return None;
            }
        }
        Some(Channel::new(joint?, side?))
    }
}

/// The Plug-in Gait name inside a C3D point label, when the label is one: it ends with
/// `Angle` or `Angles`, or with that and a model variant's suffix (`LKneeAnglesV`,
/// `LKneeAngles_N18`). `LKneeAnglesV` -> `LKneeAngles`; `LKNE`, `l.hip`: None. The caller
/// removes the subject prefix (`Matt:`) first.
pub(crate) fn plug_in_gait_angle_name(label: &str) -> Option<&str> {
    let lower = label.to_ascii_lowercase();
    let at = lower.rfind("angle")?;
    let mut end = at + "angle".len();
    if lower[end..].starts_with('s') {
        end += 1;
    }
    let suffix = &label[end..];
    let variant = suffix.eq_ignore_ascii_case("v")
        || suffix.strip_prefix('_').is_some_and(|rest| {
            !rest.is_empty() && rest.chars().all(|c| c.is_ascii_alphanumeric())
        });
    (suffix.is_empty() || variant).then(|| &label[..end])
}

fn side_name_order(side: Side) -> u8 {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

impl Ord for Channel {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.joint, side_name_order(self.side)).cmp(&(other.joint, side_name_order(other.side)))
    }
}

impl PartialOrd for Channel {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}_{}", self.joint.motion(), self.side)
    }
}

/// The reason a channel name given by a caller (`--map COLUMN=CHANNEL`) was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{0:?} is not a channel: use hip_flexion_left, hip_flexion_right, knee_flexion_left, \
     knee_flexion_right, ankle_dorsiflexion_left or ankle_dorsiflexion_right"
)]
pub struct UnknownChannel(pub String);

impl FromStr for Channel {
    type Err = UnknownChannel;

    /// Canonical names, and every spelling [`Channel::recognise`] accepts.
    fn from_str(s: &str) -> Result<Channel, UnknownChannel> {
        Channel::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(s.trim()))
            .or_else(|| Channel::recognise(s))
            .ok_or_else(|| UnknownChannel(s.to_string()))
    }
}

impl Serialize for Channel {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Channel {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

/// Lower-case words of a column name: separators split, and so does a change from lower to
/// upper case (`LKneeAngles` -> `l`, `knee`, `angles`).
fn words(name: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut current = String::new();
    let chars: Vec<char> = name.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            if !current.is_empty() {
                words.push(std::mem::take(&mut current));
            }
            continue;
        }
        let prev = i.checked_sub(1).map(|p| chars[p]);
        let next = chars.get(i + 1).copied();
        let starts_word = c.is_uppercase()
            && prev.is_some_and(|p| {
                p.is_lowercase() || (p.is_uppercase() && next.is_some_and(char::is_lowercase))
            });
        if starts_word && !current.is_empty() {
            words.push(std::mem::take(&mut current));
        }
        current.extend(c.to_lowercase());
    }
    if !current.is_empty() {
        words.push(current);
    }
    words
}

fn side_word(word: &str) -> Option<Side> {
    match word {
        "l" | "left" | "lt" | "lft" | "links" => Some(Side::Left),
        "r" | "right" | "rt" | "rgt" | "rechts" => Some(Side::Right),
        _ => None,
    }
}

fn joint_word(word: &str) -> Option<Joint> {
    match word {
        "hip" => Some(Joint::Hip),
        "knee" => Some(Joint::Knee),
        "ankle" => Some(Joint::Ankle),
        _ => None,
    }
}

/// `lhip`, `rknee`: a side letter glued to a joint word, as some exporters write.
fn side_joint_word(word: &str) -> Option<(Side, Joint)> {
    let (first, rest) = word.split_at_checked(1)?;
    Some((side_word(first)?, joint_word(rest)?))
}

/// Words that say "the sagittal angle" and nothing else.
fn is_filler(word: &str) -> bool {
    matches!(
        word,
        "flexion"
            | "flex"
            | "flx"
            | "extension"
            | "ext"
            | "fe"
            | "angle"
            | "angles"
            | "ang"
            | "sagittal"
            | "joint"
            | "value"
            | "dorsiflexion"
            | "dorsi"
            | "plantarflexion"
            | "df"
            | "pf"
            | "deg"
            | "degrees"
            | "rad"
            | "radians"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn common_spellings_map_to_canonical_channels() {
        let cases = [
            ("L Hip", "hip_flexion_left"),
            ("Left Hip Flexion", "hip_flexion_left"),
            ("hip_l", "hip_flexion_left"),
            ("RKneeAngles", "knee_flexion_right"),
            ("knee_angle_l", "knee_flexion_left"),
            ("hip_flexion_r", "hip_flexion_right"),
            ("Knee Flexion/Extension Right", "knee_flexion_right"),
            ("LKNEE", "knee_flexion_left"),
            ("rknee", "knee_flexion_right"),
            ("ankle_angle_r", "ankle_dorsiflexion_right"),
            ("KNEE_FLEXION_LEFT", "knee_flexion_left"),
        ];
        for (spelling, canonical) in cases {
            let channel = Channel::recognise(spelling).map(Channel::name);
            assert_eq!(channel.as_deref(), Some(canonical), "{spelling}");
        }
    }

    #[test]
    fn other_names_need_an_explicit_mapping() {
        for name in [
            "R Hip Abduction",
            "Knee Moment L",
            "hip",
            "time",
            "Left Right Knee",
            "L Hip Knee",
            "",
        ] {
            assert_eq!(Channel::recognise(name), None, "{name}");
        }
    }

    #[test]
    fn plug_in_gait_labels_keep_their_name_without_the_variant_suffix() {
        for (label, name) in [
            ("LKneeAngles", Some("LKneeAngles")),
            ("LHipAnglesV", Some("LHipAngles")),
            ("LKneeAngles_N18", Some("LKneeAngles")),
            ("LAbsAnkleAngle", Some("LAbsAnkleAngle")),
            ("RKneeAnglesX", None),
            ("LKneeAngles_", None),
            ("LKNE", None),
            ("l.hip", None),
            ("L.Knee", None),
        ] {
            assert_eq!(plug_in_gait_angle_name(label), name, "{label}");
        }
        let channel = |label| plug_in_gait_angle_name(label).and_then(Channel::recognise);
        assert_eq!(
            channel("LKneeAngles_N18"),
            Some(Channel::new(Joint::Knee, Side::Left))
        );
        assert_eq!(
            channel("RHipAnglesV"),
            Some(Channel::new(Joint::Hip, Side::Right))
        );
        assert_eq!(channel("LAbsAnkleAngle"), None);
        assert_eq!(channel("LFootProgressAngles"), None);
    }

    #[test]
    fn names_round_trip_through_from_str() {
        for channel in Channel::ALL {
            assert_eq!(channel.name().parse::<Channel>(), Ok(channel));
        }
        assert!("elbow_left".parse::<Channel>().is_err());
    }
}
