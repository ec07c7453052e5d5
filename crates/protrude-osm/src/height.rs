//! Building heights from OSM tags.
//!
//! The rules, in order (the first that gives a usable value wins):
//! 1. **Measured**: `height`, else `building:height`, parsed by [`parse_length`]
//!    ("12", "12.13 m", "12,5", "40 ft", "40'", "40'6\"", "12 m;15 m" → the first).
//! 2. **Estimated**: (`building:levels` + `roof:levels`) × the storey height.
//! 3. **Defaulted**: the default height.
//!
//! A value that is present but unusable (not a number, negative, zero, absurd) is
//! skipped with a problem message, and the next rule is tried.
//!
//! `min_height` (else `building:min_level` × storey height) is read too. The heightfield
//! can only hold columns that stand on the ground, so a building's column always runs
//! from the ground to its **top**; the minimum height only serves to compute the storey
//! height of its facade (the levels span `top - min`), and buildings that have one are
//! counted in the report.

use crate::model::Tags;

/// The tallest height accepted, in metres (the tallest building is 828 m).
pub const MAX_HEIGHT_M: f64 = 1000.0;
/// The most levels accepted.
pub const MAX_LEVELS: f64 = 300.0;
/// The storey height range a facade map can hold, in decimetres.
pub const STOREY_DM_RANGE: std::ops::RangeInclusive<u8> = 25..=60;

/// Why a length or a level count could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValueError {
    /// Nothing but spaces (or a leading `;`).
    #[error("the value is empty")]
    Empty,
    /// Not a number, or a number followed by something that is not a unit.
    #[error("'{0}' is not a number")]
    NotANumber(String),
    /// A number with a unit that is not one of m, ft, cm.
    #[error("'{value}' has an unknown unit '{unit}' (expected m, ft or ')")]
    UnknownUnit {
        /// The whole value.
        value: String,
        /// The unit found.
        unit: String,
    },
    /// A negative value.
    #[error("'{0}' is negative")]
    Negative(String),
    /// Above the accepted maximum.
    #[error("'{value}' is more than {max}")]
    TooLarge {
        /// The whole value.
        value: String,
        /// The maximum.
        max: f64,
    },
}

/// Parses an OSM length: a number with an optional unit, in metres.
///
/// Accepts "12", "12.13 m", "12,5" (a decimal comma), "40 ft", "40 feet", "40'",
/// "40'6\"", "120 cm", and lists such as "12 m;15 m" (the first value is taken). The
/// result is finite and `>= 0`; "tall", "NaN", "inf" and "-3" are errors.
pub fn parse_length(value: &str) -> Result<f64, ValueError> {
    let text = first_of_list(value)?;
    if text.contains('\'') || text.contains('"') || text.contains('′') || text.contains('″') {
        return parse_feet_inches(text, value);
    }
    let (number, unit) = split_number(text);
    let n = parse_number(number, value)?;
    let factor = match unit.to_ascii_lowercase().as_str() {
        "" | "m" | "meter" | "meters" | "metre" | "metres" => 1.0,
        "ft" | "feet" | "foot" => 0.3048,
        "cm" => 0.01,
        _ => return Err(ValueError::UnknownUnit { value: value.into(), unit: unit.into() }),
    };
    check_range(n * factor, MAX_HEIGHT_M, value)
}

/// Parses a level count such as "5", "2.5", "3,5" or "4;5" (the first).
pub fn parse_levels(value: &str) -> Result<f64, ValueError> {
    let text = first_of_list(value)?;
    let (number, unit) = split_number(text);
    if !unit.is_empty() {
        return Err(ValueError::NotANumber(value.into()));
    }
    check_range(parse_number(number, value)?, MAX_LEVELS, value)
}

fn first_of_list(value: &str) -> Result<&str, ValueError> {
    let text = value.split(';').next().unwrap_or("").trim();
    if text.is_empty() {
        return Err(ValueError::Empty);
    }
    Ok(text)
}

/// Splits "12.5 m" into ("12.5", "m"): the longest prefix of sign, digits and separators.
fn split_number(text: &str) -> (&str, &str) {
    let end = text.find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | ',' | '-' | '+'))).unwrap_or(text.len());
    (text[..end].trim(), text[end..].trim())
}

/// A decimal number with `.` or one `,` as the decimal mark.
fn parse_number(number: &str, whole: &str) -> Result<f64, ValueError> {
    let bad = || ValueError::NotANumber(whole.into());
    if number.is_empty() || (number.contains('.') && number.contains(',')) || number.matches(',').count() > 1 {
        return Err(bad());
    }
    let n: f64 = number.replace(',', ".").parse().map_err(|_| bad())?;
    if !n.is_finite() {
        return Err(bad());
    }
    Ok(n)
}

fn check_range(n: f64, max: f64, whole: &str) -> Result<f64, ValueError> {
    if n < 0.0 {
        Err(ValueError::Negative(whole.into()))
    } else if n > max {
        Err(ValueError::TooLarge { value: whole.into(), max })
    } else {
        Ok(n)
    }
}

