//! Joint-name normalisation and the per-part synonym vocabulary.
//!
//! A raw name such as `mixamorig:LeftUpLeg`, `Character1_LeftForeArm`, `UpperLeg_L`, `lclavicle` or
//! `Bip01 R Thigh` becomes lowercase words with the namespace, rig prefixes and side marker taken
//! out (`up leg` + left). The words, glued together without numbers (`upleg`), are looked up in a
//! vocabulary that says which body part the name denotes and how surely.

/// Body side of a joint, from its name or its place.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    /// The performer's left.
    Left,
    /// The performer's right.
    Right,
}

/// The body parts joint names are matched against (chain roles, not canonical joints).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Part {
    Pelvis,
    Spine,
    Chest,
    Neck,
    Head,
    Collar,
    UpperArm,
    ForeArm,
    Hand,
    Thigh,
    Shin,
    Foot,
    Toe,
}

impl Part {
    /// Tells whether the part belongs to a leg.
    pub(crate) fn is_leg(self) -> bool {
        matches!(self, Part::Thigh | Part::Shin | Part::Foot | Part::Toe)
    }

    /// Tells whether the part belongs to an arm.
    pub(crate) fn is_arm(self) -> bool {
        matches!(
            self,
            Part::Collar | Part::UpperArm | Part::ForeArm | Part::Hand
        )
    }

    /// Tells whether the part is the neck or head.
    pub(crate) fn is_head(self) -> bool {
        matches!(self, Part::Neck | Part::Head)
    }
}

/// Strength of a clear name match.
pub(crate) const STRONG: f64 = 3.0;
/// Strength of an ambiguous name match (`shoulder` may be a clavicle or an upper arm).
pub(crate) const WEAK: f64 = 1.0;

/// Glued word → (part, strength). `hip` is resolved by side (see [`Name::score`]).
const VOCABULARY: &[(&str, Part, f64)] = &[
    ("hips", Part::Pelvis, STRONG),
    ("pelvis", Part::Pelvis, STRONG),
    ("spine", Part::Spine, STRONG),
    ("spine", Part::Chest, WEAK),
    ("lowerback", Part::Spine, STRONG),
    ("lowback", Part::Spine, STRONG),
    ("lowerspine", Part::Spine, STRONG),
    ("ab", Part::Spine, STRONG),
    ("abs", Part::Spine, STRONG),
    ("abdomen", Part::Spine, STRONG),
    ("waist", Part::Spine, STRONG),
    ("torso", Part::Spine, WEAK),
    ("back", Part::Spine, WEAK),
    ("chest", Part::Chest, STRONG),
    ("upperchest", Part::Chest, STRONG),
    ("upperback", Part::Chest, STRONG),
    ("upback", Part::Chest, STRONG),
    ("upperspine", Part::Chest, STRONG),
    ("thorax", Part::Chest, STRONG),
    ("ribcage", Part::Chest, STRONG),
    ("sternum", Part::Chest, STRONG),
    ("neck", Part::Neck, STRONG),
    ("lowerneck", Part::Neck, STRONG),
    ("neckbase", Part::Neck, STRONG),
    ("upperneck", Part::Neck, WEAK),
    ("head", Part::Head, STRONG),
    ("skull", Part::Head, STRONG),
    ("cranium", Part::Head, STRONG),
    ("collar", Part::Collar, STRONG),
    ("collarbone", Part::Collar, STRONG),
    ("clavicle", Part::Collar, STRONG),
    ("clav", Part::Collar, STRONG),
    ("scapula", Part::Collar, STRONG),
    ("shoulder", Part::Collar, WEAK),
    ("shoulder", Part::UpperArm, WEAK),
    ("arm", Part::UpperArm, STRONG),
    ("upperarm", Part::UpperArm, STRONG),
    ("uparm", Part::UpperArm, STRONG),
    ("humerus", Part::UpperArm, STRONG),
    ("forearm", Part::ForeArm, STRONG),
    ("lowerarm", Part::ForeArm, STRONG),
    ("lowarm", Part::ForeArm, STRONG),
    ("loarm", Part::ForeArm, STRONG),
    ("elbow", Part::ForeArm, STRONG),
    ("radius", Part::ForeArm, STRONG),
    ("ulna", Part::ForeArm, STRONG),
    ("hand", Part::Hand, STRONG),
    ("wrist", Part::Hand, STRONG),
    ("palm", Part::Hand, WEAK),
    ("thigh", Part::Thigh, STRONG),
    ("upleg", Part::Thigh, STRONG),
    ("upperleg", Part::Thigh, STRONG),
    ("femur", Part::Thigh, STRONG),
    ("knee", Part::Shin, STRONG),
    ("leg", Part::Shin, STRONG),
    ("lowerleg", Part::Shin, STRONG),
    ("lowleg", Part::Shin, STRONG),
    ("loleg", Part::Shin, STRONG),
    ("shin", Part::Shin, STRONG),
    ("calf", Part::Shin, STRONG),
    ("tibia", Part::Shin, STRONG),
    ("shank", Part::Shin, STRONG),
    ("crus", Part::Shin, STRONG),
    ("ankle", Part::Foot, STRONG),
    ("foot", Part::Foot, STRONG),
    ("talus", Part::Foot, STRONG),
    ("toe", Part::Toe, STRONG),
    ("toes", Part::Toe, STRONG),
    ("toebase", Part::Toe, STRONG),
    ("ball", Part::Toe, STRONG),
    ("football", Part::Toe, STRONG),
    ("metatarsal", Part::Toe, STRONG),
];

/// Words that mark a joint no canonical joint comes from: fingers, twist bones, end effectors, face.
const SKIP_WORDS: &[&str] = &[
    "twist",
    "roll",
    "finger",
    "fingers",
    "thumb",
    "index",
    "middle",
    "ring",
    "pinky",
    "pinkie",
    "little",
    "eye",
    "eyes",
    "jaw",
    "tongue",
    "nub",
    "end",
    "site",
    "top",
    "tip",
    "ik",
    "pole",
    "target",
    "helper",
    "aux",
    "prop",
    "weapon",
    "hair",
    "nose",
    "ear",
    "lid",
    "brow",
    "lip",
    "teeth",
    "heel",
    "carpal",
    "metacarpal",
    "phalanx",
    "dummy",
];

/// Rig and exporter prefixes carrying no anatomy (`mixamorig`, `Bip01`, `Character1`, `jnt`).
const NOISE_WORDS: &[&str] = &[
    "mixamorig",
    "bip",
    "biped",
    "character",
    "char",
    "joint",
    "jnt",
    "jt",
    "bone",
    "bn",
    "def",
    "deform",
    "rig",
    "skel",
    "skeleton",
    "ctrl",
    "sk",
    "grp",
    "center",
    "ctr",
    "c",
    "root",
];

const LEFT_WORDS: &[&str] = &["l", "left", "lft", "lt"];
const RIGHT_WORDS: &[&str] = &["r", "right", "rgt", "rt"];

/// Word pieces that only appear glued into compounds (`upleg`, `forearm`, `toebase`).
const PIECES: &[&str] = &["up", "upper", "low", "lower", "lo", "fore", "base", "mid"];

/// A normalised joint name.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Name {
    /// The lowercase anatomical words glued together, without side, noise or numbers (`upleg`):
    /// the vocabulary key.
    pub glued: String,
    /// Side marker found in the name.
    pub side: Option<Side>,
    /// The name marks a finger, twist bone, end effector or face joint.
    pub skip: bool,
    /// Vocabulary score per part (`Part as usize`).
    scores: [f64; PART_COUNT],
    /// The part scored highest, if any (the first of equals).
    best: Option<(Part, f64)>,
}

impl Name {
    /// Returns how surely this name denotes `part` (0 when it does not).
    pub(crate) fn score(&self, part: Part) -> f64 {
        self.scores[part as usize]
    }

    /// Returns the part this name denotes most surely, if any.
    pub(crate) fn best_part(&self) -> Option<(Part, f64)> {
        self.best
    }
}

/// Every part, in `Part as usize` order.
const PARTS: [Part; PART_COUNT] = [
    Part::Pelvis,
    Part::Spine,
    Part::Chest,
    Part::Neck,
    Part::Head,
    Part::Collar,
    Part::UpperArm,
    Part::ForeArm,
    Part::Hand,
    Part::Thigh,
    Part::Shin,
    Part::Foot,
    Part::Toe,
];
const PART_COUNT: usize = 13;

/// Returns how surely a name with these glued words and side denotes `part`.
fn vocabulary_score(glued: &str, side: Option<Side>, skip: bool, part: Part) -> f64 {
    if skip {
        return 0.0;
    }
    if glued == "hip" {
        // "LeftHip" is a thigh root, a lone "Hip" the pelvis.
        return match (side, part) {
            (Some(_), Part::Thigh) | (None, Part::Pelvis) => STRONG,
            _ => 0.0,
        };
    }
    VOCABULARY
        .iter()
        .filter(|(w, p, _)| *w == glued && *p == part)
        .map(|(_, _, s)| *s)
        .fold(0.0, f64::max)
}

/// Splits a raw name into lowercase pieces at separators, case changes and digit boundaries.
fn raw_pieces(raw: &str) -> Vec<String> {
    // The namespace ends at the last ':' (Maya, Mixamo) or '|' / '/' (scene paths).
    let base = raw.rsplit([':', '|', '/']).next().unwrap_or(raw);
    let chars: Vec<char> = base.chars().collect();
    let mut out = Vec::new();
    let mut cur = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        if let Some(&prev) = cur.chars().last().as_ref() {
            let next = chars.get(i + 1).copied();
            let boundary = (prev.is_lowercase() && c.is_uppercase())
                || (prev.is_ascii_digit() != c.is_ascii_digit())
                || (prev.is_uppercase()
                    && c.is_uppercase()
                    && next.is_some_and(|n| n.is_lowercase()));
            if boundary {
                out.push(std::mem::take(&mut cur));
            }
        }
        cur.push(c);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out.into_iter().map(|p| p.to_lowercase()).collect()
}