/// "40'", "40'6\"", "40' 6\"" (also with the prime signs ′ ″).
fn parse_feet_inches(text: &str, whole: &str) -> Result<f64, ValueError> {
    let bad = || ValueError::NotANumber(whole.into());
    let normal = text.replace('′', "'").replace('″', "\"");
    let (feet, rest) = match normal.split_once('\'') {
        Some((f, r)) => (f.trim(), r.trim()),
        None => ("0", normal.as_str()),
    };
    let inches = match rest.strip_suffix('"') {
        Some(i) => i.trim(),
        None if rest.is_empty() => "0",
        None => return Err(bad()),
    };
    let f = parse_number(feet, whole)?;
    let i = parse_number(inches, whole)?;
    if f < 0.0 || i < 0.0 {
        return Err(ValueError::Negative(whole.into()));
    }
    check_range(f * 0.3048 + i * 0.0254, MAX_HEIGHT_M, whole)
}

/// Where a building's height came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum HeightSource {
    /// From `height` or `building:height`.
    Measured,
    /// From `building:levels` (+ `roof:levels`) times the storey height.
    Estimated,
    /// The default height.
    Defaulted,
}

/// The height options (see [`crate::ImportOptions`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightRules {
    /// Metres per storey for buildings known only by their levels.
    pub storey_height: f64,
    /// Metres for buildings with neither a height nor levels.
    pub default_height: f64,
}

/// A building's vertical extent, as far as the tags tell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildingHeight {
    /// The top of the building (roof included) above the ground, metres.
    pub top: f64,
    /// Where the building starts above the ground, metres (0 for most).
    pub min: f64,
    /// Levels above ground including roof levels, if tagged.
    pub levels: Option<f64>,
    /// Where `top` came from.
    pub source: HeightSource,
}

impl BuildingHeight {
    /// The storey height for the facade: `(top - min) / levels` when both a measured
    /// height and levels are known, else the option's storey height; in decimetres,
    /// clamped to [`STOREY_DM_RANGE`].
    pub fn storey_dm(&self, rules: &HeightRules) -> u8 {
        let storey = match (self.source, self.levels) {
            (HeightSource::Measured, Some(l)) if l >= 1.0 => (self.top - self.min) / l,
            _ => rules.storey_height,
        };
        let dm = (storey * 10.0).round().clamp(*STOREY_DM_RANGE.start() as f64, *STOREY_DM_RANGE.end() as f64);
        dm as u8
    }
}

/// Reads a building's height from its tags. Returns the height and the problems met
/// (each a message about one tag, e.g. "height='tall' is not a number; ...").
pub fn building_height(tags: &Tags, rules: &HeightRules) -> (BuildingHeight, Vec<String>) {
    let mut problems = Vec::new();
    let mut measured = None;
    for key in ["height", "building:height"] {
        if let Some(v) = tags.get(key) {
            match parse_length(v) {
                Ok(h) if h > 0.0 => {
                    measured = Some(h);
                    break;
                }
                Ok(_) => problems.push(format!("{key}: '{v}' is zero")),
                Err(e) => problems.push(format!("{key}: {e}")),
            }
        }
    }
    let mut level_problems = Vec::new();
    let mut levels_of = |key: &str| -> Option<f64> {
        let v = tags.get(key)?;
        parse_levels(v).map_err(|e| level_problems.push(format!("{key}: {e}; ignored"))).ok()
    };
    let building_levels = levels_of("building:levels");
    let roof_levels = levels_of("roof:levels");
    let levels = building_levels.map(|l| l + roof_levels.unwrap_or(0.0));

    let (top, source) = match (measured, levels) {
        (Some(h), _) => (h, HeightSource::Measured),
        (None, Some(l)) if l > 0.0 => ((l * rules.storey_height).min(MAX_HEIGHT_M), HeightSource::Estimated),
        (None, _) => (rules.default_height, HeightSource::Defaulted),
    };
    let fallback = match source {
        HeightSource::Measured => "used building:height instead",
        HeightSource::Estimated => "estimated from building:levels instead",
        HeightSource::Defaulted => "used the default height instead",
    };
    problems.iter_mut().for_each(|p| *p = format!("{p}; {fallback}"));
    problems.extend(level_problems);

    let mut min = 0.0;
    if let Some(v) = tags.get("min_height") {
        match parse_length(v) {
            Ok(m) => min = m,
            Err(e) => problems.push(format!("min_height: {e}; ignored")),
        }
    } else if let Some(v) = tags.get("building:min_level") {
        match parse_levels(v) {
            Ok(l) => min = l * rules.storey_height,
            Err(e) => problems.push(format!("building:min_level: {e}; ignored")),
        }
    }
    if min >= top {
        problems.push(format!("min_height {min:.2} m is not below the top {top:.2} m; ignored"));
        min = 0.0;
    }
    (BuildingHeight { top, min, levels: levels.filter(|&l| l > 0.0), source }, problems)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_in_the_forms_osm_uses() {
        let table: &[(&str, f64)] = &[
            ("12", 12.0),
            ("12.13 m", 12.13),
            ("12.13m", 12.13),
            ("12,5", 12.5),
            ("40 ft", 12.192),
            ("40ft", 12.192),
            ("40'", 12.192),
            ("40'6\"", 12.3444),
            ("40′", 12.192),
            ("12 m;15 m", 12.0),
            (" 7 metres ", 7.0),
            ("350 cm", 3.5),
            ("0", 0.0),
        ];
        for &(text, want) in table {
            let got = parse_length(text).unwrap_or_else(|e| panic!("{text}: {e}"));
            assert!((got - want).abs() < 1e-9, "{text}: got {got}, want {want}");
        }
    }

    #[test]
    fn bad_lengths_are_errors() {
        for text in
            ["tall", "", " ; 3", "NaN", "nan", "inf", "-3", "-3 m", "1,2,3", "1.2,3", "12 furlongs", "5000", "m"]
        {
            assert!(parse_length(text).is_err(), "{text:?} parsed as {:?}", parse_length(text));
        }
        assert_eq!(parse_length("-3"), Err(ValueError::Negative("-3".into())));
        assert_eq!(parse_length("tall"), Err(ValueError::NotANumber("tall".into())));
    }

    #[test]
    fn levels() {
        assert_eq!(parse_levels("5"), Ok(5.0));
        assert_eq!(parse_levels("2,5"), Ok(2.5));
        assert_eq!(parse_levels("4;5"), Ok(4.0));
        assert!(parse_levels("5 floors").is_err());
        assert!(parse_levels("-1").is_err());
        assert!(parse_levels("1000").is_err());
    }

    const RULES: HeightRules = HeightRules { storey_height: 3.0, default_height: 9.0 };

    fn height_of(tags: &[(&str, &str)]) -> (BuildingHeight, Vec<String>) {
        building_height(&Tags::from_pairs(tags.iter().copied()), &RULES)
    }

    #[test]
    fn height_then_levels_then_default() {
        let (h, p) = height_of(&[("building", "yes"), ("height", "12.13 m"), ("building:levels", "5")]);
        assert_eq!((h.top, h.source, h.levels, p.len()), (12.13, HeightSource::Measured, Some(5.0), 0));
        let (h, _) = height_of(&[("building:height", "20")]);
        assert_eq!((h.top, h.source), (20.0, HeightSource::Measured));
        let (h, _) = height_of(&[("building:levels", "4"), ("roof:levels", "1")]);
        assert_eq!((h.top, h.source, h.levels), (15.0, HeightSource::Estimated, Some(5.0)));
        let (h, p) = height_of(&[("building", "yes")]);
        assert_eq!((h.top, h.source, p.len()), (9.0, HeightSource::Defaulted, 0));
    }

    #[test]
    fn an_unparseable_height_falls_back_and_says_so() {
        let (h, p) = height_of(&[("height", "tall"), ("building:levels", "3")]);
        assert_eq!((h.top, h.source), (9.0, HeightSource::Estimated));
        assert_eq!(p.len(), 1);
        assert!(p[0].contains("height:") && p[0].contains("tall") && p[0].contains("building:levels"), "{p:?}");
        let (h, p) = height_of(&[("height", "-4")]);
        assert_eq!((h.top, h.source), (9.0, HeightSource::Defaulted));
        assert!(p[0].contains("negative") && p[0].contains("default"), "{p:?}");
        let (h, p) = height_of(&[("height", "NaN"), ("building:height", "14")]);
        assert_eq!((h.top, h.source, p.len()), (14.0, HeightSource::Measured, 1));
    }

    #[test]
    fn min_height_keeps_the_top_and_sets_the_storey() {
        let (h, p) = height_of(&[("height", "30"), ("min_height", "10"), ("building:levels", "5")]);
        assert_eq!((h.top, h.min, p.len()), (30.0, 10.0, 0));
        assert_eq!(h.storey_dm(&RULES), 40);
        let (h, _) = height_of(&[("building:levels", "6"), ("building:min_level", "2")]);
        assert_eq!((h.top, h.min), (18.0, 6.0));
        let (h, p) = height_of(&[("height", "5"), ("min_height", "8")]);
        assert_eq!((h.top, h.min, p.len()), (5.0, 0.0, 1));
    }

    #[test]
    fn storey_height_is_clamped_to_what_a_facade_map_holds() {
        let (h, _) = height_of(&[("height", "100"), ("building:levels", "5")]);
        assert_eq!(h.storey_dm(&RULES), 60);
        let (h, _) = height_of(&[("height", "4"), ("building:levels", "4")]);
        assert_eq!(h.storey_dm(&RULES), 25);
        let (h, _) = height_of(&[("height", "4")]);
        assert_eq!(h.storey_dm(&RULES), 30);
    }
}