/// Longest glued run the segmenter tries to split.
const MAX_SEGMENTED: usize = 32;

/// Tells whether `w` is a word the segmenter knows.
fn known(w: &str) -> bool {
    VOCABULARY.iter().any(|(v, _, _)| *v == w)
        || w == "hip"
        || SKIP_WORDS.contains(&w)
        || NOISE_WORDS.contains(&w)
        || LEFT_WORDS.contains(&w)
        || RIGHT_WORDS.contains(&w)
        || PIECES.contains(&w)
}

/// Splits an all-lowercase run (`lhipjoint`) into known words, fewest words first; `None` if it
/// cannot be covered.
fn segment(run: &str) -> Option<Vec<String>> {
    if run.is_empty() || !run.is_ascii() {
        return None;
    }
    let n = run.len();
    // best[i] = fewest words covering run[..i], with the split point that achieves it.
    let mut best: Vec<Option<(usize, usize)>> = vec![None; n + 1];
    best[0] = Some((0, 0));
    for end in 1..=n {
        for start in 0..end {
            let Some((count, _)) = best[start] else {
                continue;
            };
            if known(&run[start..end]) && best[end].map_or(true, |(c, _)| count + 1 < c) {
                best[end] = Some((count + 1, start));
            }
        }
    }
    best[n]?;
    let mut words = Vec::new();
    let mut end = n;
    while end > 0 {
        let (_, start) = best[end]?;
        words.push(run[start..end].to_owned());
        end = start;
    }
    words.reverse();
    Some(words)
}

/// Normalises a raw joint name (see the module docs).
pub(crate) fn normalize(raw: &str) -> Name {
    let mut pieces = Vec::new();
    for p in raw_pieces(raw) {
        // Glued lowercase runs (`lhipjoint`) are split only when not a word themselves.
        let split = if known(&p) || p.len() > MAX_SEGMENTED {
            None
        } else {
            segment(&p)
        };
        match split {
            Some(words) if words.len() > 1 => pieces.extend(words),
            _ => pieces.push(p),
        }
    }
    let mut words = Vec::new();
    let mut side = None;
    let mut skip = false;
    for p in pieces {
        if p.chars().all(|c| c.is_ascii_digit()) || NOISE_WORDS.contains(&p.as_str()) {
            continue;
        }
        if LEFT_WORDS.contains(&p.as_str()) {
            side = Some(Side::Left);
        } else if RIGHT_WORDS.contains(&p.as_str()) {
            side = Some(Side::Right);
        } else {
            skip |= SKIP_WORDS.contains(&p.as_str());
            words.push(p);
        }
    }
    let glued = words.concat();
    let scores = PARTS.map(|p| vocabulary_score(&glued, side, skip, p));
    let best = PARTS.iter().zip(scores).filter(|(_, s)| *s > 0.0).fold(
        None,
        |best: Option<(Part, f64)>, (&p, s)| match best {
            Some(b) if b.1 >= s => Some(b),
            _ => Some((p, s)),
        },
    );
    Name {
        glued,
        side,
        skip,
        scores,
        best,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(raw: &str, glued: &str, side: Option<Side>) {
        let n = normalize(raw);
        assert_eq!(n.glued, glued, "{raw}: {n:?}");
        assert_eq!(n.side, side, "{raw}: {n:?}");
    }

    #[test]
    fn splits_real_conventions() {
        use Side::*;
        check("mixamorig:LeftUpLeg", "upleg", Some(Left));
        check("UpperLeg_L", "upperleg", Some(Left));
        check("LHipJoint", "hip", Some(Left));
        check("lhand", "hand", Some(Left));
        check("rclavicle", "clavicle", Some(Right));
        check("Bip01 R Thigh", "thigh", Some(Right));
        check("Character1_LeftForeArm", "forearm", Some(Left));
        check("thigh.L", "thigh", Some(Left));
        check("RightToeBase", "toebase", Some(Right));
        check("lowerback", "lowerback", None);
        check("joint_Root", "", None);
        check("Spine1", "spine", None);
        check("Bip01 Spine2", "spine", None);
        assert!(normalize("mixamorig:LeftHandIndex1").skip);
        assert!(normalize("HeadTop_End").skip);
        assert!(normalize("LeftUpLegRoll").skip);
        assert!(!normalize("Leg").skip);
        assert_eq!(normalize("Leg").side, None);
        assert_eq!(normalize("ring").glued, "ring");
    }

    #[test]
    fn scores_ambiguous_words_by_context() {
        assert_eq!(normalize("LeftHip").score(Part::Thigh), STRONG);
        assert_eq!(normalize("Hips").score(Part::Pelvis), STRONG);
        assert_eq!(normalize("LeftShoulder").score(Part::Collar), WEAK);
        assert_eq!(normalize("LeftShoulder").score(Part::UpperArm), WEAK);
        assert_eq!(normalize("LeftArm").score(Part::UpperArm), STRONG);
        assert_eq!(normalize("LeftLeg").score(Part::Shin), STRONG);
        assert_eq!(normalize("LeftFoot").score(Part::Foot), STRONG);
    }
}
